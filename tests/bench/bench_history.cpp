// Benchmark: mission history on a real `unisat serve` on loopback, with the size case of the
// history issue (500 ticks, 20 labels, lawnmower planner so that most clouds stay unfound):
// database bytes, export and import time and size, a replay's time to its first tick and to
// all ticks at 16x, and the time a resume after SIGKILL takes to rebuild the engine.
//
//   bench_history [OUT.json]
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/support/cli_runner.h"
#include "tests/support/http_client.h"
#include "tests/support/server_process.h"

using nlohmann::json;
using namespace unisat::test;
using Clock = std::chrono::steady_clock;

namespace {

const std::string kApi = "/api/v1/missions/";

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::filesystem::path fresh(const std::string& name) {
  const auto p = scratch_dir() / name;
  for (const char* s : {"", "-wal", "-shm", ".log"}) std::filesystem::remove(p.string() + s);
  return p;
}

json definition(int duration, double speed) {
  std::ifstream f(std::string(UNISAT_SOURCE_DIR) + "/data/missions/base.json");
  json def = json::parse(f);
  for (auto& cl : def["clusters"]) cl["cardinality"] = {0.1, 0.2, 0.3, 0.2, 0.2};  // 5 x 4 = 20 labels
  def["duration"] = duration;
  def["speed"] = speed;
  def["seed"] = 17;
  def["source"] = "simulated";
  def["planner"] = "lawnmower";
  return def;
}

std::string create(HttpClient& c, const json& def) {
  const auto r = c.post("/api/v1/missions", def.dump());
  if (r.status != 201) throw std::runtime_error("create: " + r.body);
  return r.json().at("id");
}

json wait_state(HttpClient& c, const std::string& id, const std::string& not_state) {
  for (;;) {
    const json m = c.get(kApi + id).json();
    if (m.at("state") != not_state) return m;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string out_path = argc > 1 ? argv[1] : "";
  json report{{"machine", "see README (2 cores)"}, {"mission", "base clusters x4 objects: 20 labels, 500 ticks, lawnmower"}};
  try {
    const auto db = fresh("bench_history.db");
    std::string id, bundle;
    {
      ServerProcess server(db);
      HttpClient c(server.port());
      id = create(c, definition(500, 0));
      auto t0 = Clock::now();
      if (c.post(kApi + id + "/start", "").status != 200) throw std::runtime_error("start");
      wait_state(c, id, "running");
      report["run_s"] = since(t0);
      t0 = Clock::now();
      const auto r = c.get(kApi + id + "/export");
      report["export_s"] = since(t0);
      report["export_mb"] = static_cast<double>(r.body.size()) / 1e6;
      bundle = r.body;

      // Replay at 16x: time to the first tick, and to all of them (500 ticks, dt 1 s = 31 s).
      t0 = Clock::now();
      WsClient w(server.port(), kApi + id + "/replay?speed=16&particles=64");
      int ticks = 0;
      while (auto msg = w.read(std::chrono::seconds(10))) {
        const json j = json::parse(*msg);
        if (j.at("type") == "tick" && ++ticks == 1) report["replay_first_tick_s"] = since(t0);
        if (j.at("type") == "replay" && j.at("state") == "ended") break;
      }
      report["replay_ticks"] = ticks;
      report["replay_all_s"] = since(t0);
      server.stop();
    }
    std::uintmax_t bytes = std::filesystem::file_size(db);
    if (std::filesystem::exists(db.string() + "-wal")) bytes += std::filesystem::file_size(db.string() + "-wal");
    report["db_mb"] = static_cast<double>(bytes) / 1e6;

    {  // Import into another server.
      ServerProcess other(fresh("bench_history_import.db"));
      HttpClient c(other.port());
      const auto t0 = Clock::now();
      const auto r = c.post("/api/v1/missions/import", bundle);
      report["import_s"] = since(t0);
      if (r.status != 201) throw std::runtime_error("import: " + r.body.substr(0, 300));
      other.stop();
    }

    {  // Resume after SIGKILL: the engine is rebuilt by replaying the stored inputs.
      const auto kdb = fresh("bench_history_kill.db");
      std::string kid;
      int stored = 0;
      {
        ServerProcess server(kdb);
        HttpClient c(server.port());
        kid = create(c, definition(500, 0));
        if (c.post(kApi + kid + "/start", "").status != 200) throw std::runtime_error("start");
        while (c.get(kApi + kid).json().at("ticks").get<int>() < 250)
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
        server.kill_now();
      }
      ServerProcess server(kdb);
      HttpClient c(server.port());
      stored = c.get(kApi + kid).json().at("ticks");
      const auto t0 = Clock::now();
      const auto r = c.post(kApi + kid + "/resume", R"({"speed": 0})");
      report["resume_s"] = since(t0);
      report["resume_replayed_ticks"] = stored;
      if (r.status != 200) throw std::runtime_error("resume: " + r.body);
      wait_state(c, kid, "running");
      server.stop();
    }
  } catch (const std::exception& e) {
    spdlog::error("bench_history: {}", e.what());
    return 1;
  }
  std::printf("%s\n", report.dump(2).c_str());
  if (!out_path.empty()) std::ofstream(out_path) << report.dump(2) << "\n";
  return 0;
}
