// The SQLite mission store (db/store.h) on real database files in the scratch folder.
#include <signal.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "db/cloud_blob.h"
#include "db/integrity.h"
#include "db/migrations.h"
#include "db/store.h"
#include "tests/support/big_history.h"
#include "tests/support/cli_runner.h"
#include "tests/support/float_cloud.h"
#include "tests/support/page_size.h"

namespace fs = std::filesystem;
namespace db = unisat::db;

namespace {

using Counts = std::vector<std::pair<std::string, std::int64_t>>;

/// A database path of the scratch folder, removed (with -wal and -shm) before and after.
struct TempDb {
  explicit TempDb(const std::string& name) : path((unisat::test::scratch_dir() / name).string()) {
    remove();
  }
  ~TempDb() { remove(); }
  void remove() const {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path + suffix);
  }
  std::string path;
};

std::string read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

std::unique_ptr<db::Store> open_ok(const std::string& path) {
  auto r = db::Store::open(path);
  if (auto* e = std::get_if<std::string>(&r)) FAIL("open failed: " << *e);
  return std::move(std::get<std::unique_ptr<db::Store>>(r));
}

std::string open_error(const std::string& path) {
  auto r = db::Store::open(path);
  REQUIRE(std::holds_alternative<std::string>(r));
  return std::get<std::string>(r);
}

/// A raw SQLite connection, to look at the file behind the store's back.
struct Raw {
  explicit Raw(const std::string& path) { REQUIRE(sqlite3_open(path.c_str(), &db) == SQLITE_OK); }
  ~Raw() { sqlite3_close(db); }
  void exec(const std::string& sql) const {
    char* msg = nullptr;
    const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg);
    const std::string error = msg ? msg : "";
    sqlite3_free(msg);
    INFO(sql << ": " << error);
    REQUIRE(rc == SQLITE_OK);
  }
  std::string text(const std::string& sql) const {
    sqlite3_stmt* s = nullptr;
    REQUIRE(sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) == SQLITE_OK);
    std::string out;
    if (sqlite3_step(s) == SQLITE_ROW && sqlite3_column_text(s, 0))
      out = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    sqlite3_finalize(s);
    return out;
  }
  std::int64_t integer(const std::string& sql) const { return std::stoll(text(sql)); }
  sqlite3* db = nullptr;
};

db::MissionRow mission_row(const std::string& id, std::int64_t created_ms,
                           const std::string& state = "draft") {
  db::MissionRow m;
  m.id = id;
  m.name = "mission " + id;
  m.state = state;
  m.source = "simulated";
  m.planner = "unisat";
  m.seed = 42;
  m.scenario = "base";
  m.definition_json = R"({"scenario": "base", "planner": "unisat"})";
  m.speed = 10.0;
  m.created_ms = created_ms;
  m.updated_ms = created_ms;
  return m;
}

/// `n` particles of deterministic bytes (every byte value occurs, NULs included).
db::ParticleRow particle_row(const std::string& label, int n, int salt) {
  db::ParticleRow p;
  p.label = label;
  p.count = n;
  p.blob.resize(db::stored_cloud_bytes(n));  // the store checks the size only
  for (std::size_t i = 0; i < p.blob.size(); ++i)
    p.blob[i] = static_cast<char>((i * 7 + salt) & 0xff);
  return p;
}

db::TickWrite tick_write(const std::string& mission, int t, bool with_children = true) {
  db::TickWrite w;
  w.mission_id = mission;
  w.tick.t = t;
  w.tick.at_ms = 1000 + t;
  w.tick.agent_x = 100.5 + t;
  w.tick.agent_y = 880.25 - t;
  w.tick.action = t % 12;
  w.tick.entropy = 61.3 - 0.1 * t;
  if (t % 2 == 0) w.tick.ospa2 = 12.5 + t;
  w.tick.estimates = t % 3;
  w.tick.json = R"({"type": "tick", "t": )" + std::to_string(t) + "}";
  if (with_children) {
    w.scan = db::ScanRow{
        t, R"({"t": )" + std::to_string(t) + R"(, "agent": {"x": 1, "y": 2}, "detections": []})"};
    w.particles = {particle_row("c0:0", 5, t), particle_row("c0:1", 3, t + 1)};
    w.events = {db::EventRow{0, t, 1000 + t, "state", R"({"tick": )" + std::to_string(t) + "}"}};
  }
  return w;
}

std::int64_t count_of(const Counts& counts, const std::string& table) {
  for (const auto& [name, n] : counts)
    if (name == table) return n;
  FAIL("no table " << table);
  return -1;
}

std::vector<std::string> ids(const std::vector<db::MissionRow>& rows) {
  std::vector<std::string> out;
  for (const auto& r : rows) out.push_back(r.id);
  return out;
}

/// A store file with one mission and `n` ticks, closed again.
void make_db(const std::string& path, int n) {
  auto s = open_ok(path);
  REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
  for (int t = 0; t < n; ++t) {
    auto w = tick_write("m-1", t);
    w.tick.json += std::string(400, 'x');
    REQUIRE(s->write_tick(w).empty());
  }
}

}  // namespace

TEST_CASE("a new file is created, migrated to the current schema and put in WAL mode", "[db]") {
  TempDb f("new.db");
  REQUIRE(!fs::exists(f.path));
  {
    auto s = open_ok(f.path);
    CHECK(s->path() == f.path);
    CHECK(s->schema_version() == db::current_schema_version());
    CHECK(db::current_schema_version() >= 1);
    CHECK(!s->read_only());
    REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
    CHECK(fs::exists(f.path + "-wal"));  // the write went to the write-ahead log
    Raw raw(f.path);                     // another connection reads meanwhile
    CHECK(raw.text("PRAGMA journal_mode") == "wal");
    CHECK(raw.integer("PRAGMA user_version") == db::current_schema_version());
    CHECK(raw.integer("PRAGMA application_id") == db::kApplicationId);
    CHECK(raw.integer("SELECT count(*) FROM missions") == 1);
    for (const char* table : {"missions", "ticks", "scans", "particles", "events"})
      CHECK(
          raw.integer(
              std::string("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = '") +
              table + "'") == 1);
    CHECK(raw.integer("SELECT count(*) FROM sqlite_master WHERE type = 'index' AND name LIKE "
                      "'missions_by_%'") == 2);
  }
  // Closed: checkpointed into the file, the log removed, and WAL recorded in the header.
  CHECK(!fs::exists(f.path + "-wal"));
  const std::string bytes = read_bytes(f.path);
  REQUIRE(bytes.size() >= 100);
  CHECK(bytes.substr(0, 16) == std::string("SQLite format 3\0", 16));
  CHECK(bytes[18] == 2);  // file format write version 2 = WAL
  CHECK(bytes[19] == 2);
}

TEST_CASE("reopening a store keeps its data", "[db]") {
  TempDb f("reopen.db");
  auto m = mission_row("m-keep", 5, "running");
  m.seed = UINT64_MAX;  // the full uint64 range survives the signed column
  m.error = "";
  {
    auto s = open_ok(f.path);
    REQUIRE(s->insert_mission(m).empty());
    REQUIRE(s->write_tick(tick_write("m-keep", 0)).empty());
  }
  auto s = open_ok(f.path);
  CHECK(s->schema_version() == db::current_schema_version());
  const auto got = s->mission("m-keep");
  REQUIRE(got);
  CHECK(got->seed == UINT64_MAX);
  CHECK(got->state == "running");
  CHECK(got->ticks == 1);
  CHECK(s->tick("m-keep", 0));
  CHECK(s->scans("m-keep").size() == 1);
}

TEST_CASE("an in-memory store works", "[db]") {
  auto s = open_ok(":memory:");
  CHECK(s->schema_version() == db::current_schema_version());
  REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
  CHECK(s->mission("m-1"));
}

