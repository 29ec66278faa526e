find_package(Catch2 2.13 REQUIRED)
include(Catch)

# Test code is not the code under test: the test files and Catch's main build at -O0 in both
# trees (-O3 cost 28 s for catch_main.cpp alone; at -O1 GCC 12 gives false -Warray-bounds on
# std::string in test bodies); the libraries they test keep their tree's level, and the
# benchmarks -O3.
set(UNISAT_TEST_OPT -O0)

add_library(unisat_catch_main OBJECT support/catch_main.cpp)
target_link_libraries(unisat_catch_main PUBLIC Catch2::Catch2)
target_compile_options(unisat_catch_main PRIVATE ${UNISAT_TEST_OPT})

# The tests' HTTP and WebSocket clients (http_client.h), compiled once: Beast's templates cost
# ~45 s of compile time in each test file that instantiated them under the sanitizers.
find_package(Boost 1.74 REQUIRED)
add_library(unisat_test_client STATIC support/http_client.cpp)
target_link_libraries(unisat_test_client PUBLIC nlohmann_json::nlohmann_json Boost::headers Threads::Threads
                                         PRIVATE unisat_warnings)
target_include_directories(unisat_test_client PUBLIC ${PROJECT_SOURCE_DIR})
if(UNISAT_SANITIZE)
  # -O0 like the test files: at -O2 under the sanitizers it took 160 s to compile (two compiles
  # at once, measured). The Release tree keeps -O3: the benchmarks' WebSocket viewers use it.
  target_compile_options(unisat_test_client PRIVATE -O0)
endif()

# One test executable per component, named after it; registered by its path under tests/ without
# ".cpp" (engine/belief/test_lmb), the target and the ctest prefix are the file's name (test_lmb).
function(unisat_test path)
  get_filename_component(name ${path} NAME)
  # ctest splits a test name at ';' into entries whose filters match nothing (and pass).
  file(STRINGS ${path}.cpp _semicolon_names REGEX "TEST_CASE\\(\"[^\"]*;")
  if(_semicolon_names)
    message(FATAL_ERROR "tests/${path}.cpp: a TEST_CASE name contains ';' (ctest would split it)")
  endif()
  # A name starting with '-' is taken by Catch for an option: the test prints its usage and passes.
  file(STRINGS ${path}.cpp _dash_names REGEX "TEST_CASE\\(\"-")
  if(_dash_names)
    message(FATAL_ERROR "tests/${path}.cpp: a TEST_CASE name starts with '-' (Catch would read it as an option)")
  endif()
  add_executable(${name} ${path}.cpp $<TARGET_OBJECTS:unisat_catch_main>)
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
    engine/belief/test_adaptive_birth
    engine/belief/test_birth_places
    engine/belief/test_association
    engine/belief/test_belief_init
    engine/belief/test_entropy
    engine/belief/test_glmb_filter
    engine/belief/test_lmb
    engine/belief/test_murty
    engine/belief/test_search_areas
    engine/core/test_assignment
    engine/loop/test_mission_cost
    engine/models/test_models
    engine/models/test_polygon
    engine/models/test_spatial_density
    engine/models/test_workspace
    engine/planning/test_candidate_paths
    engine/planning/test_planner
    engine/planning/test_team_planner
    engine/simulation/test_monte_carlo
    engine/simulation/test_ospa
    engine/simulation/test_ospa2
    engine/simulation/test_simulation
    api/formats/test_cot
    api/formats/test_geodetic
    api/formats/test_geojson
    api/formats/test_plan_files
    api/formats/test_tracks_csv
    api/routes/test_geo_export
    api/routes/test_openapi
    api/routes/test_replay_command
    api/routes/test_router
    api/wire/test_base64
    api/wire/test_mission_bundle
    api/wire/test_mission_json
    api/wire/test_mission_request
    api/wire/test_scenario_json
    server/cli/test_cli_bench
    server/cli/test_cli_db
    server/cli/test_cli_filter
    server/cli/test_cli_ospa2
    server/cli/test_serve_config
    server/http/test_http_server
    server/http/test_static_files
    server/runtime/test_autopilot
    server/runtime/test_cot_push
    server/runtime/test_malloc_arenas
    server/runtime/test_tick_watchdog
    server/test_faults
    server/test_history
    server/test_hostile_input
    server/test_search_readout
    server/test_server
    db/test_cloud_blob
    server/test_startup
    db/test_mbtiles
    db/test_store
  )
  unisat_test(${t})
  get_filename_component(_target ${t} NAME)
  # One precompiled header for every test (same flags): the first test builds it.
  if(UNISAT_PCH AND _unisat_pch_owner)
    target_precompile_headers(${_target} REUSE_FROM ${_unisat_pch_owner})
  elseif(UNISAT_PCH)
    target_precompile_headers(${_target} PRIVATE <catch2/catch.hpp> <nlohmann/json.hpp> <Eigen/Dense> <string>
                              <vector> <functional> <filesystem>)
    set(_unisat_pch_owner ${_target})
  endif()
