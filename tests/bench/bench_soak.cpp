// Soak benchmark: MISSIONS simulated Base Config missions at 10 ticks per second at once,
// VIEWERS WebSocket viewers spread over them, and wrk on the REST API, all for SECONDS against
// a real `unisat serve` on loopback. Reports every 10 s the server's resident memory, ticks
// run, WebSocket clients and dropped frames; at the end the tick latency p50/p99 after the
// warm-up (from the server's unisat_tick_seconds histogram), the memory trend after the
// warm-up, wrk's requests and non-2xx answers, and what the viewers saw. Then the crash: the
// server is SIGKILLed with every mission running, started again on the same file (the time
// from the fork to its URL and to the first /healthz 200), every mission (interrupted) is
// resumed and runs RESUME_SECONDS more, the server stops, and every mission's stored ticks are
// checked: t = 0..n-1 with no gap, missions.ticks = n, no orphan particle row
// (db::Store::check_mission). The ticks stored and the bytes a tick are the file's.
// scripts/soak.sh runs it.
//
//   bench_soak [MISSIONS=20] [VIEWERS=100] [SECONDS=600] [OUT.json] [WRK_CONNECTIONS=16] [RESUME_SECONDS=20]
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "bench_util.h"
#include "db/store.h"
#include "tests/support/cli_runner.h"
#include "tests/support/http_client.h"
#include "tests/support/server_process.h"

using nlohmann::json;
using namespace unisat::test;
using namespace unisat::bench;
using Clock = std::chrono::steady_clock;

