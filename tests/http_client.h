// Synchronous HTTP and WebSocket clients for the tests (Boost.Beast), with a deadline on every
// operation so that a test never hangs (a timeout throws std::runtime_error), and raw-socket
// helpers for tests that send bytes by hand (slow uploads, malformed or pipelined requests).
#pragma once

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

namespace unisat::test {

/// How long any one client operation may take.
inline constexpr std::chrono::milliseconds kClientTimeout{10000};

struct HttpReply {
  int status = 0;
  std::map<std::string, std::string> headers;  ///< names in lower case
  std::string body;

  nlohmann::json json() const { return nlohmann::json::parse(body); }
  /// The header's value or "" (`name` in lower case).
  std::string header(const std::string& name) const {
    const auto it = headers.find(name);
    return it == headers.end() ? std::string() : it->second;
  }
};

namespace client_detail {

namespace net = boost::asio;
namespace beast = boost::beast;
using Clock = std::chrono::steady_clock;

inline std::string lower(beast::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

/// Runs `ioc` until `done` or `deadline`; false when the deadline passed first.
inline bool run_until(net::io_context& ioc, const bool& done, Clock::time_point deadline) {
  if (ioc.stopped()) ioc.restart();
  while (!done) {
    if (ioc.run_one_until(deadline) == 0 && !done) {
      if (Clock::now() >= deadline) return false;
      if (ioc.stopped()) return false;  // nothing left to wait for
    }
  }
  return true;
}

/// Lets every pending handler of `ioc` finish (after the socket was closed).
inline void flush(net::io_context& ioc) {
  ioc.restart();
  ioc.run();
  ioc.restart();
}

/// a + b without the "literal" + std::string(..) that g++ 12 misreads (-Wrestrict).
inline std::string cat(std::string a, const std::string& b) {
  a.append(b);
  return a;
}

inline net::ip::tcp::endpoint loopback(std::uint16_t port, const std::string& host = "127.0.0.1") {
  return {net::ip::make_address(host), port};
}

}  // namespace client_detail

/// One keep-alive connection, opened again when the server has closed it.
class HttpClient {
 public:
  explicit HttpClient(std::uint16_t port, std::string host = "127.0.0.1")
      : port_(port), host_(std::move(host)) {}
  ~HttpClient() { disconnect(); }
  HttpClient(const HttpClient&) = delete;
  HttpClient& operator=(const HttpClient&) = delete;

  HttpReply request(const std::string& method, const std::string& target,
                    const std::string& body = "",
                    const std::map<std::string, std::string>& headers = {}) {
    namespace http = client_detail::beast::http;
    for (int attempt = 0;; ++attempt) {
      const bool reused = stream_.has_value();
      if (!stream_) connect();
      http::request<http::string_body> req;
      const auto verb = http::string_to_verb(method);
      if (verb == http::verb::unknown)
        req.method_string(method);
      else
        req.method(verb);
      req.target(target);
      req.version(11);
      std::string host = host_;
      host.append(":").append(std::to_string(port_));
      req.set(http::field::host, host);
      req.set(http::field::user_agent, "unisat-test");
      for (const auto& [k, v] : headers) req.set(k, v);
      req.body() = body;
      if (!body.empty() || verb == http::verb::post || verb == http::verb::put ||
          verb == http::verb::patch)
        req.prepare_payload();

      const auto deadline = client_detail::Clock::now() + kClientTimeout;
      boost::system::error_code ec;
      bool done = false;
      http::async_write(*stream_, req, [&](boost::system::error_code e, std::size_t) {
        ec = e;
        done = true;
      });
      wait(done, deadline, "write");
      if (ec) {
        disconnect();
        if (reused && attempt == 0) continue;
        throw std::runtime_error(client_detail::cat("HttpClient: write failed: ", ec.message()));
      }
      http::response_parser<http::string_body> parser;
      parser.body_limit(boost::none);
      parser.skip(verb == http::verb::head);
      done = false;
      http::async_read(*stream_, buffer_, parser, [&](boost::system::error_code e, std::size_t) {
        ec = e;
        done = true;
      });
      wait(done, deadline, "read");
      if (ec) {
        const bool nothing = buffer_.size() == 0 && !parser.got_some();
        disconnect();
        // A kept-alive connection the server had closed: once more on a new one.
        if (reused && attempt == 0 && nothing) continue;
        throw std::runtime_error(client_detail::cat("HttpClient: read failed: ", ec.message()));
      }
      auto& res = parser.get();
      HttpReply reply;
      reply.status = static_cast<int>(res.result_int());
      for (const auto& f : res)
        reply.headers[client_detail::lower(f.name_string())] = std::string(f.value());
      reply.body = std::move(res.body());
      if (!res.keep_alive()) disconnect();
      return reply;
    }
  }