TEST_CASE("insert_mission and mission round-trip every field, and a duplicate id is refused", "[db]") {
  TempDb f("missions.db");
  auto s = open_ok(f.path);
  db::MissionRow m = mission_row("m-all", 1700000000123, "failed");
  m.name = "Hikers \"north\" ridge, ünïcode";
  m.source = "live";
  m.planner = "multiobjective";
  m.seed = 0x8000000000000001ULL;
  m.scenario = "";
  m.definition_json = std::string(R"({"a": "with a NUL )") + '\0' + R"( inside"})";
  m.speed = 0.25;
  m.updated_ms = 1700000000999;
  m.ticks = 7;
  m.error = "engine: diverged";
  REQUIRE(s->insert_mission(m).empty());
  const auto got = s->mission("m-all");
  REQUIRE(got);
  CHECK(got->id == m.id);
  CHECK(got->name == m.name);
  CHECK(got->state == m.state);
  CHECK(got->source == m.source);
  CHECK(got->planner == m.planner);
  CHECK(got->seed == m.seed);
  CHECK(got->scenario == m.scenario);
  CHECK(got->definition_json == m.definition_json);
  CHECK(got->speed == m.speed);
  CHECK(got->created_ms == m.created_ms);
  CHECK(got->updated_ms == m.updated_ms);
  CHECK(got->ticks == m.ticks);
  CHECK(got->error == m.error);

  CHECK(!s->mission("m-none"));
  const Counts before = s->row_counts();
  auto dup = mission_row("m-all", 2);
  const std::string e = s->insert_mission(dup);
  CHECK(e == "mission m-all already exists");
  CHECK(s->row_counts() == before);
  CHECK(s->mission("m-all")->name == m.name);
}

TEST_CASE("missions lists in (created_ms, id) order with a state filter and cursor pages", "[db]") {
  TempDb f("list.db");
  auto s = open_ok(f.path);
  // Inserted out of order, with ties in created_ms.
  const std::vector<std::tuple<std::string, std::int64_t, std::string>> rows = {
      {"m-c", 100, "running"}, {"m-a", 100, "draft"}, {"m-b", 100, "running"},
      {"m-e", 300, "running"}, {"m-d", 200, "draft"}, {"m-f", 200, "running"},
      {"m-0", 300, "draft"}};
  for (const auto& [id, created, state] : rows)
    REQUIRE(s->insert_mission(mission_row(id, created, state)).empty());

  db::MissionFilter all;
  CHECK(ids(s->missions(all)) ==
        std::vector<std::string>{"m-a", "m-b", "m-c", "m-d", "m-f", "m-0", "m-e"});

  SECTION("limit") {
    all.limit = 3;
    CHECK(ids(s->missions(all)) == std::vector<std::string>{"m-a", "m-b", "m-c"});
    all.limit = 0;
    CHECK(s->missions(all).empty());
  }
  SECTION("state filter") {
    db::MissionFilter running;
    running.state = "running";
    CHECK(ids(s->missions(running)) == std::vector<std::string>{"m-b", "m-c", "m-f", "m-e"});
    running.state = "paused";
    CHECK(s->missions(running).empty());
  }
  SECTION("cursor pages of 2, across the ties, with and without the state filter") {
    for (const std::optional<std::string>& state :
         {std::optional<std::string>(), std::optional<std::string>("running")}) {
      db::MissionFilter page;
      page.state = state;
      page.limit = 2;
      std::vector<std::string> seen;
      int pages = 0;
      for (;;) {
        const auto got = s->missions(page);
        REQUIRE(got.size() <= 2);
        if (got.empty()) break;
        ++pages;
        for (const auto& r : got) seen.push_back(r.id);
        page.after = std::make_pair(got.back().created_ms, got.back().id);
        REQUIRE(pages < 10);
      }
      db::MissionFilter unpaged;
      unpaged.state = state;
      CHECK(seen == ids(s->missions(unpaged)));
      CHECK(pages == (state ? 2 : 4));
    }
  }
  SECTION("after a cursor inside a tie") {
    db::MissionFilter page;
    page.after = std::make_pair(std::int64_t{100}, std::string("m-a"));
    CHECK(ids(s->missions(page)) ==
          std::vector<std::string>{"m-b", "m-c", "m-d", "m-f", "m-0", "m-e"});
    page.after =
        std::make_pair(std::int64_t{200}, std::string("m-zzz"));  // an id that does not exist
    CHECK(ids(s->missions(page)) == std::vector<std::string>{"m-0", "m-e"});
  }
}

TEST_CASE("update_mission_state and update_mission_speed", "[db]") {
  TempDb f("update.db");
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
  REQUIRE(s->insert_mission(mission_row("m-2", 2)).empty());

  CHECK(s->update_mission_state("m-1", "failed", 50, "engine: diverged").empty());
  auto m = s->mission("m-1");
  CHECK(m->state == "failed");
  CHECK(m->updated_ms == 50);
  CHECK(m->error == "engine: diverged");
  CHECK(s->update_mission_state("m-1", "running", 60).empty());
  m = s->mission("m-1");
  CHECK(m->state == "running");
  CHECK(m->error.empty());

  CHECK(s->update_mission_speed("m-1", 2.5, 70).empty());
  m = s->mission("m-1");
  CHECK(m->speed == 2.5);
  CHECK(m->updated_ms == 70);
  CHECK(s->mission("m-2")->state == "draft");  // the other mission is untouched
  CHECK(s->mission("m-2")->speed == 10.0);

  CHECK(s->update_mission_state("m-none", "running", 1) == "no such mission");
  CHECK(s->update_mission_speed("m-none", 1.0, 1) == "no such mission");
}

TEST_CASE("write_tick writes the tick, scan, particles and events together and counts the tick",
          "[db]") {
  TempDb f("tick.db");
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
  const auto w = tick_write("m-1", 0);
  REQUIRE(s->write_tick(w).empty());

  const Counts c = s->row_counts();
  CHECK(c == Counts{{"missions", 1}, {"ticks", 1}, {"scans", 1}, {"particles", 2}, {"events", 1}});
  const auto m = s->mission("m-1");
  CHECK(m->ticks == 1);
  CHECK(m->updated_ms == w.tick.at_ms);

  const auto t = s->tick("m-1", 0);
  REQUIRE(t);
  CHECK(t->t == 0);
  CHECK(t->at_ms == w.tick.at_ms);
  CHECK(t->agent_x == w.tick.agent_x);
  CHECK(t->agent_y == w.tick.agent_y);
  CHECK(t->action == w.tick.action);
  CHECK(t->entropy == w.tick.entropy);
  CHECK(t->ospa2 == w.tick.ospa2);
  CHECK(t->estimates == w.tick.estimates);
  CHECK(t->json == w.tick.json);
  const auto sc = s->scans("m-1");
  REQUIRE(sc.size() == 1);
  CHECK(sc[0].t == 0);
  CHECK(sc[0].json == w.scan->json);
  const auto ev = s->events("m-1");
  REQUIRE(ev.size() == 1);
  CHECK(ev[0].id > 0);
  CHECK(ev[0].t == 0);
  CHECK(ev[0].kind == "state");
  CHECK(ev[0].json == w.events[0].json);

  // A tick without scan, particles or events, and with no OSPA(2).
  auto bare = tick_write("m-1", 1, false);
  bare.tick.ospa2.reset();
  REQUIRE(s->write_tick(bare).empty());
  CHECK(!s->tick("m-1", 1)->ospa2);
  CHECK(s->mission("m-1")->ticks == 2);
  CHECK(count_of(s->row_counts(), "ticks") == 2);
  CHECK(count_of(s->row_counts(), "scans") == 1);
}

TEST_CASE("a failed write_tick changes nothing", "[db]") {
  TempDb f("tick_fail.db");
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
  REQUIRE(s->write_tick(tick_write("m-1", 0)).empty());
  REQUIRE(s->write_tick(tick_write("m-1", 1)).empty());
  const Counts before = s->row_counts();
  const auto mission_before = s->mission("m-1");

  SECTION("a tick t that already exists") {
    auto again = tick_write("m-1", 1);
    again.tick.json = "changed";
    again.scan->t = 99;  // would be new: must be rolled back with the rest
    CHECK(s->write_tick(again) == "tick 1 already exists");
    CHECK(s->tick("m-1", 1)->json == tick_write("m-1", 1).tick.json);
  }
  SECTION("an earlier tick again") {
    CHECK(s->write_tick(tick_write("m-1", 0)) == "tick 0 already exists");
  }
  SECTION("a scan that already exists, after the tick row went in") {
    auto w = tick_write("m-1", 2);
    w.scan->t = 0;
    CHECK(s->write_tick(w) == "scan 0 already exists");
    CHECK(!s->tick("m-1", 2));
  }
  SECTION("a label given twice") {
    auto w = tick_write("m-1", 2);
    w.particles.push_back(w.particles[0]);
    CHECK(s->write_tick(w) == "particles c0:0 of tick 2 given twice");
  }
  SECTION("a blob whose size does not match its count") {
    auto w = tick_write("m-1", 2);
    w.particles[1].blob.pop_back();
    CHECK(s->write_tick(w) == "particles c0:1: blob is 37 bytes, not 20 + 6 * count (3)");
  }
  SECTION("a mission that does not exist") {
    CHECK(s->write_tick(tick_write("m-none", 0)) == "no such mission");
  }
  CHECK(s->row_counts() == before);
  const auto mission_after = s->mission("m-1");
  CHECK(mission_after->ticks == mission_before->ticks);
  CHECK(mission_after->updated_ms == mission_before->updated_ms);
}

TEST_CASE("ticks(from, to, limit) are in t order within the bounds", "[db]") {
  TempDb f("ticks.db");
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
  REQUIRE(s->insert_mission(mission_row("m-2", 2)).empty());
  for (int t : {5, 0, 3, 1, 4, 2, 9, 7})
    REQUIRE(s->write_tick(tick_write("m-1", t, false)).empty());
  REQUIRE(s->write_tick(tick_write("m-2", 3, false)).empty());
  auto ts = [&](int from, int to, int limit) {
    std::vector<int> out;
    for (const auto& r : s->ticks("m-1", from, to, limit)) out.push_back(r.t);
    return out;
  };
  CHECK(ts(0, 100, 100) == std::vector<int>{0, 1, 2, 3, 4, 5, 7, 9});
  CHECK(ts(2, 5, 100) == std::vector<int>{2, 3, 4, 5});  // both bounds included
  CHECK(ts(2, 5, 3) == std::vector<int>{2, 3, 4});
  CHECK(ts(6, 6, 10).empty());
  CHECK(ts(6, 8, 10) == std::vector<int>{7});
  CHECK(ts(5, 2, 10).empty());
  CHECK(ts(0, 100, 0).empty());
  CHECK(s->ticks("m-2", 0, 100, 100).size() == 1);
  CHECK(s->ticks("m-none", 0, 100, 100).empty());
  CHECK(s->mission("m-1")->ticks == 8);  // t + 1 of the last write (t = 7)
}

TEST_CASE("particle blobs round-trip byte-exact", "[db]") {
  TempDb f("blobs.db");
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
  auto w = tick_write("m-1", 0, false);
  w.particles = {particle_row("c0:1", 1000, 3), particle_row("b9:0", 1, 0),
                 particle_row("c1:0", 0, 0)};
  // float32 specials: NaN, -0, infinity, a denormal.
  const std::uint32_t specials[3] = {0x7fc00001u, 0x80000000u, 0x7f800000u};
  for (int i = 0; i < 3; ++i)
    for (int b = 0; b < 4; ++b)
      w.particles[1].blob[4 * i + b] = static_cast<char>((specials[i] >> (8 * b)) & 0xff);
  REQUIRE(s->write_tick(w).empty());
  const auto got = s->particles("m-1", 0);
  REQUIRE(got.size() == 3);  // ordered by label
  CHECK(got[0].label == "b9:0");
  CHECK(got[0].count == 1);
  CHECK(got[0].blob == w.particles[1].blob);
  CHECK(got[1].label == "c0:1");
  CHECK(got[1].count == 1000);
  CHECK(got[1].blob.size() == 6020);
  CHECK(got[1].blob == w.particles[0].blob);
  CHECK(got[2].label == "c1:0");
  CHECK(got[2].count == 0);
  CHECK(got[2].blob.size() == 20);  // a cloud without points: its header
  CHECK(s->particles("m-1", 1).empty());
}

TEST_CASE("delete_mission removes every row of that mission and only those", "[db]") {
  TempDb f("delete.db");
  auto s = open_ok(f.path);
  for (const char* id : {"m-1", "m-2"}) {
    REQUIRE(s->insert_mission(mission_row(id, 1)).empty());
    for (int t = 0; t < 3; ++t) REQUIRE(s->write_tick(tick_write(id, t)).empty());
    REQUIRE(s->add_event(id, db::EventRow{0, -1, 5, "note", "{}"}).empty());
  }
  const Counts both = s->row_counts();
  CHECK(both ==
        Counts{{"missions", 2}, {"ticks", 6}, {"scans", 6}, {"particles", 12}, {"events", 8}});
  CHECK(s->delete_mission("m-1") == "");
  CHECK(s->row_counts() ==
        Counts{{"missions", 1}, {"ticks", 3}, {"scans", 3}, {"particles", 6}, {"events", 4}});
  CHECK(!s->mission("m-1"));
  CHECK(s->ticks("m-1", 0, 10, 10).empty());
  CHECK(s->scans("m-1").empty());
  CHECK(s->particles("m-1", 0).empty());
  CHECK(s->events("m-1").empty());
  CHECK(s->mission("m-2")->ticks == 3);
  CHECK(s->ticks("m-2", 0, 10, 10).size() == 3);
  CHECK(s->particles("m-2", 2).size() == 2);
  CHECK(s->events("m-2").size() == 4);
  CHECK(s->delete_mission("m-1") == unisat::db::kNoSuchMission);
  CHECK(s->delete_mission("m-none") == unisat::db::kNoSuchMission);
}

TEST_CASE("add_event keeps events in order, with t = -1 for none", "[db]") {
  TempDb f("events.db");
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
  REQUIRE(
      s->add_event("m-1", db::EventRow{12345, -1, 10, "state", R"({"state": "running"})"}).empty());
  REQUIRE(s->write_tick(tick_write("m-1", 0)).empty());
  REQUIRE(s->add_event("m-1", db::EventRow{0, 0, 30, "error", R"({"message": "x"})"}).empty());
  const auto ev = s->events("m-1");
  REQUIRE(ev.size() == 3);
  CHECK(ev[0].id < ev[1].id);
  CHECK(ev[1].id < ev[2].id);
  CHECK(ev[0].id != 12345);  // assigned by the store
  CHECK(ev[0].t == -1);
  CHECK(ev[0].at_ms == 10);
  CHECK(ev[0].kind == "state");
  CHECK(ev[0].json == R"({"state": "running"})");
  CHECK(ev[1].t == 0);
  CHECK(ev[2].kind == "error");
  const Counts before = s->row_counts();
  CHECK(s->add_event("m-none", db::EventRow{0, -1, 1, "state", "{}"}) == "no such mission");
  CHECK(s->row_counts() == before);
  CHECK(s->events("m-none").empty());
}

TEST_CASE("transition_all marks every running mission interrupted", "[db]") {
  TempDb f("transition.db");
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-3", 30, "running")).empty());
  REQUIRE(s->insert_mission(mission_row("m-1", 10, "running")).empty());
  REQUIRE(s->insert_mission(mission_row("m-2", 20, "paused")).empty());
  REQUIRE(s->insert_mission(mission_row("m-4", 40, "finished")).empty());
  CHECK(s->transition_all("running", "interrupted", 999) == std::vector<std::string>{"m-1", "m-3"});
  for (const char* id : {"m-1", "m-3"}) {
    CHECK(s->mission(id)->state == "interrupted");
    CHECK(s->mission(id)->updated_ms == 999);
  }
  CHECK(s->mission("m-2")->state == "paused");
  CHECK(s->mission("m-2")->updated_ms == 20);
  CHECK(s->mission("m-4")->state == "finished");
  CHECK(s->transition_all("running", "interrupted", 1000).empty());
}

TEST_CASE("a file that is not a SQLite database is refused and left unchanged", "[db]") {
  TempDb f("text.db");
  for (const std::string& text :
       {std::string("hello\n"), std::string(5000, 'x') + "\nnot a database at all\n"}) {
    write_bytes(f.path, text);
    const std::string e = open_error(f.path);
    CHECK(e == f.path + ": not a SQLite database");
    CHECK(read_bytes(f.path) == text);
    CHECK(!fs::exists(f.path + "-wal"));
    CHECK(!fs::exists(f.path + "-journal"));
  }
}

TEST_CASE("a database file of another application is refused and left unchanged", "[db]") {
  TempDb f("other.db");
  {
    Raw raw(f.path);
    raw.exec("CREATE TABLE notes (x TEXT); INSERT INTO notes VALUES ('mine')");
  }
  const std::string bytes = read_bytes(f.path);
  const std::string e = open_error(f.path);
  CHECK(e == f.path + ": not a UniSaT mission database (application_id 0, 1 schema objects)");
  CHECK(read_bytes(f.path) == bytes);
}

TEST_CASE("a database migrated by a newer binary is refused and left unchanged", "[db]") {
  TempDb f("newer.db");
  make_db(f.path, 2);
  const int newer = db::current_schema_version() + 6;
  {
    Raw raw(f.path);
    raw.exec("PRAGMA user_version = " + std::to_string(newer));
  }
  const std::string bytes = read_bytes(f.path);
  const std::string e = open_error(f.path);
  CHECK(e == f.path + ": schema version " + std::to_string(newer) + " is newer than this binary's " +
                 std::to_string(db::current_schema_version()) +
                 " (a newer unisat wrote it, and this one cannot read what it stores: run that version on it; the file"
                 " is left as it is)");
  CHECK(read_bytes(f.path) == bytes);
  Raw raw(f.path);
  CHECK(raw.integer("PRAGMA user_version") == newer);
}

TEST_CASE("a corrupt schema is refused at open, and corruption further in opens and check_database finds it", "[db]") {
  TempDb f("corrupt.db");
  make_db(f.path, 200);
  std::string bytes = read_bytes(f.path);
  REQUIRE(bytes.size() >= 100);
  // The file's page size (the header's bytes 16-17, big-endian; 1 means 65536).
  const std::size_t size_field = static_cast<unsigned char>(bytes[16]) << 8 | static_cast<unsigned char>(bytes[17]);
  const std::size_t page = size_field == 1 ? 65536 : size_field;
  REQUIRE(bytes.size() >= 6 * page);
  // A table's leaf page (type 13) from the middle of the file on.
  std::size_t at = (bytes.size() / page / 2) * page;
  while (at + page < bytes.size() && bytes[at] != 0x0d) at += page;
  REQUIRE(bytes[at] == 0x0d);
  const std::string prefix = f.path + ": database disk image is malformed";
  SECTION("garbage over the schema's page (page 1 past its header): refused") {
    for (std::size_t i = 100; i < page; ++i) bytes[i] = static_cast<char>((i * 31 + 7) & 0xff);
    write_bytes(f.path, bytes);
    const std::string e = open_error(f.path);
    INFO(e);
    CHECK(e.rfind(prefix, 0) == 0);
    CHECK(e.find('\n') == std::string::npos);
  }
  SECTION("garbage over two pages of the history: it opens, and the checks name it") {
    for (std::size_t i = at; i < at + 2 * page; ++i) bytes[i] = static_cast<char>((i * 31 + 7) & 0xff);
    write_bytes(f.path, bytes);
    { open_ok(f.path); }
    for (auto mode : {db::CheckMode::Quick, db::CheckMode::Full}) {
      const db::CheckReport r = db::check_database(f.path, mode);
      INFO(db::to_string(mode) << ": " << r.error);
      CHECK(r.ran());
      CHECK(!r.ok());
      REQUIRE(!r.problems.empty());
      for (const auto& p : r.problems) CHECK(p.find('\n') == std::string::npos);
    }
  }
  SECTION("a broken cell pointer: it opens, and quick_check reports it") {
    bytes[at + 8] = static_cast<char>(bytes[at + 8] ^ 0xff);
    bytes[at + 9] = static_cast<char>(bytes[at + 9] ^ 0x0f);
    write_bytes(f.path, bytes);
    { open_ok(f.path); }
    const db::CheckReport r = db::check_database(f.path, db::CheckMode::Quick);
    CHECK(r.ran());
    REQUIRE(r.problems.size() >= 1);
    INFO(r.problems[0]);
    CHECK(r.problems[0].find("ok") != 0);
  }
  {
    Raw raw(f.path);  // the header is still readable: the store did not mark the file
    CHECK(raw.integer("PRAGMA user_version") == db::current_schema_version());
  }
}

TEST_CASE("check_database: a sound file passes both checks and the progress covers its pages", "[db]") {
  TempDb f("check-sound.db");
  make_db(f.path, 300);
  std::int64_t last_read = -1, total = 0;
  int calls = 0;
  const db::CheckReport r = db::check_database(f.path, db::CheckMode::Quick, [&](std::int64_t read, std::int64_t n) {
    CHECK(read >= last_read);  // pages read only grow
    last_read = read;
    total = n;
    ++calls;
    return true;
  });
  INFO(r.error);
  CHECK(r.ok());
  CHECK(r.schema_version == db::current_schema_version());
  CHECK(r.page_size == static_cast<std::int64_t>(unisat::test::sqlite_page_size(f.path)));
  CHECK(r.page_size == 16384);  // a new file's
  CHECK(r.page_count * r.page_size == static_cast<std::int64_t>(fs::file_size(f.path)));
  CHECK(r.pages_read >= r.page_count * 9 / 10);  // it reads the whole file
  CHECK(calls > 0);
  CHECK(total == r.page_count);
  CHECK(db::check_database(f.path, db::CheckMode::Full).ok());
  SECTION("a progress callback that returns false cancels it") {
    const auto c = db::check_database(f.path, db::CheckMode::Full, [](std::int64_t, std::int64_t) { return false; });
    CHECK(c.error == f.path + ": cancelled");
  }
}

TEST_CASE("check_database refuses a missing file, a folder, a file that is not SQLite and another application's database, "
          "and creates nothing", "[db]") {
  TempDb missing("check-missing.db");
  CHECK(db::check_database(missing.path, db::CheckMode::Quick).error == missing.path + ": no such file");
  CHECK(!fs::exists(missing.path));
  const std::string folder = (unisat::test::scratch_dir()).string();
  CHECK(db::check_database(folder, db::CheckMode::Quick).error == folder + ": not a regular file");
  TempDb text("check-text.db");
  write_bytes(text.path, "my notes, not a database, but long enough to be looked at as one..................."
                         "................................................................................");
  CHECK(db::check_database(text.path, db::CheckMode::Quick).error == text.path + ": not a SQLite database");
  TempDb other("check-other.db");
  {
    Raw raw(other.path);
    raw.exec("CREATE TABLE notes (x TEXT); INSERT INTO notes VALUES ('hello')");
  }
  const auto r = db::check_database(other.path, db::CheckMode::Quick);
  CHECK(r.error.rfind(other.path + ": not a UniSaT mission database (application_id 0, 1 schema objects)", 0) == 0);
}

TEST_CASE("opening a large database reads its header and schema, not its history", "[db]") {
  // A file of a few hundred MB (copies of one mission's rows, tests/support/big_history.h):
  // opening it must read as few pages as opening a small one. Pages, not seconds: the evidence
  // does not depend on the machine's load (the 10 GB timing is bench_startup's).
  TempDb small("open-small.db");
  TempDb big("open-big.db");
  make_db(small.path, 50);
  make_db(big.path, 500);
  const auto copies = unisat::test::grow_by_copies(big.path, "m-1", 256ll << 20);
  REQUIRE(copies.size() >= 10);
  const auto page = static_cast<std::int64_t>(unisat::test::sqlite_page_size(big.path));
  const std::int64_t pages = static_cast<std::int64_t>(fs::file_size(big.path)) / page;
  REQUIRE(pages >= (256 << 20) / page);
  std::int64_t small_read = 0, big_read = 0;
  {
    auto s = open_ok(small.path);
    small_read = s->pages_read();
  }
  {
    auto s = open_ok(big.path);
    big_read = s->pages_read();
    // The start path's other step: the missions that were running become interrupted.
    CHECK(s->transition_all("running", "interrupted", 5).empty());
    INFO("pages read: " << s->pages_read() << " of " << pages);
    CHECK(s->pages_read() <= 16);
    CHECK(s->mission(copies.back())->ticks == 500);
  }
  SECTION("a check cancelled from another thread stops inside the table it reads, and says so") {
    // The other thread cancels while the check is inside its statement: the check's progress
    // callback (called once before the first page, then every 20 000 SQLite steps) waits at its
    // second call, mid-statement, until the other thread has cancelled; the check then stops
    // before the end, having read fewer pages than a whole check. (A canceller that raced the
    // check, and a bound of half the file, lost under load: the whole file was read once before
    // the first progress step, in the b-tree walk, which has none.)
    const db::CheckReport whole = db::check_database(big.path, db::CheckMode::Full);
    REQUIRE(whole.error.empty());
    db::CheckCancel cancel;
    std::atomic<bool> reading{false}, cancelled{false};
    std::thread canceller([&] {
      while (!reading) std::this_thread::yield();
      cancel.cancel();
      cancelled = true;
    });
    int calls = 0;
    const db::CheckReport c = db::check_database(big.path, db::CheckMode::Full, [&](std::int64_t, std::int64_t) {
      if (++calls == 2) {
        reading = true;
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
        while (!cancelled && std::chrono::steady_clock::now() < until) std::this_thread::yield();
      }
      return true;
    }, &cancel);
    canceller.join();
    CHECK(calls >= 2);
    CHECK(c.error == big.path + ": cancelled");
    CHECK(c.problems.empty());
    INFO("pages read before the cancel took: " << c.pages_read << " of " << pages << "; a whole check reads "
                                                 << whole.pages_read);
    CHECK(c.pages_read < whole.pages_read);
    db::CheckCancel already;
    already.cancel();
    const auto d = db::check_database(big.path, db::CheckMode::Quick, {}, &already);
    CHECK(d.error == big.path + ": cancelled");
    CHECK(d.pages_read == 0);
  }
  INFO("pages read to open: small " << small_read << ", big " << big_read << " of " << pages);
  CHECK(big_read >= 1);
  CHECK(big_read <= 8);
  CHECK(big_read <= small_read + 2);  // the same work whatever the history holds
  // What the integrity check reads instead: the whole file.
  const db::CheckReport r = db::check_database(big.path, db::CheckMode::Quick);
  CHECK(r.ok());
  CHECK(r.pages_read >= pages * 9 / 10);
}

TEST_CASE("a missing folder gives a clear error", "[db]") {
  const std::string path = (unisat::test::scratch_dir() / "no-such-folder" / "x.db").string();
  CHECK(open_error(path) == path + ": unable to open database file");
  CHECK(!fs::exists(path));
}

namespace {

/// Opens the read-only store and tries every write: 0 when all behave, else which failed.
int probe_read_only(const std::string& path) {
  auto r = db::Store::open(path);
  if (!std::holds_alternative<std::unique_ptr<db::Store>>(r)) return 10;
  auto& s = std::get<std::unique_ptr<db::Store>>(r);
  if (!s->read_only()) return 11;
  if (!s->mission("m-1")) return 12;  // reads work
  const auto before = s->row_counts();
  if (s->insert_mission(mission_row("m-2", 2)).find("readonly") == std::string::npos) return 13;
  if (s->update_mission_state("m-1", "running", 5).find("readonly") == std::string::npos) return 14;
  if (s->update_mission_speed("m-1", 1.0, 5).find("readonly") == std::string::npos) return 15;
  if (s->write_tick(tick_write("m-1", 7)).find("readonly") == std::string::npos) return 16;
  if (s->add_event("m-1", db::EventRow{0, -1, 1, "state", "{}"}).find("readonly") ==
      std::string::npos)
    return 17;
  if (s->delete_mission("m-1").find("readonly") == std::string::npos) return 18;
  if (!s->transition_all("draft", "running", 5).empty()) return 19;
  db::MissionImport imp;
  imp.row = mission_row("m-3", 3);
  if (s->import_mission(imp).find("readonly") == std::string::npos) return 21;
  db::RetentionPolicy p;
  p.states = {"draft"};
  p.keep = 0;
  std::string error;
  if (!s->prune(p, error).empty() || error.find("readonly") == std::string::npos) return 22;
  if (s->row_counts() != before || s->mission("m-1")->state != "draft") return 20;
  return 0;
}

}  // namespace

TEST_CASE("writes to a read-only file return an error and change nothing", "[db]") {
  const fs::path dir = unisat::test::scratch_dir() / "readonly";
  fs::create_directories(dir);
  // The -shm file of a read-only WAL reader is created next to the database.
  fs::permissions(dir, fs::perms::all);
  TempDb f("readonly/ro.db");
  make_db(f.path, 3);
  fs::permissions(f.path, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  const std::string bytes = read_bytes(f.path);

  int code = -1;
  if (::geteuid() != 0) {
    code = probe_read_only(f.path);
  } else {
    // root writes through mode 0444: probe in a child that drops to nobody.
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(77);
      ::_exit(probe_read_only(f.path));
    }
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    REQUIRE(WIFEXITED(status));
    code = WEXITSTATUS(status);
  }
  if (code == 77) {
    WARN("running as root and cannot drop privileges: read-only file not tested");
  } else {
    INFO("probe_read_only returned " << code);
    CHECK(code == 0);
  }
  CHECK(read_bytes(f.path) == bytes);
  fs::permissions(f.path, fs::perms::owner_read | fs::perms::owner_write);
}

TEST_CASE("writes to a file moved or deleted while open are refused and change nothing, and resume once it is back",
          "[db]") {
  TempDb f("moved-store.db");
  const std::string away = f.path + ".away";
  fs::remove(away);
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
  CHECK(!s->moved());
  fs::rename(f.path, away);
  CHECK(s->moved());
  const std::string e = s->insert_mission(mission_row("m-2", 2));
  CHECK(e == f.path + ": the database file was moved or deleted while open: writes are refused until it is back in place");
  CHECK(s->write_tick(tick_write("m-1", 0)).find("moved or deleted") != std::string::npos);
  CHECK(s->missions(db::MissionFilter{}).size() == 1);  // reads go on
  fs::rename(away, f.path);
  CHECK(!s->moved());
  CHECK(s->insert_mission(mission_row("m-2", 2)).empty());
  // Deleted: nothing more goes into the unlinked file, whose contents would be lost at close.
  fs::remove(f.path);
  CHECK(s->moved());
  CHECK(s->insert_mission(mission_row("m-3", 3)).find("moved or deleted") != std::string::npos);
}

TEST_CASE("two threads write ticks to different missions concurrently", "[db]") {
  TempDb f("threads.db");
  auto s = open_ok(f.path);
  const int n = 150;
  REQUIRE(s->insert_mission(mission_row("m-a", 1, "running")).empty());
  REQUIRE(s->insert_mission(mission_row("m-b", 2, "running")).empty());
  std::atomic<int> failures{0};
  std::atomic<bool> done{false};
  auto writer = [&](const std::string& id) {
    for (int t = 0; t < n; ++t)
      if (!s->write_tick(tick_write(id, t)).empty()) ++failures;
  };
  std::thread reader([&] {  // reads meanwhile must see whole ticks only
    while (!done) {
      for (const char* id : {"m-a", "m-b"}) {
        const int ticks = s->mission(id)->ticks;
        const auto rows = s->ticks(id, 0, n, n);
        const auto scans = s->scans(id);
        if (static_cast<int>(rows.size()) < ticks || scans.size() < rows.size()) ++failures;
      }
    }
  });
  std::thread a(writer, "m-a"), b(writer, "m-b");
  a.join();
  b.join();
  done = true;
  reader.join();
  CHECK(failures == 0);
  CHECK(s->row_counts() == Counts{{"missions", 2},
                                  {"ticks", 2 * n},
                                  {"scans", 2 * n},
                                  {"particles", 4 * n},
                                  {"events", 2 * n}});
  for (const char* id : {"m-a", "m-b"}) {
    CHECK(s->mission(id)->ticks == n);
    const auto rows = s->ticks(id, 0, n, 2 * n);
    REQUIRE(rows.size() == static_cast<std::size_t>(n));
    for (int t = 0; t < n; ++t) CHECK(rows[static_cast<std::size_t>(t)].t == t);
  }
}

TEST_CASE("each migration runs in its own transaction", "[db]") {
  TempDb f("migrate.db");
  Raw raw(f.path);
  const std::vector<const char*> scripts = {
      "CREATE TABLE a (x INTEGER);",
      "CREATE TABLE b (y INTEGER); INSERT INTO no_such_table VALUES (1);"};
  const std::string e = db::apply_migrations(raw.db, scripts);
  CHECK(e == "migration to version 2: no such table: no_such_table");
  CHECK(raw.integer("PRAGMA user_version") == 1);  // the first one stays
  CHECK(raw.integer("SELECT count(*) FROM sqlite_master WHERE name = 'a'") == 1);
  CHECK(raw.integer("SELECT count(*) FROM sqlite_master WHERE name = 'b'") == 0);

  const std::vector<const char*> fixed = {scripts[0], "CREATE TABLE b (y INTEGER);"};
  CHECK(db::apply_migrations(raw.db, fixed).empty());
  CHECK(raw.integer("PRAGMA user_version") == 2);
  CHECK(db::apply_migrations(raw.db, fixed).empty());  // nothing left to do
  CHECK(db::apply_migrations(raw.db, std::vector<const char*>{fixed[0]}) ==
        "schema version 2 is newer than this binary's 1");
}

namespace {

/// This binary's migrations and a slow one after them: 200 000 rows and an index on them, in
/// the one transaction apply_migrations gives each migration.
std::vector<db::Migration> with_slow_migration() {
  std::vector<db::Migration> scripts = db::migration_scripts();
  scripts.push_back(
      "CREATE TABLE big AS WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < 200000) "
      "SELECT i, hex(randomblob(16)) AS h FROM n; CREATE INDEX big_by_h ON big (h);");
  return scripts;
}

/// Runs apply_migrations(scripts) on `path` (in WAL mode, as the store opens files) in a child
/// process, and SIGKILLs it `kill_after` after it begins (never, without). True when it ended
/// by itself with the migrations done; `took` is from their beginning to the child's end.
bool migrate_in_child(const std::string& path, const std::vector<db::Migration>& scripts,
                      std::optional<std::chrono::microseconds> kill_after, std::chrono::microseconds& took) {
  int ready[2];
  REQUIRE(pipe(ready) == 0);
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    close(ready[0]);
    sqlite3* h = nullptr;
    if (sqlite3_open(path.c_str(), &h) != SQLITE_OK) _exit(2);
    if (sqlite3_exec(h, "PRAGMA journal_mode = WAL", nullptr, nullptr, nullptr) != SQLITE_OK) _exit(2);
    const char go = 'g';
    if (write(ready[1], &go, 1) != 1) _exit(2);
    _exit(db::apply_migrations(h, scripts).empty() ? 0 : 3);
  }
  close(ready[1]);
  char go = 0;
  const bool began = read(ready[0], &go, 1) == 1;
  close(ready[0]);
  const auto t0 = std::chrono::steady_clock::now();
  if (began && kill_after) {
    std::this_thread::sleep_for(*kill_after);
    kill(pid, SIGKILL);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  took = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0);
  REQUIRE(began);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace

TEST_CASE("SIGKILL during a migration leaves the file at the version before it or after it, and the next open finishes it",
          "[db]") {
  TempDb base("migrate-kill-base.db");
  {
    auto s = open_ok(base.path);  // this binary's version, with a mission and a tick in it
    REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
    REQUIRE(s->write_tick(tick_write("m-1", 0)).empty());
  }
  REQUIRE(!fs::exists(base.path + "-wal"));  // the last close checkpointed it into the file
  const auto scripts = with_slow_migration();
  TempDb run("migrate-kill.db");
  auto fresh_copy = [&] {
    run.remove();
    fs::copy_file(base.path, run.path);
  };
  // How long the slow migration takes here, unkilled: the kills fall inside that time.
  fresh_copy();
  std::chrono::microseconds whole{};
  REQUIRE(migrate_in_child(run.path, scripts, std::nullopt, whole));
  std::mt19937 rng(20261217);  // seeded: the same kill points on every run
  std::uniform_real_distribution<double> fraction(0.02, 1.4);  // some kills come after the end
  int interrupted = 0;
  for (int k = 0; k < 12; ++k) {
    fresh_copy();
    const std::chrono::microseconds at(static_cast<long long>(fraction(rng) * static_cast<double>(whole.count())));
    std::chrono::microseconds took{};
    const bool finished = migrate_in_child(run.path, scripts, at, took);
    INFO("kill " << k << " at " << at.count() << " us of " << whole.count() << " us; finished: " << finished);
    Raw raw(run.path);
    CHECK(raw.text("PRAGMA quick_check") == "ok");
    const auto version = raw.integer("PRAGMA user_version");
    const auto big = raw.integer("SELECT count(*) FROM sqlite_master WHERE name IN ('big', 'big_by_h')");
    const int ours = db::current_schema_version(), slow = ours + 1;
    if (version == ours) {
      ++interrupted;
      CHECK(!finished);
      CHECK(big == 0);  // nothing of the interrupted migration is left
    } else {
      CHECK(version == slow);
      CHECK(big == 2);
      CHECK(raw.integer("SELECT count(*) FROM big") == 200000);
    }
    // What was stored before is untouched either way.
    CHECK(raw.integer("SELECT count(*) FROM missions WHERE id = 'm-1'") == 1);
    CHECK(raw.integer("SELECT count(*) FROM ticks WHERE mission_id = 'm-1'") == 1);
    // The next open migrates what is left.
    CHECK(db::apply_migrations(raw.db, scripts).empty());
    CHECK(raw.integer("PRAGMA user_version") == slow);
    CHECK(raw.integer("SELECT count(*) FROM big") == 200000);
  }
  INFO("migration unkilled: " << whole.count() << " us");
  CHECK(interrupted > 0);  // most kills fall inside the migration
}

namespace {

/// An import of the ticks `ts`, each with a scan, two particle rows and an event, as
/// tick_write() makes them; row.ticks is the last t + 1.
db::MissionImport mission_import(const std::string& id, const std::vector<int>& ts) {
  db::MissionImport m;
  m.row = mission_row(id, 1700000000000, "finished");
  for (int t : ts) {
    const auto w = tick_write(id, t);
    m.ticks.push_back(db::ImportTick{w.tick, w.particles, {}});
    m.scans.push_back(*w.scan);
    m.events.insert(m.events.end(), w.events.begin(), w.events.end());
  }
  m.row.ticks = ts.empty() ? 0 : ts.back() + 1;
  return m;
}

std::optional<int> next_t(const db::Store& s, const std::string& id, int t, bool forward) {
  const auto row = s.next_tick(id, t, forward);
  return row ? std::optional<int>(row->t) : std::nullopt;
}

}  // namespace

TEST_CASE("next_tick finds the nearest stored tick in either direction across gaps", "[db]") {
  TempDb f("next_tick.db");
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
  REQUIRE(s->insert_mission(mission_row("m-2", 2)).empty());
  for (int t : {2, 3, 7, 10}) REQUIRE(s->write_tick(tick_write("m-1", t, false)).empty());
  for (int t : {0, 5, 20}) REQUIRE(s->write_tick(tick_write("m-2", t, false)).empty());
  const int max = std::numeric_limits<int>::max();
  const int min = std::numeric_limits<int>::min();

  SECTION("forward: the smallest stored t' >= t") {
    CHECK(next_t(*s, "m-1", min, true) == 2);
    CHECK(next_t(*s, "m-1", 0, true) == 2);  // before the first tick
    CHECK(next_t(*s, "m-1", 2, true) == 2);  // a stored t is itself
    CHECK(next_t(*s, "m-1", 3, true) == 3);
    CHECK(next_t(*s, "m-1", 4, true) == 7);  // inside a gap
    CHECK(next_t(*s, "m-1", 8, true) == 10);
    CHECK(next_t(*s, "m-1", 10, true) == 10);  // the last tick
    CHECK(next_t(*s, "m-1", 11, true) == std::nullopt);
    CHECK(next_t(*s, "m-1", max, true) == std::nullopt);
  }
  SECTION("reverse: the largest stored t' <= t") {
    CHECK(next_t(*s, "m-1", max, false) == 10);
    CHECK(next_t(*s, "m-1", 11, false) == 10);  // after the last tick
    CHECK(next_t(*s, "m-1", 10, false) == 10);
    CHECK(next_t(*s, "m-1", 9, false) == 7);  // inside a gap
    CHECK(next_t(*s, "m-1", 6, false) == 3);
    CHECK(next_t(*s, "m-1", 2, false) == 2);  // the first tick
    CHECK(next_t(*s, "m-1", 1, false) == std::nullopt);
    CHECK(next_t(*s, "m-1", min, false) == std::nullopt);
  }
  SECTION("the whole row, and only the mission's own ticks") {
    const auto row = s->next_tick("m-1", 8, true);
    REQUIRE(row);
    const auto want = tick_write("m-1", 10, false).tick;
    CHECK(row->t == 10);
    CHECK(row->at_ms == want.at_ms);
    CHECK(row->agent_x == want.agent_x);
    CHECK(row->agent_y == want.agent_y);
    CHECK(row->action == want.action);
    CHECK(row->entropy == want.entropy);
    CHECK(row->ospa2 == want.ospa2);
    CHECK(row->estimates == want.estimates);
    CHECK(row->json == want.json);
    CHECK(next_t(*s, "m-2", 11, true) == 20);  // m-1 has none after 10, m-2 has
    CHECK(next_t(*s, "m-2", 19, false) == 5);  // not m-1's 10 or 7
    CHECK(next_t(*s, "m-none", 0, true) == std::nullopt);
    CHECK(next_t(*s, "m-none", max, false) == std::nullopt);
  }
}

TEST_CASE("tick_range gives the smallest and largest stored t", "[db]") {
  TempDb f("tick_range.db");
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
  REQUIRE(s->insert_mission(mission_row("m-2", 2)).empty());
  CHECK(s->tick_range("m-1") == std::nullopt);  // a mission without ticks
  CHECK(s->tick_range("m-none") == std::nullopt);
  REQUIRE(s->write_tick(tick_write("m-1", 4, false)).empty());
  CHECK(s->tick_range("m-1") == std::make_pair(4, 4));
  for (int t : {9, 6, 13}) REQUIRE(s->write_tick(tick_write("m-1", t, false)).empty());
  for (int t : {0, 30}) REQUIRE(s->write_tick(tick_write("m-2", t, false)).empty());
  CHECK(s->tick_range("m-1") == std::make_pair(4, 13));
  CHECK(s->tick_range("m-2") == std::make_pair(0, 30));
  {
    Raw raw(f.path);  // a hole at the start: the range starts at the next stored tick
    raw.exec("DELETE FROM ticks WHERE mission_id = 'm-1' AND t = 4");
  }
  CHECK(s->tick_range("m-1") == std::make_pair(6, 13));
}

TEST_CASE("import_mission round-trips the mission, ticks, particles, scans and events", "[db]") {
  TempDb f("import.db");
  auto s = open_ok(f.path);
  db::MissionImport m = mission_import("m-imp", {0, 1, 3});
  m.row.name = "imported \"ridge\" ünïcode";
  m.row.source = "live";
  m.row.planner = "multiobjective";
  m.row.seed = 0x8000000000000001ULL;
  m.row.scenario = "";
  m.row.speed = 0.5;
  m.row.created_ms = 1700000000123;
  m.row.updated_ms = 1700000000999;
  m.row.ticks = 42;  // written as given, not recomputed from the ticks
  m.row.error = "engine: diverged";
  m.ticks[0].tick.ospa2.reset();  // tick_write() gives even t an OSPA(2), odd t none
  m.ticks[1].tick.ospa2 = 7.25;
  m.ticks[2].particles.push_back(particle_row("z9:9", 1000, 77));
  m.ticks[2].particles.push_back(particle_row("a0:0", 0, 0));
  const std::uint32_t nan_bits = 0x7fc00001u;  // a NaN payload must survive unchanged
  for (int b = 0; b < 4; ++b)
    m.ticks[0].particles[0].blob[b] = static_cast<char>((nan_bits >> (8 * b)) & 0xff);
  m.scans.push_back(db::ScanRow{2, R"({"t": 2, "detections": []})"});  // a scan of no tick
  // Events out of at_ms order with made-up ids: the given order is kept, the ids are new.
  m.events.insert(m.events.begin(), db::EventRow{999, -1, 5000, "imported", R"({"n": 1})"});
  m.events.push_back(db::EventRow{1, 3, 10, "error", R"({"message": "late"})"});
  REQUIRE(s->import_mission(m).empty());

  const auto got = s->mission("m-imp");
  REQUIRE(got);
  CHECK(got->id == "m-imp");
  CHECK(got->name == m.row.name);
  CHECK(got->state == "finished");
  CHECK(got->source == "live");
  CHECK(got->planner == "multiobjective");
  CHECK(got->seed == 0x8000000000000001ULL);
  CHECK(got->scenario.empty());
  CHECK(got->definition_json == m.row.definition_json);
  CHECK(got->speed == 0.5);
  CHECK(got->created_ms == 1700000000123);
  CHECK(got->updated_ms == 1700000000999);
  CHECK(got->ticks == 42);
  CHECK(got->error == "engine: diverged");

  const auto ticks = s->ticks("m-imp", 0, 100, 100);
  REQUIRE(ticks.size() == 3);
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    const db::TickRow& want = m.ticks[i].tick;
    INFO("tick " << want.t);
    CHECK(ticks[i].t == want.t);
    CHECK(ticks[i].at_ms == want.at_ms);
    CHECK(ticks[i].agent_x == want.agent_x);
    CHECK(ticks[i].agent_y == want.agent_y);
    CHECK(ticks[i].action == want.action);
    CHECK(ticks[i].entropy == want.entropy);
    CHECK(ticks[i].ospa2 == want.ospa2);
    CHECK(ticks[i].estimates == want.estimates);
    CHECK(ticks[i].json == want.json);
  }
  CHECK(!ticks[0].ospa2);
  CHECK(ticks[1].ospa2 == 7.25);

  for (const auto& k : m.ticks) {
    INFO("particles of tick " << k.tick.t);
    auto want = k.particles;
    std::sort(want.begin(), want.end(),
              [](const db::ParticleRow& a, const db::ParticleRow& b) { return a.label < b.label; });
    const auto p = s->particles("m-imp", k.tick.t);
    REQUIRE(p.size() == want.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      CHECK(p[i].label == want[i].label);
      CHECK(p[i].count == want[i].count);
      CHECK(p[i].blob == want[i].blob);  // byte-exact
    }
  }
  const auto big = s->particles("m-imp", 3);
  REQUIRE(big.size() == 4);
  CHECK(big[0].label == "a0:0");
  CHECK(big[0].blob.size() == 20);
  CHECK(big[3].label == "z9:9");
  CHECK(big[3].blob.size() == 6020);
  CHECK(s->particles("m-imp", 0)[0].blob.substr(0, 4) == std::string("\x01\x00\xc0\x7f", 4));

  const auto scans = s->scans("m-imp");
  REQUIRE(scans.size() == 4);
  CHECK(scans[0].t == 0);
  CHECK(scans[0].json == m.scans[0].json);
  CHECK(scans[2].t == 2);
  CHECK(scans[2].json == R"({"t": 2, "detections": []})");
  CHECK(scans[3].t == 3);
  CHECK(scans[3].json == m.scans[2].json);

  const auto events = s->events("m-imp");
  REQUIRE(events.size() == m.events.size());
  REQUIRE(events.size() == 5);
  for (std::size_t i = 0; i < events.size(); ++i) {
    INFO("event " << i);
    CHECK(events[i].t == m.events[i].t);
    CHECK(events[i].at_ms == m.events[i].at_ms);
    CHECK(events[i].kind == m.events[i].kind);
    CHECK(events[i].json == m.events[i].json);
    if (i > 0) CHECK(events[i - 1].id < events[i].id);
  }
  CHECK(events[0].kind == "imported");
  CHECK(events[0].t == -1);
  CHECK(events[0].id != 999);
  CHECK(events[4].kind == "error");
  CHECK(s->row_counts() ==
        Counts{{"missions", 1}, {"ticks", 3}, {"scans", 4}, {"particles", 8}, {"events", 5}});

  // A mission without rows imports too.
  db::MissionImport bare;
  bare.row = mission_row("m-bare", 7, "draft");
  REQUIRE(s->import_mission(bare).empty());
  CHECK(s->mission("m-bare")->state == "draft");
  CHECK(s->mission("m-bare")->ticks == 0);
  CHECK(count_of(s->row_counts(), "missions") == 2);
}

TEST_CASE("a failing import_mission writes nothing", "[db]") {
  TempDb f("import_fail.db");
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-1", 1, "running")).empty());
  for (int t = 0; t < 2; ++t) REQUIRE(s->write_tick(tick_write("m-1", t)).empty());
  const Counts before = s->row_counts();
  REQUIRE(before ==
          Counts{{"missions", 1}, {"ticks", 2}, {"scans", 2}, {"particles", 4}, {"events", 2}});
  db::MissionImport m = mission_import("m-new", {0, 1, 2});
  std::string id = "m-new";

  SECTION("a duplicate id") {
    m = mission_import("m-1", {0, 1, 2});
    id = "m-1";
    CHECK(s->import_mission(m) == "mission m-1 already exists");
    CHECK(s->mission("m-1")->state == "running");  // the stored mission is untouched
    CHECK(s->mission("m-1")->ticks == 2);
  }
  SECTION("a tick given twice, after other rows went in") {
    m.ticks.push_back(m.ticks[1]);
    CHECK(s->import_mission(m) == "tick 1 already exists");
  }
  SECTION("a scan given twice") {
    m.scans.push_back(m.scans[2]);
    CHECK(s->import_mission(m) == "scan 2 already exists");
  }
  SECTION("a particle label given twice") {
    m.ticks[2].particles.push_back(m.ticks[2].particles[0]);
    CHECK(s->import_mission(m) == "particles c0:0 of tick 2 given twice");
  }
  SECTION("a blob whose size does not match its count") {
    m.ticks[1].particles[0].blob += "x";
    CHECK(s->import_mission(m) == "tick 1: particles c0:0: blob is 51 bytes, not 20 + 6 * count (5)");
  }
  CHECK(s->row_counts() == before);
  if (id == "m-new") CHECK(!s->mission("m-new"));
  CHECK(s->scans(id).size() == (id == "m-1" ? 2u : 0u));
  // Nothing is left half-done: the same import goes through once fixed.
  REQUIRE(s->import_mission(mission_import("m-fixed", {0, 1, 2})).empty());
  CHECK(s->row_counts() ==
        Counts{{"missions", 2}, {"ticks", 5}, {"scans", 5}, {"particles", 10}, {"events", 5}});
}

TEST_CASE("import_mission of 500 ticks with 20 labels each takes well under a second", "[db]") {
  TempDb f("import_big.db");
  auto s = open_ok(f.path);
  db::MissionImport m = mission_import("m-big", {});
  for (int t = 0; t < 500; ++t) {
    auto w = tick_write("m-big", t);
    w.tick.json += std::string(300, 'x');
    db::ImportTick k{w.tick, {}, {}};
    for (int i = 0; i < 20; ++i) {
      // Appended, not "c" + ...: GCC 12 warns falsely (-Wrestrict) on that at -O3.
      std::string label = "c";
      label += std::to_string(i);
      label += ":0";
      k.particles.push_back(particle_row(label, 64, t + i));
    }
    m.ticks.push_back(std::move(k));
    m.scans.push_back(*w.scan);
    m.events.push_back(w.events[0]);
  }
  m.row.ticks = 500;
  const auto t0 = std::chrono::steady_clock::now();
  REQUIRE(s->import_mission(m).empty());
  const auto took = std::chrono::steady_clock::now() - t0;
  INFO("import took " << std::chrono::duration_cast<std::chrono::milliseconds>(took).count()
                      << " ms");
  CHECK(took < std::chrono::seconds(1));
  CHECK(
      s->row_counts() ==
      Counts{
          {"missions", 1}, {"ticks", 500}, {"scans", 500}, {"particles", 10000}, {"events", 500}});
  CHECK(s->particles("m-big", 499)[0].blob == m.ticks[499].particles[0].blob);
  CHECK(s->tick_range("m-big") == std::make_pair(0, 499));
  CHECK(s->check_mission("m-big").empty());
}

namespace {

/// Missions a..g with two full ticks each (2 ticks, 2 scans, 4 particle rows, 2 events),
/// then put in their state at their updated_ms. d and g tie on updated_ms (g is newer by id).
void make_retention_db(db::Store& s) {
  const std::vector<std::tuple<std::string, std::string, std::int64_t>> rows = {
      {"m-a", "finished", 100}, {"m-b", "stopped", 200}, {"m-c", "failed", 300},
      {"m-d", "finished", 400}, {"m-e", "running", 50},  {"m-f", "draft", 60},
      {"m-g", "finished", 400}};
  for (const auto& [id, state, updated] : rows) {
    REQUIRE(s.insert_mission(mission_row(id, 1, "running")).empty());
    for (int t = 0; t < 2; ++t) REQUIRE(s.write_tick(tick_write(id, t)).empty());
    REQUIRE(s.update_mission_state(id, state, updated).empty());
  }
}

Counts counts_of_missions(std::int64_t n) {
  return {
      {"missions", n}, {"ticks", 2 * n}, {"scans", 2 * n}, {"particles", 4 * n}, {"events", 2 * n}};
}

std::vector<std::string> remaining(const db::Store& s) {
  return ids(s.missions(db::MissionFilter{std::nullopt, std::nullopt, 100}));
}

}  // namespace

TEST_CASE("prune deletes eligible missions by age, by count or both, with all their rows", "[db]") {
  TempDb f("prune.db");
  auto s = open_ok(f.path);
  make_retention_db(*s);
  REQUIRE(s->row_counts() == counts_of_missions(7));
  db::RetentionPolicy p;
  p.states = {"finished", "stopped", "failed"};
  std::string error = "stale";  // cleared on success

  SECTION("by age: updated_ms strictly before the cutoff") {
    p.older_than_ms = 300;
    CHECK(s->prune(p, error) == std::vector<std::string>{"m-a", "m-b"});
    CHECK(error.empty());
    CHECK(remaining(*s) == std::vector<std::string>{"m-c", "m-d", "m-e", "m-f", "m-g"});
    CHECK(s->row_counts() == counts_of_missions(5));
    for (const char* gone : {"m-a", "m-b"}) {
      CHECK(!s->mission(gone));
      CHECK(s->ticks(gone, 0, 10, 10).empty());
      CHECK(s->scans(gone).empty());
      CHECK(s->particles(gone, 0).empty());
      CHECK(s->particles(gone, 1).empty());
      CHECK(s->events(gone).empty());
    }
    CHECK(s->ticks("m-c", 0, 10, 10).size() == 2);  // the cutoff itself stays
    CHECK(s->particles("m-c", 1).size() == 2);
    CHECK(s->events("m-c").size() == 2);
    CHECK(s->prune(p, error).empty());  // nothing left to do
    CHECK(error.empty());
  }
  SECTION("by count: the newest `keep` by (updated_ms, id) stay") {
    p.keep = 2;
    CHECK(s->prune(p, error) == std::vector<std::string>{"m-a", "m-b", "m-c"});
    CHECK(error.empty());
    CHECK(remaining(*s) == std::vector<std::string>{"m-d", "m-e", "m-f", "m-g"});
    CHECK(s->row_counts() == counts_of_missions(4));
    p.keep = 1;  // d and g tie on updated_ms: g is the newer by id
    CHECK(s->prune(p, error) == std::vector<std::string>{"m-d"});
    CHECK(remaining(*s) == std::vector<std::string>{"m-e", "m-f", "m-g"});
    p.keep = 0;
    CHECK(s->prune(p, error) == std::vector<std::string>{"m-g"});
    CHECK(remaining(*s) == std::vector<std::string>{"m-e", "m-f"});  // not eligible
    CHECK(s->row_counts() == counts_of_missions(2));
    CHECK(s->events("m-e").size() == 2);
  }
  SECTION("by count, keeping more than there are") {
    p.keep = 5;
    CHECK(s->prune(p, error).empty());
    CHECK(error.empty());
    CHECK(s->row_counts() == counts_of_missions(7));
  }
  SECTION("both: the age adds missions the count keeps") {
    p.older_than_ms = 350;
    p.keep = 3;  // alone it deletes a and b
    CHECK(s->prune(p, error) == std::vector<std::string>{"m-a", "m-b", "m-c"});
    CHECK(s->row_counts() == counts_of_missions(4));
  }
  SECTION("both: the count adds missions the age keeps") {
    p.older_than_ms = 150;  // alone it deletes a
    p.keep = 1;
    CHECK(s->prune(p, error) == std::vector<std::string>{"m-a", "m-b", "m-c", "m-d"});
    CHECK(remaining(*s) == std::vector<std::string>{"m-e", "m-f", "m-g"});
  }
  SECTION("only missions in the given states are eligible") {
    p.keep = 0;
    p.states = {"stopped"};
    CHECK(s->prune(p, error) == std::vector<std::string>{"m-b"});
    p.states = {"running", "draft", "running"};  // a state given twice counts once
    p.older_than_ms = 55;
    p.keep.reset();
    CHECK(s->prune(p, error) == std::vector<std::string>{"m-e"});  // m-f (60) is newer
    p.states.clear();
    p.keep = 0;
    CHECK(s->prune(p, error).empty());
    CHECK(error.empty());
    CHECK(remaining(*s) == std::vector<std::string>{"m-a", "m-c", "m-d", "m-f", "m-g"});
    CHECK(s->row_counts() == counts_of_missions(5));
  }
  SECTION("neither an age nor a count deletes nothing") {
    CHECK(s->prune(p, error).empty());
    CHECK(error.empty());
    CHECK(s->row_counts() == counts_of_missions(7));
  }
  SECTION("a negative keep is an error and deletes nothing") {
    p.keep = -1;
    p.older_than_ms = 1000;
    CHECK(s->prune(p, error).empty());
    CHECK(error == "keep is negative (-1)");
    CHECK(s->row_counts() == counts_of_missions(7));
  }
}

TEST_CASE("prune_candidates names what prune deletes, deleting nothing", "[db]") {
  TempDb f("prune-candidates.db");
  auto s = open_ok(f.path);
  make_retention_db(*s);
  db::RetentionPolicy p;
  p.states = {"finished", "stopped", "failed"};
  p.older_than_ms = 300;
  p.keep = 3;
  std::string error = "stale";
  const auto named = s->prune_candidates(p, error);
  CHECK(error.empty());
  CHECK(s->row_counts() == counts_of_missions(7));
  CHECK(named == s->prune(p, error));
  CHECK(named == std::vector<std::string>{"m-a", "m-b"});
  p.keep = -1;
  CHECK(s->prune_candidates(p, error).empty());
  CHECK(error == "keep is negative (-1)");
}

TEST_CASE("delete_mission_step deletes a mission from its last tick back, consistent after every step", "[db]") {
  TempDb f("retention-steps.db");
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-old", 1, "running")).empty());
  REQUIRE(s->insert_mission(mission_row("m-keep", 2, "running")).empty());
  for (int t = 0; t < 10; ++t) {
    REQUIRE(s->write_tick(tick_write("m-old", t)).empty());
    REQUIRE(s->write_tick(tick_write("m-keep", t)).empty());
  }
  REQUIRE(s->add_event("m-old", db::EventRow{0, -1, 5, "note", "{}"}).empty());
  REQUIRE(s->update_mission_state("m-old", "finished", 50).empty());
  const std::vector<std::string> ended = {"finished", "stopped", "failed"};
  CHECK(s->missions_oldest_first(ended) == std::vector<std::pair<std::string, bool>>{{"m-old", true}});

  SECTION("a running mission is refused, untouched") {
    const auto r = s->delete_mission_step("m-keep", 3, ended);
    CHECK(r.refused);
    CHECK(r.error.empty());
    CHECK(s->mission("m-keep")->ticks == 10);
    CHECK(s->delete_mission_step("m-none", 3, ended).refused);
  }
  SECTION("4 ticks a step: 10, 6, 2, gone") {
    std::vector<int> left;
    std::int64_t rows = 0;
    for (int step = 0; step < 10; ++step) {
      const auto r = s->delete_mission_step("m-old", 4, ended);
      REQUIRE(r.error.empty());
      REQUIRE(!r.refused);
      rows += r.rows;
      if (r.done) break;
      const auto m = s->mission("m-old");
      REQUIRE(m);
      left.push_back(m->ticks);
      CHECK(s->check_mission("m-old").empty());  // a shorter mission, never a broken one
      CHECK(s->tick_range("m-old") == std::make_pair(0, m->ticks - 1));
    }
    CHECK(left == std::vector<int>{6, 2});
    CHECK(!s->mission("m-old"));
    CHECK(rows == 10 * 5 + 1 + 1);  // per tick: tick, scan, 2 particle rows, event; the note; the mission
    CHECK(s->events("m-old").empty());
    CHECK(s->mission("m-keep")->ticks == 10);
    CHECK(s->check_mission("m-keep").empty());
  }
  SECTION("remove_particles_step removes the particle rows, latest ticks first, and keeps the rest") {
    auto r = s->remove_particles_step("m-old", 4, ended);
    REQUIRE(r.error.empty());
    CHECK(r.rows == 8);
    CHECK(!r.done);
    CHECK(s->particles("m-old", 6).empty());
    CHECK(s->cloud_labels("m-old", 6).empty());
    CHECK(s->particles("m-old", 5).size() == 2);
    CHECK(s->check_mission("m-old").empty());  // consistent after every step
    r = s->remove_particles_step("m-old", 100, ended);
    CHECK(r.rows == 12);
    CHECK(r.done);
    CHECK(s->mission("m-old")->ticks == 10);
    CHECK(s->ticks("m-old", 0, 100, 100).size() == 10);
    CHECK(s->scans("m-old").size() == 10);
    CHECK(s->check_mission("m-old").empty());
    CHECK(s->missions_oldest_first(ended) == std::vector<std::pair<std::string, bool>>{{"m-old", false}});
    CHECK(s->particles("m-keep", 3).size() == 2);
    CHECK(s->remove_particles_step("m-keep", 4, ended).refused);
    CHECK(s->particles("m-keep", 0).size() == 2);
  }
}

TEST_CASE("bytes_in_use leaves out the free pages that deletes leave", "[db]") {
  TempDb empty("bytes-in-use-empty.db");
  const std::int64_t schema_only = open_ok(empty.path)->bytes_in_use();
  TempDb f("bytes-in-use.db");
  make_db(f.path, 3000);  // a few MB: the packed messages are small
  auto s = open_ok(f.path);
  const std::int64_t before = s->bytes_in_use();
  CHECK(before == s->size_bytes());
  REQUIRE(before > 4 * schema_only);
  CHECK(s->delete_mission("m-1").empty());
  CHECK(s->size_bytes() == before);  // SQLite keeps the pages (no VACUUM)
  CHECK(s->bytes_in_use() < before / 4);
  CHECK(s->bytes_in_use() <= schema_only + 4 * 16384);  // the tables' and indexes' roots, a few more
}

TEST_CASE("size_bytes is the database's pages and grows after writing", "[db]") {
  TempDb f("size.db");
  std::int64_t written = 0;
  {
    auto s = open_ok(f.path);
    const std::int64_t empty = s->size_bytes();
    CHECK(empty >= 4096 * 10);  // a page per table and index, at least
    CHECK(empty % 4096 == 0);
    REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
    for (int t = 0; t < 60; ++t) {
      auto w = tick_write("m-1", t);
      // 2000 characters that do not pack much smaller (the store packs a tick's message).
      std::uint32_t x = 2463534242u + static_cast<std::uint32_t>(t);
      for (int i = 0; i < 2000; ++i) {
        x ^= x << 13, x ^= x >> 17, x ^= x << 5;
        w.tick.json += static_cast<char>('!' + x % 90);
      }
      REQUIRE(s->write_tick(w).empty());
    }
    written = s->size_bytes();
    CHECK(written >= empty + 60 * 1500);
    Raw raw(f.path);  // the same pages as another connection sees them, WAL included
    CHECK(written == raw.integer("PRAGMA page_count") * raw.integer("PRAGMA page_size"));
    CHECK(fs::exists(f.path + "-wal"));
  }
  // Closed and checkpointed: the file itself has that size now.
  CHECK(static_cast<std::int64_t>(fs::file_size(f.path)) == written);
  auto s = open_ok(f.path);
  CHECK(s->size_bytes() == written);
  auto mem = open_ok(":memory:");
  CHECK(mem->size_bytes() > 0);
}

TEST_CASE("check_mission is empty for consistent missions", "[db]") {
  TempDb f("check_ok.db");
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-1", 1, "running")).empty());
  REQUIRE(s->add_event("m-1", db::EventRow{0, -1, 1, "state", "{}"}).empty());
  for (int t = 0; t < 5; ++t) REQUIRE(s->write_tick(tick_write("m-1", t)).empty());
  REQUIRE(s->add_event("m-1", db::EventRow{0, 4, 2, "error", "{}"}).empty());
  CHECK(s->check_mission("m-1").empty());
  REQUIRE(s->insert_mission(mission_row("m-draft", 2)).empty());  // no ticks, ticks = 0
  REQUIRE(s->add_event("m-draft", db::EventRow{0, -1, 1, "state", "{}"}).empty());
  CHECK(s->check_mission("m-draft").empty());
  REQUIRE(s->import_mission(mission_import("m-gaps", {0, 3, 4, 9})).empty());  // t skipped
  CHECK(s->mission("m-gaps")->ticks == 10);
  CHECK(s->check_mission("m-gaps").empty());
  CHECK(s->check_mission("m-none") == std::vector<std::string>{"no such mission"});
}

TEST_CASE("check_mission names each problem of hand-broken rows", "[db]") {
  TempDb f("check_broken.db");
  auto s = open_ok(f.path);
  for (const char* id : {"m-1", "m-2"}) {
    REQUIRE(s->insert_mission(mission_row(id, 1, "running")).empty());
    for (int t = 0; t < 5; ++t) REQUIRE(s->write_tick(tick_write(id, t)).empty());
  }
  REQUIRE(s->insert_mission(mission_row("m-empty", 3)).empty());
  REQUIRE(s->check_mission("m-1").empty());
  Raw raw(f.path);  // behind the store's back, as a crash or a bug would leave the file
  using Problems = std::vector<std::string>;
  const auto last_event = [&] { return raw.text("SELECT max(id) FROM events"); };

  SECTION("missions.ticks off") {
    raw.exec("UPDATE missions SET ticks = 9 WHERE id = 'm-1'");
    CHECK(s->check_mission("m-1") ==
          Problems{"missions.ticks is 9, but the last stored tick is 4 (so it should be 5)"});
    raw.exec("UPDATE missions SET ticks = 2 WHERE id = 'm-empty'");
    CHECK(s->check_mission("m-empty") ==
          Problems{"missions.ticks is 2, but no tick is stored (so it should be 0)"});
  }
  SECTION("a tick without its scan") {
    raw.exec("DELETE FROM scans WHERE mission_id = 'm-1' AND t = 2");
    CHECK(s->check_mission("m-1") == Problems{"tick 2 has no scan"});
  }
  SECTION("a scan without its tick") {
    raw.exec("INSERT INTO scans (mission_id, t, json) VALUES ('m-1', 3000, '{}')");
    CHECK(s->check_mission("m-1") == Problems{"scan 3000 has no tick"});
  }
  SECTION("a lost tick in the middle leaves its scan and particles behind") {
    raw.exec("DELETE FROM ticks WHERE mission_id = 'm-1' AND t = 1");
    CHECK(s->check_mission("m-1") ==
          Problems{"scan 1 has no tick", "particles of t 1 belong to no stored tick (2 rows)"});
  }
  SECTION("an event after the last tick") {
    raw.exec(
        "INSERT INTO events (mission_id, t, at_ms, kind, json) VALUES ('m-1', 6, 1, 'state', "
        "'{}')");
    CHECK(s->check_mission("m-1") ==
          Problems{"event " + last_event() + " refers to t 6, after the last stored tick 4"});
    raw.exec(
        "INSERT INTO events (mission_id, t, at_ms, kind, json) VALUES ('m-empty', 0, 1, 'state', "
        "'{}')");
    CHECK(s->check_mission("m-empty") ==
          Problems{"event " + last_event() + " refers to t 0, but no tick is stored"});
  }
  SECTION("an empty tick JSON text") {
    raw.exec("UPDATE ticks SET json = '' WHERE mission_id = 'm-1' AND t = 3");
    CHECK(s->check_mission("m-1") == Problems{"tick 3 has an empty JSON text"});
  }
  SECTION("a torn last tick: its row lost, the count and event kept") {
    raw.exec("DELETE FROM ticks WHERE mission_id = 'm-1' AND t = 4");
    raw.exec("DELETE FROM scans WHERE mission_id = 'm-1' AND t = 4");
    raw.exec("DELETE FROM particles WHERE mission_id = 'm-1' AND t = 4");
    const std::string event = raw.text("SELECT id FROM events WHERE mission_id = 'm-1' AND t = 4");
    CHECK(s->check_mission("m-1") ==
          Problems{"missions.ticks is 5, but the last stored tick is 3 (so it should be 4)",
                   "event " + event + " refers to t 4, after the last stored tick 3"});
  }
  SECTION("every problem at once, in the order of the checks") {
    raw.exec("UPDATE missions SET ticks = 7 WHERE id = 'm-1'");
    raw.exec("DELETE FROM scans WHERE mission_id = 'm-1' AND t IN (0, 3)");
    raw.exec("DELETE FROM ticks WHERE mission_id = 'm-1' AND t = 2");
    raw.exec(
        "INSERT INTO particles (mission_id, t, label, count, blob) VALUES "
        "('m-1', 8, 'c0:0', 0, x'')");
    raw.exec(
        "INSERT INTO events (mission_id, t, at_ms, kind, json) VALUES ('m-1', 5, 1, 'state', "
        "'{}')");
    raw.exec("UPDATE ticks SET json = '' WHERE mission_id = 'm-1' AND t IN (1, 4)");
    CHECK(s->check_mission("m-1") ==
          Problems{"missions.ticks is 7, but the last stored tick is 4 (so it should be 5)",
                   "tick 0 has no scan", "tick 3 has no scan", "scan 2 has no tick",
                   "particles of t 2 belong to no stored tick (2 rows)",
                   "particles of t 8 belong to no stored tick (1 row)",
                   "event " + last_event() + " refers to t 5, after the last stored tick 4",
                   "tick 1 has an empty JSON text", "tick 4 has an empty JSON text"});
  }
  CHECK(s->check_mission("m-2").empty());  // the other mission's rows are not affected
}

TEST_CASE("for_each_tick visits every tick in the range in t order across pages, and stops when asked", "[db]") {
  TempDb f("for_each_tick.db");
  auto s = open_ok(f.path);
  REQUIRE(s->insert_mission(mission_row("m-1", 1)).empty());
  REQUIRE(s->insert_mission(mission_row("m-2", 2)).empty());
  std::vector<int> stored;
  for (int t = 0; t < 400; t += (t % 7 == 0 ? 2 : 1)) {  // gaps, and more than two pages
    REQUIRE(s->write_tick(tick_write("m-1", t, false)).empty());
    stored.push_back(t);
  }
  REQUIRE(s->write_tick(tick_write("m-2", 3, false)).empty());
  auto visit = [&](int from, int to, int stop_after = -1) {
    std::vector<int> seen;
    s->for_each_tick("m-1", from, to, [&](const db::TickRow& r) {
      seen.push_back(r.t);
      return static_cast<int>(seen.size()) != stop_after;
    });
    return seen;
  };
  CHECK(visit(0, std::numeric_limits<int>::max()) == stored);
  std::vector<int> inside;
  for (int t : stored)
    if (t >= 100 && t <= 260) inside.push_back(t);
  CHECK(visit(100, 260) == inside);
  CHECK(visit(128, 127).empty());
  CHECK(visit(0, 399, 130) == std::vector<int>(stored.begin(), stored.begin() + 130));
  CHECK(visit(0, 399, 1) == std::vector<int>{0});
}

TEST_CASE("every SQL statement of the store is a string literal: values reach SQL only as bound parameters",
          "[db]") {
  // A source check: each call of Db::stmt, Db::exec and Db::scalar in the store's files
  // (db/store*.cpp and db/store*.h) starts its SQL with a literal ("..." or a column-list macro
  // followed by one), never a built string.
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(UNISAT_SOURCE_DIR "/db"))
    if (e.path().filename().string().rfind("store", 0) == 0) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 2);
  int calls = 0;
  int rollbacks = 0;
  for (const auto& file : files) {
    std::ifstream f(file);
    const std::string src((std::istreambuf_iterator<char>(f)), {});
    REQUIRE(src.size() > 500);
    for (const std::string call : {"stmt(", "exec(", "scalar("}) {
      for (auto at = src.find(call); at != std::string::npos; at = src.find(call, at + 1)) {
        const char before = at > 0 ? src[at - 1] : ' ';
        if (before != '.' && before != '>') continue;  // a member call: db.exec(, impl_->db.stmt(
        const auto arg = src.find_first_not_of(" \n", at + call.size());
        const std::string head = src.substr(arg, 40);
        INFO(file.filename().string() << ": " << call << " at offset " << at << ": " << head);
        // The transaction's BEGIN picks one of two literals.
        CHECK((head[0] == '"' || head.rfind("write ? \"BEGIN IMMEDIATE\" : \"BEGIN\"", 0) == 0));
        ++calls;
      }
    }
    // The only raw statement: the transaction's ROLLBACK.
    INFO(file.filename().string());
    CHECK(src.find("sqlite3_exec(") == src.find("sqlite3_exec(db_.handle, \"ROLLBACK\""));
    if (src.find("sqlite3_exec(") != std::string::npos) ++rollbacks;
  }
  CHECK(calls >= 20);
  CHECK(rollbacks == 1);
}

