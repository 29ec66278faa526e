#include "db/store_rows.h"

#include <sqlite3.h>

namespace unisat::db::detail {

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

}  // namespace unisat::db::detail
