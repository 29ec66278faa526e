# The `unisat` executable: the subcommands and the mission server (`unisat serve`), in groups:
#   http/       the HTTP/WebSocket transport (Beast sessions, limits) and the front that every
#               request passes (bearer tokens, the Origin check, the browser app's static files)
#   runtime/    the missions: MissionManager, a MissionSession per mission, a ReplaySession per
#               replay socket, the CoT push
#   telemetry/  the Prometheus metrics and the log line formats (with the request id)
#   cli/        main.cpp, the subcommands (cli_*.cpp), `serve`'s configuration, the study's SVG
find_package(Boost 1.74 REQUIRED)
add_library(unisat_cli
  cli/budget_flags.cpp
  cli/cli_args.cpp
  cli/cli_bench.cpp
  cli/cli_db.cpp
  cli/cli_filter.cpp
  cli/cli_ospa2.cpp
  cli/cli_serve.cpp
  cli/cli_sense.cpp
  cli/cli_simulate.cpp
  cli/serve_config.cpp
  cli/svg_plot.cpp
  http/auth.cpp
  http/front.cpp
  http/origin_policy.cpp
  http/static_files.cpp
  runtime/basemap_set.cpp
  runtime/cot_push.cpp
  runtime/db_checker.cpp
  runtime/malloc_arenas.cpp
  runtime/tick_watchdog.cpp
  runtime/mission_manager.cpp
  runtime/autopilot_board.cpp
  runtime/mission_retention.cpp
  runtime/mission_session.cpp
  runtime/mission_session_commands.cpp
  runtime/mission_session_engine.cpp
  runtime/mission_session_ticks.cpp
  runtime/replay_session.cpp
  telemetry/metrics.cpp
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


add_executable(unisat cli/main.cpp)
target_link_libraries(unisat PRIVATE unisat_cli unisat_warnings)
set_target_properties(unisat PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The network front (Boost.Beast): HTTP/1.1 and WebSocket on one port (server/http/http_server.h).
find_package(Boost 1.74 REQUIRED)
add_library(unisat_net
  http/http_server.cpp
  http/http_session.cpp
  http/server_core.cpp
  http/ws_session.cpp
  telemetry/log_format.cpp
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
