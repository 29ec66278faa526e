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

#include "db/store.h"
#include "tests/support/cli_runner.h"
#include "tests/support/http_client.h"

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

/// Every stored tick message of a mission, in t order.
inline std::vector<std::string> stored_ticks(HttpClient& c, const std::string& id) {
  std::vector<std::string> out;
  for (int from = 0;;) {
    const auto r = c.get("/api/v1/missions/" + id + "/ticks?limit=1000&from=" + std::to_string(from));
    REQUIRE(r.status == 200);
    const json page = r.json();
    for (const auto& t : page.at("ticks")) out.push_back(t.dump());
    if (page.at("next").is_null()) break;
    from = page.at("next").get<int>();
  }
  return out;
}

/// Problems with the stored rows of every mission in the file.
inline std::vector<std::string> stored_problems(const std::filesystem::path& db) {
  auto opened = unisat::db::Store::open(db.string());
  REQUIRE(std::holds_alternative<std::unique_ptr<unisat::db::Store>>(opened));
  auto& store = *std::get<std::unique_ptr<unisat::db::Store>>(opened);
  std::vector<std::string> out;
  unisat::db::MissionFilter all;
  all.limit = 100000;
  for (const auto& m : store.missions(all))
    for (const auto& p : store.check_mission(m.id)) out.push_back(m.id + ": " + p);
  return out;
}

}  // namespace unisat::test
