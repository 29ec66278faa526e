// A mission's stored history read back (db/store.h): its ticks by t (a range, one, the nearest
// in a direction, the range's ends), its scans, particle rows and events, for the views, the
// replays, the export and a resume; and check_mission, the consistency of those rows.
#include "db/store.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <functional>
#include <optional>
#include <utility>

#include "db/store_impl.h"
#include "db/packed_text.h"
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

/// The labels of a ticks.clouds text.
std::vector<std::string> split_labels(const std::string& list) {
  std::vector<std::string> out;
  for (std::size_t at = 0; at < list.size();) {
    const std::size_t end = std::min(list.find(' ', at), list.size());
    if (end > at) out.push_back(list.substr(at, end - at));
    at = end + 1;
  }
  return out;
}

/// Every label a tick lists in ticks.clouds has a cloud stored at or before it.
void check_cloud_labels(Db& db, const std::string& id, Problems& out) {
  std::vector<std::pair<int, std::string>> ticks;
  {
    Stmt s = db.stmt("SELECT t, clouds FROM ticks WHERE mission_id = ?1 AND clouds != '' ORDER BY t", id);
    while (s.step()) ticks.emplace_back(s.i32(0), s.text(1));
  }
  for (const auto& [t, list] : ticks)
    for (const auto& label : split_labels(list)) {
      Stmt s = db.stmt("SELECT 1 FROM particles WHERE mission_id = ?1 AND label = ?2 AND t <= ?3 LIMIT 1", id, label, t);
      if (!s.step())
        out.push_back("tick " + std::to_string(t) + " has a cloud of " + label + ", but none is stored at or before it");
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
  check_cloud_labels(db, id, out);
  check_late_events(db, id, last, out);
  each_t(db.stmt("SELECT t FROM ticks WHERE mission_id = ?1 AND length(json) = 0 ORDER BY t", id),
         "tick ", " has an empty JSON text", out);
  snapshot.commit();
  return out;
}

}  // namespace

TickRow Store::Impl::unpacked(const std::string& mission_id, StoredTick&& st) const {
  TickRow r = std::move(st.row);
  if (st.packed.packed.empty() && !st.packed.ref_t) return r;  // the empty text, or text before version 3
  // The chain back to a message packed alone, or to the one last read.
  std::vector<std::pair<int, PackedTick>> chain;
  chain.emplace_back(r.t, std::move(st.packed));
  std::string text;
  while (chain.back().second.ref_t) {
    const int ref = *chain.back().second.ref_t;
    if (auto c = last_read.find(mission_id); c != last_read.end() && c->second.first == ref) {
      text = c->second.second;
      break;
    }
    if (chain.size() > static_cast<std::size_t>(4 * kChain))
      fail("tick " + std::to_string(r.t) + ": its message's chain is longer than " + std::to_string(4 * kChain),
           SQLITE_CORRUPT);
    Stmt s = db.stmt("SELECT json, ref_t FROM ticks WHERE mission_id = ?1 AND t = ?2", mission_id, ref);
    if (!s.step() || !s.is_blob(0))
      fail("tick " + std::to_string(chain.back().first) + ": the tick its message is packed against (" +
               std::to_string(ref) + ") is missing",
           SQLITE_CORRUPT);
    PackedTick p{s.blob(0), s.is_null(1) ? std::nullopt : std::optional<int>(s.i32(1))};
    chain.emplace_back(ref, std::move(p));
  }
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    auto next = unpack_text(it->second.packed, it->second.ref_t ? text : std::string());
    if (!next) fail("tick " + std::to_string(it->first) + ": its stored message cannot be unpacked", SQLITE_CORRUPT);
    text = std::move(*next);
  }
  r.json = text;
  if (last_read.size() >= 64) last_read.clear();  // a text each: keep it to the missions read lately
  last_read[mission_id] = {r.t, std::move(text)};
  return r;
}

