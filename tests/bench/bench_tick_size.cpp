// What a stored tick holds: for each mission, the bytes of its stored rows per tick (the tick
// message as stored, the particle blobs, the scan) and the tick message's fields by the size of
// their JSON text (the plan's parts apart), averaged over the mission's ticks, as a Markdown
// table (docs/operations.md, "What a tick stores") and JSON.
//
//   bench_tick_size [--ticks N] [--base-only] [--binary UNISAT] [OUT.json]
//       runs three missions on a real `unisat serve` (this build's, or UNISAT: another build's,
//       to measure the store of another version): Base seed 1, a team of two on Base, and a live
//       mission fed Base's scans, N ticks each (default 200), and measures them, with the two
//       simulated missions' mean tick time and database-write time per tick (the server's
//       /metrics before and after each); --base-only flies Base alone, so that the file's size
//       is one mission's (docs/operations.md's 500-tick and eight-hour files)
//   bench_tick_size --db FILE [MISSION_ID ...] [OUT.json]
//       measures stored missions (all of them without ids) of a database of any schema version;
//       the file is opened read-only and not migrated
#include <spdlog/spdlog.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include <sqlite3.h>

#include "db/packed_text.h"
#include "tests/support/cli_runner.h"
#include "tests/support/http_client.h"
#include "tests/support/server_process.h"

using nlohmann::json;
using namespace unisat::test;

