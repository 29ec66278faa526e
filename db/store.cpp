// The SQLite mission store (db/store.h).
//
// One connection per Store, used only under Impl::mutex (so it is opened SQLITE_OPEN_NOMUTEX).
// Statements are prepared once and cached; every value reaches SQL as a bound parameter.
// Connection settings: journal_mode=WAL; synchronous=NORMAL, under which a commit survives a
// crash of the process and the file stays consistent on power loss, which may lose the last
// commits (FULL would fsync once per tick); foreign_keys=ON; busy_timeout 5 s.
//
// Opening refuses a file before anything is written to it: it first reads application_id and
// user_version (reads only; this is what fails on a file that is not SQLite), refuses another
// application's database or a newer schema, runs PRAGMA quick_check, and only then switches
// to WAL and migrates (db/migrations.h).
#include "db/store.h"

#include <spdlog/spdlog.h>
#include <sqlite3.h>

#include <algorithm>
#include <functional>
#include <mutex>
#include <unordered_map>
#include <utility>

#include "db/migrations.h"

namespace unisat::db {
namespace {

constexpr int kBusyTimeoutMs = 5000;

/// Thrown inside this file with the text a method returns; never leaves it.
struct Failure {
  int code = SQLITE_ERROR;  ///< SQLite (extended) result code
  std::string what;
};

[[noreturn]] void fail(std::string what, int code = SQLITE_ERROR) {
  throw Failure{code, std::move(what)};
}

[[noreturn]] void fail_sqlite(sqlite3* db) {
  fail(sqlite3_errmsg(db), sqlite3_extended_errcode(db));
}

/// A cached statement in use: bound on construction, reset and unbound when it goes.
class Stmt {
 public:
  explicit Stmt(sqlite3_stmt* s) : s_(s) {}
  Stmt(Stmt&& o) noexcept : s_(std::exchange(o.s_, nullptr)) {}
  ~Stmt() {
    if (!s_) return;
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  template <class... A>
  void bind(const A&... args) {
    int i = 0;
    (bind_one(++i, args), ...);
  }
  void bind_blob(int i, const std::string& v) {
    check(sqlite3_bind_blob64(s_, i, v.data(), v.size(), SQLITE_STATIC));
  }

  /// The raw result code of the next step (SQLITE_ROW, SQLITE_DONE or an error).
  int step_rc() { return sqlite3_step(s_); }
  /// True on a row, false when done; throws on an error.
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail_sqlite(db());
  }
  void run() {
    while (step()) {
    }
  }

  bool is_null(int c) const { return sqlite3_column_type(s_, c) == SQLITE_NULL; }
  std::int64_t i64(int c) const { return sqlite3_column_int64(s_, c); }
  int i32(int c) const { return sqlite3_column_int(s_, c); }
  double dbl(int c) const { return sqlite3_column_double(s_, c); }
  std::string text(int c) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(s_, c));
    return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(s_, c)))
             : std::string();
  }
  std::string blob(int c) const {
    const auto* p = static_cast<const char*>(sqlite3_column_blob(s_, c));
    return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(s_, c)))
             : std::string();
  }

  sqlite3* db() const { return sqlite3_db_handle(s_); }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) fail_sqlite(db());
  }
  void bind_one(int i, const std::string& v) {
    check(sqlite3_bind_text64(s_, i, v.data(), v.size(), SQLITE_STATIC, SQLITE_UTF8));
  }
  void bind_one(int i, std::int64_t v) { check(sqlite3_bind_int64(s_, i, v)); }
  void bind_one(int i, int v) { check(sqlite3_bind_int(s_, i, v)); }
  void bind_one(int i, double v) { check(sqlite3_bind_double(s_, i, v)); }
  void bind_one(int i, const std::optional<double>& v) {
    check(v ? sqlite3_bind_double(s_, i, *v) : sqlite3_bind_null(s_, i));
  }
  void bind_one(int i, const std::optional<int>& v) {
    check(v ? sqlite3_bind_int(s_, i, *v) : sqlite3_bind_null(s_, i));
  }

  sqlite3_stmt* s_;
};

