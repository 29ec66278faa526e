// The Cursor on Target push (`unisat serve --cot-push udp://HOST:PORT` or tcp://HOST:PORT):
// after every stored tick of a mission with a geodetic origin, its tracks' CoT events
// (api/formats/cot.h) go to one configured receiver (a TAK server, a ground station's CoT input).
// UDP: one datagram per event. TCP: one connection, events written one after the other,
// reconnected after a second when it breaks. Sending never blocks a mission: events are
// queued to the pusher's own thread, at most kQueueCap messages, the oldest dropped beyond
// (counted), and events produced while a TCP receiver is unreachable are dropped.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <variant>

namespace unisat::server {

class CotPush {
 public:
  static constexpr std::size_t kQueueCap = 4096;

  /// Parses `url` and starts the pusher's thread; an error message when the URL is not
  /// udp://HOST:PORT or tcp://HOST:PORT or the host does not resolve.
  static std::variant<std::unique_ptr<CotPush>, std::string> create(const std::string& url);
  ~CotPush();  ///< stops the thread; events still queued are dropped
  CotPush(const CotPush&) = delete;
  CotPush& operator=(const CotPush&) = delete;

  /// Queues each line of `events` (one CoT event per line) for sending. Any thread.
  void send(const std::string& events);

  std::uint64_t sent() const { return sent_.load(); }
  std::uint64_t dropped() const { return dropped_.load(); }
  const std::string& url() const { return url_; }

 private:
  struct Impl;
  CotPush() = default;
  std::unique_ptr<Impl> impl_;
  std::string url_;
  std::atomic<std::uint64_t> sent_{0}, dropped_{0};
};

}  // namespace unisat::server
