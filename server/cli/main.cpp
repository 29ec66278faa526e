// The `unisat` executable: one binary, with subcommands.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <string>
#include <vector>

#include "server/cli/cli_db.h"
#include "server/cli/cli_filter.h"
#include "server/cli/cli_bench.h"
#include "server/cli/cli_ospa2.h"
#include "server/cli/cli_serve.h"
#include "server/cli/cli_sense.h"
#include "server/cli/cli_simulate.h"
#include "server/telemetry/log_format.h"

namespace {

constexpr const char* kUsage =
    "usage: unisat <command> [options]\n"
    "commands:\n"
    "  filter   run the belief filter over recorded scans (unisat filter --help)\n"
    "  simulate one simulated mission of a scenario (unisat simulate --help)\n"
    "  sense    the simulated detector of a live mission flown by an autopilot (unisat sense --help)\n"
    "  bench    the Monte Carlo study of planners on scenarios (unisat bench --help)\n"
    "  ospa2    OSPA(2) tracking error between true and estimated tracks (unisat ospa2 --help)\n"
    "  serve    the mission server: REST API, WebSocket stream, SQLite store (unisat serve --help)\n"
    "  db       the mission database: `db check PATH [--full]`, its integrity (unisat db --help)\n"
    "  version  print the version\n";

}  // namespace

int main(int argc, char** argv) {
  // Logs go to stderr so that stdout carries only the command's output.
  spdlog::set_default_logger(spdlog::stderr_color_mt("unisat"));
  unisat::server::set_log_format("text");  // `unisat serve --log-format json` switches to JSON lines
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  const std::vector<std::string> rest(argv + 2, argv + argc);
  if (cmd == "filter") return unisat::cli::run_filter(rest);
  if (cmd == "ospa2") return unisat::cli::run_ospa2(rest);
  if (cmd == "simulate") return unisat::cli::run_simulate(rest);
  if (cmd == "sense") return unisat::cli::run_sense(rest);
  if (cmd == "bench") return unisat::cli::run_bench(rest);
  if (cmd == "serve") return unisat::cli::run_serve(rest);
  if (cmd == "db") return unisat::cli::run_db(rest);
  if (cmd == "version" || cmd == "--version") {
    std::puts("unisat 0.1.0");
    return 0;
  }
  if (cmd == "help" || cmd == "--help" || cmd == "-h") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  spdlog::error("unknown command '{}'", cmd);
  std::fputs(kUsage, stderr);
  return 2;
}
