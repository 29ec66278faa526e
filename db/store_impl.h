// Store::Impl, internal to the store's files (db/store*.cpp): the path, the connection under
// its mutex, and the write and read wrappers every method goes through.
#pragma once

#include <spdlog/spdlog.h>
#include <sqlite3.h>

#include <mutex>
#include <string>
#include <unordered_map>
#include <utility>

#include "db/store.h"
#include "db/store_connection.h"
#include "db/store_rows.h"

namespace unisat::db {

namespace detail {
constexpr const char* kMovedError =
    "the database file was moved or deleted while open: writes are refused until it is back in place";
}  // namespace detail

struct Store::Impl {
  std::string path;
  int version = 0;
  bool read_only = false;
  mutable std::mutex mutex;
  mutable detail::Db db;
  /// Per mission, the end of the chain its next write_tick packs against (store_rows.h).
  std::unordered_map<std::string, detail::ChainEnd> chain_ends;
  /// Per mission, the last tick message unpacked (t, text): the next one in t order is packed
  /// against it, so a replay or an export unpacks each message once.
  mutable std::unordered_map<std::string, std::pair<int, std::string>> last_read;

  /// Forgets a mission's chain ends (it was deleted, or a write of it failed).
  void forget(const std::string& id) {
    chain_ends.erase(id);
    last_read.erase(id);
  }

  /// The tick of a row read with UNISAT_TICK_READ_COLUMNS, its message unpacked (store_history.cpp).
  TickRow unpacked(const std::string& mission_id, detail::StoredTick&& row) const;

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
    if (moved()) return path + ": " + detail::kMovedError;
    try {
      detail::Txn txn(db, true);
      f();
      txn.commit();
      return "";
    } catch (const detail::Failure& e) {
      return e.what;
    }
  }

  /// Runs f; on an error logs it and returns R{}.
  template <class R, class F>
  R read(const char* what, F&& f) const {
    std::lock_guard lock(mutex);
    try {
      return f();
    } catch (const detail::Failure& e) {
      spdlog::error("{}: {}: {}", path, what, e.what);
      return R{};
    }
  }
};

}  // namespace unisat::db
