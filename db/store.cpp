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
// application's database or a newer schema, and only then switches to WAL and migrates
// (db/migrations.h). Everything it reads is the header and the schema: the first pages, never
// the history. The integrity check that reads the whole file is db/integrity.h's, run by
// `unisat db check` and, after the server listens, in the background.
//
// The store in files: this one opens the file (and counts and measures it);
// db/store_missions.cpp writes, lists and prunes missions; db/store_ticks.cpp writes a running
// mission's ticks; db/store_history.cpp reads a mission's history back and checks it.
// Internal to them: db/store_connection.h (Stmt, Db, Txn), db/store_impl.h (Store::Impl),
// db/store_rows.h (the column lists, row readers and row inserts).
#include "db/store.h"

#include <spdlog/spdlog.h>
#include <sqlite3.h>

#include "db/migrations.h"
#include "db/store_impl.h"

namespace unisat::db {

using namespace detail;

namespace {

constexpr int kBusyTimeoutMs = 5000;
/// After "schema version N is newer than this binary's M": what a downgrade means.
constexpr const char* kNewerAdvice =
    " (a newer unisat wrote it, and this one cannot read what it stores: run that version on it; the file is left as it is)";

std::string opened_error(const std::string& path, const Failure& f) {
  if (is(f, SQLITE_NOTADB)) return path + ": not a SQLite database";
  const std::string malformed = path + ": database disk image is malformed";
  if (is(f, SQLITE_CORRUPT))
    return f.what == sqlite3_errstr(SQLITE_CORRUPT) ? malformed : malformed + " (" + f.what + ")";
  return path + ": " + f.what;
}

}  // namespace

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
      return path + ": schema version " + std::to_string(version) + " is newer than this binary's " +
             std::to_string(current) + kNewerAdvice;
    // A new file's pages are 16 KiB (SQLite's default is 4 KiB): a packed tick message is a few
    // kB, and in 4 KiB pages a fifth of the file was the pages' unused room (dbstat, measured).
    // Only before the file's first table: a page size is fixed once the file is in WAL mode.
    if (objects == 0 && version == 0) db.exec("PRAGMA page_size = 16384");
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

std::int64_t Store::bytes_in_use() const {
  return impl_->read<std::int64_t>("measuring the database", [&] {
    Db& db = impl_->db;
    return (db.scalar("PRAGMA main.page_count") - db.scalar("PRAGMA main.freelist_count")) *
           db.scalar("PRAGMA main.page_size");
  });
}

std::int64_t Store::pages_read() const {
  std::lock_guard lock(impl_->mutex);
  int current = 0, highest = 0;
  if (sqlite3_db_status(impl_->db.handle, SQLITE_DBSTATUS_CACHE_MISS, &current, &highest, 0) != SQLITE_OK)
    return -1;
  return current;
}

std::int64_t Store::size_bytes() const {
  return impl_->read<std::int64_t>("measuring the database", [&] {
    Db& db = impl_->db;
    return db.scalar("PRAGMA main.page_count") * db.scalar("PRAGMA main.page_size");
  });
}

}  // namespace unisat::db
