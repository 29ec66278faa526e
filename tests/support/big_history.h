// A large mission database made quickly, for the start-up tests and benchmarks: one stored
// mission's rows (ticks, scans, particles, events) copied into new finished missions with one
// INSERT ... SELECT per table, until the file reaches a size. The copies are real SQLite
// content (b-tree pages holding real rows) that quick_check would have to read.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace unisat::test {

namespace detail {
inline void exec_or_throw(sqlite3* db, const std::string& sql) {
  char* msg = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg) != SQLITE_OK) {
    const std::string why = msg ? msg : sqlite3_errmsg(db);
    sqlite3_free(msg);
    throw std::runtime_error(sql.substr(0, 80) + ": " + why);
  }
}
}  // namespace detail

/// Copies mission `source` of the database at `path` (no server holding it) into finished
/// missions "<source>-copy-K", K = 1, 2, ..., created and last updated K ms after it, until the
/// file holds at least `target_bytes`; returns the copies' ids, oldest first.
inline std::vector<std::string> grow_by_copies(const std::string& path, const std::string& source,
                                               std::int64_t target_bytes) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    throw std::runtime_error(path + ": cannot open");
  }
  std::vector<std::string> ids;
  try {
    detail::exec_or_throw(db, "PRAGMA synchronous = OFF");
    for (int k = 1; static_cast<std::int64_t>(std::filesystem::file_size(path)) < target_bytes; ++k) {
      const std::string id = source + "-copy-" + std::to_string(k);
      const std::string ks = std::to_string(k), src = "'" + source + "'", to = "'" + id + "'";
      detail::exec_or_throw(db, "BEGIN IMMEDIATE");
      detail::exec_or_throw(
          db, "INSERT INTO missions SELECT " + to + ", name || ' copy " + ks +
                  "', 'finished', source, planner, seed, scenario, definition_json, speed, created_ms + " + ks +
                  ", created_ms + " + ks + ", ticks, error FROM missions WHERE id = " + src);
      if (sqlite3_changes(db) != 1) throw std::runtime_error("no mission " + source + " in " + path);
      detail::exec_or_throw(db, "INSERT INTO ticks SELECT " + to +
                                    ", t, at_ms, agent_x, agent_y, action, entropy, ospa2, estimates, json, clouds, ref_t"
                                    " FROM ticks WHERE mission_id = " + src);
      detail::exec_or_throw(db, "INSERT INTO scans SELECT " + to + ", t, json FROM scans WHERE mission_id = " + src);
      detail::exec_or_throw(db, "INSERT INTO particles SELECT " + to +
                                    ", t, label, count, blob FROM particles WHERE mission_id = " + src);
      detail::exec_or_throw(db, "INSERT INTO events (mission_id, t, at_ms, kind, json) SELECT " + to +
                                    ", t, at_ms, kind, json FROM events WHERE mission_id = " + src + " ORDER BY id");
      detail::exec_or_throw(db, "COMMIT");
      // Into the main file, so that its size is the database's (the -wal file is emptied).
      detail::exec_or_throw(db, "PRAGMA wal_checkpoint(TRUNCATE)");
      ids.push_back(id);
    }
  } catch (...) {
    sqlite3_close(db);
    throw;
  }
  sqlite3_close(db);
  return ids;
}

}  // namespace unisat::test
