// The store's rows as SQL, internal to the store's files (db/store*.cpp): the column lists
// and the readers of a missions row and a ticks row, and the row inserts shared by the
// single-row writes (db/store_missions.cpp, db/store_ticks.cpp) and import_mission.
#pragma once

#include <string>
#include <vector>

#include "db/store.h"
#include "db/store_connection.h"

#define UNISAT_MISSION_COLUMNS                                                 \
  "id, name, state, source, planner, seed, scenario, definition_json, speed, " \
  "created_ms, updated_ms, ticks, error"

#define UNISAT_TICK_COLUMNS "t, at_ms, agent_x, agent_y, action, entropy, ospa2, estimates, json"

namespace unisat::db::detail {

/// The row a statement selecting UNISAT_MISSION_COLUMNS is on.
MissionRow mission_from(const Stmt& s);
/// The row a statement selecting UNISAT_TICK_COLUMNS is on.
TickRow tick_from(const Stmt& s);

// The inserts: each fails (throws Failure) with the reason, a duplicate row named.
void insert_event(Db& db, const std::string& mission_id, const EventRow& e);
/// Why `particles` cannot be stored, or "" (a blob must hold exactly `count` x, y, w triples).
std::string blob_problem(const std::vector<ParticleRow>& particles);

void insert_mission_row(Db& db, const MissionRow& m);
void insert_tick(Db& db, const std::string& mission_id, const TickRow& k);
void insert_scan(Db& db, const std::string& mission_id, const ScanRow& scan);
void insert_particles(Db& db, const std::string& mission_id, int t,
                      const std::vector<ParticleRow>& particles);

/// Deletes one mission's rows, children first (the cascade would find none left to look up).
/// Returns whether the mission row existed.
bool delete_rows(Db& db, const std::string& id);

}  // namespace unisat::db::detail
