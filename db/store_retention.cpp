// Retention a few ticks at a time (db/store.h): the missions a policy would delete, the ended
// missions oldest first, and the two small steps (a mission's particle rows, a mission's last
// ticks) that the server's background retention repeats until a mission is gone.
#include "db/store.h"

#include <algorithm>
#include <optional>
#include <tuple>

#include "db/store_impl.h"
#include "db/store_rows.h"

namespace unisat::db {

using namespace detail;

namespace {

/// Inside a transaction: whether mission `id` exists and its state is one of `states`.
bool in_states(Db& db, const std::string& id, const std::vector<std::string>& states) {
  Stmt s = db.stmt("SELECT state FROM missions WHERE id = ?1", id);
  if (!s.step()) return false;
  const std::string state = s.text(0);
  return std::find(states.begin(), states.end(), state) != states.end();
}

/// One retention step in one transaction of `impl`'s, only while mission `id` is in one of
/// `states`: `body(db, step)` removes and counts; refused, with nothing written, otherwise.
template <class Impl, class Body>
RetentionStep step_in_states(Impl& impl, const std::string& id, const std::vector<std::string>& states, Body body) {
  RetentionStep r;
  bool allowed = true;
  r.error = impl.write([&] {
    allowed = in_states(impl.db, id, states);
    if (allowed) body(impl.db, r);
  });
  if (!r.error.empty()) return RetentionStep{r.error, 0, false, false};
  if (!allowed) {
    RetentionStep refused;
    refused.refused = true;
    return refused;
  }
  return r;
}

/// Where retention's step cuts a mission: the first t of its latest `max_ticks` distinct t in
/// the ticks or in the particle rows, or nothing when there are none; a step removes
/// everything from it on.
enum class CutOf { Ticks, Particles };
std::optional<int> latest_cut(Db& db, CutOf of, const std::string& id, int max_ticks) {
  Stmt s = of == CutOf::Ticks
               ? db.stmt("SELECT min(t) FROM (SELECT t FROM ticks WHERE mission_id = ?1 ORDER BY t DESC LIMIT ?2)",
                         id, std::max(1, max_ticks))
               : db.stmt("SELECT min(t) FROM (SELECT DISTINCT t FROM particles WHERE mission_id = ?1 "
                         "ORDER BY t DESC LIMIT ?2)",
                         id, std::max(1, max_ticks));
  if (s.step() && !s.is_null(0)) return s.i32(0);
  return std::nullopt;
}

}  // namespace

std::vector<std::string> Store::prune_candidates(const RetentionPolicy& p, std::string& error) const {
  error.clear();
  if (p.keep && *p.keep < 0) {
    error = "keep is negative (" + std::to_string(*p.keep) + ")";
    return {};
  }
  if (!p.older_than_ms && !p.keep) return {};
  std::lock_guard lock(impl_->mutex);
  try {
    return prunable(impl_->db, p);
  } catch (const Failure& f) {
    error = f.what;
    return {};
  }
}

std::vector<std::pair<std::string, bool>> Store::missions_oldest_first(const std::vector<std::string>& states) const {
  using Rows = std::vector<std::pair<std::string, bool>>;
  return impl_->read<Rows>("listing ended missions", [&] {
    Db& db = impl_->db;
    std::vector<std::tuple<std::int64_t, std::string, bool>> rows;
    Txn snapshot(db, false);
    for (const auto& state : states) {
      Stmt s = db.stmt(
          "SELECT updated_ms, id, EXISTS (SELECT 1 FROM particles p WHERE p.mission_id = m.id)"
          " FROM missions m WHERE state = ?1",
          state);
      while (s.step()) rows.emplace_back(s.i64(0), s.text(1), s.i64(2) != 0);
    }
    snapshot.commit();
    std::sort(rows.begin(), rows.end());
    Rows out;
    for (auto& [ms, id, has] : rows) out.emplace_back(std::move(id), has);
    return out;
  });
}

RetentionStep Store::remove_particles_step(const std::string& id, int max_ticks,
                                           const std::vector<std::string>& states) {
  return step_in_states(*impl_, id, states, [&](Db& db, RetentionStep& r) {
    // The latest ticks' rows first: a tick draws, for each label it lists in `clouds`, the last
    // cloud stored at or before it, so the ticks before a cut keep every row they draw, and
    // the ticks from the cut on list no cloud once their rows are gone.
    const std::optional<int> from = latest_cut(db, CutOf::Particles, id, max_ticks);
    if (from) {
      db.exec("DELETE FROM particles WHERE mission_id = ?1 AND t >= ?2", id, *from);
      r.rows = db.changes();
      db.exec("UPDATE ticks SET clouds = '' WHERE mission_id = ?1 AND t >= ?2 AND clouds != ''", id, *from);
    }
    Stmt left = db.stmt("SELECT EXISTS (SELECT 1 FROM particles WHERE mission_id = ?1)", id);
    r.done = !left.step() || left.i64(0) == 0;
  });
}

RetentionStep Store::delete_mission_step(const std::string& id, int max_ticks,
                                         const std::vector<std::string>& states) {
  return step_in_states(*impl_, id, states, [&](Db& db, RetentionStep& r) {
    // The smallest t of the last max_ticks ticks: everything from it on goes.
    const std::optional<int> from = latest_cut(db, CutOf::Ticks, id, max_ticks);
    std::optional<int> first;
    {
      Stmt s = db.stmt("SELECT t FROM ticks WHERE mission_id = ?1 ORDER BY t LIMIT 1", id);
      if (s.step()) first = s.i32(0);
    }
    if (!from || *from <= *first) {  // the last step: everything
      const std::int64_t before = db.scalar("SELECT total_changes()");
      delete_rows(db, id);
      r.rows = db.scalar("SELECT total_changes()") - before;
      r.done = true;
      return;
    }
    std::int64_t rows = 0;
    db.exec("DELETE FROM particles WHERE mission_id = ?1 AND t >= ?2", id, *from);
    rows += db.changes();
    db.exec("DELETE FROM scans WHERE mission_id = ?1 AND t >= ?2", id, *from);
    rows += db.changes();
    db.exec("DELETE FROM events WHERE mission_id = ?1 AND t >= ?2", id, *from);
    rows += db.changes();
    db.exec("DELETE FROM ticks WHERE mission_id = ?1 AND t >= ?2", id, *from);
    rows += db.changes();
    Stmt last = db.stmt("SELECT t FROM ticks WHERE mission_id = ?1 ORDER BY t DESC LIMIT 1", id);
    const int ticks = last.step() ? last.i32(0) + 1 : 0;
    db.exec("UPDATE missions SET ticks = ?2 WHERE id = ?1", id, ticks);
    r.rows = rows;
  });
}

}  // namespace unisat::db