/// The connection and its statement cache.
class Db {
 public:
  Db() = default;
  ~Db() {
    for (auto& [sql, s] : cache_) sqlite3_finalize(s);
    if (handle) sqlite3_close(handle);
  }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  /// The cached statement of `sql` (a string literal: cached by its address), bound to args.
  template <class... A>
  Stmt stmt(const char* sql, const A&... args) {
    auto it = cache_.find(sql);
    if (it == cache_.end()) {
      sqlite3_stmt* s = nullptr;
      if (sqlite3_prepare_v3(handle, sql, -1, SQLITE_PREPARE_PERSISTENT, &s, nullptr) != SQLITE_OK)
        fail_sqlite(handle);
      it = cache_.emplace(sql, s).first;
    }
    Stmt st(it->second);
    st.bind(args...);
    return st;
  }
  template <class... A>
  void exec(const char* sql, const A&... args) {
    stmt(sql, args...).run();
  }
  std::int64_t scalar(const char* sql) {
    Stmt s = stmt(sql);
    if (!s.step()) fail(std::string("no result from ") + sql);
    return s.i64(0);
  }
  std::int64_t changes() const { return sqlite3_changes64(handle); }

  sqlite3* handle = nullptr;

 private:
  std::unordered_map<const char*, sqlite3_stmt*> cache_;
};

