// The network front: one TCP port for HTTP/1.1 and WebSocket (Boost.Beast), a pool of I/O
// threads, limits on what a client may send, and clean shutdown. It knows nothing of
// missions: every HTTP request goes to the `http` handler, every WebSocket upgrade request
// to the `upgrade` handler (both in api/ terms).
//
// Limits (answered by the server itself, before any handler runs, as problem+json):
//  - a request target (path and query) over 8 KiB: 414; a header block over
//    `max_header_bytes` with a shorter target: 431; body over `max_body_bytes` (or the
//    request's own limit, `body_limit_for`): 413;
//  - a client that does not send a whole request within `read_timeout`: connection closed
//    (slow uploads, idle keep-alive);
//  - at most `max_connections` open connections; beyond that new ones are closed at once.
// Handlers run on the I/O thread that read the request and must not block; a handler that
// needs work elsewhere (a mission's strand) answers later through the Responder, from any
// thread. Keep-alive and pipelining: requests on one connection are answered in order.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "api/routes/http_message.h"
#include "api/routes/ws_connection.h"

namespace unisat::server {

struct HttpServerOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 8080;  ///< 0 = any free port (see HttpServer::port())
  int threads = 2;            ///< I/O threads
  std::size_t max_body_bytes = 4u << 20;
  /// Another body limit for some requests (e.g. mission imports), by method and target;
  /// 0 = max_body_bytes. Asked once the header is read.
  std::function<std::size_t(std::string_view method, std::string_view target)> body_limit_for;
  std::size_t max_header_bytes = 16u << 10;
  std::chrono::milliseconds read_timeout{30000};
  std::size_t max_connections = 1024;
  // WebSocket client queues (api/routes/ws_connection.h).
  std::size_t ws_event_cap = 1024;
  std::size_t ws_channel_depth = 64;  ///< pending frames per channel
  std::chrono::milliseconds ws_write_timeout{10000};
  std::size_t ws_max_message_bytes = 64u << 10;  ///< incoming commands
};

class HttpServer {
 public:
  using HttpHandler = std::function<void(api::HttpRequest, api::Responder)>;
  using UpgradeHandler = std::function<api::WsUpgrade(const api::HttpRequest&)>;

  HttpServer(HttpServerOptions options, HttpHandler http, UpgradeHandler upgrade);
  ~HttpServer();  ///< stop() and join
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// Binds and starts the I/O threads. Returns "" or the reason it could not bind.
  std::string start();
  /// The bound port (after start()).
  std::uint16_t port() const;
  /// Stops accepting, closes every connection (WebSockets with 1001 going away) and joins
  /// the I/O threads. Idempotent. Not from a handler (it joins the I/O threads). Answers and
  /// sends from other threads after this are no-ops; on_close runs for every WebSocket that
  /// was open (on this thread for those still open when the threads are joined).
  void stop();

  /// Open connections and WebSocket clients now (for /metrics).
  std::size_t connections() const;
  std::size_t websockets() const;
  /// Frames dropped by coalescing over all WebSocket clients since start.
  std::uint64_t dropped_frames() const;
  /// The most frames ever pending on one channel of one WebSocket client since start (never
  /// more than ws_channel_depth: the memory a slow client costs is bounded).
  std::size_t ws_frame_backlog_peak() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace unisat::server
