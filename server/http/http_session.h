// One HTTP/1.1 connection: reads requests with the server's limits, hands each to the handler
// with a Responder, and writes the answers in request order (a handler may answer later from
// any thread; the Responder posts back onto this connection's strand). Reading runs ahead of
// the answers by at most kMaxPipeline requests. An accepted WebSocket upgrade hands the socket
// to a WsSession once every earlier answer has been written.
//
// The read deadline: while the server waits for the client (no answer pending) the client has
// read_timeout to send a whole request, counted from when the wait began, not per byte; while
// answers are pending the client waits for us and no read deadline runs. A write must complete
// within read_timeout too.
//
// Closing after a last answer (Connection: close, 413, 431, 400): our side is shut down and
// what the client still sends is discarded for a short linger, so that it reads the answer
// rather than a reset.
#pragma once

#include <array>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "api/routes/http_message.h"
#include "api/routes/ws_connection.h"
#include "server/http/server_core.h"

namespace unisat::server {

class HttpSession : public Connection, public std::enable_shared_from_this<HttpSession> {
 public:
  static constexpr std::size_t kMaxPipeline = 16;

  HttpSession(ServerCore& core, boost::asio::ip::tcp::socket socket);
  /// Starts reading (on the strand).
  void start();
  void shutdown() override;
  void abandon() override;
  /// From a Responder, any thread: the answer to request number `seq` of this connection.
  void deliver(std::uint64_t seq, api::HttpResponse response);

 private:
  using Response = boost::beast::http::response<boost::beast::http::string_body>;
  using Request = boost::beast::http::request<boost::beast::http::string_body>;

  struct Slot {
    std::uint64_t seq = 0;
    std::string request_id;
    unsigned version = 11;
    bool keep_alive = true;
    bool head = false;
    std::optional<Response> response;  // until it is written
    bool written = false;
    // An accepted upgrade, waiting for the earlier answers.
    std::optional<api::WsHandlers> upgrade;
    Request upgrade_request;
  };

  void do_read();
  /// The header is in: sets the route's body limit, then reads the body.
  void on_header(boost::beast::error_code ec);
  void on_read(boost::beast::error_code ec);
  void on_read_error(boost::beast::error_code ec);
  void dispatch();
  Slot& push_slot(std::string request_id, unsigned version, bool keep_alive, bool head);
  void call_http(api::HttpRequest request, std::uint64_t seq);
  void call_upgrade(api::HttpRequest request, std::uint64_t seq);
  api::Responder make_responder(std::uint64_t seq, const std::string& request_id);
  void on_response(std::uint64_t seq, api::HttpResponse response);
  void do_write();
  void on_write(boost::beast::error_code ec);
  void hand_over();

  void arm_deadline(std::chrono::steady_clock::duration d);
  void disarm_deadline();
  void on_deadline(boost::beast::error_code ec);
  void close_gracefully();
  void drain();
  void close_now();

  ServerCore& core_;
  boost::asio::any_io_executor ex_;  // the connection's strand
  boost::beast::tcp_stream stream_;
  boost::asio::steady_timer deadline_;
  boost::beast::flat_buffer buffer_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
  std::size_t body_limit_ = 0;  // of the request being read
  std::deque<Slot> pending_;  // in request order, answered or not
  std::uint64_t next_seq_ = 0;
  std::string remote_;
  std::array<char, 4096> discard_{};

  bool reading_ = false;
  bool writing_ = false;
  bool read_done_ = false;  // no further request will be read
  bool closing_ = false;    // answers are no longer written
  bool draining_ = false;   // our side is shut down; discarding what the client still sends
  bool finished_ = false;   // socket closed (or handed over) and out of the registry
};

}  // namespace unisat::server