endforeach()
# GCC 12's <regex> (used by test_openapi's schema checker for "pattern") gives a false
# -Wmaybe-uninitialized in std::function under the sanitizers; it is libstdc++'s, not ours.
set_source_files_properties(api/routes/test_openapi.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
# The same false positive from Beast's response parser (boost::none in basic_parser) under the
# sanitizers in test_history's inlining; Beast's, not ours.
set_source_files_properties(server/test_history.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
target_link_libraries(test_store PRIVATE unisat_db)
target_link_libraries(test_cloud_blob PRIVATE unisat_db)
target_link_libraries(test_http_server PRIVATE unisat_net)
find_package(ZLIB REQUIRED)
target_link_libraries(test_history PRIVATE ZLIB::ZLIB)  # it gunzips an export

# Fuzz targets: "fuzz replay: NAME" runs each over its committed corpus (tests/fuzz/corpus);
# `make fuzz` builds and runs the libFuzzer executables (clang, -DUNISAT_FUZZ=ON).
add_subdirectory(fuzz)

# Benchmarks and tools (not tests): `make bench` runs them. Not in the sanitizer build
# (figures under ASan mean nothing, and `make test` builds that tree from scratch).
if(NOT UNISAT_SANITIZE)
add_executable(bench_filter bench/bench_filter.cpp)
target_link_libraries(bench_filter PRIVATE unisat_api unisat_warnings)
set_target_properties(bench_filter PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The scene of the GM-GLMB demo of Vo and Vo's RFS toolbox (bench/demo_scene.h).
add_executable(bench_demo_scene bench/bench_demo_scene.cpp)
target_link_libraries(bench_demo_scene PRIVATE unisat_api unisat_warnings)
set_target_properties(bench_demo_scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(record_scene bench/record_scene.cpp)
target_link_libraries(record_scene PRIVATE unisat_api unisat_warnings)
set_target_properties(record_scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(bench_planner bench/bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE unisat_api unisat_warnings)
set_target_properties(bench_planner PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The server benchmarks run a real `unisat serve` (tests/support/server_process.h).
add_executable(bench_history bench/bench_history.cpp)
target_link_libraries(bench_history PRIVATE unisat_cli unisat_test_client unisat_warnings)
target_compile_definitions(bench_history PRIVATE UNISAT_BINARY="$<TARGET_FILE:unisat>"
                                                 UNISAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(bench_history PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# What a stored tick holds (docs/operations.md): three missions on a real server, or a stored file.
add_executable(bench_tick_size bench/bench_tick_size.cpp)
target_link_libraries(bench_tick_size PRIVATE unisat_db unisat_cli unisat_test_client unisat_warnings)
target_compile_definitions(bench_tick_size PRIVATE UNISAT_BINARY="$<TARGET_FILE:unisat>"
                                                   UNISAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(bench_tick_size PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(bench_startup bench/bench_startup.cpp)
target_link_libraries(bench_startup PRIVATE unisat_cli unisat_test_client unisat_warnings)
target_compile_definitions(bench_startup PRIVATE UNISAT_BINARY="$<TARGET_FILE:unisat>"
                                                 UNISAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(bench_startup PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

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

# The MAVLink bridge (server/mavlink/) against the simulated autopilot (server/mavlink/sim), and with a real
# `unisat serve`: one ctest entry per test file in server/mavlink/test. Release tree only, as above.
if(UNISAT_WEB AND NOT UNISAT_SANITIZE)
  file(GLOB _bridge_tests CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/server/mavlink/test/*.test.mjs")
  foreach(_t ${_bridge_tests})
    get_filename_component(_name "${_t}" NAME_WE)
    add_test(NAME "bridge: ${_name}" COMMAND "${UNISAT_NODE}" --test --test-reporter=spec "${_t}")
    set_tests_properties("bridge: ${_name}" PROPERTIES TIMEOUT 300
      ENVIRONMENT "UNISAT_BINARY=$<TARGET_FILE:unisat>;UNISAT_WEB_ROOT=${UNISAT_WEB_ROOT};UNISAT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()

# Packaging (docker/, scripts/build-release.sh) without Docker, which CI does not have: the
# runtime layout installed from this tree (no rebuild) and served with the image's CMD, the
# Dockerfile's steps, the compose file; and the Kubernetes bench Jobs run as local processes.
# Release tree only: the layout needs the web app, and the sanitizer build has none.
if(UNISAT_WEB AND NOT UNISAT_SANITIZE)
  add_test(NAME "packaging: runtime layout, image start command and Dockerfile steps"
           COMMAND bash "${PROJECT_SOURCE_DIR}/tests/docker/test_packaging.sh")
  set_tests_properties("packaging: runtime layout, image start command and Dockerfile steps" PROPERTIES
    TIMEOUT 60 ENVIRONMENT "UNISAT_BUILD_DIR=${PROJECT_BINARY_DIR};UNISAT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_test(NAME "bench job: the k8s shards merge to the single-process study"
           COMMAND bash "${PROJECT_SOURCE_DIR}/tests/docker/test_bench_job.sh")
  set_tests_properties("bench job: the k8s shards merge to the single-process study" PROPERTIES
    TIMEOUT 120 PROCESSORS 2
    ENVIRONMENT "UNISAT_BINARY=$<TARGET_FILE:unisat>;UNISAT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_test(NAME "study grid: the map's nine cells, its table and heat map"
           COMMAND bash "${PROJECT_SOURCE_DIR}/tests/scripts/test_study_grid.sh")
  set_tests_properties("study grid: the map's nine cells, its table and heat map" PROPERTIES
    TIMEOUT 300 PROCESSORS 2
    ENVIRONMENT "UNISAT_BINARY=$<TARGET_FILE:unisat>;UNISAT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