/// BEGIN (IMMEDIATE for writes) ... COMMIT; rolls back when left without commit().
class Txn {
 public:
  Txn(Db& db, bool write) : db_(db) { db_.exec(write ? "BEGIN IMMEDIATE" : "BEGIN"); }
  ~Txn() {
    if (!sqlite3_get_autocommit(db_.handle))
      sqlite3_exec(db_.handle, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  Txn(const Txn&) = delete;
  Txn& operator=(const Txn&) = delete;
  void commit() { db_.exec("COMMIT"); }

 private:
  Db& db_;
};

bool is(const Failure& f, int primary) { return (f.code & 0xff) == primary; }

#define UNISAT_MISSION_COLUMNS                                                 \
  "id, name, state, source, planner, seed, scenario, definition_json, speed, " \
  "created_ms, updated_ms, ticks, error"

MissionRow mission_from(const Stmt& s) {
  MissionRow m;
  m.id = s.text(0);
  m.name = s.text(1);
  m.state = s.text(2);
  m.source = s.text(3);
  m.planner = s.text(4);
  m.seed = static_cast<std::uint64_t>(s.i64(5));
  m.scenario = s.text(6);
  m.definition_json = s.text(7);
  m.speed = s.dbl(8);
  m.created_ms = s.i64(9);
  m.updated_ms = s.i64(10);
  m.ticks = s.i32(11);
  m.error = s.text(12);
  return m;
}

#define UNISAT_TICK_COLUMNS "t, at_ms, agent_x, agent_y, action, entropy, ospa2, estimates, json"

TickRow tick_from(const Stmt& s) {
  TickRow r;
  r.t = s.i32(0);
  r.at_ms = s.i64(1);
  r.agent_x = s.dbl(2);
  r.agent_y = s.dbl(3);
  r.action = s.i32(4);
  r.entropy = s.dbl(5);
  if (!s.is_null(6)) r.ospa2 = s.dbl(6);
  r.estimates = s.i32(7);
  r.json = s.text(8);
  return r;
}

void insert_event(Db& db, const std::string& mission_id, const EventRow& e) {
  Stmt s = db.stmt(
      "INSERT INTO events (mission_id, t, at_ms, kind, json) VALUES (?1, ?2, ?3, ?4, ?5)",
      mission_id, e.t >= 0 ? std::optional<int>(e.t) : std::nullopt, e.at_ms, e.kind, e.json);
  const int rc = s.step_rc();
  if (rc == SQLITE_CONSTRAINT_FOREIGNKEY) fail("no such mission", rc);
  if (rc != SQLITE_DONE) fail_sqlite(s.db());
}

/// Why `particles` cannot be stored, or "" (a blob must hold exactly `count` x, y, w triples).
std::string blob_problem(const std::vector<ParticleRow>& particles) {
  for (const auto& p : particles) {
    if (p.count < 0 || p.blob.size() != 12 * static_cast<std::size_t>(p.count))
      return "particles " + p.label + ": blob is " + std::to_string(p.blob.size()) +
             " bytes, not 12 * count (" + std::to_string(p.count) + ")";
  }
  return "";
}

// The row inserts shared by the single-row writes and import_mission. Each names its statement
// by one string literal, so every caller (and every loop iteration) reuses the one prepared
// statement of the cache.

void insert_mission_row(Db& db, const MissionRow& m) {
  Stmt s =
      db.stmt("INSERT INTO missions (" UNISAT_MISSION_COLUMNS
              ") VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)",
              m.id, m.name, m.state, m.source, m.planner, static_cast<std::int64_t>(m.seed),
              m.scenario, m.definition_json, m.speed, m.created_ms, m.updated_ms, m.ticks, m.error);
  const int rc = s.step_rc();
  if (rc == SQLITE_CONSTRAINT_PRIMARYKEY) fail("mission " + m.id + " already exists", rc);
  if (rc != SQLITE_DONE) fail_sqlite(s.db());
}

void insert_tick(Db& db, const std::string& mission_id, const TickRow& k) {
  Stmt s = db.stmt("INSERT INTO ticks (mission_id, " UNISAT_TICK_COLUMNS
                   ") VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
                   mission_id, k.t, k.at_ms, k.agent_x, k.agent_y, k.action, k.entropy, k.ospa2,
                   k.estimates, k.json);
  const int rc = s.step_rc();
  if (rc == SQLITE_CONSTRAINT_PRIMARYKEY)
    fail("tick " + std::to_string(k.t) + " already exists", rc);
  if (rc != SQLITE_DONE) fail_sqlite(s.db());
}

void insert_scan(Db& db, const std::string& mission_id, const ScanRow& scan) {
  Stmt s = db.stmt("INSERT INTO scans (mission_id, t, json) VALUES (?1, ?2, ?3)", mission_id,
                   scan.t, scan.json);
  const int rc = s.step_rc();
  if (rc == SQLITE_CONSTRAINT_PRIMARYKEY)
    fail("scan " + std::to_string(scan.t) + " already exists", rc);
  if (rc != SQLITE_DONE) fail_sqlite(s.db());
}

void insert_particles(Db& db, const std::string& mission_id, int t,
                      const std::vector<ParticleRow>& particles) {
  for (const auto& p : particles) {
    Stmt s = db.stmt(
        "INSERT INTO particles (mission_id, t, label, count, blob) VALUES (?1, ?2, ?3, ?4, ?5)",
        mission_id, t, p.label, p.count);
    s.bind_blob(5, p.blob);
    const int rc = s.step_rc();
    if (rc == SQLITE_CONSTRAINT_PRIMARYKEY)
      fail("particles " + p.label + " of tick " + std::to_string(t) + " given twice", rc);
    if (rc != SQLITE_DONE) fail_sqlite(s.db());
  }
}

/// Deletes one mission's rows, children first (the cascade would find none left to look up).
/// Returns whether the mission row existed.
bool delete_rows(Db& db, const std::string& id) {
  db.exec("DELETE FROM events WHERE mission_id = ?1", id);
  db.exec("DELETE FROM particles WHERE mission_id = ?1", id);
  db.exec("DELETE FROM scans WHERE mission_id = ?1", id);
  db.exec("DELETE FROM ticks WHERE mission_id = ?1", id);
  db.exec("DELETE FROM missions WHERE id = ?1", id);
  return db.changes() > 0;
}

/// The missions `p` deletes, oldest first by (updated_ms, id).
std::vector<std::string> prunable(Db& db, const RetentionPolicy& p) {
  std::vector<std::string> states = p.states;
  std::sort(states.begin(), states.end());
  states.erase(std::unique(states.begin(), states.end()), states.end());
  // One indexed query per state (missions_by_state) rather than an IN list, whose length
  // would have to be spliced into the SQL text.
  std::vector<std::pair<std::int64_t, std::string>> eligible;  // (updated_ms, id)
  for (const auto& state : states) {
    Stmt s = db.stmt("SELECT updated_ms, id FROM missions WHERE state = ?1", state);
    while (s.step()) eligible.emplace_back(s.i64(0), s.text(1));
  }
  std::sort(eligible.begin(), eligible.end(), std::greater<>());  // newest first
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < eligible.size(); ++i) {
    const bool old = p.older_than_ms && eligible[i].first < *p.older_than_ms;
    const bool surplus = p.keep && i >= static_cast<std::size_t>(*p.keep);
    if (old || surplus) ids.push_back(eligible[i].second);
  }
  std::reverse(ids.begin(), ids.end());
  return ids;
}

using Problems = std::vector<std::string>;

/// The mission's largest stored t, -1 without ticks.
int last_t(Db& db, const std::string& id) {
  Stmt s = db.stmt("SELECT t FROM ticks WHERE mission_id = ?1 ORDER BY t DESC LIMIT 1", id);
  return s.step() ? s.i32(0) : -1;
}

void check_tick_count(int ticks, int last, Problems& out) {
  if (ticks == last + 1) return;
  const std::string head = "missions.ticks is " + std::to_string(ticks) + ", but ";
  out.push_back(last < 0 ? head + "no tick is stored (so it should be 0)"
                         : head + "the last stored tick is " + std::to_string(last) +
                               " (so it should be " + std::to_string(last + 1) + ")");
}

/// One problem `before` t `after` for each t the statement yields in its first column.
void each_t(Stmt s, const char* before, const char* after, Problems& out) {
  while (s.step()) out.push_back(before + std::to_string(s.i32(0)) + after);
}

void check_orphan_particles(Db& db, const std::string& id, Problems& out) {
  Stmt s = db.stmt(
      "SELECT t, count(*) FROM particles p WHERE mission_id = ?1 AND NOT EXISTS"
      " (SELECT 1 FROM ticks k WHERE k.mission_id = ?1 AND k.t = p.t) GROUP BY t ORDER BY t",
      id);
  while (s.step()) {
    const std::int64_t rows = s.i64(1);
    out.push_back("particles of t " + std::to_string(s.i32(0)) + " belong to no stored tick (" +
                  std::to_string(rows) + (rows == 1 ? " row)" : " rows)"));
  }
}

void check_late_events(Db& db, const std::string& id, int last, Problems& out) {
  Stmt s =
      db.stmt("SELECT id, t FROM events WHERE mission_id = ?1 AND t > ?2 ORDER BY id", id, last);
  while (s.step()) {
    const std::string head =
        "event " + std::to_string(s.i64(0)) + " refers to t " + std::to_string(s.i32(1));
    out.push_back(last < 0 ? head + ", but no tick is stored"
                           : head + ", after the last stored tick " + std::to_string(last));
  }
}

/// check_mission() on one read snapshot; throws Failure when a read fails.
Problems mission_problems(Db& db, const std::string& id) {
  Txn snapshot(db, false);  // every check sees the same commit
  std::optional<int> ticks;
  {
    Stmt s = db.stmt("SELECT ticks FROM missions WHERE id = ?1", id);
    if (s.step()) ticks = s.i32(0);
  }
  if (!ticks) return {"no such mission"};
  const int last = last_t(db, id);
  Problems out;
  check_tick_count(*ticks, last, out);
  each_t(db.stmt("SELECT t FROM ticks k WHERE mission_id = ?1 AND NOT EXISTS"
                 " (SELECT 1 FROM scans s WHERE s.mission_id = ?1 AND s.t = k.t) ORDER BY t",
                 id),
         "tick ", " has no scan", out);
  each_t(db.stmt("SELECT t FROM scans s WHERE mission_id = ?1 AND NOT EXISTS"
                 " (SELECT 1 FROM ticks k WHERE k.mission_id = ?1 AND k.t = s.t) ORDER BY t",
                 id),
         "scan ", " has no tick", out);
  check_orphan_particles(db, id, out);
  check_late_events(db, id, last, out);
  each_t(db.stmt("SELECT t FROM ticks WHERE mission_id = ?1 AND length(json) = 0 ORDER BY t", id),
         "tick ", " has an empty JSON text", out);
  snapshot.commit();
  return out;
}

std::string opened_error(const std::string& path, const Failure& f) {
  if (is(f, SQLITE_NOTADB)) return path + ": not a SQLite database";
  const std::string malformed = path + ": database disk image is malformed";
  if (is(f, SQLITE_CORRUPT))
    return f.what == sqlite3_errstr(SQLITE_CORRUPT) ? malformed : malformed + " (" + f.what + ")";
  return path + ": " + f.what;
}

constexpr const char* kMovedError =
    "the database file was moved or deleted while open: writes are refused until it is back in place";

}  // namespace