namespace {

const std::string kApi = "/api/v1/missions/";

std::filesystem::path fresh(const std::string& name) {
  const auto p = scratch_dir() / name;
  for (const char* s : {"", "-wal", "-shm", ".log"}) std::filesystem::remove(p.string() + s);
  return p;
}

json base(int ticks) {
  std::ifstream f(std::string(UNISAT_SOURCE_DIR) + "/data/missions/base.json");
  json def = json::parse(f);
  def["duration"] = ticks;
  def["speed"] = 0;
  def["seed"] = 1;
  def["source"] = "simulated";
  return def;
}

std::string create(HttpClient& c, const json& def) {
  const auto r = c.post("/api/v1/missions", def.dump());
  if (r.status != 201) throw std::runtime_error("create: " + r.body);
  return r.json().at("id");
}

/// The server's cumulative tick and database-write time from /metrics (seconds and counts).
struct Timing {
  double tick_s = 0, tick_n = 0, db_s = 0, db_n = 0;
};

Timing timing(HttpClient& c) {
  const auto r = c.get("/metrics");
  if (r.status != 200) throw std::runtime_error("metrics: " + std::to_string(r.status));
  Timing t;
  std::istringstream in(r.body);
  std::string name;
  double value = 0;
  while (in >> name) {
    if (name[0] == '#' || !(in >> value)) {
      in.clear();
      in.ignore(1 << 20, '\n');
      continue;
    }
    if (name == "unisat_tick_seconds_sum") t.tick_s = value;
    if (name == "unisat_tick_seconds_count") t.tick_n = value;
    if (name == "unisat_db_write_seconds_sum") t.db_s = value;
    if (name == "unisat_db_write_seconds_count") t.db_n = value;
  }
  return t;
}

/// Mean tick and database-write time (ms) between two /metrics readings.
json timing_between(const Timing& a, const Timing& b) {
  const auto ms = [](double s, double n) { return n > 0 ? 1e3 * s / n : 0.0; };
  return {{"tick_ms_mean", ms(b.tick_s - a.tick_s, b.tick_n - a.tick_n)},
          {"db_write_ms_mean", ms(b.db_s - a.db_s, b.db_n - a.db_n)},
          {"ticks_timed", b.tick_n - a.tick_n}};
}

void run_to_end(HttpClient& c, const std::string& id) {
  if (c.post(kApi + id + "/start", "").status != 200) throw std::runtime_error("start " + id);
  while (c.get(kApi + id).json().at("state") == "running") std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

/// Base, a team of two on Base, and a live Base mission fed the first one's scans; returns
/// their ids and names, and the two simulated missions' mean tick times (by id) in `times`.
std::vector<std::pair<std::string, std::string>> fly(const std::filesystem::path& db, int ticks,
                                                      const std::string& binary, bool base_only,
                                                      std::map<std::string, json>& times) {
  ChildOptions child;
  child.binary = binary;
  ServerProcess server(db, {}, child);
  HttpClient c(server.port());
  std::vector<std::pair<std::string, std::string>> out;
  const std::string b = create(c, base(ticks));
  const Timing t0 = timing(c);
  run_to_end(c, b);
  const Timing t1 = timing(c);
  times[b] = timing_between(t0, t1);
  out.emplace_back(b, "Base (seed 1)");
  if (base_only) {
    server.stop();
    return out;
  }
  json team = base(ticks);
  team.erase("agent");
  team["agents"] = json::array({{{"name", "a"}, {"start", {600, 600}}}, {{"name", "b"}, {"start", {300, 300}}}});
  const std::string t = create(c, team);
  run_to_end(c, t);
  times[t] = timing_between(t1, timing(c));
  out.emplace_back(t, "team of two (Base)");
  json live = base(ticks);
  live["source"] = "live";
  const std::string l = create(c, live);
  if (c.post(kApi + l + "/start", "").status != 200) throw std::runtime_error("start live");
  const auto exported = c.get(kApi + b + "/export");
  if (exported.status != 200) throw std::runtime_error("export: " + exported.body.substr(0, 300));
  int posted = 0;
  const json bundle = json::parse(exported.body);  // kept: the loop reads into it
  for (const auto& s : bundle.at("scans")) {
    const auto r = c.post(kApi + l + "/scans", s.dump());
    if (r.status != 200) throw std::runtime_error("live scan: " + r.body.substr(0, 300));
    ++posted;
  }
  spdlog::info("live mission {}: {} scans posted, {} ticks", l, posted, c.get(kApi + l).json().at("ticks").dump());
  c.post(kApi + l + "/stop", "");
  out.emplace_back(l, "live (Base's scans)");
  server.stop();
  return out;
}

/// Bytes of `"key":value` in a compact dump, per top-level key (and the plan's keys as
/// "plan.KEY", a team's aircraft as one "agents").
void add_fields(const json& tick, std::map<std::string, double>& bytes) {
  for (const auto& [k, v] : tick.items()) {
    bytes[k] += static_cast<double>(k.size() + 3 + v.dump().size());
    if (k == "plan" && v.is_object())
      for (const auto& [pk, pv] : v.items()) bytes["plan." + pk] += static_cast<double>(pk.size() + 3 + pv.dump().size());
  }
}

/// A read-only connection to a mission database, at whatever schema version it is.
class RawDb {
 public:
  explicit RawDb(const std::string& path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
      throw std::runtime_error(path + ": " + sqlite3_errmsg(db_));
  }
  ~RawDb() { sqlite3_close(db_); }
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;

  /// Calls row(stmt) for each result row of `sql` with the text parameters `args`.
  template <class Row>
  void each(const char* sql, const std::vector<std::string>& args, Row row) const {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db_, sql, -1, &s, nullptr) != SQLITE_OK) throw std::runtime_error(sqlite3_errmsg(db_));
    for (std::size_t i = 0; i < args.size(); ++i)
      sqlite3_bind_text(s, static_cast<int>(i + 1), args[i].c_str(), -1, SQLITE_TRANSIENT);
    int rc;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) row(s);
    sqlite3_finalize(s);
    if (rc != SQLITE_DONE) throw std::runtime_error(sqlite3_errmsg(db_));
  }
  double number(const char* sql, const std::vector<std::string>& args = {}) const {
    double v = 0;
    each(sql, args, [&](sqlite3_stmt* s) { v = sqlite3_column_double(s, 0); });
    return v;
  }

 private:
  sqlite3* db_ = nullptr;
};

std::string bytes_of(sqlite3_stmt* s, int c) {
  const auto* p = static_cast<const char*>(sqlite3_column_blob(s, c));
  return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(s, c))) : std::string();
}

