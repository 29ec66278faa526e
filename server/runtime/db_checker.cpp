#include "server/runtime/db_checker.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "server/telemetry/metrics.h"

namespace unisat::server {

DbChecker::~DbChecker() { stop(); }

const char* DbChecker::name(State s) {
  switch (s) {
    case State::Off: return "off";
    case State::Checking: return "checking";
    case State::Ok: return "ok";
    case State::Corrupt: return "corrupt";
    case State::Failed: return "failed";
  }
  return "off";
}

void DbChecker::start(const std::string& path, db::CheckMode mode) {
  std::lock_guard lock(m_);
  if (thread_.joinable()) return;
  state_ = State::Checking;
  mode_ = mode;
  thread_ = std::thread([this, path, mode] { run(path, mode); });
}

void DbChecker::stop() {
  cancel_.cancel();
  std::thread t;
  {
    std::lock_guard lock(m_);
    t.swap(thread_);
  }
  if (t.joinable()) t.join();
}

void DbChecker::run(std::string path, db::CheckMode mode) {
  spdlog::info("db check: {} check of {} started in the background (the API answers meanwhile)",
               db::to_string(mode), path);
  auto last_log = std::chrono::steady_clock::now();
  db::CheckReport r = db::check_database(path, mode, [&](std::int64_t read, std::int64_t total) {
    pages_read_ = read;
    page_count_ = total;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_log > std::chrono::seconds(30)) {
      last_log = now;
      spdlog::info("db check: {} of {} pages read ({:.0f}%)", read, total,
                   total > 0 ? 100.0 * static_cast<double>(read) / static_cast<double>(total) : 0.0);
    }
    return true;
  }, &cancel_);
  pages_read_ = r.pages_read;
  if (r.page_count > 0) page_count_ = r.page_count;
  State st = State::Ok;
  if (!r.ran()) {
    st = State::Failed;
    if (cancel_.cancelled())
      spdlog::info("db check: {}", r.error);
    else
      spdlog::error("db check: could not check: {}", r.error);
  } else if (!r.problems.empty()) {
    st = State::Corrupt;
    spdlog::error("db check: {} is CORRUPT: {} problem{} found by the {} check in {:.1f} s (the server goes on "
                  "serving what it can read; `unisat db check {}` for the full list)",
                  path, r.problems.size(), r.problems.size() == 1 ? "" : "s", db::to_string(mode), r.seconds, path);
    for (std::size_t i = 0; i < std::min<std::size_t>(r.problems.size(), 10); ++i)
      spdlog::error("db check: {}", r.problems[i]);
  } else {
    spdlog::info("db check: {} is sound ({} check of {} pages in {:.1f} s)", path, db::to_string(mode),
                 r.page_count, r.seconds);
  }
  std::lock_guard lock(m_);
  report_ = std::move(r);
  state_ = st;
}

DbChecker::State DbChecker::state() const {
  std::lock_guard lock(m_);
  return state_;
}

nlohmann::json DbChecker::status() const {
  std::lock_guard lock(m_);
  nlohmann::json j{{"state", name(state_)}};
  if (state_ == State::Off) return j;
  const std::int64_t read = pages_read_, total = page_count_;
  j["mode"] = db::to_string(mode_);
  j["pages_read"] = read;
  j["page_count"] = total;
  j["progress"] = state_ == State::Checking ? (total > 0 ? std::min(1.0, static_cast<double>(read) / total) : 0.0) : 1.0;
  if (state_ == State::Checking) return j;
  j["seconds"] = report_.seconds;
  j["problem_count"] = report_.problems.size();
  nlohmann::json problems = nlohmann::json::array();
  for (std::size_t i = 0; i < std::min<std::size_t>(report_.problems.size(), 10); ++i)
    problems.push_back(report_.problems[i]);
  j["problems"] = std::move(problems);
  if (!report_.error.empty()) j["error"] = report_.error;
  return j;
}

std::string DbChecker::metrics() const {
  State st;
  std::size_t problems = 0;
  {
    std::lock_guard lock(m_);
    st = state_;
    problems = report_.problems.size();
  }
  std::string out = "# HELP unisat_db_check_state The background integrity check (--db-check): 1 for its state\n"
                    "# TYPE unisat_db_check_state gauge\n";
  for (State s : {State::Off, State::Checking, State::Ok, State::Corrupt, State::Failed})
    out += std::string("unisat_db_check_state{state=\"") + name(s) + "\"} " + (s == st ? "1" : "0") + "\n";
  out += metric_line("unisat_db_check_pages_read", "gauge", "Pages the integrity check has read",
                     static_cast<double>(pages_read_.load()));
  out += metric_line("unisat_db_check_problems", "gauge", "Problems the integrity check found (0 until it ends)",
                     static_cast<double>(problems));
  return out;
}

}  // namespace unisat::server