struct Store::Impl {
  std::string path;
  int version = 0;
  bool read_only = false;
  mutable std::mutex mutex;
  mutable Db db;

  /// True when the file was renamed or deleted since it was opened (SQLite's
  /// SQLITE_FCNTL_HAS_MOVED: the inode at `path` is not the open one; never in memory).
  bool moved() const {
    int has_moved = 0;
    return sqlite3_file_control(db.handle, "main", SQLITE_FCNTL_HAS_MOVED, &has_moved) == SQLITE_OK &&
           has_moved != 0;
  }

  /// Runs f in one write transaction: "" when committed, else the error (nothing written).
  /// Nothing is written to a file that was moved or deleted while open: in WAL mode SQLite
  /// would go on writing to it, and what a deleted file gets is lost when it is closed.
  template <class F>
  std::string write(F&& f) {
    std::lock_guard lock(mutex);
    if (moved()) return path + ": " + kMovedError;
    try {
      Txn txn(db, true);
      f();
      txn.commit();
      return "";
    } catch (const Failure& e) {
      return e.what;
    }
  }

  /// Runs f; on an error logs it and returns R{}.
  template <class R, class F>
  R read(const char* what, F&& f) const {
    std::lock_guard lock(mutex);
    try {
      return f();
    } catch (const Failure& e) {
      spdlog::error("{}: {}: {}", path, what, e.what);
      return R{};
    }
  }
};

