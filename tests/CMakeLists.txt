find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_library(unisat_catch_main OBJECT catch_main.cpp)
target_link_libraries(unisat_catch_main PUBLIC Catch2::Catch2)

# One test executable per component, named after it.
function(unisat_test name)
  # ctest splits a test name at ';' into entries whose filters match nothing (and pass).
  file(STRINGS ${name}.cpp _semicolon_names REGEX "TEST_CASE\\(\"[^\"]*;")
  if(_semicolon_names)
    message(FATAL_ERROR "tests/${name}.cpp: a TEST_CASE name contains ';' (ctest would split it)")
  endif()
  add_executable(${name} ${name}.cpp $<TARGET_OBJECTS:unisat_catch_main>)
  target_link_libraries(${name} PRIVATE unisat_cli Catch2::Catch2 unisat_warnings)
  target_compile_definitions(${name} PRIVATE UNISAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             UNISAT_BINARY="$<TARGET_FILE:unisat>")
  if(UNISAT_SANITIZE)
    target_compile_definitions(${name} PRIVATE UNISAT_SANITIZED=1)
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}: ")
endfunction()

foreach(t
    test_assignment
    test_association
    test_base64
    test_belief_init
    test_cli_bench
    test_cli_filter
    test_cli_ospa2
    test_entropy
    test_glmb_filter
    test_history
    test_http_server
    test_lmb
    test_mission_bundle
    test_mission_json
    test_mission_request
    test_models
    test_murty
    test_openapi
    test_planner
    test_ospa2
    test_replay_command
    test_router
    test_scenario_json
    test_server
    test_simulation
    test_spatial_density
    test_static_files
    test_store
    test_tracks_csv
  )
  unisat_test(${t})
endforeach()
# GCC 12's <regex> (used by test_openapi's schema checker for "pattern") gives a false
# -Wmaybe-uninitialized in std::function under the sanitizers; it is libstdc++'s, not ours.
set_source_files_properties(test_openapi.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
# The same false positive from Beast's response parser (boost::none in basic_parser) under the
# sanitizers in test_history's inlining; Beast's, not ours.
set_source_files_properties(test_history.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
target_link_libraries(test_store PRIVATE unisat_db)
target_link_libraries(test_http_server PRIVATE unisat_net)

# Benchmarks and tools (not tests): `make bench` runs them. Not in the sanitizer build
# (figures under ASan mean nothing, and `make test` builds that tree from scratch).
if(NOT UNISAT_SANITIZE)
add_executable(bench_filter bench/bench_filter.cpp)
target_link_libraries(bench_filter PRIVATE unisat_api unisat_warnings)
set_target_properties(bench_filter PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(record_scene bench/record_scene.cpp)
target_link_libraries(record_scene PRIVATE unisat_api unisat_warnings)
set_target_properties(record_scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(bench_planner bench/bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE unisat_api unisat_warnings)
set_target_properties(bench_planner PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The server benchmarks run a real `unisat serve` (tests/server_process.h).
add_executable(bench_history bench/bench_history.cpp)
target_link_libraries(bench_history PRIVATE unisat_cli unisat_warnings)
target_compile_definitions(bench_history PRIVATE UNISAT_BINARY="$<TARGET_FILE:unisat>"
                                                 UNISAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(bench_history PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(bench_stream bench/bench_stream.cpp)
target_link_libraries(bench_stream PRIVATE unisat_cli unisat_warnings)
target_compile_definitions(bench_stream PRIVATE UNISAT_BINARY="$<TARGET_FILE:unisat>")
set_target_properties(bench_stream PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endif()

# The browser app in Debian's Chromium (playwright-core), against a real `unisat serve`: one
# ctest entry per test file in web/test. Release tree only (the sanitizer build skips them).
if(UNISAT_WEB AND NOT UNISAT_SANITIZE)
  file(GLOB _web_tests CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/web/test/*.test.mjs")
  foreach(_t ${_web_tests})
    get_filename_component(_name "${_t}" NAME_WE)
    add_test(NAME "web: ${_name}" COMMAND "${UNISAT_NODE}" --test --test-reporter=spec "${_t}")
    set_tests_properties("web: ${_name}" PROPERTIES TIMEOUT 300
      ENVIRONMENT "UNISAT_BINARY=$<TARGET_FILE:unisat>;UNISAT_WEB_ROOT=${UNISAT_WEB_ROOT};UNISAT_SHOTS=${PROJECT_BINARY_DIR}/screenshots")
  endforeach()
endif()
