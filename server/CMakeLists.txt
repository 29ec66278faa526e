# The `unisat` executable: the subcommands and the mission server (`unisat serve`).
find_package(Boost 1.74 REQUIRED)
add_library(unisat_cli
  auth.cpp
  cli_args.cpp
  cli_bench.cpp
  cli_filter.cpp
  cli_ospa2.cpp
  cli_serve.cpp
  cli_simulate.cpp
  cot_push.cpp
  front.cpp
  metrics.cpp
  mission_manager.cpp
  mission_session.cpp
  origin_policy.cpp
  replay_session.cpp
  serve_config.cpp
  static_files.cpp
  svg_plot.cpp
)
target_include_directories(unisat_cli PUBLIC ${PROJECT_SOURCE_DIR})
# unisat_net (the Beast front) is defined below.
target_link_libraries(unisat_cli PUBLIC unisat_api unisat_db unisat_net Boost::headers spdlog::spdlog
                                 PRIVATE unisat_warnings)
if(UNISAT_PCH)
  # <utility> first: Boost 1.74's asio/awaitable.hpp uses std::exchange without including it.
  target_precompile_headers(unisat_cli PRIVATE <utility> <nlohmann/json.hpp> <Eigen/Dense> <spdlog/spdlog.h>
                            <boost/asio/strand.hpp> <boost/asio/steady_timer.hpp> <boost/asio/ip/tcp.hpp>
                            <boost/beast/core.hpp> <boost/beast/http.hpp> <boost/beast/websocket.hpp>)
endif()


add_executable(unisat main.cpp)
target_link_libraries(unisat PRIVATE unisat_cli unisat_warnings)
set_target_properties(unisat PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The network front (Boost.Beast): HTTP/1.1 and WebSocket on one port (server/http_server.h).
find_package(Boost 1.74 REQUIRED)
add_library(unisat_net
  http_server.cpp
  http_session.cpp
  log_format.cpp
  server_core.cpp
  ws_session.cpp
)
target_include_directories(unisat_net PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(unisat_net PUBLIC unisat_api Boost::headers Threads::Threads spdlog::spdlog
                                 PRIVATE unisat_warnings)
if(UNISAT_PCH)
  # <utility> first: Boost 1.74's asio/awaitable.hpp uses std::exchange without including it.
  target_precompile_headers(unisat_net PRIVATE <utility> <nlohmann/json.hpp> <Eigen/Dense> <spdlog/spdlog.h>
                            <boost/asio/strand.hpp> <boost/asio/steady_timer.hpp> <boost/asio/ip/tcp.hpp>
                            <boost/beast/core.hpp> <boost/beast/http.hpp> <boost/beast/websocket.hpp>)
endif()
