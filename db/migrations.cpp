#include "db/migrations.h"

#include <sqlite3.h>

#include <cstdint>
#include <map>
#include <string>

#include "db/cloud_blob.h"
#include "db/packed_text.h"
#include "db/store.h"
#include "db/store_rows.h"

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

// Version 3: a mission's history in a tenth of the room (docs/operations.md, "What a tick
// stores"). The tick messages are packed (db/packed_text.h), each against the message of the
// tick before it in chains of at most kChain (ticks.ref_t: the tick it is packed against, NULL
// when alone); the particle clouds are quantised to their box, kept only where they moved
// (db/cloud_blob.h) and packed, each tick listing the labels that have a cloud (ticks.clouds) so
// that a replay finds the last stored cloud of each (particles_by_label). The SQL adds the
// columns and the index and fills the lists from the rows as they are (every cloud of every
// tick); the C++ step then re-encodes, thins and packs the clouds and packs the messages.
constexpr const char* kSchemaV3 = R"sql(
ALTER TABLE ticks ADD COLUMN clouds TEXT NOT NULL DEFAULT '';
ALTER TABLE ticks ADD COLUMN ref_t INTEGER;
UPDATE ticks SET clouds = coalesce((SELECT group_concat(label, ' ') FROM
  (SELECT label FROM particles p WHERE p.mission_id = ticks.mission_id AND p.t = ticks.t ORDER BY label)), '');
CREATE INDEX particles_by_label ON particles (mission_id, label, t);
)sql";

/// Runs `sql` with `bind` and `row` per result row; "" or the error.
template <class Bind, class Row>
std::string each_row(sqlite3* db, const char* sql, Bind bind, Row row) {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &s, nullptr) != SQLITE_OK) return sqlite3_errmsg(db);
  bind(s);
  int rc;
  while ((rc = sqlite3_step(s)) == SQLITE_ROW) row(s);
  std::string error = rc == SQLITE_DONE ? "" : sqlite3_errmsg(db);
  sqlite3_finalize(s);
  return error;
}

std::string column_bytes(sqlite3_stmt* s, int c) {
  const auto* p = static_cast<const char*>(sqlite3_column_blob(s, c));
  return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(s, c))) : std::string();
}

/// Packs every mission's tick messages in t order, each against the one before (store_rows.h),
/// 256 rows at a time.
std::string pack_tick_messages(sqlite3* db) {
  std::vector<std::string> missions;
  std::string e = each_row(
      db, "SELECT id FROM missions ORDER BY id", [](sqlite3_stmt*) {},
      [&](sqlite3_stmt* s) { missions.push_back(column_bytes(s, 0)); });
  if (!e.empty()) return "packing the tick messages: " + e;
  for (const auto& id : missions) {
    detail::ChainEnd end;
    for (int after = -1;;) {
      std::vector<std::pair<std::int64_t, TickRow>> rows;
      e = each_row(
          db, "SELECT rowid, t, json FROM ticks WHERE mission_id = ?1 AND t > ?2 ORDER BY t LIMIT 256",
          [&](sqlite3_stmt* s) {
            sqlite3_bind_text(s, 1, id.c_str(), -1, SQLITE_TRANSIENT);
            sqlite3_bind_int(s, 2, after);
          },
          [&](sqlite3_stmt* s) {
            TickRow r;
            r.t = sqlite3_column_int(s, 1);
            r.json = column_bytes(s, 2);
            rows.emplace_back(sqlite3_column_int64(s, 0), std::move(r));
          });
      if (!e.empty()) return "packing the tick messages: " + e;
      if (rows.empty()) break;
      for (const auto& [rowid, row] : rows) {
        const detail::PackedTick packed = detail::pack_tick(row, end);
        e = each_row(
            db, "UPDATE ticks SET json = ?1, ref_t = ?2 WHERE rowid = ?3",
            [&](sqlite3_stmt* s) {
              sqlite3_bind_blob64(s, 1, packed.packed.data(), packed.packed.size(), SQLITE_STATIC);
              if (packed.ref_t) sqlite3_bind_int(s, 2, *packed.ref_t);
              else sqlite3_bind_null(s, 2);
              sqlite3_bind_int64(s, 3, rowid);
            },
            [](sqlite3_stmt*) {});
        if (!e.empty()) return "packing the tick messages: " + e;
      }
      after = rows.back().second.t;
    }
  }
  return "";
}