Store::Store() : impl_(std::make_unique<Impl>()) {}
Store::~Store() = default;

std::variant<std::unique_ptr<Store>, std::string> Store::open(const std::string& path) {
  std::unique_ptr<Store> store(new Store());
  Impl& impl = *store->impl_;
  Db& db = impl.db;
  impl.path = path;
  const int rc =
      sqlite3_open_v2(path.c_str(), &db.handle,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK)
    return path + ": " + (db.handle ? sqlite3_errmsg(db.handle) : sqlite3_errstr(rc));
  sqlite3_extended_result_codes(db.handle, 1);
  sqlite3_busy_timeout(db.handle, kBusyTimeoutMs);
  const int current = current_schema_version();
  try {
    // Connection settings only: nothing is written to the file yet.
    db.exec("PRAGMA foreign_keys = ON");
    db.exec("PRAGMA synchronous = NORMAL");
    const std::int64_t app = db.scalar("PRAGMA application_id");
    const std::int64_t version = db.scalar("PRAGMA user_version");
    const std::int64_t objects = db.scalar("SELECT count(*) FROM sqlite_master");
    if (app != kApplicationId && (app != 0 || (version <= current && objects > 0)))
      return path + ": not a UniSaT mission database (application_id " + std::to_string(app) +
             ", " + std::to_string(objects) + " schema objects)";
    if (version > current)
      return path + ": schema version " + std::to_string(version) +
             " is newer than this binary's " + std::to_string(current);
    {
      Stmt check = db.stmt("PRAGMA quick_check");
      std::string first;
      int problems = 0;
      while (check.step()) {
        if (problems++ == 0) first = check.text(0);
      }
      if (problems != 1 || first != "ok") {
        // On one line, without the "*** in database main ***" banner line.
        const std::string banner = "*** in database main ***\n";
        if (first.rfind(banner, 0) == 0) first.erase(0, banner.size());
        for (std::size_t i = first.find('\n'); i != std::string::npos; i = first.find('\n', i))
          first.replace(i, 1, "; ");
        std::string what = path + ": database disk image is malformed (quick_check: " + first;
        if (problems > 1) what += ", and " + std::to_string(problems - 1) + " more";
        return what + ")";
      }
    }
    {
      Stmt wal = db.stmt("PRAGMA journal_mode = WAL");
      const std::string mode = wal.step() ? wal.text(0) : "";
      if (mode != "wal" && mode != "memory")
        return path + ": cannot use WAL mode (journal_mode is " + mode + ")";
    }
    if (version < current) {
      const std::string error = apply_migrations(db.handle, migration_scripts());
      if (!error.empty()) return path + ": " + error;
      spdlog::info("{}: migrated the schema from version {} to {}", path, version, current);
    }
    impl.version = static_cast<int>(db.scalar("PRAGMA user_version"));
  } catch (const Failure& f) {
    return opened_error(path, f);
  }
  impl.read_only = sqlite3_db_readonly(db.handle, "main") == 1;
  if (impl.read_only) spdlog::warn("{}: opened read-only, every write will fail", path);
  return store;
}

int Store::schema_version() const { return impl_->version; }
const std::string& Store::path() const { return impl_->path; }
bool Store::read_only() const { return impl_->read_only; }

