// The database's integrity check in the background (db/integrity.h), started after the server
// listens (`unisat serve --db-check quick|full|off`): the API answers meanwhile, /readyz says
// "checking" with the progress, then "ready" or "corrupt" with SQLite's findings, which are
// also logged (as errors) and counted in /metrics. A corrupt file is not closed: the server
// goes on serving what it can read, and a write that meets a broken page fails as any write
// error does (the tick is reported, nothing stored is lost). Cancelled at shutdown.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "db/integrity.h"

namespace unisat::server {

class DbChecker {
 public:
  enum class State { Off, Checking, Ok, Corrupt, Failed };

  DbChecker() = default;
  ~DbChecker();
  DbChecker(const DbChecker&) = delete;
  DbChecker& operator=(const DbChecker&) = delete;

  /// Starts the check of `path` on a thread of its own (once).
  void start(const std::string& path, db::CheckMode mode);
  /// Cancels a check in progress (at once, sqlite3_interrupt) and joins its thread.
  void stop();

  State state() const;
  /// {"state": "off"|"checking"|"ok"|"corrupt"|"failed", "mode", "pages_read", "page_count",
  /// "progress" (0..1), "seconds", "problems" (at most 10 of them), "problem_count", "error"}.
  nlohmann::json status() const;
  /// The unisat_db_check_* lines of /metrics.
  std::string metrics() const;

  static const char* name(State s);

 private:
  void run(std::string path, db::CheckMode mode);

  mutable std::mutex m_;
  State state_ = State::Off;
  db::CheckMode mode_ = db::CheckMode::Quick;
  db::CheckReport report_;
  std::atomic<std::int64_t> pages_read_{0}, page_count_{0};
  db::CheckCancel cancel_;
  std::thread thread_;
};

}  // namespace unisat::server
