// Start-up benchmark (issue 35): a mission database of GB gigabytes (one real Base Config
// mission of 500 ticks at 256 particles a label, a second one SIGKILLed while running, then the
// first one's rows copied with INSERT ... SELECT until the file has the size:
// tests/support/big_history.h), and `unisat serve` started on it RUNS times. Reports, per start,
// the time from fork to the printed URL and to the first /healthz 200 (the bound: 2 s),
// the pages the start read, and for the first start the background quick_check: its time (what
// every start cost before it left the start path), the pages it read, and /healthz and the
// mission list answering while it ran.
//
//   bench_startup [GB=10] [OUT.json] [RUNS=3]
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "bench_util.h"
#include "tests/support/big_history.h"
#include "tests/support/cli_runner.h"
#include "tests/support/http_client.h"
#include "tests/support/server_process.h"

using nlohmann::json;
using namespace unisat::test;
using namespace unisat::bench;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

json wait_state(HttpClient& c, const std::string& id, const std::string& leave, int min_ticks) {
  for (;;) {
    const json m = c.get("/api/v1/missions/" + id).json();
    if (m.at("state") != leave && m.at("ticks").get<int>() >= min_ticks) return m;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

}  // namespace

int main(int argc, char** argv) {
  const double gb = argc > 1 ? std::atof(argv[1]) : 10.0;
  const std::string out_path = argc > 2 ? argv[2] : "";
  const int runs = argc > 3 ? std::atoi(argv[3]) : 3;
  if (!(gb > 0) || runs < 1) {
    spdlog::error("usage: bench_startup [GB > 0] [OUT.json] [RUNS >= 1]");
    return 2;
  }
  const auto db = scratch_dir() / "bench_startup.db";
  const auto remove_db = [&db] {
    for (const char* s : {"", "-wal", "-shm", ".log"}) std::filesystem::remove(db.string() + s);
  };
  remove_db();
  std::string source, killed;
  {
    ServerProcess server(db, {"--log-level", "warn"});
    HttpClient c(server.port());
    std::ifstream f(UNISAT_SOURCE_DIR "/data/missions/base.json");
    json def = json::parse(f);
    def["duration"] = 500;
    def["speed"] = 0;
    def["source"] = "simulated";
    source = c.post("/api/v1/missions", def.dump()).json().at("id");
    c.post("/api/v1/missions/" + source + "/start", "");
    wait_state(c, source, "running", 0);
    def["duration"] = 100000;
    def["speed"] = 20;
    killed = c.post("/api/v1/missions", def.dump()).json().at("id");
    c.post("/api/v1/missions/" + killed + "/start", "");
    wait_state(c, killed, "draft", 20);
    server.kill_now();
  }
  const auto t_build = Clock::now();
  const auto copies = grow_by_copies(db.string(), source, static_cast<std::int64_t>(gb * (1ll << 30)));
  const double build_s = ms_since(t_build) / 1e3;
  const auto bytes = static_cast<std::int64_t>(std::filesystem::file_size(db));
  spdlog::info("bench_startup: {} bytes ({} copies of a 500-tick mission) built in {:.1f} s", bytes, copies.size(), build_s);

  json starts = json::array();
  json check;
  for (int run = 0; run < runs; ++run) {
    const auto t0 = Clock::now();
    ServerProcess server(db, {"--log-level", "info"});
    const double url_ms = ms_since(t0);
    HttpClient c(server.port());
    const int health = c.get("/healthz").status;
    const double health_ms = ms_since(t0);
    const std::string m = c.get("/metrics").body;
    json one{{"run", run + 1},
             {"url_printed_ms", url_ms},
             {"healthz_ms", health_ms},
             {"healthz_status", health},
             {"start_pages_read", metric(m, "unisat_db_start_pages_read")},
             {"start_seconds_in_process", metric(m, "unisat_start_seconds")}};
    spdlog::info("bench_startup: start {}: {}", run + 1, one.dump());
    starts.push_back(one);
    if (run == 0) {
      // The background check: its time, and the API meanwhile.
      std::vector<double> health_lat, list_lat;
      json r;
      for (;;) {
        auto t = Clock::now();
        const int h = c.get("/healthz").status;
        health_lat.push_back(ms_since(t));
        t = Clock::now();
        const int l = c.get("/api/v1/missions?limit=50").status;
        list_lat.push_back(ms_since(t));
        if (h != 200 || l != 200) spdlog::error("bench_startup: /healthz {} and the list {} during the check", h, l);
        r = c.get("/readyz").json();
        if (r.at("db_check").at("state") != "checking") break;
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
      }
      check = {{"state", r.at("db_check").at("state")},
               {"seconds", r.at("db_check").at("seconds")},
               {"pages_read", r.at("db_check").at("pages_read")},
               {"page_count", r.at("db_check").at("page_count")},
               {"healthz_during_check_p50_ms", percentile(health_lat, 0.5)},
               {"healthz_during_check_max_ms", percentile(health_lat, 1.0)},
               {"list_during_check_p50_ms", percentile(list_lat, 0.5)},
               {"list_during_check_max_ms", percentile(list_lat, 1.0)},
               {"samples", health_lat.size()}};
      spdlog::info("bench_startup: background check: {}", check.dump());
      const json killed_m = c.get("/api/v1/missions/" + killed).json();
      if (killed_m.at("state") != "interrupted") spdlog::error("bench_startup: the killed mission is {}", killed_m.dump());
    }
    server.stop();
  }
  std::vector<double> health_ms;
  for (const auto& s : starts) health_ms.push_back(s.at("healthz_ms").get<double>());
  const json report{{"benchmark", "startup"},
                    {"database_bytes", bytes},
                    {"pages", bytes / 4096},
                    {"missions", copies.size() + 2},
                    {"build_seconds", build_s},
                    {"starts", starts},
                    {"healthz_ms_max", percentile(health_ms, 1.0)},
                    {"background_check", check}};
  std::printf("startup: %.2f GB database (%zu missions), %d starts: /healthz after %.0f ms at most (bound 2000 ms), "
              "%s pages read to start; background quick_check %s in %.1f s reading %s pages, /healthz meanwhile p50 %.1f "
              "ms max %.1f ms, mission list p50 %.1f ms max %.1f ms\n",
              static_cast<double>(bytes) / (1ll << 30), copies.size() + 2, runs, percentile(health_ms, 1.0),
              starts[0].at("start_pages_read").dump().c_str(), check.at("state").get<std::string>().c_str(),
              check.at("seconds").get<double>(), check.at("pages_read").dump().c_str(),
              check.at("healthz_during_check_p50_ms").get<double>(), check.at("healthz_during_check_max_ms").get<double>(),
              check.at("list_during_check_p50_ms").get<double>(), check.at("list_during_check_max_ms").get<double>());
  if (!out_path.empty()) std::ofstream(out_path) << report.dump(2) << "\n";
  remove_db();
  return percentile(health_ms, 1.0) < 2000 && check.at("state") == "ok" ? 0 : 1;
}