bool Store::moved() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->moved();
}

std::string Store::insert_mission(const MissionRow& m) {
  return impl_->write([&] { insert_mission_row(impl_->db, m); });
}

std::string Store::update_mission_state(const std::string& id, const std::string& state,
                                        std::int64_t updated_ms, const std::string& error) {
  return impl_->write([&] {
    impl_->db.exec("UPDATE missions SET state = ?2, updated_ms = ?3, error = ?4 WHERE id = ?1", id,
                   state, updated_ms, error);
    if (impl_->db.changes() == 0) fail("no such mission");
  });
}

std::string Store::update_mission_speed(const std::string& id, double speed,
                                        std::int64_t updated_ms) {
  return impl_->write([&] {
    impl_->db.exec("UPDATE missions SET speed = ?2, updated_ms = ?3 WHERE id = ?1", id, speed,
                   updated_ms);
    if (impl_->db.changes() == 0) fail("no such mission");
  });
}

std::string Store::delete_mission(const std::string& id) {
  bool found = false;
  const std::string error = impl_->write([&] { found = delete_rows(impl_->db, id); });
  if (!error.empty()) {
    spdlog::error("{}: deleting mission {}: {}", impl_->path, id, error);
    return error;
  }
  return found ? "" : kNoSuchMission;
}

std::string Store::import_mission(const MissionImport& m) {
  for (const auto& k : m.ticks) {
    if (std::string problem = blob_problem(k.particles); !problem.empty())
      return "tick " + std::to_string(k.tick.t) + ": " + problem;
  }
  const std::string& id = m.row.id;
  return impl_->write([&] {
    Db& db = impl_->db;
    insert_mission_row(db, m.row);  // first: the children reference it
    for (const auto& scan : m.scans) insert_scan(db, id, scan);
    for (const auto& k : m.ticks) {
      insert_tick(db, id, k.tick);
      insert_particles(db, id, k.tick.t, k.particles);
    }
    for (const auto& e : m.events) insert_event(db, id, e);
  });
}

std::vector<std::string> Store::prune(const RetentionPolicy& p, std::string& error) {
  error.clear();
  if (p.keep && *p.keep < 0) {
    error = "keep is negative (" + std::to_string(*p.keep) + ")";
    return {};
  }
  if (!p.older_than_ms && !p.keep) return {};
  std::vector<std::string> ids;
  // Chosen inside the write transaction: no mission changes between choosing and deleting.
  error = impl_->write([&] {
    ids = prunable(impl_->db, p);
    for (const auto& id : ids) delete_rows(impl_->db, id);
  });
  if (!error.empty()) return {};
  return ids;
}

std::optional<MissionRow> Store::mission(const std::string& id) const {
  return impl_->read<std::optional<MissionRow>>(
      "reading a mission", [&]() -> std::optional<MissionRow> {
        Stmt s =
            impl_->db.stmt("SELECT " UNISAT_MISSION_COLUMNS " FROM missions WHERE id = ?1", id);
        if (!s.step()) return std::nullopt;
        return mission_from(s);
      });
}

std::vector<MissionRow> Store::missions(const MissionFilter& filter) const {
  using Rows = std::vector<MissionRow>;
  if (filter.limit <= 0) return {};
  return impl_->read<Rows>("listing missions", [&] {
    Db& db = impl_->db;
    const std::int64_t limit = filter.limit;
    // One fixed statement per filter shape, so each can use its index.
    auto run = [](Stmt s) {
      Rows rows;
      while (s.step()) rows.push_back(mission_from(s));
      return rows;
    };
    if (filter.state && filter.after)
      return run(db.stmt("SELECT " UNISAT_MISSION_COLUMNS
                         " FROM missions WHERE state = ?1 AND (created_ms, id) > (?2, ?3)"
                         " ORDER BY created_ms, id LIMIT ?4",
                         *filter.state, filter.after->first, filter.after->second, limit));
    if (filter.state)
      return run(db.stmt("SELECT " UNISAT_MISSION_COLUMNS
                         " FROM missions WHERE state = ?1 ORDER BY created_ms, id LIMIT ?2",
                         *filter.state, limit));
    if (filter.after)
      return run(db.stmt(
          "SELECT " UNISAT_MISSION_COLUMNS
          " FROM missions WHERE (created_ms, id) > (?1, ?2) ORDER BY created_ms, id LIMIT ?3",
          filter.after->first, filter.after->second, limit));
    return run(db.stmt(
        "SELECT " UNISAT_MISSION_COLUMNS " FROM missions ORDER BY created_ms, id LIMIT ?1", limit));
  });
}

