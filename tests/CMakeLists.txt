find_package(Catch2 2.13 REQUIRED)
include(Catch)

# Test code is not the code under test: the test files and Catch's main build at -O0 in both
# trees (-O3 cost 28 s for catch_main.cpp alone; at -O1 GCC 12 gives false -Warray-bounds on
# std::string in test bodies); the libraries they test keep their tree's level, and the
# benchmarks -O3.
set(UNISAT_TEST_OPT -O0)

add_library(unisat_catch_main OBJECT catch_main.cpp)
target_link_libraries(unisat_catch_main PUBLIC Catch2::Catch2)
target_compile_options(unisat_catch_main PRIVATE ${UNISAT_TEST_OPT})

# The tests' HTTP and WebSocket clients (http_client.h), compiled once: Beast's templates cost
# ~45 s of compile time in each test file that instantiated them under the sanitizers.
find_package(Boost 1.74 REQUIRED)
add_library(unisat_test_client STATIC http_client.cpp)
target_link_libraries(unisat_test_client PUBLIC nlohmann_json::nlohmann_json Boost::headers Threads::Threads
                                         PRIVATE unisat_warnings)
if(UNISAT_SANITIZE)
  # -O0 like the test files: at -O2 under the sanitizers it took 160 s to compile (two compiles
  # at once, measured). The Release tree keeps -O3: the benchmarks' WebSocket viewers use it.
  target_compile_options(unisat_test_client PRIVATE -O0)
endif()

# One test executable per component, named after it.
function(unisat_test name)
  # ctest splits a test name at ';' into entries whose filters match nothing (and pass).
  file(STRINGS ${name}.cpp _semicolon_names REGEX "TEST_CASE\\(\"[^\"]*;")
  if(_semicolon_names)
    message(FATAL_ERROR "tests/${name}.cpp: a TEST_CASE name contains ';' (ctest would split it)")
  endif()
  # A name starting with '-' is taken by Catch for an option: the test prints its usage and passes.
  file(STRINGS ${name}.cpp _dash_names REGEX "TEST_CASE\\(\"-")
  if(_dash_names)
    message(FATAL_ERROR "tests/${name}.cpp: a TEST_CASE name starts with '-' (Catch would read it as an option)")
  endif()
  add_executable(${name} ${name}.cpp $<TARGET_OBJECTS:unisat_catch_main>)
  target_link_libraries(${name} PRIVATE unisat_cli unisat_test_client Catch2::Catch2 unisat_warnings)
  target_compile_definitions(${name} PRIVATE UNISAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             UNISAT_BINARY="$<TARGET_FILE:unisat>")
  if(UNISAT_SANITIZE)
    target_compile_definitions(${name} PRIVATE UNISAT_SANITIZED=1)
  endif()
  # The test bodies are not the hot code: at -O0 a Catch+Beast test file compiled 3x faster
  # under the sanitizers (test_server.cpp: 240 s at -O2 -g, 72 s at -O0 -g1, measured).
  target_compile_options(${name} PRIVATE ${UNISAT_TEST_OPT})
  catch_discover_tests(${name} TEST_PREFIX "${name}: ")
endfunction()

foreach(t
    test_assignment
    test_association
    test_base64
    test_belief_init
    test_candidate_paths
    test_cli_bench
    test_cli_filter
    test_cli_ospa2
    test_cot
    test_cot_push
    test_entropy
    test_faults
    test_geo_export
    test_geodetic
    test_geojson
    test_glmb_filter
    test_history
    test_hostile_input
    test_http_server
    test_lmb
    test_mbtiles
    test_mission_bundle
    test_mission_cost
    test_mission_json
    test_mission_request
    test_models
    test_monte_carlo
    test_murty
    test_openapi
    test_plan_files
    test_planner
    test_team_planner
    test_polygon
    test_ospa2
    test_replay_command
    test_router
    test_scenario_json
    test_search_areas
    test_search_readout
    test_serve_config
    test_server
    test_simulation
    test_spatial_density
    test_static_files
    test_store
    test_tick_watchdog
    test_tracks_csv
    test_workspace
  )
  unisat_test(${t})
  # One precompiled header for every test (same flags): the first test builds it.
  if(UNISAT_PCH AND _unisat_pch_owner)
    target_precompile_headers(${t} REUSE_FROM ${_unisat_pch_owner})
  elseif(UNISAT_PCH)
    target_precompile_headers(${t} PRIVATE <catch2/catch.hpp> <nlohmann/json.hpp> <Eigen/Dense> <string>
                              <vector> <functional> <filesystem>)
    set(_unisat_pch_owner ${t})
  endif()
