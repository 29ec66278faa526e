// A mission's stored history read back (db/store.h): its ticks by t (a range, one, the nearest
// in a direction, the range's ends), its scans, particle rows and events, for the views, the
// replays, the export and a resume; and check_mission, the consistency of those rows.
#include "db/store.h"

#include <spdlog/spdlog.h>

#include <functional>
#include <optional>
#include <utility>

#include "db/store_impl.h"
#include "db/store_rows.h"

namespace unisat::db {

using namespace detail;

namespace {

using Problems = std::vector<std::string>;

/// The mission's largest stored t, -1 without ticks.
int last_t(Db& db, const std::string& id) {
  Stmt s = db.stmt("SELECT t FROM ticks WHERE mission_id = ?1 ORDER BY t DESC LIMIT 1", id);
  return s.step() ? s.i32(0) : -1;
}

void check_tick_count(int ticks, int last, Problems& out) {
  if (ticks == last + 1) return;
  const std::string head = "missions.ticks is " + std::to_string(ticks) + ", but ";
  out.push_back(last < 0 ? head + "no tick is stored (so it should be 0)"
                         : head + "the last stored tick is " + std::to_string(last) +
                               " (so it should be " + std::to_string(last + 1) + ")");
}

/// One problem `before` t `after` for each t the statement yields in its first column.
void each_t(Stmt s, const char* before, const char* after, Problems& out) {
  while (s.step()) out.push_back(before + std::to_string(s.i32(0)) + after);
}

void check_orphan_particles(Db& db, const std::string& id, Problems& out) {
  Stmt s = db.stmt(
      "SELECT t, count(*) FROM particles p WHERE mission_id = ?1 AND NOT EXISTS"
      " (SELECT 1 FROM ticks k WHERE k.mission_id = ?1 AND k.t = p.t) GROUP BY t ORDER BY t",
      id);
  while (s.step()) {
    const std::int64_t rows = s.i64(1);
    out.push_back("particles of t " + std::to_string(s.i32(0)) + " belong to no stored tick (" +
                  std::to_string(rows) + (rows == 1 ? " row)" : " rows)"));
  }
}

void check_late_events(Db& db, const std::string& id, int last, Problems& out) {
  Stmt s =
      db.stmt("SELECT id, t FROM events WHERE mission_id = ?1 AND t > ?2 ORDER BY id", id, last);
  while (s.step()) {
    const std::string head =
        "event " + std::to_string(s.i64(0)) + " refers to t " + std::to_string(s.i32(1));
    out.push_back(last < 0 ? head + ", but no tick is stored"
                           : head + ", after the last stored tick " + std::to_string(last));
  }
}

/// check_mission() on one read snapshot; throws Failure when a read fails.
Problems mission_problems(Db& db, const std::string& id) {
  Txn snapshot(db, false);  // every check sees the same commit
  std::optional<int> ticks;
  {
    Stmt s = db.stmt("SELECT ticks FROM missions WHERE id = ?1", id);
    if (s.step()) ticks = s.i32(0);
  }
  if (!ticks) return {"no such mission"};
  const int last = last_t(db, id);
  Problems out;
  check_tick_count(*ticks, last, out);
  each_t(db.stmt("SELECT t FROM ticks k WHERE mission_id = ?1 AND NOT EXISTS"
                 " (SELECT 1 FROM scans s WHERE s.mission_id = ?1 AND s.t = k.t) ORDER BY t",
                 id),
         "tick ", " has no scan", out);
  each_t(db.stmt("SELECT t FROM scans s WHERE mission_id = ?1 AND NOT EXISTS"
                 " (SELECT 1 FROM ticks k WHERE k.mission_id = ?1 AND k.t = s.t) ORDER BY t",
                 id),
         "scan ", " has no tick", out);
  check_orphan_particles(db, id, out);
  check_late_events(db, id, last, out);
  each_t(db.stmt("SELECT t FROM ticks WHERE mission_id = ?1 AND length(json) = 0 ORDER BY t", id),
         "tick ", " has an empty JSON text", out);
  snapshot.commit();
  return out;
}

}  // namespace

std::vector<TickRow> Store::ticks(const std::string& mission_id, int from, int to,
                                  int limit) const {
  using Rows = std::vector<TickRow>;
  if (limit <= 0 || from > to) return {};
  return impl_->read<Rows>("reading ticks", [&] {
    Stmt s = impl_->db.stmt(
        "SELECT " UNISAT_TICK_COLUMNS
        " FROM ticks WHERE mission_id = ?1 AND t BETWEEN ?2 AND ?3 ORDER BY t LIMIT ?4",
        mission_id, from, to, limit);
    Rows rows;
    while (s.step()) rows.push_back(tick_from(s));
    return rows;
  });
}

void Store::for_each_tick(const std::string& mission_id, int from, int to,
                          const std::function<bool(const TickRow&)>& fn) const {
  constexpr int kPage = 128;
  while (from <= to) {
    const auto rows = ticks(mission_id, from, to, kPage);
    for (const auto& r : rows)
      if (!fn(r)) return;
    if (static_cast<int>(rows.size()) < kPage || rows.back().t == to) break;
    from = rows.back().t + 1;
  }
}

std::optional<TickRow> Store::tick(const std::string& mission_id, int t) const {
  return impl_->read<std::optional<TickRow>>("reading a tick", [&]() -> std::optional<TickRow> {
    Stmt s =
        impl_->db.stmt("SELECT " UNISAT_TICK_COLUMNS " FROM ticks WHERE mission_id = ?1 AND t = ?2",
                       mission_id, t);
    if (!s.step()) return std::nullopt;
    return tick_from(s);
  });
}

std::optional<TickRow> Store::next_tick(const std::string& mission_id, int t, bool forward) const {
  return impl_->read<std::optional<TickRow>>("seeking a tick", [&]() -> std::optional<TickRow> {
    // One fixed statement per direction, each one seek into the primary key (mission_id, t).
    Db& db = impl_->db;
    Stmt s = forward ? db.stmt("SELECT " UNISAT_TICK_COLUMNS
                               " FROM ticks WHERE mission_id = ?1 AND t >= ?2 ORDER BY t LIMIT 1",
                               mission_id, t)
                     : db.stmt("SELECT " UNISAT_TICK_COLUMNS
                               " FROM ticks WHERE mission_id = ?1 AND t <= ?2"
                               " ORDER BY t DESC LIMIT 1",
                               mission_id, t);
    if (!s.step()) return std::nullopt;
    return tick_from(s);
  });
}

std::optional<std::pair<int, int>> Store::tick_range(const std::string& mission_id) const {
  using Range = std::optional<std::pair<int, int>>;
  return impl_->read<Range>("reading the tick range", [&]() -> Range {
    // One statement, so both ends come from the same commit; each end is one index seek.
    Stmt s = impl_->db.stmt(
        "SELECT (SELECT t FROM ticks WHERE mission_id = ?1 ORDER BY t LIMIT 1),"
        " (SELECT t FROM ticks WHERE mission_id = ?1 ORDER BY t DESC LIMIT 1)",
        mission_id);
    if (!s.step() || s.is_null(0)) return std::nullopt;
    return std::make_pair(s.i32(0), s.i32(1));
  });
}

std::vector<ScanRow> Store::scans(const std::string& mission_id) const {
  using Rows = std::vector<ScanRow>;
  return impl_->read<Rows>("reading scans", [&] {
    Stmt s =
        impl_->db.stmt("SELECT t, json FROM scans WHERE mission_id = ?1 ORDER BY t", mission_id);
    Rows rows;
    while (s.step()) rows.push_back(ScanRow{s.i32(0), s.text(1)});
    return rows;
  });
}

std::vector<ParticleRow> Store::particles(const std::string& mission_id, int t) const {
  using Rows = std::vector<ParticleRow>;
  return impl_->read<Rows>("reading particles", [&] {
    Stmt s = impl_->db.stmt(
        "SELECT label, count, blob FROM particles WHERE mission_id = ?1 AND t = ?2 ORDER BY label",
        mission_id, t);
    Rows rows;
    while (s.step()) rows.push_back(ParticleRow{s.text(0), s.i32(1), s.blob(2)});
    return rows;
  });
}

std::vector<EventRow> Store::events(const std::string& mission_id) const {
  using Rows = std::vector<EventRow>;
  return impl_->read<Rows>("reading events", [&] {
    Stmt s = impl_->db.stmt(
        "SELECT id, t, at_ms, kind, json FROM events WHERE mission_id = ?1 ORDER BY id",
        mission_id);
    Rows rows;
    while (s.step())
      rows.push_back(
          EventRow{s.i64(0), s.is_null(1) ? -1 : s.i32(1), s.i64(2), s.text(3), s.text(4)});
    return rows;
  });
}

std::vector<std::string> Store::check_mission(const std::string& mission_id) const {
  return impl_->read<Problems>("checking a mission", [&] {
    try {
      return mission_problems(impl_->db, mission_id);
    } catch (const Failure& e) {
      // Not read()'s empty answer, which would claim a consistent mission.
      spdlog::error("{}: checking mission {}: {}", impl_->path, mission_id, e.what);
      return Problems{e.what};
    }
  });
}

}  // namespace unisat::db