std::vector<std::string> Store::transition_all(const std::string& from_state,
                                               const std::string& to_state, std::int64_t at_ms) {
  std::vector<std::string> ids;
  const std::string error = impl_->write([&] {
    Db& db = impl_->db;
    {
      Stmt s =
          db.stmt("SELECT id FROM missions WHERE state = ?1 ORDER BY created_ms, id", from_state);
      while (s.step()) ids.push_back(s.text(0));
    }
    db.exec("UPDATE missions SET state = ?2, updated_ms = ?3 WHERE state = ?1", from_state,
            to_state, at_ms);
  });
  if (!error.empty()) {
    spdlog::error("{}: marking {} missions {}: {}", impl_->path, from_state, to_state, error);
    return {};
  }
  return ids;
}

std::string Store::write_tick(const TickWrite& w) {
  if (std::string problem = blob_problem(w.particles); !problem.empty()) return problem;
  const TickRow& k = w.tick;
  return impl_->write([&] {
    Db& db = impl_->db;
    db.exec("UPDATE missions SET ticks = ?2, updated_ms = ?3 WHERE id = ?1", w.mission_id, k.t + 1,
            k.at_ms);
    if (db.changes() == 0) fail("no such mission");
    insert_tick(db, w.mission_id, k);
    if (w.scan) insert_scan(db, w.mission_id, *w.scan);
    insert_particles(db, w.mission_id, k.t, w.particles);
    for (const auto& e : w.events) insert_event(db, w.mission_id, e);
  });
}

std::string Store::add_event(const std::string& mission_id, const EventRow& e) {
  return impl_->write([&] { insert_event(impl_->db, mission_id, e); });
}

std::vector<TickRow> Store::ticks(const std::string& mission_id, int from, int to,
                                  int limit) const {
  using Rows = std::vector<TickRow>;
  if (limit <= 0 || from > to) return {};
  return impl_->read<Rows>("reading ticks", [&] {
    Stmt s = impl_->db.stmt(
        "SELECT " UNISAT_TICK_COLUMNS
        " FROM ticks WHERE mission_id = ?1 AND t BETWEEN ?2 AND ?3 ORDER BY t LIMIT ?4",
        mission_id, from, to, limit);
    Rows rows;
    while (s.step()) rows.push_back(tick_from(s));
    return rows;
  });
}

void Store::for_each_tick(const std::string& mission_id, int from, int to,
                          const std::function<bool(const TickRow&)>& fn) const {
  constexpr int kPage = 128;
  while (from <= to) {
    const auto rows = ticks(mission_id, from, to, kPage);
    for (const auto& r : rows)
      if (!fn(r)) return;
    if (static_cast<int>(rows.size()) < kPage || rows.back().t == to) break;
    from = rows.back().t + 1;
  }
}

std::optional<TickRow> Store::tick(const std::string& mission_id, int t) const {
  return impl_->read<std::optional<TickRow>>("reading a tick", [&]() -> std::optional<TickRow> {
    Stmt s =
        impl_->db.stmt("SELECT " UNISAT_TICK_COLUMNS " FROM ticks WHERE mission_id = ?1 AND t = ?2",
                       mission_id, t);
    if (!s.step()) return std::nullopt;
    return tick_from(s);
  });
}

std::optional<TickRow> Store::next_tick(const std::string& mission_id, int t, bool forward) const {
  return impl_->read<std::optional<TickRow>>("seeking a tick", [&]() -> std::optional<TickRow> {
    // One fixed statement per direction, each one seek into the primary key (mission_id, t).
    Db& db = impl_->db;
    Stmt s = forward ? db.stmt("SELECT " UNISAT_TICK_COLUMNS
                               " FROM ticks WHERE mission_id = ?1 AND t >= ?2 ORDER BY t LIMIT 1",
                               mission_id, t)
                     : db.stmt("SELECT " UNISAT_TICK_COLUMNS
                               " FROM ticks WHERE mission_id = ?1 AND t <= ?2"
                               " ORDER BY t DESC LIMIT 1",
                               mission_id, t);
    if (!s.step()) return std::nullopt;
    return tick_from(s);
  });
}