/// Re-encodes the float32 clouds (12 bytes a point) and keeps those CloudThinner keeps, label
/// by label in t order, 256 rows at a time.
std::string thin_clouds(sqlite3* db) {
  struct Row {
    std::int64_t rowid;
    std::string mission, label;
    int t, count;
    std::string blob;
  };
  std::string mission, label;
  int t = -1;
  CloudThinner thinner;
  std::string last_key;  // mission + '\n' + label of the thinner's rows
  for (;;) {
    std::vector<Row> rows;
    std::string e = each_row(
        db,
        "SELECT rowid, mission_id, label, t, count, blob FROM particles"
        " WHERE (mission_id, label, t) > (?1, ?2, ?3) ORDER BY mission_id, label, t LIMIT 256",
        [&](sqlite3_stmt* s) {
          sqlite3_bind_text(s, 1, mission.c_str(), -1, SQLITE_TRANSIENT);
          sqlite3_bind_text(s, 2, label.c_str(), -1, SQLITE_TRANSIENT);
          sqlite3_bind_int(s, 3, t);
        },
        [&](sqlite3_stmt* s) {
          rows.push_back(Row{sqlite3_column_int64(s, 0), column_bytes(s, 1), column_bytes(s, 2), sqlite3_column_int(s, 3),
                             sqlite3_column_int(s, 4), column_bytes(s, 5)});
        });
    if (!e.empty()) return "re-encoding the particle clouds: " + e;
    if (rows.empty()) return "";
    for (const auto& r : rows) {
      const std::string key = r.mission + '\n' + r.label;
      if (key != last_key) thinner = CloudThinner();
      last_key = key;
      const auto kept = thinner.keep(r.t, {TickCloud{r.label, r.count, r.blob}});
      const bool keep = !kept.empty();
      const std::string packed = keep ? pack_text(kept[0].blob) : "";
      e = each_row(
          db, keep ? "UPDATE particles SET blob = ?2 WHERE rowid = ?1" : "DELETE FROM particles WHERE rowid = ?1",
          [&](sqlite3_stmt* s) {
            sqlite3_bind_int64(s, 1, r.rowid);
            if (keep) sqlite3_bind_blob64(s, 2, packed.data(), packed.size(), SQLITE_STATIC);
          },
          [](sqlite3_stmt*) {});
      if (!e.empty()) return "re-encoding the particle clouds: " + e;
    }
    mission = rows.back().mission;
    label = rows.back().label;
    t = rows.back().t;
  }
}

std::string compact_history(sqlite3* db) {
  std::string e = thin_clouds(db);
  return e.empty() ? pack_tick_messages(db) : e;
}

}  // namespace

const std::vector<Migration>& migration_scripts() {
  static const std::vector<Migration> scripts = {kSchemaV1, kSchemaV2, Migration(kSchemaV3, compact_history)};
  return scripts;
}

int current_schema_version() { return static_cast<int>(migration_scripts().size()); }

std::string apply_migrations(sqlite3* db, const std::vector<const char*>& scripts) {
  return apply_migrations(db, std::vector<Migration>(scripts.begin(), scripts.end()));
}

std::string apply_migrations(sqlite3* db, const std::vector<Migration>& scripts) {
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
      const Migration& m = scripts[static_cast<std::size_t>(next - 1)];
      ok = exec(db, m.sql, error);
      if (ok && m.code) {
        error = m.code(db);
        ok = error.empty();
      }
      ok = ok && exec(db, set_version.c_str(), error);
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