TEST_CASE("migration 2: the missions stored before flew the paper's planner, now unisat-paper", "[db]") {
  TempDb f("migrate-planner.db");
  {
    Raw raw(f.path);
    REQUIRE(db::apply_migrations(raw.db, {db::migration_scripts()[0]}).empty());  // a version-1 file
    for (const char* planner : {"unisat", "multiobjective"}) {
      const std::string id = std::string("m-") + planner;
      raw.exec("INSERT INTO missions (id, name, state, source, planner, seed, scenario, definition_json, speed, "
               "created_ms, updated_ms) VALUES ('" + id + "', 'x', 'finished', 'simulated', '" + planner +
               "', 1, 'base', '{\"planner\": \"" + planner + "\", \"seed\": 1}', 0, 1, 1)");
    }
  }
  auto s = open_ok(f.path);
  CHECK(s->schema_version() == db::current_schema_version());
  const auto paper = s->mission("m-unisat");
  REQUIRE(paper);
  CHECK(paper->planner == "unisat-paper");
  CHECK(nlohmann::json::parse(paper->definition_json).at("planner") == "unisat-paper");
  CHECK(nlohmann::json::parse(paper->definition_json).at("seed") == 1);
  const auto other = s->mission("m-multiobjective");
  REQUIRE(other);
  CHECK(other->planner == "multiobjective");
  CHECK(nlohmann::json::parse(other->definition_json).at("planner") == "multiobjective");
}