json measure(const RawDb& db, const std::string& id, const std::string& name) {
  const std::vector<std::string> arg{id};
  const double n_ticks = db.number("SELECT count(*) FROM ticks WHERE mission_id = ?1", arg);
  const double k = n_ticks > 0 ? n_ticks : 1.0;
  auto per_tick = [&](const char* sql) { return db.number(sql, arg) / k; };
  std::map<std::string, double> fields;
  double text = 0, candidates = 0, path_points = 0, waypoints = 0;
  // Schema version 3 packs a message against the one before it (ticks.ref_t): read in t order.
  const bool chained = db.number("SELECT count(*) FROM pragma_table_info('ticks') WHERE name = 'ref_t'") > 0;
  std::string previous;
  int previous_t = -1;
  db.each(chained ? "SELECT json, t, ref_t FROM ticks WHERE mission_id = ?1 ORDER BY t"
                  : "SELECT json, t, NULL FROM ticks WHERE mission_id = ?1 ORDER BY t",
          arg, [&](sqlite3_stmt* s) {
    std::string message = bytes_of(s, 0);
    if (sqlite3_column_type(s, 0) == SQLITE_BLOB) {
      const bool ref = sqlite3_column_type(s, 2) != SQLITE_NULL;
      if (ref && sqlite3_column_int(s, 2) != previous_t)
        throw std::runtime_error("mission " + id + ": a tick is packed against one that is not the tick before");
      auto unpacked = unisat::db::unpack_text(message, ref ? previous : std::string());
      if (!unpacked) throw std::runtime_error("mission " + id + ": a tick message cannot be unpacked");
      message = std::move(*unpacked);
    }
    previous = message;
    previous_t = sqlite3_column_int(s, 1);
    const json tj = json::parse(message);
    text += static_cast<double>(message.size());
    add_fields(tj, fields);
    if (tj.at("plan").is_object()) {
      const json& plan = tj.at("plan");
      candidates += static_cast<double>(plan.at("candidates").size());
      for (const auto& cand : plan.at("candidates")) path_points += static_cast<double>(cand.at("path").size());
      waypoints += static_cast<double>(plan.at("waypoints").size());
    }
  });
  json f = json::object();
  for (const auto& [key, b] : fields) f[key] = b / k;
  const double ticks_b = per_tick("SELECT coalesce(sum(length(CAST(json AS BLOB))), 0) FROM ticks WHERE mission_id = ?1");
  const double particles_b = per_tick("SELECT coalesce(sum(length(blob)), 0) FROM particles WHERE mission_id = ?1");
  const double scans_b = per_tick("SELECT coalesce(sum(length(CAST(json AS BLOB))), 0) FROM scans WHERE mission_id = ?1");
  const double events_b = per_tick("SELECT coalesce(sum(length(CAST(json AS BLOB))), 0) FROM events WHERE mission_id = ?1");
  return {{"mission", id},
          {"name", name},
          {"ticks", static_cast<long>(n_ticks)},
          {"stored_per_tick",
           {{"tick_message", ticks_b},
            {"particles", particles_b},
            {"scan", scans_b},
            {"events", events_b},
            {"total", ticks_b + particles_b + scans_b + events_b}}},
          {"tick_message_text_per_tick", text / k},
          {"particle_rows_per_tick", per_tick("SELECT count(*) FROM particles WHERE mission_id = ?1")},
          {"particle_points_per_tick", per_tick("SELECT coalesce(sum(count), 0) FROM particles WHERE mission_id = ?1")},
          {"candidates_per_plan", candidates / k},
          {"candidate_path_points_per_plan", path_points / k},
          {"waypoints_per_plan", waypoints / k},
          {"fields", f}};
}