namespace {

struct ViewerStats {
  std::atomic<long> ticks{0}, gaps{0}, unexpected_closes{0}, connects{0};
};

/// One viewer: reads the stream of `path` until `stop`, counting ticks and gaps in t.
void view(std::uint16_t port, const std::string& path, const std::atomic<bool>& stop, ViewerStats& st) {
  while (!stop) {
    try {
      WsClient ws(port, path);
      st.connects.fetch_add(1);
      int last_t = -1;
      bool ended = false;
      while (!stop && !ws.closed()) {
        auto msg = ws.read(std::chrono::milliseconds(500));
        if (!msg) continue;
        const json j = json::parse(*msg);
        const std::string type = j.value("type", "");
        if (type == "tick") {
          const int t = j.at("t");
          if (last_t >= 0 && t != last_t + 1) st.gaps.fetch_add(1);
          last_t = t;
          st.ticks.fetch_add(1);
        } else if (type == "state" && j.value("state", "") != "running") {
          ended = true;
        }
      }
      if (!stop && !ended) st.unexpected_closes.fetch_add(1);
      if (ended) return;
    } catch (const std::exception&) {
      if (!stop) st.unexpected_closes.fetch_add(1);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
}

long rss_slope_kib_per_min(const json& samples, int from_second) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& s : samples) {
    const double x = s.at("second").get<double>() / 60.0, y = s.at("rss_kib").get<double>();
    if (s.at("second").get<int>() < from_second) continue;
    n += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  if (n < 2 || n * sxx - sx * sx == 0) return 0;
  return static_cast<long>((n * sxy - sx * sy) / (n * sxx - sx * sx));
}

}  // namespace

int main(int argc, char** argv) {
  const int missions = argc > 1 ? std::atoi(argv[1]) : 20;
  const int viewers = argc > 2 ? std::atoi(argv[2]) : 100;
  const int seconds = argc > 3 ? std::atoi(argv[3]) : 600;
  const std::string out_path = argc > 4 ? argv[4] : "";
  const int wrk_connections = argc > 5 ? std::atoi(argv[5]) : 16;
  const int resume_seconds = argc > 6 ? std::atoi(argv[6]) : 20;
  if (missions < 1 || viewers < 0 || seconds < 20 || wrk_connections < 1 || resume_seconds < 1) {
    spdlog::error("usage: bench_soak [MISSIONS] [VIEWERS] [SECONDS >= 20] [OUT.json] [WRK_CONNECTIONS] [RESUME_SECONDS >= 1]");
    return 2;
  }
  const int warmup = std::max(10, std::min(60, seconds / 5) / 10 * 10);  // a sample falls on it
  const auto db = scratch_dir() / "bench_soak.db";
  for (const char* s : {"", "-wal", "-shm", ".log"}) std::filesystem::remove(db.string() + s);
  auto server = std::make_unique<ServerProcess>(db, std::vector<std::string>{"--particles", "32", "--log-level", "warn"});
  auto client = std::make_unique<HttpClient>(server->port());
  HttpClient& c = *client;

  // Missions long enough to run the whole soak at 10 ticks per second.
  std::ifstream base_file(UNISAT_SOURCE_DIR "/data/missions/base.json");
  const json base = json::parse(base_file);
  std::vector<std::string> ids;
  for (int k = 0; k < missions; ++k) {
    json def = base;
    def["duration"] = 10 * seconds + 100;
    def["speed"] = 10;
    def["seed"] = k + 1;
    def["source"] = "simulated";
    def["name"] = "soak-" + std::to_string(k);
    const auto made = c.post("/api/v1/missions", def.dump());
    if (made.status != 201) {
      spdlog::error("create failed: {} {}", made.status, made.body);
      return 1;
    }
    ids.push_back(made.json().at("id"));
  }
  std::atomic<bool> stop{false};
  ViewerStats vst;
  std::vector<std::thread> threads;
  for (int v = 0; v < viewers; ++v)
    threads.emplace_back(view, server->port(), "/api/v1/missions/" + ids[static_cast<std::size_t>(v % missions)] + "/stream",
                         std::cref(stop), std::ref(vst));
  for (const auto& id : ids)
    if (c.post("/api/v1/missions/" + id + "/start", "").status != 200) return 1;

  // wrk over the reads an operations centre makes, in turn.
  const auto lua = write_scratch("soak.lua",
                                 "local paths = {\"/api/v1/missions\", \"/api/v1/missions/" + ids[0] +
                                     "/tracks\", \"/api/v1/missions/" + ids[missions / 2] + "\", \"/api/v1/missions/" +
                                     ids[missions - 1] + "/plan\", \"/api/v1/scenarios\"}\n"
                                     "local i = 0\n"
                                     "request = function()\n  i = i % #paths + 1\n  return wrk.format(\"GET\", paths[i])\nend\n");
  const auto wrk_out = scratch_dir() / "soak.wrk";
  const std::string wrk_cmd = "wrk -t1 -c" + std::to_string(wrk_connections) + " -d" + std::to_string(seconds) +
                              "s --latency -s " + lua.string() + " http://127.0.0.1:" + std::to_string(server->port()) +
                              " > " + wrk_out.string() + " 2>&1";
  std::thread wrk([&wrk_cmd] {
    if (std::system(wrk_cmd.c_str()) != 0) spdlog::error("wrk failed");
  });

  json samples = json::array();
  std::vector<std::pair<double, double>> hist_warm;
  const auto t0 = Clock::now();
  long api_errors = 0;
  for (int s = 10; s <= seconds; s += 10) {
    std::this_thread::sleep_until(t0 + std::chrono::seconds(s));
    const auto m = c.get("/metrics");
    if (m.status != 200) ++api_errors;
    if (s == warmup) hist_warm = histogram(m.body, "unisat_tick_seconds");
    const auto running = c.get("/api/v1/missions?state=running&limit=500");
    if (running.status != 200) ++api_errors;
    const json sample{{"second", s},
                      {"rss_kib", server->rss_kib()},
                      {"ticks", metric(m.body, "unisat_ticks_total")},
                      {"running", running.status == 200 ? running.json().at("missions").size() : 0},
                      {"websocket_clients", metric(m.body, "unisat_websocket_clients")},
                      {"dropped_frames", metric(m.body, "unisat_dropped_frames_total")},
                      {"db_bytes", metric(m.body, "unisat_db_bytes")},
                      {"viewer_ticks", vst.ticks.load()}};
    spdlog::info("soak {} s: {}", s, sample.dump());
    samples.push_back(sample);
  }
  wrk.join();
  const std::string final_metrics = c.get("/metrics").body;
  const auto hist_end = histogram(final_metrics, "unisat_tick_seconds");
  stop = true;
  for (auto& t : threads) t.join();

  long tick_failures = static_cast<long>(metric(final_metrics, "unisat_tick_failures_total"));
  int still_running = 0;
  for (const auto& id : ids)
    if (c.get("/api/v1/missions/" + id).json().at("state") == "running") ++still_running;
  const std::string wrk_text = slurp(wrk_out);
  auto wrk_field = [&wrk_text](const std::string& key) -> std::string {
    const auto at = wrk_text.find(key);
    if (at == std::string::npos) return "";
    const auto b = wrk_text.find_first_not_of(" \t", at + key.size());
    return wrk_text.substr(b, wrk_text.find_first_of(" \n", b) - b);
  };
  const std::string non2xx = wrk_field("Non-2xx or 3xx responses:");
  const std::string socket_errors = wrk_field("Socket errors:");
  const long rss_warm = samples[static_cast<std::size_t>(warmup / 10 - 1)].at("rss_kib");
  const long rss_end = samples.back().at("rss_kib");
  long rss_max = 0;
  for (const auto& s : samples)
    if (s.at("second").get<int>() >= warmup) rss_max = std::max(rss_max, s.at("rss_kib").get<long>());
  // The store's growth: bytes per tick stored and per hour of the soak's missions, over the
  // samples after the warm-up (the database's pages in use, as /metrics reports them).
  const json& warm_sample = samples[static_cast<std::size_t>(warmup / 10 - 1)];
  const double grown = samples.back().at("db_bytes").get<double>() - warm_sample.at("db_bytes").get<double>();
  const double ticks_since = samples.back().at("ticks").get<double>() - warm_sample.at("ticks").get<double>();
  const double hours_since = (samples.back().at("second").get<double>() - warm_sample.at("second").get<double>()) / 3600.0;
  const double bytes_per_tick = ticks_since > 0 ? grown / ticks_since : 0.0;
  const double mb_per_hour = hours_since > 0 ? grown / 1e6 / hours_since : 0.0;
  // The crash: SIGKILL with every mission running, a restart, a resume of every mission.
  const std::int64_t bytes_before_kill = static_cast<std::int64_t>(std::filesystem::file_size(db));
  server->kill_now();
  client.reset();
  const auto t_restart = Clock::now();
  server = std::make_unique<ServerProcess>(db, std::vector<std::string>{"--particles", "32", "--log-level", "warn"});
  const double restart_url_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_restart).count();
  client = std::make_unique<HttpClient>(server->port());
  HttpClient& c2 = *client;
  const int health = c2.get("/healthz").status;
  const double restart_healthz_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_restart).count();
  int interrupted = 0, resumed = 0;
  for (const auto& id : ids) {
    if (c2.get("/api/v1/missions/" + id).json().at("state") == "interrupted") ++interrupted;
    if (c2.post("/api/v1/missions/" + id + "/resume", "").status == 200) ++resumed;
  }
  std::this_thread::sleep_for(std::chrono::seconds(resume_seconds));
  long running_after_resume = 0;
  for (const auto& id : ids) {
    if (c2.get("/api/v1/missions/" + id).json().at("state") == "running") ++running_after_resume;
    c2.post("/api/v1/missions/" + id + "/stop", "");
  }
  const std::string resumed_metrics = c2.get("/metrics").body;
  tick_failures += static_cast<long>(metric(resumed_metrics, "unisat_tick_failures_total"));
  const long restart_rss = server->rss_kib();
  const int stop_code = server->stop();
  client.reset();
  // Every mission's stored ticks, straight from the file.
  long contiguous = 0, ticks_stored = 0;
  json broken = json::array();
  {
    auto opened = unisat::db::Store::open(db.string());
    auto& store = *std::get<std::unique_ptr<unisat::db::Store>>(opened);
    for (const auto& id : ids) {
      const auto row = store.mission(id);
      const auto range = store.tick_range(id);
      long n = 0;
      store.for_each_tick(id, 0, std::numeric_limits<int>::max(), [&](const unisat::db::TickRow& k) {
        if (k.t != n) broken.push_back(id + ": tick " + std::to_string(n) + " missing before " + std::to_string(k.t));
        n = k.t + 1;
        return true;
      });
      std::vector<std::string> problems = store.check_mission(id);
      if (row && range && range->first == 0 && row->ticks == n && problems.empty())
        ++contiguous;
      else
        broken.push_back(id + ": ticks " + std::to_string(row ? row->ticks : -1) + ", stored up to " +
                         std::to_string(n) + (problems.empty() ? "" : ", " + problems.front()));
      ticks_stored += n;
    }
  }
  const auto db_bytes = static_cast<std::int64_t>(std::filesystem::file_size(db));
  spdlog::info("soak: restart after SIGKILL: URL after {:.0f} ms, /healthz {} after {:.0f} ms; {} of {} interrupted, {} "
               "resumed; {} of {} missions contiguous, {} ticks stored, {} bytes",
               restart_url_ms, health, restart_healthz_ms, interrupted, missions, resumed, contiguous, missions,
               ticks_stored, db_bytes);
  const json report{{"benchmark", "soak"},
                    {"missions", missions},
                    {"viewers", viewers},
                    {"seconds", seconds},
                    {"warmup_s", warmup},
                    {"speed_ticks_per_s", 10},
                    {"ticks_run", samples.back().at("ticks")},
                    {"missions_running_at_end", still_running},
                    {"tick_failures", tick_failures},
                    {"tick_latency_p50_ms", 1e3 * histogram_quantile(hist_warm, hist_end, 0.5)},
                    {"tick_latency_p99_ms", 1e3 * histogram_quantile(hist_warm, hist_end, 0.99)},
                    {"rss_kib_after_warmup", rss_warm},
                    {"rss_kib_max_after_warmup", rss_max},
                    {"rss_kib_end", rss_end},
                    {"rss_slope_kib_per_min_after_warmup", rss_slope_kib_per_min(samples, warmup)},
                    {"viewer_ticks", vst.ticks.load()},
                    {"viewer_gaps", vst.gaps.load()},
                    {"viewer_unexpected_closes", vst.unexpected_closes.load()},
                    {"viewer_connects", vst.connects.load()},
                    {"dropped_frames", samples.back().at("dropped_frames")},
                    {"wrk_requests_per_s", wrk_field("Requests/sec:")},
                    {"wrk_latency_p99", wrk_field("99%")},
                    {"wrk_non_2xx", non2xx.empty() ? "0" : non2xx},
                    {"wrk_socket_errors", socket_errors},
                    {"api_errors", api_errors},
                    {"db_bytes_in_use_before_kill", samples.back().at("db_bytes")},
                    {"db_bytes_per_tick_after_warmup", bytes_per_tick},
                    {"db_mb_per_hour_after_warmup", mb_per_hour},
                    {"db_mb_per_hour_per_mission_at_1_tick_per_s", bytes_per_tick * 3600 / 1e6},
                    {"db_bytes_at_kill", bytes_before_kill},
                    {"restart_url_ms", restart_url_ms},
                    {"restart_healthz_ms", restart_healthz_ms},
                    {"restart_healthz_status", health},
                    {"interrupted_after_restart", interrupted},
                    {"resumed", resumed},
                    {"running_after_resume", running_after_resume},
                    {"resume_seconds", resume_seconds},
                    {"rss_kib_after_resume", restart_rss},
                    {"stop_exit_code", stop_code},
                    {"missions_contiguous", contiguous},
                    {"not_contiguous", broken},
                    {"ticks_stored", ticks_stored},
                    {"db_bytes", db_bytes},
                    {"bytes_per_tick", ticks_stored > 0 ? db_bytes / ticks_stored : 0},
                    {"every_10s", samples}};
  std::printf("soak: %d missions at 10 ticks/s, %d viewers, wrk -c%d, %d s: %s ticks, %d still running, "
              "%ld tick failures; tick latency p50 %.2f ms p99 %.2f ms; RSS %ld KiB after warm-up, max %ld, end %ld "
              "(slope %ld KiB/min); viewers: %ld ticks, %ld gaps, %ld unexpected closes; wrk %s req/s, p99 %s, "
              "non-2xx %s; API errors %ld; database %.0f bytes a tick, %.1f MB an hour (%.1f MB an hour a mission at 1 tick/s); "
              "SIGKILL and restart: URL after %.0f ms, /healthz after %.0f ms, %d of %d "
              "interrupted and %d resumed, %ld running after %d s; %ld of %d missions contiguous; %ld ticks stored, "
              "%lld bytes (%lld a tick)\n",
              missions, viewers, wrk_connections, seconds, samples.back().at("ticks").dump().c_str(), still_running,
              tick_failures, report.at("tick_latency_p50_ms").get<double>(), report.at("tick_latency_p99_ms").get<double>(),
              rss_warm, rss_max, rss_end, report.at("rss_slope_kib_per_min_after_warmup").get<long>(), vst.ticks.load(),
              vst.gaps.load(), vst.unexpected_closes.load(), wrk_field("Requests/sec:").c_str(), wrk_field("99%").c_str(),
              non2xx.empty() ? "0" : non2xx.c_str(), api_errors, bytes_per_tick, mb_per_hour, bytes_per_tick * 3600 / 1e6,
              restart_url_ms, restart_healthz_ms, interrupted, missions,
              resumed, running_after_resume, resume_seconds, contiguous, missions, ticks_stored,
              static_cast<long long>(db_bytes), static_cast<long long>(ticks_stored > 0 ? db_bytes / ticks_stored : 0));
  if (!out_path.empty()) std::ofstream(out_path) << report.dump(2) << "\n";
  const bool ok = tick_failures == 0 && still_running == missions && non2xx.empty() && api_errors == 0 &&
                  vst.unexpected_closes.load() == 0 && health == 200 && resumed == missions &&
                  contiguous == missions && stop_code == 0;
  return ok ? 0 : 1;
}
