#include "db/migrations.h"

#include <sqlite3.h>

#include "db/store.h"

namespace unisat::db {
namespace {

// Version 1. Every child row references its mission (ON DELETE CASCADE; delete_mission also
// deletes the children itself, in one transaction). missions.seed holds the uint64 seed's
// bit pattern as a signed 64-bit integer. events.t is NULL for an event of no tick.
constexpr const char* kSchemaV1 = R"sql(
CREATE TABLE missions (
  id              TEXT    NOT NULL PRIMARY KEY,
  name            TEXT    NOT NULL,
  state           TEXT    NOT NULL,
  source          TEXT    NOT NULL,
  planner         TEXT    NOT NULL,
  seed            INTEGER NOT NULL,
  scenario        TEXT    NOT NULL,
  definition_json TEXT    NOT NULL,
  speed           REAL    NOT NULL,
  created_ms      INTEGER NOT NULL,
  updated_ms      INTEGER NOT NULL,
  ticks           INTEGER NOT NULL DEFAULT 0,
  error           TEXT    NOT NULL DEFAULT ''
);
CREATE INDEX missions_by_created ON missions (created_ms, id);
CREATE INDEX missions_by_state ON missions (state, created_ms, id);

CREATE TABLE ticks (
  mission_id TEXT    NOT NULL REFERENCES missions (id) ON DELETE CASCADE,
  t          INTEGER NOT NULL,
  at_ms      INTEGER NOT NULL,
  agent_x    REAL    NOT NULL,
  agent_y    REAL    NOT NULL,
  action     INTEGER NOT NULL,
  entropy    REAL    NOT NULL,
  ospa2      REAL,
  estimates  INTEGER NOT NULL,
  json       TEXT    NOT NULL,
  PRIMARY KEY (mission_id, t)
);

CREATE TABLE scans (
  mission_id TEXT    NOT NULL REFERENCES missions (id) ON DELETE CASCADE,
  t          INTEGER NOT NULL,
  json       TEXT    NOT NULL,
  PRIMARY KEY (mission_id, t)
);

CREATE TABLE particles (
  mission_id TEXT    NOT NULL REFERENCES missions (id) ON DELETE CASCADE,
  t          INTEGER NOT NULL,
  label      TEXT    NOT NULL,
  count      INTEGER NOT NULL,
  blob       BLOB    NOT NULL,
  PRIMARY KEY (mission_id, t, label)
);

CREATE TABLE events (
  id         INTEGER PRIMARY KEY AUTOINCREMENT,
  mission_id TEXT    NOT NULL REFERENCES missions (id) ON DELETE CASCADE,
  t          INTEGER,
  at_ms      INTEGER NOT NULL,
  kind       TEXT    NOT NULL,
  json       TEXT    NOT NULL
);
CREATE INDEX events_by_mission ON events (mission_id, id);

PRAGMA application_id = 1433299283;
)sql";
static_assert(kApplicationId == 1433299283, "kSchemaV1 sets the application_id literally");

bool exec(sqlite3* db, const char* sql, std::string& error) {
  char* msg = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &msg) == SQLITE_OK) return true;
  error = msg ? msg : sqlite3_errmsg(db);
  sqlite3_free(msg);
  return false;
}

bool user_version(sqlite3* db, int& version, std::string& error) {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &s, nullptr) != SQLITE_OK) {
    error = sqlite3_errmsg(db);
    return false;
  }
  const int rc = sqlite3_step(s);
  if (rc == SQLITE_ROW) version = sqlite3_column_int(s, 0);
  if (rc != SQLITE_ROW) error = sqlite3_errmsg(db);
  sqlite3_finalize(s);
  return rc == SQLITE_ROW;
}

std::string newer(int version, int ours) {
  return "schema version " + std::to_string(version) + " is newer than this binary's " +
         std::to_string(ours);
}

// Version 2. "unisat" names the goal-directed UniSaT planner from this version on; the missions
// stored before flew the paper's, now "unisat-paper" (engine/planning/planner.h). Their
// definitions say so, so that a resume or a re-run flies the planner they flew.
constexpr const char* kSchemaV2 = R"sql(
UPDATE missions SET planner = 'unisat-paper' WHERE planner = 'unisat';
UPDATE missions SET definition_json = json_set(definition_json, '$.planner', 'unisat-paper')
  WHERE json_valid(definition_json) AND json_extract(definition_json, '$.planner') = 'unisat';
)sql";

}  // namespace

const std::vector<const char*>& migration_scripts() {
  static const std::vector<const char*> scripts = {kSchemaV1, kSchemaV2};
  return scripts;
}

int current_schema_version() { return static_cast<int>(migration_scripts().size()); }

std::string apply_migrations(sqlite3* db, const std::vector<const char*>& scripts) {
  const int target = static_cast<int>(scripts.size());
  std::string error;
  int version = 0;
  if (!user_version(db, version, error)) return "reading the schema version: " + error;
  for (int next = version + 1; next <= target; ++next) {
    const std::string at = "migration to version " + std::to_string(next) + ": ";
    if (!exec(db, "BEGIN IMMEDIATE", error)) return at + error;
    // Read again under the write lock: another process may have migrated meanwhile.
    bool ok = user_version(db, version, error);
    if (ok && version < next) {
      // The version is our own loop counter, not outside input: PRAGMA takes no parameters.
      const std::string set_version = "PRAGMA user_version = " + std::to_string(next);
      ok = exec(db, scripts[static_cast<std::size_t>(next - 1)], error) &&
           exec(db, set_version.c_str(), error);
    }
    if (ok && version > target) {
      exec(db, "ROLLBACK", error);
      return newer(version, target);
    }
    if (ok) ok = exec(db, "COMMIT", error);
    if (!ok) {
      const std::string reason = at + error;
      if (!sqlite3_get_autocommit(db)) exec(db, "ROLLBACK", error);
      return reason;
    }
  }
  if (version > target) return newer(version, target);
  return "";
}

}  // namespace unisat::db
