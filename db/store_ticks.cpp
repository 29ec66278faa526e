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
  return impl_->write([&] {
    Db& db = impl_->db;
    db.exec("UPDATE missions SET ticks = ?2, updated_ms = ?3 WHERE id = ?1", w.mission_id, k.t + 1,
            k.at_ms);
    if (db.changes() == 0) fail("no such mission");
    insert_tick(db, w.mission_id, k);
    if (w.scan) insert_scan(db, w.mission_id, *w.scan);
    insert_particles(db, w.mission_id, k.t, w.particles);
    for (const auto& e : w.events) insert_event(db, w.mission_id, e);
  });
}

std::string Store::add_event(const std::string& mission_id, const EventRow& e) {
  return impl_->write([&] { insert_event(impl_->db, mission_id, e); });
}

}  // namespace unisat::db
