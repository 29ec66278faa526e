// One accepted WebSocket: the handshake, the read loop that feeds on_text, and the bounded
// outgoing queues of api/routes/ws_connection.h. The route handlers never hold this object: on_open
// gets a WsConnection handle that reaches the session through a weak pointer and the server's
// gate, so a handle kept after the connection or the server is gone is harmless.
//
// Outgoing messages go out in the order they were sent, one write in flight at a time: the
// next is the oldest pending event or frame over all queues. The queues are guarded by a
// mutex so that send_* from any thread enqueues (and drops) at once, and posts onto the strand
// only to wake an idle writer.
//
// Closing: a close we start (the handle's close(), event cap, write timeout, server stop)
// stops the queues, sends the close frame behind the write in flight, and tears the socket
// down if the close has not completed within a grace period. on_close runs once, after the
// socket is closed, when on_open ran.
#pragma once

#include <atomic>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "api/routes/ws_connection.h"
#include "server/http/server_core.h"

namespace unisat::server {

/// What a WsConnection handle reads without reaching the session.
struct WsShared {
  std::atomic<bool> open{false};
  std::atomic<std::uint64_t> dropped{0};
};

class WsSession : public Connection, public std::enable_shared_from_this<WsSession> {
 public:
  using Request = boost::beast::http::request<boost::beast::http::string_body>;

  WsSession(ServerCore& core, boost::beast::tcp_stream stream, Request request,
            api::WsHandlers handlers, std::string request_id);
  /// Accepts the handshake (on the strand).
  void start();
  void shutdown() override;
  void abandon() override;

  // From the handle, any thread (the caller holds the gate).
  void enqueue_event(std::string text);
  void enqueue_frame(int channel, std::string payload, bool binary);
  void request_close(std::uint16_t code, std::string reason);

 private:
  struct Item {
    std::uint64_t seq = 0;
    std::string payload;
    bool binary = false;
  };

  void on_accept(boost::beast::error_code ec);
  void do_read();
  void on_read(boost::beast::error_code ec);
  bool pick_locked(Item& out);
  void clear_locked();
  void wake_locked();
  void write_next();
  void on_write(boost::beast::error_code ec);
  void begin_close(std::uint16_t code, std::string reason, std::chrono::milliseconds grace);
  void teardown();
  void finish(boost::beast::error_code ec);

  ServerCore& core_;
  boost::asio::any_io_executor ex_;  // the connection's strand
  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  Request request_;
  api::WsHandlers handlers_;
  const std::string request_id_;
  const std::shared_ptr<WsShared> shared_ = std::make_shared<WsShared>();
  boost::beast::flat_buffer rbuf_;
  boost::asio::steady_timer write_timer_;
  boost::asio::steady_timer close_timer_;
  Item inflight_;
  std::uint64_t write_gen_ = 0;

  // Strand only.
  bool opened_ = false;         // on_open ran
  bool writing_ = false;        // a message write is in flight
  bool close_started_ = false;  // we sent (or queued) a close frame
  bool finished_ = false;

  // Guarded by qm_.
  std::mutex qm_;
  std::deque<Item> events_;
  std::map<int, std::deque<Item>> frames_;
  std::uint64_t next_seq_ = 0;
  bool stopped_ = false;  // no more messages are queued or written
  bool awake_ = false;    // the writer is running or a wake-up is posted
};

}  // namespace unisat::server
