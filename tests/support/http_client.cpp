#include "tests/support/http_client.h"

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cctype>
#include <cerrno>

namespace unisat::test {

namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using Clock = std::chrono::steady_clock;

std::string lower(beast::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

/// Runs `ioc` until `done` or `deadline`; false when the deadline passed first.
bool run_until(net::io_context& ioc, const bool& done, Clock::time_point deadline) {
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
void flush(net::io_context& ioc) {
  ioc.restart();
  ioc.run();
  ioc.restart();
}

/// a + b without the "literal" + std::string(..) that g++ 12 misreads (-Wrestrict).
std::string cat(std::string a, const std::string& b) {
  a.append(b);
  return a;
}

net::ip::tcp::endpoint loopback(std::uint16_t port, const std::string& host = "127.0.0.1") {
  return {net::ip::make_address(host), port};
}

}  // namespace

// ---- HttpClient ----

struct HttpClient::Impl {
  Impl(std::uint16_t p, std::string h) : port(p), host(std::move(h)) {}

  void connect() {
    stream.emplace(ioc);
    boost::system::error_code ec;
    bool done = false;
    stream->async_connect(loopback(port, host), [&](boost::system::error_code e) {
      ec = e;
      done = true;
    });
    wait(done, Clock::now() + kClientTimeout, "connect");
    if (ec) {
      disconnect();
      throw std::runtime_error(cat("HttpClient: connect failed: ", ec.message()));
    }
  }
  void disconnect() {
    if (!stream) return;
    stream->close();
    flush(ioc);
    stream.reset();
    buffer.clear();
  }
  void wait(const bool& done, Clock::time_point deadline, const char* what) {
    if (run_until(ioc, done, deadline)) return;
    disconnect();
    throw std::runtime_error(cat("HttpClient: timeout in ", what));
  }

  std::uint16_t port;
  std::string host;
  net::io_context ioc;
  std::optional<beast::tcp_stream> stream;
  beast::flat_buffer buffer;
};

HttpClient::HttpClient(std::uint16_t port, std::string host) : impl_(std::make_unique<Impl>(port, std::move(host))) {}
HttpClient::~HttpClient() { impl_->disconnect(); }
bool HttpClient::connected() const { return impl_->stream.has_value(); }
void HttpClient::disconnect() { impl_->disconnect(); }

HttpReply HttpClient::post(const std::string& target, const std::string& body,
                           const std::map<std::string, std::string>& headers) {
  auto h = headers;
  bool has_type = false;
  for (const auto& [k, v] : h) has_type = has_type || lower(k) == "content-type";
  if (!has_type) h["Content-Type"] = "application/json";
  return request("POST", target, body, h);
}

HttpReply HttpClient::request(const std::string& method, const std::string& target, const std::string& body,
                              const std::map<std::string, std::string>& headers) {
  Impl& s = *impl_;
  for (int attempt = 0;; ++attempt) {
    const bool reused = s.stream.has_value();
    if (!s.stream) s.connect();
    http::request<http::string_body> req;
    const auto verb = http::string_to_verb(method);
    if (verb == http::verb::unknown)
      req.method_string(method);
    else
      req.method(verb);
    req.target(target);
    req.version(11);
    std::string host = s.host;
    host.append(":").append(std::to_string(s.port));
    req.set(http::field::host, host);
    req.set(http::field::user_agent, "unisat-test");
    for (const auto& [k, v] : headers) req.set(k, v);
    req.body() = body;
    if (!body.empty() || verb == http::verb::post || verb == http::verb::put || verb == http::verb::patch)
      req.prepare_payload();

    const auto deadline = Clock::now() + kClientTimeout;
    boost::system::error_code ec;
    bool done = false;
    http::async_write(*s.stream, req, [&](boost::system::error_code e, std::size_t) {
      ec = e;
      done = true;
    });
    s.wait(done, deadline, "write");
    if (ec) {
      s.disconnect();
      if (reused && attempt == 0) continue;
      throw std::runtime_error(cat("HttpClient: write failed: ", ec.message()));
    }
    http::response_parser<http::string_body> parser;
    parser.body_limit(boost::none);
    parser.skip(verb == http::verb::head);
    done = false;
    http::async_read(*s.stream, s.buffer, parser, [&](boost::system::error_code e, std::size_t) {
      ec = e;
      done = true;
    });
    s.wait(done, deadline, "read");
    if (ec) {
      const bool nothing = s.buffer.size() == 0 && !parser.got_some();
      s.disconnect();
      // A kept-alive connection the server had closed: once more on a new one.
      if (reused && attempt == 0 && nothing) continue;
      throw std::runtime_error(cat("HttpClient: read failed: ", ec.message()));
    }
    auto& res = parser.get();
    HttpReply reply;
    reply.status = static_cast<int>(res.result_int());
    for (const auto& f : res) reply.headers[lower(f.name_string())] = std::string(f.value());
    reply.body = std::move(res.body());
    if (!res.keep_alive()) s.disconnect();
    return reply;
  }
}

// ---- WsClient ----

WsRefused::WsRefused(int s, std::string b)
    : std::runtime_error(cat("WebSocket upgrade refused with HTTP ", std::to_string(s))), status(s), body(std::move(b)) {}

struct WsClient::Impl {
  Impl() : ws(ioc) {}

  void start_read() {
    if (reading) return;
    reading = true;
    read_done = false;
    ws.async_read(buf, [this](boost::system::error_code e, std::size_t) {
      read_ec = e;
      read_done = true;
    });
  }
  void wait(const bool& done, Clock::time_point deadline, const char* what) {
    if (run_until(ioc, done, deadline)) return;
    abandon();
    throw std::runtime_error(cat("WsClient: timeout in ", what));
  }
  // Closes the TCP socket and lets pending handlers finish.
  void abandon() {
    auto& layer = beast::get_lowest_layer(ws);
    boost::system::error_code ignored;
    layer.socket().close(ignored);
    flush(ioc);
    closed = true;
  }

  net::io_context ioc;
  websocket::stream<beast::tcp_stream> ws;
  beast::flat_buffer buf;
  std::map<std::string, std::string> handshake_headers;
  bool reading = false;
  bool read_done = false;
  bool closed = false;
  bool last_binary = false;
  boost::system::error_code read_ec;
  std::optional<int> close_code;
};

WsClient::WsClient(std::uint16_t port, const std::string& target, const std::map<std::string, std::string>& headers,
                   int receive_buffer_bytes)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  auto& socket = beast::get_lowest_layer(s.ws).socket();
  socket.open(net::ip::tcp::v4());
  if (receive_buffer_bytes > 0) socket.set_option(net::socket_base::receive_buffer_size(receive_buffer_bytes));
  const auto deadline = Clock::now() + kClientTimeout;
  boost::system::error_code ec;
  bool done = false;
  beast::get_lowest_layer(s.ws).async_connect(loopback(port), [&](boost::system::error_code e) {
    ec = e;
    done = true;
  });
  s.wait(done, deadline, "connect");
  if (ec) throw std::runtime_error(cat("WsClient: connect failed: ", ec.message()));
  s.ws.read_message_max(std::size_t{256} << 20);
  s.ws.set_option(websocket::stream_base::decorator([headers](websocket::request_type& req) {
    for (const auto& [k, v] : headers) req.set(k, v);
  }));
  websocket::response_type res;
  std::string host = "127.0.0.1:";
  host.append(std::to_string(port));
  done = false;
  s.ws.async_handshake(res, host, target, [&](boost::system::error_code e) {
    ec = e;
    done = true;
  });
  s.wait(done, deadline, "handshake");
  for (const auto& f : res) s.handshake_headers[lower(f.name_string())] = std::string(f.value());
  if (ec == websocket::error::upgrade_declined) {
    s.abandon();
    throw WsRefused(static_cast<int>(res.result_int()), res.body());
  }
  if (ec) {
    s.abandon();
    throw std::runtime_error(cat("WsClient: handshake failed: ", ec.message()));
  }
}

WsClient::~WsClient() { impl_->abandon(); }

std::optional<std::string> WsClient::read(std::chrono::milliseconds timeout) {
  Impl& s = *impl_;
  if (s.closed) return std::nullopt;
  s.start_read();
  run_until(s.ioc, s.read_done, Clock::now() + timeout);
  if (!s.read_done) return std::nullopt;  // the read stays pending for the next call
  s.reading = false;
  s.read_done = false;
  if (s.read_ec) {
    s.closed = true;
    // A close frame may have come before the error (the reply to it can fail).
    if (s.ws.reason().code != websocket::close_code::none) s.close_code = s.ws.reason().code;
    return std::nullopt;
  }
  s.last_binary = s.ws.got_binary();
  std::string out = beast::buffers_to_string(s.buf.data());
  s.buf.consume(s.buf.size());
  return out;
}

bool WsClient::last_binary() const { return impl_->last_binary; }

void WsClient::send(const std::string& text) {
  Impl& s = *impl_;
  if (s.closed) throw std::runtime_error("WsClient: send on a closed socket");
  s.ws.text(true);
  boost::system::error_code ec;
  bool done = false;
  s.ws.async_write(net::buffer(text), [&](boost::system::error_code e, std::size_t) {
    ec = e;
    done = true;
  });
  s.wait(done, Clock::now() + kClientTimeout, "send");
  if (ec) throw std::runtime_error(cat("WsClient: send failed: ", ec.message()));
}

void WsClient::close() {
  Impl& s = *impl_;
  if (s.closed) return;
  boost::system::error_code ec;
  bool done = false;
  s.ws.async_close(websocket::close_code::normal, [&](boost::system::error_code e) {
    ec = e;
    done = true;
  });
  const auto deadline = Clock::now() + kClientTimeout;
  s.wait(done, deadline, "close");
  if (s.reading) run_until(s.ioc, s.read_done, deadline);
  s.closed = true;
  if (!ec) s.close_code = s.ws.reason().code;
  s.abandon();
}

std::optional<int> WsClient::close_code() const { return impl_->close_code; }
bool WsClient::closed() const { return impl_->closed; }
const std::map<std::string, std::string>& WsClient::handshake_headers() const { return impl_->handshake_headers; }

// ---- RawConnection ----

RawConnection::RawConnection(std::uint16_t port) {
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

bool RawConnection::send(const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const auto n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

bool RawConnection::wait_closed(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!peer_closed_) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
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

void RawConnection::shutdown_write() {
  if (fd_ >= 0) ::shutdown(fd_, SHUT_WR);
}

void RawConnection::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::string raw_exchange(std::uint16_t port, const std::string& bytes, std::chrono::milliseconds timeout) {
  RawConnection c(port);
  c.send(bytes);
  c.wait_closed(timeout);
  return c.received();
}

}  // namespace unisat::test
