#include "server/runtime/tick_watchdog.h"

namespace unisat::server {

TickWatchdog::TickWatchdog() : thread_([this] { run(); }) {}

TickWatchdog::~TickWatchdog() {
  {
    std::lock_guard lock(m_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

std::uint64_t TickWatchdog::arm(std::atomic<bool>* flag, std::atomic<bool>* fired, Clock::time_point deadline) {
  std::uint64_t id;
  {
    std::lock_guard lock(m_);
    id = next_id_++;
    armed_.emplace(id, Entry{flag, fired, deadline});
  }
  cv_.notify_all();
  return id;
}

void TickWatchdog::disarm(std::uint64_t id) {
  std::lock_guard lock(m_);
  armed_.erase(id);
}

void TickWatchdog::run() {
  std::unique_lock lock(m_);
  while (!stop_) {
    auto next = Clock::time_point::max();
    const auto now = Clock::now();
    for (auto it = armed_.begin(); it != armed_.end();) {
      if (it->second.deadline <= now) {
        if (it->second.fired) it->second.fired->store(true);
        it->second.flag->store(true);
        it = armed_.erase(it);
      } else {
        next = std::min(next, it->second.deadline);
        ++it;
      }
    }
    if (next == Clock::time_point::max())
      cv_.wait(lock);
    else
      cv_.wait_until(lock, next);
  }
}

}  // namespace unisat::server
