// The tick deadline (--tick-timeout): one thread that sets a tick's cancel flag when the
// tick is still running at its deadline. A mission's strand arms it before a tick and disarms
// it after; the engine's loops read the flag (engine/core/cancel.h), so a tick past its
// deadline stops within one of their checks and the worker is free.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <thread>

namespace unisat::server {

class TickWatchdog {
 public:
  using Clock = std::chrono::steady_clock;

  TickWatchdog();
  ~TickWatchdog();
  TickWatchdog(const TickWatchdog&) = delete;
  TickWatchdog& operator=(const TickWatchdog&) = delete;

  /// Sets `*flag` (and `*fired`, when given) at `deadline` unless disarmed first. The flags
  /// must outlive the arming. Returns the arming's id.
  std::uint64_t arm(std::atomic<bool>* flag, std::atomic<bool>* fired, Clock::time_point deadline);
  /// Forgets an arming; after it returns the flags are not touched for it any more.
  void disarm(std::uint64_t id);

 private:
  struct Entry {
    std::atomic<bool>* flag;
    std::atomic<bool>* fired;
    Clock::time_point deadline;
  };
  void run();

  std::mutex m_;
  std::condition_variable cv_;
  std::map<std::uint64_t, Entry> armed_;
  std::uint64_t next_id_ = 1;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace unisat::server