namespace {

using unisat::test::float_blob;

}  // namespace

TEST_CASE("migration 3: a version-2 file's tick messages are packed and its clouds quantised and thinned, drawn the same",
          "[db]") {
  TempDb f("migrate-compact.db");
  // A version-2 file as the binaries before issue 33 wrote it: every tick's message as text,
  // every tick's every cloud as float32 triples.
  std::map<int, std::string> messages;
  std::map<int, std::map<std::string, std::vector<db::CloudPoint>>> clouds;  // t -> label -> points
  {
    Raw raw(f.path);
    const auto& scripts = db::migration_scripts();
    REQUIRE(db::apply_migrations(raw.db, {scripts[0], scripts[1]}).empty());
    raw.exec("INSERT INTO missions (id, name, state, source, planner, seed, scenario, definition_json, speed, "
             "created_ms, updated_ms, ticks) VALUES ('m-old', 'old', 'finished', 'simulated', 'unisat-paper', 1, "
             "'base', '{}', 0, 1, 1, 60)");
    std::mt19937 rng(3);
    std::normal_distribution<double> g(0.0, 50.0), walk(0.0, 0.1);
    std::vector<db::CloudPoint> a(256), b(100);
    for (auto& p : a) p = {static_cast<float>(300 + g(rng)), static_cast<float>(900 + g(rng)), 1.0f / 256};
    for (auto& p : b) p = {static_cast<float>(800 + g(rng)), static_cast<float>(300 + g(rng)), 0.01f};
    sqlite3_stmt* tick = nullptr;
    sqlite3_stmt* part = nullptr;
    REQUIRE(sqlite3_prepare_v2(raw.db,
                               "INSERT INTO ticks (mission_id, t, at_ms, agent_x, agent_y, action, entropy, estimates, json)"
                               " VALUES ('m-old', ?1, 0, 0, 0, 0, 0, 0, ?2)",
                               -1, &tick, nullptr) == SQLITE_OK);
    REQUIRE(sqlite3_prepare_v2(raw.db,
                               "INSERT INTO particles (mission_id, t, label, count, blob) VALUES ('m-old', ?1, ?2, ?3, ?4)",
                               -1, &part, nullptr) == SQLITE_OK);
    raw.exec("BEGIN");
    for (int t = 0; t < 60; ++t) {
      for (auto& p : a) p.x = static_cast<float>(p.x + walk(rng)), p.y = static_cast<float>(p.y + walk(rng));
      if (t == 20)
        for (auto& p : a) p.x += 30.0f;  // a jump: stored again
      clouds[t]["c0:1"] = a;
      if (t < 30) clouds[t]["c0:2"] = b;  // gone after tick 29
      messages[t] = R"({"type":"tick","t":)" + std::to_string(t) + R"(,"lmb":[{"label":"c0:1"}],"pad":")" +
                    std::string(300, 'x') + "\"}";
      raw.exec("INSERT INTO scans (mission_id, t, json) VALUES ('m-old', " + std::to_string(t) + ", '{}')");
      sqlite3_bind_int(tick, 1, t);
      sqlite3_bind_text(tick, 2, messages[t].c_str(), -1, SQLITE_TRANSIENT);
      REQUIRE(sqlite3_step(tick) == SQLITE_DONE);
      sqlite3_reset(tick);
      for (const auto& [label, pts] : clouds[t]) {
        const std::string blob = float_blob(pts);
        sqlite3_bind_int(part, 1, t);
        sqlite3_bind_text(part, 2, label.c_str(), -1, SQLITE_TRANSIENT);
        sqlite3_bind_int(part, 3, static_cast<int>(pts.size()));
        sqlite3_bind_blob(part, 4, blob.data(), static_cast<int>(blob.size()), SQLITE_TRANSIENT);
        REQUIRE(sqlite3_step(part) == SQLITE_DONE);
        sqlite3_reset(part);
      }
    }
    raw.exec("COMMIT");
    sqlite3_finalize(tick);
    sqlite3_finalize(part);
    REQUIRE(raw.integer("SELECT count(*) FROM particles") == 90);
  }
  {
    auto s = open_ok(f.path);
    CHECK(s->schema_version() == 3);
    const auto problems = s->check_mission("m-old");
    for (const auto& p : problems) INFO(p);
    CHECK(problems.empty());
    if (!problems.empty()) FAIL(problems.front());
    const auto ticks = s->ticks("m-old", 0, 100, 100);
    REQUIRE(ticks.size() == 60);
    for (const auto& k : ticks) CHECK(k.json == messages[k.t]);  // the text, unchanged
    const db::CloudTolerance tol;
    for (int t = 0; t < 60; ++t) {
      INFO("tick " << t);
      const auto drawn = s->particles("m-old", t);
      REQUIRE(drawn.size() == clouds[t].size());
      for (const auto& row : drawn) {
        const auto& want = clouds[t].at(row.label);
        const auto got = db::decode_cloud(row.blob, row.count);
        REQUIRE(got.size() == want.size());
        CHECK(row.t <= t);
        double sum2 = 0;
        for (std::size_t i = 0; i < got.size(); ++i) {
          const double d = std::hypot(got[i].x - want[i].x, got[i].y - want[i].y);
          CHECK(d <= tol.max_m);
          sum2 += d * d;
          CHECK(std::fabs(got[i].w - want[i].w) <= tol.weight_share * want[i].w + 1e-6);
        }
        CHECK(std::sqrt(sum2 / static_cast<double>(got.size())) <= tol.rms_m);
      }
      CHECK(s->cloud_labels("m-old", t).size() == clouds[t].size());
    }
    // Stored again at the jump, once for the cloud that does not move, not 90 times.
    CHECK(s->particles("m-old", 20)[0].t == 20);
    CHECK(s->particles("m-old", 29)[1].t == 0);
    CHECK(s->stored_particles("m-old", 20).size() == 1);
  }
  Raw raw(f.path);
  CHECK(raw.integer("SELECT count(*) FROM ticks WHERE typeof(json) != 'blob'") == 0);
  CHECK(raw.integer("SELECT sum(length(json)) FROM ticks") < 60 * 100);
  CHECK(raw.integer("SELECT count(*) FROM particles") < 12);
  CHECK(raw.integer("SELECT count(*) FROM particles WHERE length(blob) >= 20 + 6 * count") == 0);  // packed
}
