// The retention of MissionManager (server/runtime/mission_manager.h), on a thread of its own:
// --retain-days and --retain-missions delete ended missions; --retain-bytes removes the oldest
// finished, stopped or failed missions' particle rows, then whole missions, until the pages in
// use fit the budget. Every mission goes a few ticks a transaction, every removal is logged and
// counted for /metrics.
#include <spdlog/spdlog.h>

#include <algorithm>

#include "server/runtime/mission_manager.h"

namespace unisat::server {

namespace {

const std::vector<std::string> kEnded = {"finished", "stopped", "failed", "interrupted"};
/// What the byte budget may take: an interrupted mission can still be resumed, so it is kept.
const std::vector<std::string> kOver = {"finished", "stopped", "failed"};

std::string mib(std::int64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return buf;
}

bool active(const std::string& state) { return state == "draft" || state == "running" || state == "paused"; }

}  // namespace

void MissionManager::start_maintenance() {
  if (!options_.retain_age && !options_.retain_count && !options_.retain_bytes) return;
  std::lock_guard lock(m_);
  if (shut_down_ || maintenance_.joinable()) return;
  maintenance_ = std::thread([this] { maintenance_loop(); });
}

bool MissionManager::stopping() const {
  std::lock_guard lock(m_);
  return shut_down_;
}

void MissionManager::maintenance_loop() {
  for (;;) {
    apply_retention();
    std::unique_lock lock(m_);
    if (maintenance_cv_.wait_for(lock, options_.retention_period, [this] { return shut_down_; })) return;
  }
}

bool MissionManager::begin_retire(const std::string& id) {
  std::shared_ptr<MissionSession> gone;
  {
    std::lock_guard lock(m_);
    if (auto it = sessions_.find(id); it != sessions_.end()) {
      if (active(it->second->state())) return false;
      gone = it->second;
      sessions_.erase(it);
    }
    retiring_.insert(id);
  }
  if (gone) gone->close_streams();
  return true;
}

void MissionManager::end_retire(const std::string& id) {
  std::lock_guard lock(m_);
  retiring_.erase(id);
}

bool MissionManager::retire(const std::string& id, const std::vector<std::string>& states, const char* why) {
  if (!begin_retire(id)) {
    spdlog::info("retention: mission {} is active again: kept", id);
    return false;
  }
  std::int64_t rows = 0;
  int steps = 0;
  bool gone = false;
  while (!gone) {
    if (stopping()) {
      spdlog::info("retention: stopped by the shutdown in the middle of mission {} ({} rows deleted; it is "
                   "consistent, with fewer ticks, and the next pass deletes the rest)",
                   id, rows);
      break;
    }
    const db::RetentionStep step = store_.delete_mission_step(id, options_.retention_step_ticks, states);
    if (!step.error.empty()) {
      ++retention_.failures;
      spdlog::error("retention: deleting mission {} failed after {} rows: {}", id, rows, step.error);
      break;
    }
    if (step.refused) {
      spdlog::info("retention: mission {} is no longer in a state retention deletes (or is gone): kept", id);
      break;
    }
    rows += step.rows;
    ++steps;
    gone = step.done;
  }
  retention_.rows += static_cast<std::uint64_t>(rows);
  end_retire(id);
  if (gone) spdlog::info("retention: mission {} deleted ({}): {} rows in {} transactions", id, why, rows, steps);
  return gone;
}

bool MissionManager::strip_particles(const std::string& id, const std::vector<std::string>& states) {
  if (!begin_retire(id)) return false;
  std::int64_t rows = 0;
  int steps = 0;
  bool done = false;
  while (!done && !stopping()) {
    const db::RetentionStep step = store_.remove_particles_step(id, options_.retention_step_ticks, states);
    if (!step.error.empty()) {
      ++retention_.failures;
      spdlog::error("retention: removing the particle snapshots of mission {} failed after {} rows: {}", id, rows,
                    step.error);
      break;
    }
    if (step.refused) break;
    rows += step.rows;
    ++steps;
    done = step.done;
  }
  retention_.rows += static_cast<std::uint64_t>(rows);
  end_retire(id);
  if (done)
    spdlog::info("retention: particle snapshots of mission {} removed (--retain-bytes): {} rows in {} transactions; "
                 "its ticks, scans and events are kept",
                 id, rows, steps);
  return done;
}

std::vector<std::string> MissionManager::apply_retention() {
  std::vector<std::string> deleted;
  // By age, then by count (each mission counted once, under the first that takes it).
  for (int pass = 0; pass < 2 && !stopping(); ++pass) {
    db::RetentionPolicy p;
    p.states = kEnded;
    if (pass == 0 && options_.retain_age) p.older_than_ms = now_ms() - options_.retain_age->count();
    if (pass == 1) p.keep = options_.retain_count;
    std::string err;
    const auto ids = store_.prune_candidates(p, err);
    if (!err.empty()) {
      ++retention_.failures;
      spdlog::error("retention: choosing the missions to delete failed: {}", err);
      continue;
    }
    for (const auto& id : ids) {
      if (stopping()) break;
      if (retire(id, kEnded, pass == 0 ? "--retain-days" : "--retain-missions")) {
        ++(pass == 0 ? retention_.by_age : retention_.by_count);
        deleted.push_back(id);
      }
    }
  }
  if (options_.retain_bytes) {
    const std::int64_t budget = *options_.retain_bytes;
    // A mission is stripped or deleted once a pass: one that could not be is not tried again.
    std::set<std::string> stripped, dropped;
    while (!stopping()) {
      const std::int64_t used = store_.bytes_in_use();
      if (used <= budget) break;
      std::optional<std::string> strip, drop;
      for (const auto& [id, has_particles] : store_.missions_oldest_first(kOver)) {
        if (has_particles && !strip && !stripped.count(id)) strip = id;
        if (!drop && !dropped.count(id)) drop = id;
      }
      if (!strip && !drop) {
        spdlog::warn("retention: the database holds {} in use, over --retain-bytes {}, and no finished, stopped or "
                     "failed mission is left to remove (running, paused, interrupted and draft ones are kept)",
                     mib(used), mib(budget));
        break;
      }
      if (strip) {
        stripped.insert(*strip);
        spdlog::info("retention: {} in use, over --retain-bytes {}: removing the particle snapshots of the oldest "
                     "ended mission {}",
                     mib(used), mib(budget), *strip);
        if (strip_particles(*strip, kOver)) ++retention_.particle_removals;
      } else {
        dropped.insert(*drop);
        spdlog::info("retention: {} in use, over --retain-bytes {}, and no ended mission has particle snapshots "
                     "left: deleting the oldest ended mission {}",
                     mib(used), mib(budget), *drop);
        if (retire(*drop, kOver, "--retain-bytes")) {
          ++retention_.by_bytes;
          deleted.push_back(*drop);
        }
      }
    }
  }
  ++retention_.passes;
  if (!deleted.empty()) spdlog::info("retention: {} ended missions deleted in this pass", deleted.size());
  return deleted;
}

std::string MissionManager::retention_metrics() const {
  std::string out;
  out += metric_line("unisat_retention_passes_total", "counter", "Retention passes run (at start, then every period)",
                     static_cast<double>(retention_.passes.load()));
  out += "# HELP unisat_retention_missions_deleted_total Missions deleted by retention, by the option that took them\n"
         "# TYPE unisat_retention_missions_deleted_total counter\n";
  out += "unisat_retention_missions_deleted_total{reason=\"retain-days\"} " + std::to_string(retention_.by_age.load()) + "\n";
  out += "unisat_retention_missions_deleted_total{reason=\"retain-missions\"} " +
         std::to_string(retention_.by_count.load()) + "\n";
  out += "unisat_retention_missions_deleted_total{reason=\"retain-bytes\"} " + std::to_string(retention_.by_bytes.load()) +
         "\n";
  out += metric_line("unisat_retention_particle_removals_total", "counter",
                     "Ended missions whose particle snapshots --retain-bytes removed",
                     static_cast<double>(retention_.particle_removals.load()));
  out += metric_line("unisat_retention_rows_deleted_total", "counter", "Rows retention deleted",
                     static_cast<double>(retention_.rows.load()));
  out += metric_line("unisat_retention_failures_total", "counter", "Retention steps that failed (logged)",
                     static_cast<double>(retention_.failures.load()));
  return out;
}

}  // namespace unisat::server