void print_table(const json& missions, std::int64_t db_bytes) {
  std::printf("| per tick, mean (bytes) |");
  for (const auto& m : missions) std::printf(" %s |", m.at("name").get<std::string>().c_str());
  std::printf("\n|---|");
  for (std::size_t i = 0; i < missions.size(); ++i) std::printf("---:|");
  std::printf("\n");
  auto row = [&](const std::string& label, auto get) {
    std::printf("| %s |", label.c_str());
    for (const auto& m : missions) std::printf(" %.0f |", get(m));
    std::printf("\n");
  };
  for (const char* s : {"total", "tick_message", "particles", "scan", "events"})
    row(std::string("stored: ") + s, [&](const json& m) { return m.at("stored_per_tick").at(s).get<double>(); });
  row("tick message as text", [](const json& m) { return m.at("tick_message_text_per_tick").get<double>(); });
  std::map<std::string, double> order;  // the fields by their size in the first mission
  for (const auto& m : missions)
    for (const auto& [k, v] : m.at("fields").items()) order[k] = std::max(order[k], v.get<double>());
  std::vector<std::pair<double, std::string>> keys;
  for (const auto& [k, v] : order) keys.emplace_back(-v, k);
  std::sort(keys.begin(), keys.end());
  for (const auto& [_, k] : keys)
    row("  \"" + k + "\"", [&](const json& m) { return m.at("fields").value(k, 0.0); });
  auto frow = [&](const char* label, const char* key) {
    std::printf("| %s |", label);
    for (const auto& m : missions) std::printf(" %.1f |", m.at(key).get<double>());
    std::printf("\n");
  };
  frow("particle rows (labels) stored", "particle_rows_per_tick");
  frow("particle points stored", "particle_points_per_tick");
  frow("candidates per plan", "candidates_per_plan");
  frow("candidate path points per plan", "candidate_path_points_per_plan");
  frow("waypoints per plan", "waypoints_per_plan");
  std::printf("\nticks:");
  for (const auto& m : missions) std::printf(" %ld", m.at("ticks").get<long>());
  std::printf("; database file %.2f MB\n", static_cast<double>(db_bytes) / 1e6);
}

}  // namespace

int main(int argc, char** argv) {
  std::string db_path, out_path, binary;
  std::vector<std::string> ids;
  int ticks = 200;
  bool base_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--db" && i + 1 < argc) {
      db_path = argv[++i];
      while (i + 1 < argc && std::string(argv[i + 1]).rfind("m-", 0) == 0) ids.emplace_back(argv[++i]);
    } else if (a == "--ticks" && i + 1 < argc) {
      ticks = std::stoi(argv[++i]);
    } else if (a == "--base-only") {
      base_only = true;
    } else if (a == "--binary" && i + 1 < argc) {
      binary = argv[++i];
    } else {
      out_path = a;
    }
  }
  try {
    std::vector<std::pair<std::string, std::string>> missions;
    std::map<std::string, json> times;
    if (db_path.empty()) {
      const auto db = fresh("bench_tick_size.db");
      missions = fly(db, ticks, binary, base_only, times);
      db_path = db.string();
    }
    const RawDb db(db_path);
    if (missions.empty()) {
      for (const auto& id : ids) missions.emplace_back(id, id);
      if (ids.empty())
        db.each("SELECT id, name FROM missions ORDER BY created_ms, id", {}, [&](sqlite3_stmt* s) {
          missions.emplace_back(bytes_of(s, 0), bytes_of(s, 1));
        });
    }
    const auto db_bytes = static_cast<std::int64_t>(db.number("PRAGMA page_count") * db.number("PRAGMA page_size"));
    json report{{"database", db_path},
                {"schema_version", static_cast<int>(db.number("PRAGMA user_version"))},
                {"db_bytes", db_bytes},
                {"missions", json::array()}};
    for (const auto& [id, name] : missions) {
      json m = measure(db, id, name);
      if (times.count(id)) m["timing"] = times.at(id);
      report["missions"].push_back(m);
    }
    std::printf("%s (schema version %d)\n\n", db_path.c_str(), report["schema_version"].get<int>());
    print_table(report["missions"], db_bytes);
    for (const auto& m : report["missions"])
      if (m.contains("timing"))
        std::printf("%s: tick %.3f ms mean, of which database write %.3f ms (the server's /metrics, %.0f ticks)\n",
                    m.at("name").get<std::string>().c_str(), m["timing"]["tick_ms_mean"].get<double>(),
                    m["timing"]["db_write_ms_mean"].get<double>(), m["timing"]["ticks_timed"].get<double>());
    if (!out_path.empty()) std::ofstream(out_path) << report.dump(2) << "\n";
  } catch (const std::exception& e) {
    spdlog::error("bench_tick_size: {}", e.what());
    return 1;
  }
  return 0;
}