  HttpReply get(const std::string& target, const std::map<std::string, std::string>& headers = {}) {
    return request("GET", target, "", headers);
  }
  /// With Content-Type application/json unless `headers` says otherwise.
  HttpReply post(const std::string& target, const std::string& body,
                 const std::map<std::string, std::string>& headers = {}) {
    auto h = headers;
    bool has_type = false;
    for (const auto& [k, v] : h) has_type = has_type || client_detail::lower(k) == "content-type";
    if (!has_type) h["Content-Type"] = "application/json";
    return request("POST", target, body, h);
  }
  HttpReply del(const std::string& target, const std::map<std::string, std::string>& headers = {}) {
    return request("DELETE", target, "", headers);
  }

  bool connected() const { return stream_.has_value(); }
  void disconnect() {
    if (!stream_) return;
    stream_->close();
    client_detail::flush(ioc_);
    stream_.reset();
    buffer_.clear();
  }

 private:
  void connect() {
    stream_.emplace(ioc_);
    boost::system::error_code ec;
    bool done = false;
    stream_->async_connect(client_detail::loopback(port_, host_), [&](boost::system::error_code e) {
      ec = e;
      done = true;
    });
    wait(done, client_detail::Clock::now() + kClientTimeout, "connect");
    if (ec) {
      disconnect();
      throw std::runtime_error(client_detail::cat("HttpClient: connect failed: ", ec.message()));
    }
  }

  void wait(const bool& done, client_detail::Clock::time_point deadline, const char* what) {
    if (client_detail::run_until(ioc_, done, deadline)) return;
    disconnect();
    throw std::runtime_error(client_detail::cat("HttpClient: timeout in ", what));
  }

  std::uint16_t port_;
  std::string host_;
  client_detail::net::io_context ioc_;
  std::optional<client_detail::beast::tcp_stream> stream_;
  client_detail::beast::flat_buffer buffer_;
};

/// What WsClient's constructor throws when the server answers the upgrade with a response.
struct WsRefused : std::runtime_error {
  WsRefused(int s, std::string b)
      : std::runtime_error(
            client_detail::cat("WebSocket upgrade refused with HTTP ", std::to_string(s))),
        status(s),
        body(std::move(b)) {}
  int status;
  std::string body;
};

class WsClient {
 public:
  /// Connects and upgrades; `receive_buffer_bytes` > 0 sets SO_RCVBUF before connecting (a
  /// small one makes the server's writes block when the test does not read).
  WsClient(std::uint16_t port, const std::string& target,
           const std::map<std::string, std::string>& headers = {}, int receive_buffer_bytes = 0)
      : ws_(ioc_) {
    namespace websocket = client_detail::beast::websocket;
    auto& socket = client_detail::beast::get_lowest_layer(ws_).socket();
    socket.open(client_detail::net::ip::tcp::v4());
    if (receive_buffer_bytes > 0)
      socket.set_option(client_detail::net::socket_base::receive_buffer_size(receive_buffer_bytes));
    const auto deadline = client_detail::Clock::now() + kClientTimeout;
    boost::system::error_code ec;
    bool done = false;
    client_detail::beast::get_lowest_layer(ws_).async_connect(client_detail::loopback(port),
                                                              [&](boost::system::error_code e) {
                                                                ec = e;
                                                                done = true;
                                                              });
    wait(done, deadline, "connect");
    if (ec)
      throw std::runtime_error(client_detail::cat("WsClient: connect failed: ", ec.message()));
    ws_.read_message_max(std::size_t{256} << 20);
    ws_.set_option(websocket::stream_base::decorator([headers](websocket::request_type& req) {
      for (const auto& [k, v] : headers) req.set(k, v);
    }));
    websocket::response_type res;
    std::string host = "127.0.0.1:";
    host.append(std::to_string(port));
    done = false;
    ws_.async_handshake(res, host, target, [&](boost::system::error_code e) {
      ec = e;
      done = true;
    });
    wait(done, deadline, "handshake");
    for (const auto& f : res)
      handshake_headers_[client_detail::lower(f.name_string())] = std::string(f.value());
    if (ec == websocket::error::upgrade_declined) {
      abandon();
      throw WsRefused(static_cast<int>(res.result_int()), res.body());
    }
    if (ec) {
      abandon();
      throw std::runtime_error(client_detail::cat("WsClient: handshake failed: ", ec.message()));
    }
  }
  ~WsClient() { abandon(); }
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;

