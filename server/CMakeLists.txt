# The `unisat` executable (subcommands; the HTTP/WebSocket server comes later).
add_library(unisat_cli
  cli_args.cpp
  cli_bench.cpp
  cli_filter.cpp
  cli_ospa2.cpp
  cli_simulate.cpp
  svg_plot.cpp
)
target_include_directories(unisat_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(unisat_cli PUBLIC unisat_api spdlog::spdlog PRIVATE unisat_warnings)

add_executable(unisat main.cpp)
target_link_libraries(unisat PRIVATE unisat_cli unisat_warnings)
set_target_properties(unisat PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
