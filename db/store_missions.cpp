// The missions rows of the store (db/store.h): insert, state and speed changes, delete, import,
// retention (prune), one mission, the list, the start-up transition, the states for the metrics.
#include "db/store.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <functional>
#include <utility>

#include "db/store_impl.h"
#include "db/store_rows.h"

namespace unisat::db {

using namespace detail;

std::vector<std::string> detail::prunable(Db& db, const RetentionPolicy& p) {
  std::vector<std::string> states = p.states;
  std::sort(states.begin(), states.end());
  states.erase(std::unique(states.begin(), states.end()), states.end());
  // One indexed query per state (missions_by_state) rather than an IN list, whose length
  // would have to be spliced into the SQL text.
  std::vector<std::pair<std::int64_t, std::string>> eligible;  // (updated_ms, id)
  for (const auto& state : states) {
    Stmt s = db.stmt("SELECT updated_ms, id FROM missions WHERE state = ?1", state);
    while (s.step()) eligible.emplace_back(s.i64(0), s.text(1));
  }
  std::sort(eligible.begin(), eligible.end(), std::greater<>());  // newest first
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < eligible.size(); ++i) {
    const bool old = p.older_than_ms && eligible[i].first < *p.older_than_ms;
    const bool surplus = p.keep && i >= static_cast<std::size_t>(*p.keep);
    if (old || surplus) ids.push_back(eligible[i].second);
  }
  std::reverse(ids.begin(), ids.end());
  return ids;
}

std::string Store::insert_mission(const MissionRow& m) {
  return impl_->write([&] { insert_mission_row(impl_->db, m); });
}

std::string Store::update_mission_state(const std::string& id, const std::string& state,
                                        std::int64_t updated_ms, const std::string& error) {
  return impl_->write([&] {
    impl_->db.exec("UPDATE missions SET state = ?2, updated_ms = ?3, error = ?4 WHERE id = ?1", id,
                   state, updated_ms, error);
    if (impl_->db.changes() == 0) fail("no such mission");
  });
}

std::string Store::update_mission_speed(const std::string& id, double speed,
                                        std::int64_t updated_ms) {
  return impl_->write([&] {
    impl_->db.exec("UPDATE missions SET speed = ?2, updated_ms = ?3 WHERE id = ?1", id, speed,
                   updated_ms);
    if (impl_->db.changes() == 0) fail("no such mission");
  });
}

std::string Store::delete_mission(const std::string& id) {
  bool found = false;
  const std::string error = impl_->write([&] {
    found = delete_rows(impl_->db, id);
    impl_->forget(id);
  });
  if (!error.empty()) {
    spdlog::error("{}: deleting mission {}: {}", impl_->path, id, error);
    return error;
  }
  return found ? "" : kNoSuchMission;
}

std::string Store::import_mission(const MissionImport& m) {
  for (const auto& k : m.ticks) {
    if (std::string problem = blob_problem(k.particles); !problem.empty())
      return "tick " + std::to_string(k.tick.t) + ": " + problem;
  }
  const std::string& id = m.row.id;
  return impl_->write([&] {
    Db& db = impl_->db;
    insert_mission_row(db, m.row);  // first: the children reference it
    for (const auto& scan : m.scans) insert_scan(db, id, scan);
    ChainEnd end;
    for (const auto& k : m.ticks) {
      insert_tick(db, id, k.tick, pack_tick(k.tick, end), cloud_list(k.clouds, k.particles));
      insert_particles(db, id, k.tick.t, k.particles);
    }
    for (const auto& e : m.events) insert_event(db, id, e);
  });
}

std::vector<std::string> Store::prune(const RetentionPolicy& p, std::string& error) {
  error.clear();
  if (p.keep && *p.keep < 0) {
    error = "keep is negative (" + std::to_string(*p.keep) + ")";
    return {};
  }
  if (!p.older_than_ms && !p.keep) return {};
  std::vector<std::string> ids;
  // Chosen inside the write transaction: no mission changes between choosing and deleting.
  error = impl_->write([&] {
    ids = prunable(impl_->db, p);
    for (const auto& id : ids) {
      delete_rows(impl_->db, id);
      impl_->forget(id);
    }
  });
  if (!error.empty()) return {};
  return ids;
}

std::optional<MissionRow> Store::mission(const std::string& id) const {
  return impl_->read<std::optional<MissionRow>>(
      "reading a mission", [&]() -> std::optional<MissionRow> {
        Stmt s =
            impl_->db.stmt("SELECT " UNISAT_MISSION_COLUMNS " FROM missions WHERE id = ?1", id);
        if (!s.step()) return std::nullopt;
        return mission_from(s);
      });
}

std::vector<MissionRow> Store::missions(const MissionFilter& filter) const {
  using Rows = std::vector<MissionRow>;
  if (filter.limit <= 0) return {};
  return impl_->read<Rows>("listing missions", [&] {
    Db& db = impl_->db;
    const std::int64_t limit = filter.limit;
    // One fixed statement per filter shape, so each can use its index.
    auto run = [](Stmt s) {
      Rows rows;
      while (s.step()) rows.push_back(mission_from(s));
      return rows;
    };
    if (filter.state && filter.after)
      return run(db.stmt("SELECT " UNISAT_MISSION_COLUMNS
                         " FROM missions WHERE state = ?1 AND (created_ms, id) > (?2, ?3)"
                         " ORDER BY created_ms, id LIMIT ?4",
                         *filter.state, filter.after->first, filter.after->second, limit));
    if (filter.state)
      return run(db.stmt("SELECT " UNISAT_MISSION_COLUMNS
                         " FROM missions WHERE state = ?1 ORDER BY created_ms, id LIMIT ?2",
                         *filter.state, limit));
    if (filter.after)
      return run(db.stmt(
          "SELECT " UNISAT_MISSION_COLUMNS
          " FROM missions WHERE (created_ms, id) > (?1, ?2) ORDER BY created_ms, id LIMIT ?3",
          filter.after->first, filter.after->second, limit));
    return run(db.stmt(
        "SELECT " UNISAT_MISSION_COLUMNS " FROM missions ORDER BY created_ms, id LIMIT ?1", limit));
  });
}

std::vector<std::string> Store::transition_all(const std::string& from_state,
                                               const std::string& to_state, std::int64_t at_ms) {
  std::vector<std::string> ids;
  const std::string error = impl_->write([&] {
    Db& db = impl_->db;
    {
      Stmt s =
          db.stmt("SELECT id FROM missions WHERE state = ?1 ORDER BY created_ms, id", from_state);
      while (s.step()) ids.push_back(s.text(0));
    }
    db.exec("UPDATE missions SET state = ?2, updated_ms = ?3 WHERE state = ?1", from_state,
            to_state, at_ms);
  });
  if (!error.empty()) {
    spdlog::error("{}: marking {} missions {}: {}", impl_->path, from_state, to_state, error);
    return {};
  }
  return ids;
}

std::vector<std::pair<std::string, std::string>> Store::mission_states() const {
  using Rows = std::vector<std::pair<std::string, std::string>>;
  return impl_->read<Rows>("reading mission states", [&] {
    Stmt s = impl_->db.stmt("SELECT id, state FROM missions");
    Rows rows;
    while (s.step()) rows.emplace_back(s.text(0), s.text(1));
    return rows;
  });
}

}  // namespace unisat::db
