// Helpers of the end-to-end server tests (test_server, test_history): mission definitions,
// scratch databases, and HTTP shorthands that REQUIRE what they need.
#pragma once

#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "cli_runner.h"
#include "db/store.h"
#include "http_client.h"

namespace unisat::test {

using nlohmann::json;
using namespace std::chrono_literals;

inline json base_mission() {
  std::ifstream f(std::string(UNISAT_SOURCE_DIR) + "/data/missions/base.json");
  return json::parse(f);
}

/// A short simulated Base Config mission.
inline json short_mission(int duration, double speed, std::uint64_t seed = 3) {
  json m = base_mission();
  m["duration"] = duration;
  m["speed"] = speed;
  m["seed"] = seed;
  m["source"] = "simulated";
  return m;
}

inline std::filesystem::path fresh_db(const std::string& name) {
  const auto p = scratch_dir() / name;
  for (const char* suffix : {"", "-wal", "-shm", ".log"}) std::filesystem::remove(p.string() + suffix);
  return p;
}

inline std::string create(HttpClient& c, const json& def) {
  const auto r = c.post("/api/v1/missions", def.dump());
  INFO(r.body);
  REQUIRE(r.status == 201);
  return r.json().at("id").get<std::string>();
}

inline json mission(HttpClient& c, const std::string& id) { return c.get("/api/v1/missions/" + id).json(); }

/// Polls the mission until `pred` holds (at most `timeout`).
template <class Pred>
inline json wait_for(HttpClient& c, const std::string& id, Pred pred, std::chrono::seconds timeout = 60s) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  json m = mission(c, id);
  while (!pred(m) && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(20ms);
    m = mission(c, id);
  }
  return m;
}

inline bool in_state(const json& m, const char* s) { return m.at("state") == s; }

inline std::vector<std::pair<std::string, std::int64_t>> counts(const std::filesystem::path& db) {
  auto s = unisat::db::Store::open(db.string());
  REQUIRE(std::holds_alternative<std::unique_ptr<unisat::db::Store>>(s));
  return std::get<std::unique_ptr<unisat::db::Store>>(s)->row_counts();
}


}  // namespace unisat::test
