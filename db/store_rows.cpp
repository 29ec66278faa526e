#include "db/store_rows.h"

#include <algorithm>

#include <sqlite3.h>

#include "db/cloud_blob.h"
#include "db/packed_text.h"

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

StoredTick tick_from(const Stmt& s) {
  StoredTick out;
  TickRow& r = out.row;
  r.t = s.i32(0);
  r.at_ms = s.i64(1);
  r.agent_x = s.dbl(2);
  r.agent_y = s.dbl(3);
  r.action = s.i32(4);
  r.entropy = s.dbl(5);
  if (!s.is_null(6)) r.ospa2 = s.dbl(6);
  r.estimates = s.i32(7);
  if (s.is_blob(8)) {
    out.packed.packed = s.blob(8);
    if (!s.is_null(9)) out.packed.ref_t = s.i32(9);
  } else {
    r.json = s.text(8);  // as stored before schema version 3 (not left after migration 3)
  }
  return out;
}

PackedTick pack_tick(const TickRow& k, ChainEnd& end) {
  PackedTick p;
  const bool chained = end.t >= 0 && k.t == end.t + 1 && end.length < kChain && !end.text.empty();
  p.packed = pack_text(k.json, chained ? end.text : "");
  if (chained && !p.packed.empty()) p.ref_t = end.t;
  end.length = p.ref_t ? end.length + 1 : 1;
  end.t = k.t;
  end.text = k.json;
  return p;
}

void insert_event(Db& db, const std::string& mission_id, const EventRow& e) {
  Stmt s = db.stmt(
      "INSERT INTO events (mission_id, t, at_ms, kind, json) VALUES (?1, ?2, ?3, ?4, ?5)",
      mission_id, e.t >= 0 ? std::optional<int>(e.t) : std::nullopt, e.at_ms, e.kind, e.json);
  const int rc = s.step_rc();
  if (rc == SQLITE_CONSTRAINT_FOREIGNKEY) fail("no such mission", rc);
  if (rc != SQLITE_DONE) fail_sqlite(s.db());
}

/// Why `particles` cannot be stored, or "" (a blob must hold the header and `count` points).
std::string blob_problem(const std::vector<ParticleRow>& particles) {
  for (const auto& p : particles) {
    if (p.count < 0 || p.blob.size() != stored_cloud_bytes(p.count))
      return "particles " + p.label + ": blob is " + std::to_string(p.blob.size()) +
             " bytes, not 20 + 6 * count (" + std::to_string(p.count) + ")";
    if (p.label.empty() || p.label.find(' ') != std::string::npos)
      return "particles '" + p.label + "': a label is not empty and has no space";
  }
  return "";
}

std::string cloud_list(const std::vector<std::string>& clouds, const std::vector<ParticleRow>& particles) {
  std::vector<std::string> labels = clouds;
  for (const auto& p : particles) labels.push_back(p.label);
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  std::string out;
  for (const auto& l : labels) {
    if (l.empty() || l.find(' ') != std::string::npos) continue;
    out += (out.empty() ? "" : " ") + l;
  }
  return out;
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

void insert_tick(Db& db, const std::string& mission_id, const TickRow& k, const PackedTick& packed,
                 const std::string& clouds) {
  Stmt s = db.stmt("INSERT INTO ticks (mission_id, " UNISAT_TICK_COLUMNS
                   ", clouds, ref_t) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12)",
                   mission_id, k.t, k.at_ms, k.agent_x, k.agent_y, k.action, k.entropy, k.ospa2,
                   k.estimates);
  s.bind_blob(10, packed.packed);
  s.bind_text(11, clouds);
  s.bind_int(12, packed.ref_t);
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
    const std::string packed = pack_text(p.blob);  // never empty: a cloud has its 20-byte header
    s.bind_blob(5, packed);
    const int rc = s.step_rc();
    if (rc == SQLITE_CONSTRAINT_PRIMARYKEY)
      fail("particles " + p.label + " of tick " + std::to_string(t) + " given twice", rc);
    if (rc != SQLITE_DONE) fail_sqlite(s.db());
  }
}

std::string unpacked_blob(const std::string& stored, const std::string& label, int t) {
  auto blob = unpack_text(stored);
  if (!blob) fail("particles " + label + " of tick " + std::to_string(t) + " cannot be unpacked", SQLITE_CORRUPT);
  return std::move(*blob);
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
