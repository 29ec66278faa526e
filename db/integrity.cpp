#include "db/integrity.h"

#include <sqlite3.h>

#include <chrono>
#include <filesystem>
#include <system_error>

#include "db/migrations.h"
#include "db/store_connection.h"

namespace unisat::db {

using namespace detail;

namespace {

struct ProgressState {
  sqlite3* db = nullptr;
  const CheckProgress* progress = nullptr;
  std::int64_t page_count = 0;
};

std::int64_t cache_misses(sqlite3* db) {
  int current = 0, highest = 0;
  if (sqlite3_db_status(db, SQLITE_DBSTATUS_CACHE_MISS, &current, &highest, 0) != SQLITE_OK) return 0;
  return current;
}

int on_progress(void* p) {
  auto* st = static_cast<ProgressState*>(p);
  return (*st->progress)(cache_misses(st->db), st->page_count) ? 0 : 1;
}

/// One finding of quick_check on one line, without the "*** in database main ***" banner.
std::string one_line(std::string s) {
  const std::string banner = "*** in database main ***\n";
  if (s.rfind(banner, 0) == 0) s.erase(0, banner.size());
  for (std::size_t i = s.find('\n'); i != std::string::npos; i = s.find('\n', i)) s.replace(i, 1, "; ");
  return s;
}

}  // namespace

struct CheckCancelAccess {
  /// Registers the check's connection (nullptr when it ends); false when already cancelled.
  static bool attach(CheckCancel* c, sqlite3* db) {
    if (!c) return true;
    std::lock_guard lock(c->m_);
    c->db_ = db;
    return !c->cancelled_;
  }
};

void CheckCancel::cancel() {
  std::lock_guard lock(m_);
  cancelled_ = true;
  if (db_) sqlite3_interrupt(db_);  // safe from another thread while the connection is open
}

bool CheckCancel::cancelled() const {
  std::lock_guard lock(m_);
  return cancelled_;
}

const char* to_string(CheckMode m) { return m == CheckMode::Full ? "full" : "quick"; }

CheckReport check_database(const std::string& path, CheckMode mode, const CheckProgress& progress,
                           CheckCancel* cancel) {
  CheckReport r;
  r.path = path;
  r.mode = mode;
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) {
    r.error = path + ": no such file";
    return r;
  }
  if (!std::filesystem::is_regular_file(status)) {
    r.error = path + ": not a regular file";
    return r;
  }
  Db db;
  // Read-write without CREATE when allowed (a reader of a WAL file needs its -shm), read-only
  // otherwise; query_only either way: the check writes no row. (Closing the last connection
  // checkpoints a WAL left by a crashed server into the file, as any SQLite reader would.)
  int rc = sqlite3_open_v2(path.c_str(), &db.handle, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    sqlite3_close(db.handle);
    db.handle = nullptr;
    rc = sqlite3_open_v2(path.c_str(), &db.handle, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr);
  }
  if (rc != SQLITE_OK) {
    r.error = path + ": " + (db.handle ? sqlite3_errmsg(db.handle) : sqlite3_errstr(rc));
    return r;
  }
  sqlite3_extended_result_codes(db.handle, 1);
  sqlite3_busy_timeout(db.handle, 5000);
  // Detached before the connection closes (Db's destructor runs after this guard's).
  struct Detach {
    CheckCancel* c;
    ~Detach() { CheckCancelAccess::attach(c, nullptr); }
  } detach{cancel};
  if (!CheckCancelAccess::attach(cancel, db.handle)) {
    r.error = path + ": cancelled";
    return r;
  }
  try {
    db.exec("PRAGMA query_only = 1");
    Txn snapshot(db, false);  // one snapshot: the counts and the check see the same commit
    const std::int64_t app = db.scalar("PRAGMA application_id");
    r.schema_version = static_cast<int>(db.scalar("PRAGMA user_version"));
    const std::int64_t objects = db.scalar("SELECT count(*) FROM sqlite_master");
    if (app != kApplicationId && (app != 0 || objects > 0)) {
      r.error = path + ": not a UniSaT mission database (application_id " + std::to_string(app) + ", " +
                std::to_string(objects) + " schema objects)";
      return r;
    }
    r.page_size = db.scalar("PRAGMA page_size");
    r.page_count = db.scalar("PRAGMA page_count");
    r.freelist_count = db.scalar("PRAGMA freelist_count");
    if (progress && !progress(0, r.page_count)) {
      r.error = path + ": cancelled";
      return r;
    }
    ProgressState st{db.handle, &progress, r.page_count};
    if (progress) sqlite3_progress_handler(db.handle, 20000, on_progress, &st);
    const std::int64_t before = cache_misses(db.handle);
    {
      Stmt check = mode == CheckMode::Full ? db.stmt("PRAGMA integrity_check") : db.stmt("PRAGMA quick_check");
      for (;;) {
        const int step = check.step_rc();
        if (step == SQLITE_ROW) {
          std::string line = one_line(check.text(0));
          if (line != "ok") r.problems.push_back(std::move(line));
          continue;
        }
        if (step == SQLITE_DONE) break;
        if ((step & 0xff) == SQLITE_INTERRUPT) {
          r.error = path + ": cancelled";
        } else {
          // A page so broken that the check itself stops on it is a finding, not a failure to check.
          r.problems.push_back(sqlite3_errmsg(db.handle));
        }
        break;
      }
    }
    sqlite3_progress_handler(db.handle, 0, nullptr, nullptr);
    r.pages_read = cache_misses(db.handle) - before;
    // Interrupted inside a b-tree, SQLite may end the check early without saying so: a
    // cancelled check is never a verdict.
    if (cancel && cancel->cancelled()) {
      r.error = path + ": cancelled";
      r.problems.clear();
    }
    snapshot.commit();
  } catch (const Failure& f) {
    if (is(f, SQLITE_NOTADB))
      r.error = path + ": not a SQLite database";
    else if (is(f, SQLITE_INTERRUPT))
      r.error = path + ": cancelled";
    else if (is(f, SQLITE_CORRUPT) && r.page_count > 0)
      r.problems.push_back(f.what);
    else
      r.error = path + ": " + f.what;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace unisat::db
