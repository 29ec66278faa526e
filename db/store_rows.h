// The store's rows as SQL, internal to the store's files (db/store*.cpp): the column lists
// and the readers of a missions row and a ticks row, and the row inserts shared by the
// single-row writes (db/store_missions.cpp, db/store_ticks.cpp) and import_mission.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "db/store.h"
#include "db/store_connection.h"

#define UNISAT_MISSION_COLUMNS                                                 \
  "id, name, state, source, planner, seed, scenario, definition_json, speed, " \
  "created_ms, updated_ms, ticks, error"

#define UNISAT_TICK_COLUMNS "t, at_ms, agent_x, agent_y, action, entropy, ospa2, estimates, json"
/// UNISAT_TICK_COLUMNS and the tick the message is packed against (NULL: packed alone).
#define UNISAT_TICK_READ_COLUMNS UNISAT_TICK_COLUMNS ", ref_t"

namespace unisat::db::detail {

/// The row a statement selecting UNISAT_MISSION_COLUMNS is on.
MissionRow mission_from(const Stmt& s);
/// A tick message as stored (schema version 3): packed alone, or against the message of the
/// tick before (`ref_t`), in chains of at most kChain ticks so that reading one tick unpacks at
/// most kChain messages (a replay reading in order unpacks one: Store::Impl keeps the last).
inline constexpr int kChain = 16;
struct PackedTick {
  std::string packed;
  std::optional<int> ref_t;
};
/// The end of one mission's chain of written ticks: the last tick and its message.
struct ChainEnd {
  int t = -1;
  int length = 0;  ///< ticks in its chain, the one packed alone included
  std::string text;
};
/// Packs `k.json` against `end` when it is the tick before and its chain is not full, else
/// alone; `end` becomes k.
PackedTick pack_tick(const TickRow& k, ChainEnd& end);

/// The row a statement selecting UNISAT_TICK_READ_COLUMNS is on, its message still packed:
/// `packed` and `ref_t` set, `row.json` empty (store_history.cpp unpacks it).
struct StoredTick {
  TickRow row;
  PackedTick packed;
};
StoredTick tick_from(const Stmt& s);

// The inserts: each fails (throws Failure) with the reason, a duplicate row named.
void insert_event(Db& db, const std::string& mission_id, const EventRow& e);
/// Why `particles` cannot be stored, or "" (a blob must be stored_cloud_bytes(count) long, a
/// label non-empty without spaces).
std::string blob_problem(const std::vector<ParticleRow>& particles);

void insert_mission_row(Db& db, const MissionRow& m);
/// The ticks.clouds text of a tick: its labels with a cloud (`clouds` and those of
/// `particles`), sorted, without repeats, separated by spaces.
std::string cloud_list(const std::vector<std::string>& clouds, const std::vector<ParticleRow>& particles);
/// Inserts the tick with its packed message and its ticks.clouds text.
void insert_tick(Db& db, const std::string& mission_id, const TickRow& k, const PackedTick& packed,
                 const std::string& clouds);
void insert_scan(Db& db, const std::string& mission_id, const ScanRow& scan);
/// Inserts the rows with their blobs packed (db/packed_text.h).
void insert_particles(Db& db, const std::string& mission_id, int t,
                      const std::vector<ParticleRow>& particles);
/// A particle blob as read back: unpacked (throws Failure when it does not unpack).
std::string unpacked_blob(const std::string& stored, const std::string& label, int t);

/// The missions `p` deletes, oldest first by (updated_ms, id).
std::vector<std::string> prunable(Db& db, const RetentionPolicy& p);

/// Deletes one mission's rows, children first (the cascade would find none left to look up).
/// Returns whether the mission row existed.
bool delete_rows(Db& db, const std::string& id);

}  // namespace unisat::db::detail