std::vector<TickRow> Store::ticks(const std::string& mission_id, int from, int to,
                                  int limit) const {
  using Rows = std::vector<TickRow>;
  if (limit <= 0 || from > to) return {};
  return impl_->read<Rows>("reading ticks", [&] {
    Stmt s = impl_->db.stmt(
        "SELECT " UNISAT_TICK_READ_COLUMNS
        " FROM ticks WHERE mission_id = ?1 AND t BETWEEN ?2 AND ?3 ORDER BY t LIMIT ?4",
        mission_id, from, to, limit);
    Rows rows;
    while (s.step()) rows.push_back(impl_->unpacked(mission_id, tick_from(s)));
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
        impl_->db.stmt("SELECT " UNISAT_TICK_READ_COLUMNS " FROM ticks WHERE mission_id = ?1 AND t = ?2",
                       mission_id, t);
    if (!s.step()) return std::nullopt;
    return impl_->unpacked(mission_id, tick_from(s));
  });
}

std::optional<TickRow> Store::next_tick(const std::string& mission_id, int t, bool forward) const {
  return impl_->read<std::optional<TickRow>>("seeking a tick", [&]() -> std::optional<TickRow> {
    // One fixed statement per direction, each one seek into the primary key (mission_id, t).
    Db& db = impl_->db;
    Stmt s = forward ? db.stmt("SELECT " UNISAT_TICK_READ_COLUMNS
                               " FROM ticks WHERE mission_id = ?1 AND t >= ?2 ORDER BY t LIMIT 1",
                               mission_id, t)
                     : db.stmt("SELECT " UNISAT_TICK_READ_COLUMNS
                               " FROM ticks WHERE mission_id = ?1 AND t <= ?2"
                               " ORDER BY t DESC LIMIT 1",
                               mission_id, t);
    if (!s.step()) return std::nullopt;
    return impl_->unpacked(mission_id, tick_from(s));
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

namespace {

std::vector<std::string> labels_at(Db& db, const std::string& mission_id, int t) {
  Stmt s = db.stmt("SELECT clouds FROM ticks WHERE mission_id = ?1 AND t = ?2", mission_id, t);
  return s.step() ? split_labels(s.text(0)) : std::vector<std::string>{};
}

}  // namespace

std::vector<ParticleRow> Store::particles(const std::string& mission_id, int t) const {
  using Rows = std::vector<ParticleRow>;
  return impl_->read<Rows>("reading particles", [&] {
    Db& db = impl_->db;
    Txn snapshot(db, false);  // the labels and their clouds from one commit
    Rows rows;
    for (const auto& label : labels_at(db, mission_id, t)) {
      // One seek into particles_by_label: the label's last cloud at or before t.
      Stmt s = db.stmt(
          "SELECT count, blob, t FROM particles WHERE mission_id = ?1 AND label = ?2 AND t <= ?3"
          " ORDER BY t DESC LIMIT 1",
          mission_id, label, t);
      if (s.step()) rows.push_back(ParticleRow{label, s.i32(0), unpacked_blob(s.blob(1), label, s.i32(2)), s.i32(2)});
    }
    snapshot.commit();
    return rows;
  });
}

std::vector<ParticleRow> Store::stored_particles(const std::string& mission_id, int t) const {
  using Rows = std::vector<ParticleRow>;
  return impl_->read<Rows>("reading particles", [&] {
    Stmt s = impl_->db.stmt(
        "SELECT label, count, blob FROM particles WHERE mission_id = ?1 AND t = ?2 ORDER BY label",
        mission_id, t);
    Rows rows;
    while (s.step()) rows.push_back(ParticleRow{s.text(0), s.i32(1), unpacked_blob(s.blob(2), s.text(0), t), t});
    return rows;
  });
}

std::vector<std::string> Store::cloud_labels(const std::string& mission_id, int t) const {
  using Labels = std::vector<std::string>;
  return impl_->read<Labels>("reading a tick's clouds", [&] { return labels_at(impl_->db, mission_id, t); });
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
