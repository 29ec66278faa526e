// What the connections of one HttpServer share: the options and handlers, the counters, the
// registry of open connections (so that stop() can close them), and the gate that turns a
// late call from another thread (a Responder, a WsConnection's send) into a no-op once the
// server stops, so that nothing is posted onto an io_context that is going away.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "server/http/http_server.h"

namespace unisat::server {

/// One open connection (HTTP or WebSocket) in the registry.
class Connection {
 public:
  virtual ~Connection() = default;
  /// From any thread: closes the connection on its strand (WebSockets with 1001).
  virtual void shutdown() = 0;
  /// After the I/O threads are joined: closes at once, from the calling thread.
  virtual void abandon() = 0;
};

/// Open while the server runs; calls from other threads hold `m` while they post.
struct Gate {
  std::mutex m;
  bool open = true;
};

class ServerCore {
 public:
  ServerCore(HttpServerOptions options, HttpServer::HttpHandler http,
             HttpServer::UpgradeHandler upgrade);

  const HttpServerOptions options;
  const HttpServer::HttpHandler http;
  const HttpServer::UpgradeHandler upgrade;
  const std::shared_ptr<Gate> gate = std::make_shared<Gate>();

  std::atomic<std::size_t> websockets{0};
  std::atomic<std::uint64_t> dropped_frames{0};
  std::atomic<std::size_t> frame_backlog_peak{0};

  /// "r-000001", "r-000002", ... unique per server.
  std::string next_request_id();
  /// Raises frame_backlog_peak to `n` if it is lower.
  void note_backlog(std::size_t n);

  // ---- the registry ----
  std::size_t connections() const { return connections_.load(); }
  /// False (and `c` is not added) once stop_accepting() was called.
  bool add(std::shared_ptr<Connection> c);
  /// Removes `c`; the caller must hold its own reference if it goes on running.
  void remove(Connection* c);
  /// `now` takes the place of `old` (an HTTP connection upgraded to a WebSocket); false (and
  /// only `old` removed) once stop_accepting() was called.
  bool replace(Connection* old, std::shared_ptr<Connection> now);
  /// From now on add() and replace() refuse; returns the open connections.
  std::vector<std::shared_ptr<Connection>> stop_accepting();
  std::vector<std::shared_ptr<Connection>> snapshot() const;
  /// Waits until no connection is open or `until`; true when none is.
  bool wait_empty(std::chrono::steady_clock::time_point until);

 private:
  std::atomic<std::uint64_t> requests_{0};
  std::atomic<std::size_t> connections_{0};
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::unordered_map<Connection*, std::shared_ptr<Connection>> open_;
  bool stopping_ = false;
};

}  // namespace unisat::server