endforeach()
# GCC 12's <regex> (used by test_openapi's schema checker for "pattern") gives a false
# -Wmaybe-uninitialized in std::function under the sanitizers; it is libstdc++'s, not ours.
set_source_files_properties(test_openapi.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
# The same false positive from Beast's response parser (boost::none in basic_parser) under the
# sanitizers in test_history's inlining; Beast's, not ours.
set_source_files_properties(test_history.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
target_link_libraries(test_store PRIVATE unisat_db)
target_link_libraries(test_http_server PRIVATE unisat_net)

# Fuzz targets: "fuzz replay: NAME" runs each over its committed corpus (tests/fuzz/corpus);
# `make fuzz` builds and runs the libFuzzer executables (clang, -DUNISAT_FUZZ=ON).
add_subdirectory(fuzz)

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
target_link_libraries(bench_history PRIVATE unisat_cli unisat_test_client unisat_warnings)
target_compile_definitions(bench_history PRIVATE UNISAT_BINARY="$<TARGET_FILE:unisat>"
                                                 UNISAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(bench_history PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(bench_stream bench/bench_stream.cpp)
target_link_libraries(bench_stream PRIVATE unisat_cli unisat_test_client unisat_warnings)
target_compile_definitions(bench_stream PRIVATE UNISAT_BINARY="$<TARGET_FILE:unisat>")
set_target_properties(bench_stream PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(bench_soak bench/bench_soak.cpp)
target_link_libraries(bench_soak PRIVATE unisat_cli unisat_test_client unisat_warnings)
target_compile_definitions(bench_soak PRIVATE UNISAT_BINARY="$<TARGET_FILE:unisat>"
                                              UNISAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(bench_soak PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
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

# Packaging (docker/, scripts/build-release.sh) without Docker, which CI does not have: the
# runtime layout installed from this tree (no rebuild) and served with the image's CMD, the
# Dockerfile's steps, the compose file; and the Kubernetes bench Jobs run as local processes.
# Release tree only: the layout needs the web app, and the sanitizer build has none.
if(UNISAT_WEB AND NOT UNISAT_SANITIZE)
  add_test(NAME "packaging: runtime layout, image start command and Dockerfile steps"
           COMMAND bash "${PROJECT_SOURCE_DIR}/tests/test_packaging.sh")
  set_tests_properties("packaging: runtime layout, image start command and Dockerfile steps" PROPERTIES
    TIMEOUT 60 ENVIRONMENT "UNISAT_BUILD_DIR=${PROJECT_BINARY_DIR};UNISAT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_test(NAME "bench job: the k8s shards merge to the single-process study"
           COMMAND bash "${PROJECT_SOURCE_DIR}/tests/test_bench_job.sh")
  set_tests_properties("bench job: the k8s shards merge to the single-process study" PROPERTIES
    TIMEOUT 120 PROCESSORS 2
    ENVIRONMENT "UNISAT_BINARY=$<TARGET_FILE:unisat>;UNISAT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_test(NAME "study grid: the map's nine cells, its table and heat map"
           COMMAND bash "${PROJECT_SOURCE_DIR}/tests/test_study_grid.sh")
  set_tests_properties("study grid: the map's nine cells, its table and heat map" PROPERTIES
    TIMEOUT 300 PROCESSORS 2
    ENVIRONMENT "UNISAT_BINARY=$<TARGET_FILE:unisat>;UNISAT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
