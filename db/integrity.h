// The integrity check of a mission database, off the server's start path: SQLite's
// quick_check (every page's structure: O(N), but no index compared against its table) or
// integrity_check (that too), on a connection of its own opened read-only, so that it never
// writes and never holds the store's lock. `unisat db check` runs it in the foreground; the
// server, after it listens, in the background (server/runtime/db_checker.h).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

struct sqlite3;

namespace unisat::db {

enum class CheckMode { Quick, Full };

struct CheckReport {
  std::string path;
  CheckMode mode = CheckMode::Quick;
  /// Why the check could not run ("no such file", "not a SQLite database", "not a UniSaT
  /// mission database ...", "cancelled"); "" when it ran to its end.
  std::string error;
  int schema_version = 0;          ///< PRAGMA user_version
  std::int64_t page_size = 0;
  std::int64_t page_count = 0;     ///< of the main file, as of the check's snapshot
  std::int64_t freelist_count = 0;
  std::int64_t pages_read = 0;     ///< pages the check read (its connection's cache misses)
  double seconds = 0.0;
  /// SQLite's findings, one line each (at most 100: SQLite stops there); empty when the file
  /// is sound. A finding is what SQLite printed, on one line.
  std::vector<std::string> problems;

  bool ran() const { return error.empty(); }
  bool ok() const { return error.empty() && problems.empty(); }
};

/// Called with the pages read so far and the file's pages: once before the first page, then
/// between SQLite's steps, which in SQLite 3.40 means once a b-tree (a table or an index) has
/// been checked: the largest table (particles) is most of a mission database, so the figure
/// moves in a few large jumps. Returning false cancels the check (error "cancelled").
using CheckProgress = std::function<bool(std::int64_t pages_read, std::int64_t page_count)>;

/// Cancels a check from another thread at once, also in the middle of a b-tree
/// (sqlite3_interrupt); a check started after cancel() ends before it reads a page.
class CheckCancel {
 public:
  void cancel();
  bool cancelled() const;

 private:
  friend struct CheckCancelAccess;
  mutable std::mutex m_;
  sqlite3* db_ = nullptr;  ///< the check's connection while it runs
  bool cancelled_ = false;
};

/// Checks the database at `path` without writing to it (it may be in use by a server; the
/// check then sees one snapshot). A missing file, a file that is not SQLite and another
/// application's database are errors; a newer schema is checked (integrity does not depend on
/// it) and its version reported.
CheckReport check_database(const std::string& path, CheckMode mode, const CheckProgress& progress = {},
                           CheckCancel* cancel = nullptr);

const char* to_string(CheckMode m);

}  // namespace unisat::db
