// Benchmark: VIEWERS WebSocket viewers on one Base Config mission ticking at 10 ticks per
// second, against a real `unisat serve` on loopback. Reports, per second of the run, the
// server's resident memory and the frames coalesced away (a growing queue would show in
// both), and per tick the delay from the first to the last viewer receiving it.
//
//   bench_stream [VIEWERS=50] [SECONDS=30] [OUT.json]
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "bench_util.h"
#include "tests/support/cli_runner.h"
#include "tests/support/http_client.h"
#include "tests/support/server_process.h"

using nlohmann::json;
using namespace unisat::test;
using Clock = std::chrono::steady_clock;

using unisat::bench::metric;
using unisat::bench::percentile;

int main(int argc, char** argv) {
  const int viewers = argc > 1 ? std::atoi(argv[1]) : 50;
  const int seconds = argc > 2 ? std::atoi(argv[2]) : 30;
  const std::string out_path = argc > 3 ? argv[3] : "";
  if (viewers < 1 || seconds < 1) {
    spdlog::error("usage: bench_stream [VIEWERS] [SECONDS] [OUT.json]");
    return 2;
  }
  const auto db = scratch_dir() / "bench_stream.db";
  for (const char* s : {"", "-wal", "-shm", ".log"}) std::filesystem::remove(db.string() + s);
  ServerProcess server(db);
  HttpClient c(server.port());
  const auto made = c.post("/api/v1/missions", R"({"scenario": "base", "seed": 1, "speed": 10})");
  if (made.status != 201) {
    spdlog::error("create failed: {} {}", made.status, made.body);
    return 1;
  }
  const std::string id = made.json().at("id");

  std::mutex m;
  std::map<int, std::vector<Clock::time_point>> arrivals;  // tick -> receive times
  std::vector<int> received(static_cast<std::size_t>(viewers), 0);
  std::atomic<bool> stop{false};
  std::vector<std::unique_ptr<WsClient>> clients;
  for (int i = 0; i < viewers; ++i)
    clients.push_back(std::make_unique<WsClient>(server.port(), "/api/v1/missions/" + id + "/stream"));
  std::vector<std::thread> threads;
  for (int i = 0; i < viewers; ++i) {
    threads.emplace_back([&, i] {
      while (!stop) {
        auto msg = clients[static_cast<std::size_t>(i)]->read(std::chrono::milliseconds(500));
        if (!msg) continue;
        const auto now = Clock::now();
        const json j = json::parse(*msg);
        if (j.at("type") != "tick") continue;
        std::lock_guard lock(m);
        arrivals[j.at("t").get<int>()].push_back(now);
        ++received[static_cast<std::size_t>(i)];
      }
    });
  }
  const long rss_start = server.rss_kib();
  if (c.post("/api/v1/missions/" + id + "/start", "").status != 200) return 1;
  json samples = json::array();
  for (int s = 1; s <= seconds; ++s) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    const std::string metrics = c.get("/metrics").body;
    samples.push_back({{"second", s},
                       {"rss_kib", server.rss_kib()},
                       {"ticks", c.get("/api/v1/missions/" + id).json().at("ticks")},
                       {"dropped_frames", metric(metrics, "unisat_dropped_frames_total")}});
  }
  stop = true;
  for (auto& t : threads) t.join();

  std::vector<double> spread_ms;
  int complete = 0;
  {
    std::lock_guard lock(m);
    for (const auto& [t, times] : arrivals) {
      if (static_cast<int>(times.size()) != viewers) continue;
      ++complete;
      const auto [lo, hi] = std::minmax_element(times.begin(), times.end());
      spread_ms.push_back(std::chrono::duration<double, std::milli>(*hi - *lo).count());
    }
  }
  const int ticks = samples.back().at("ticks");
  const int min_recv = *std::min_element(received.begin(), received.end());
  const json report{{"benchmark", "stream"},
                    {"viewers", viewers},
                    {"seconds", seconds},
                    {"speed_ticks_per_s", 10},
                    {"ticks_run", ticks},
                    {"ticks_every_viewer_received", complete},
                    {"min_ticks_received_by_a_viewer", min_recv},
                    {"dropped_frames", samples.back().at("dropped_frames")},
                    {"rss_kib_start", rss_start},
                    {"rss_kib_end", samples.back().at("rss_kib")},
                    {"fanout_spread_ms_p50", percentile(spread_ms, 0.5)},
                    {"fanout_spread_ms_p99", percentile(spread_ms, 0.99)},
                    {"per_second", samples}};
  std::printf("stream: %d viewers, %d s at 10 ticks/s: %d ticks run, every viewer got %d of them (min per viewer %d), "
              "dropped frames %.0f, RSS %ld -> %ld KiB, fan-out spread p50 %.2f ms p99 %.2f ms\n",
              viewers, seconds, ticks, complete, min_recv, samples.back().at("dropped_frames").get<double>(), rss_start,
              samples.back().at("rss_kib").get<long>(), percentile(spread_ms, 0.5), percentile(spread_ms, 0.99));
  if (!out_path.empty()) std::ofstream(out_path) << report.dump(2) << "\n";
  return 0;
}