  /// The next message (text, or binary as bytes); nullopt on timeout or once closed.
  std::optional<std::string> read(std::chrono::milliseconds timeout) {
    if (closed_) return std::nullopt;
    start_read();
    client_detail::run_until(ioc_, read_done_, client_detail::Clock::now() + timeout);
    if (!read_done_) return std::nullopt;  // the read stays pending for the next call
    reading_ = false;
    read_done_ = false;
    if (read_ec_) {
      closed_ = true;
      // A close frame may have come before the error (the reply to it can fail).
      if (ws_.reason().code != client_detail::beast::websocket::close_code::none)
        close_code_ = ws_.reason().code;
      return std::nullopt;
    }
    last_binary_ = ws_.got_binary();
    std::string out = client_detail::beast::buffers_to_string(buf_.data());
    buf_.consume(buf_.size());
    return out;
  }
  bool last_binary() const { return last_binary_; }

  void send(const std::string& text) {
    if (closed_) throw std::runtime_error("WsClient: send on a closed socket");
    ws_.text(true);
    boost::system::error_code ec;
    bool done = false;
    ws_.async_write(client_detail::net::buffer(text),
                    [&](boost::system::error_code e, std::size_t) {
                      ec = e;
                      done = true;
                    });
    wait(done, client_detail::Clock::now() + kClientTimeout, "send");
    if (ec) throw std::runtime_error(client_detail::cat("WsClient: send failed: ", ec.message()));
  }

  /// A normal close (1000); waits for the server's close frame.
  void close() {
    if (closed_) return;
    boost::system::error_code ec;
    bool done = false;
    ws_.async_close(client_detail::beast::websocket::close_code::normal,
                    [&](boost::system::error_code e) {
                      ec = e;
                      done = true;
                    });
    const auto deadline = client_detail::Clock::now() + kClientTimeout;
    wait(done, deadline, "close");
    if (reading_) client_detail::run_until(ioc_, read_done_, deadline);
    closed_ = true;
    if (!ec) close_code_ = ws_.reason().code;
    abandon();
  }

  /// The code of the server's close frame, once the socket is closed.
  std::optional<int> close_code() const { return close_code_; }
  bool closed() const { return closed_; }
  /// The headers of the server's handshake response, names in lower case.
  const std::map<std::string, std::string>& handshake_headers() const { return handshake_headers_; }

 private:
  void start_read() {
    if (reading_) return;
    reading_ = true;
    read_done_ = false;
    ws_.async_read(buf_, [this](boost::system::error_code e, std::size_t) {
      read_ec_ = e;
      read_done_ = true;
    });
  }

  void wait(const bool& done, client_detail::Clock::time_point deadline, const char* what) {
    if (client_detail::run_until(ioc_, done, deadline)) return;
    abandon();
    throw std::runtime_error(client_detail::cat("WsClient: timeout in ", what));
  }

  // Closes the TCP socket and lets pending handlers finish.
  void abandon() {
    auto& layer = client_detail::beast::get_lowest_layer(ws_);
    boost::system::error_code ignored;
    layer.socket().close(ignored);
    client_detail::flush(ioc_);
    closed_ = true;
  }

  client_detail::net::io_context ioc_;
  client_detail::beast::websocket::stream<client_detail::beast::tcp_stream> ws_;
  client_detail::beast::flat_buffer buf_;
  std::map<std::string, std::string> handshake_headers_;
  bool reading_ = false;
  bool read_done_ = false;
  bool closed_ = false;
  bool last_binary_ = false;
  boost::system::error_code read_ec_;
  std::optional<int> close_code_;
};

/// A plain TCP connection for bytes sent by hand.
class RawConnection {
 public:
  explicit RawConnection(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0) throw std::runtime_error("RawConnection: socket failed");
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      ::close(fd_);
      throw std::runtime_error("RawConnection: connect failed");
    }
  }
  ~RawConnection() { close(); }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  /// Sends all of `bytes`; false when the server has closed the connection.
  bool send(const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const auto n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }

  /// Reads until the server closes or `timeout` passes; true when it closed. What it sent
  /// accumulates in received().
  bool wait_closed(std::chrono::milliseconds timeout) {
    const auto deadline = client_detail::Clock::now() + timeout;
    while (!peer_closed_) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - client_detail::Clock::now());
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, static_cast<int>(std::max<long long>(0, left.count())));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return false;
      char buf[65536];
      const auto n = ::recv(fd_, buf, sizeof buf, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        peer_closed_ = true;
        break;
      }
      received_.append(buf, static_cast<std::size_t>(n));
    }
    return true;
  }

  const std::string& received() const { return received_; }
  bool peer_closed() const { return peer_closed_; }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
  std::string received_;
  bool peer_closed_ = false;
};

/// Sends `bytes` on a new connection and returns what the server answered until it closed
/// the connection or `timeout` passed.
inline std::string raw_exchange(
    std::uint16_t port, const std::string& bytes,
    std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
  RawConnection c(port);
  c.send(bytes);
  c.wait_closed(timeout);
  return c.received();
}

}  // namespace unisat::test