std::optional<std::pair<int, int>> Store::tick_range(const std::string& mission_id) const {
  using Range = std::optional<std::pair<int, int>>;
  return impl_->read<Range>("reading the tick range", [&]() -> Range {
    // One statement, so both ends come from the same commit; each end is one index seek.
    Stmt s = impl_->db.stmt(
        "SELECT (SELECT t FROM ticks WHERE mission_id = ?1 ORDER BY t LIMIT 1),"
        " (SELECT t FROM ticks WHERE mission_id = ?1 ORDER BY t DESC LIMIT 1)",
        mission_id);
    if (!s.step() || s.is_null(0)) return std::nullopt;
    return std::make_pair(s.i32(0), s.i32(1));
  });
}

std::vector<ScanRow> Store::scans(const std::string& mission_id) const {
  using Rows = std::vector<ScanRow>;
  return impl_->read<Rows>("reading scans", [&] {
    Stmt s =
        impl_->db.stmt("SELECT t, json FROM scans WHERE mission_id = ?1 ORDER BY t", mission_id);
    Rows rows;
    while (s.step()) rows.push_back(ScanRow{s.i32(0), s.text(1)});
    return rows;
  });
}

std::vector<ParticleRow> Store::particles(const std::string& mission_id, int t) const {
  using Rows = std::vector<ParticleRow>;
  return impl_->read<Rows>("reading particles", [&] {
    Stmt s = impl_->db.stmt(
        "SELECT label, count, blob FROM particles WHERE mission_id = ?1 AND t = ?2 ORDER BY label",
        mission_id, t);
    Rows rows;
    while (s.step()) rows.push_back(ParticleRow{s.text(0), s.i32(1), s.blob(2)});
    return rows;
  });
}

std::vector<EventRow> Store::events(const std::string& mission_id) const {
  using Rows = std::vector<EventRow>;
  return impl_->read<Rows>("reading events", [&] {
    Stmt s = impl_->db.stmt(
        "SELECT id, t, at_ms, kind, json FROM events WHERE mission_id = ?1 ORDER BY id",
        mission_id);
    Rows rows;
    while (s.step())
      rows.push_back(
          EventRow{s.i64(0), s.is_null(1) ? -1 : s.i32(1), s.i64(2), s.text(3), s.text(4)});
    return rows;
  });
}

std::vector<std::pair<std::string, std::string>> Store::mission_states() const {
  using Rows = std::vector<std::pair<std::string, std::string>>;
  return impl_->read<Rows>("reading mission states", [&] {
    Stmt s = impl_->db.stmt("SELECT id, state FROM missions");
    Rows rows;
    while (s.step()) rows.emplace_back(s.text(0), s.text(1));
    return rows;
  });
}

std::vector<std::pair<std::string, std::int64_t>> Store::row_counts() const {
  using Rows = std::vector<std::pair<std::string, std::int64_t>>;
  return impl_->read<Rows>("counting rows", [&] {
    Db& db = impl_->db;
    Txn snapshot(db, false);  // one snapshot for the five counts
    Rows rows = {{"missions", db.scalar("SELECT count(*) FROM missions")},
                 {"ticks", db.scalar("SELECT count(*) FROM ticks")},
                 {"scans", db.scalar("SELECT count(*) FROM scans")},
                 {"particles", db.scalar("SELECT count(*) FROM particles")},
                 {"events", db.scalar("SELECT count(*) FROM events")}};
    snapshot.commit();
    return rows;
  });
}

std::int64_t Store::size_bytes() const {
  return impl_->read<std::int64_t>("measuring the database", [&] {
    Db& db = impl_->db;
    return db.scalar("PRAGMA main.page_count") * db.scalar("PRAGMA main.page_size");
  });
}

std::vector<std::string> Store::check_mission(const std::string& mission_id) const {
  return impl_->read<Problems>("checking a mission", [&] {
    try {
      return mission_problems(impl_->db, mission_id);
    } catch (const Failure& e) {
      // Not read()'s empty answer, which would claim a consistent mission.
      spdlog::error("{}: checking mission {}: {}", impl_->path, mission_id, e.what);
      return Problems{e.what};
    }
  });
}

#undef UNISAT_TICK_COLUMNS
#undef UNISAT_MISSION_COLUMNS

}  // namespace unisat::db
