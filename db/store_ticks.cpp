// A running mission's writes to the store (db/store.h): each tick with its scan, particles,
// events and the mission's tick count in one transaction, and the events between ticks.
#include "db/store.h"

#include "db/store_impl.h"
#include "db/store_rows.h"

namespace unisat::db {

using namespace detail;

std::string Store::write_tick(const TickWrite& w) {
  if (std::string problem = blob_problem(w.particles); !problem.empty()) return problem;
  const TickRow& k = w.tick;
  ChainEnd end;
  const std::string error = impl_->write([&] {
    Db& db = impl_->db;
    db.exec("UPDATE missions SET ticks = ?2, updated_ms = ?3 WHERE id = ?1", w.mission_id, k.t + 1,
            k.at_ms);
    if (db.changes() == 0) fail("no such mission");
    if (auto it = impl_->chain_ends.find(w.mission_id); it != impl_->chain_ends.end()) end = it->second;
    insert_tick(db, w.mission_id, k, pack_tick(k, end), cloud_list(w.clouds, w.particles));
    if (w.scan) insert_scan(db, w.mission_id, *w.scan);
    insert_particles(db, w.mission_id, k.t, w.particles);
    for (const auto& e : w.events) insert_event(db, w.mission_id, e);
  });
  std::lock_guard lock(impl_->mutex);
  if (error.empty()) {
    if (impl_->chain_ends.size() >= 64 && !impl_->chain_ends.count(w.mission_id)) impl_->chain_ends.clear();
    impl_->chain_ends[w.mission_id] = std::move(end);
  }
  else impl_->chain_ends.erase(w.mission_id);  // the next tick packs alone
  return error;
}

std::string Store::add_event(const std::string& mission_id, const EventRow& e) {
  return impl_->write([&] { insert_event(impl_->db, mission_id, e); });
}

}  // namespace unisat::db
