// Synchronous HTTP and WebSocket clients for the tests (Boost.Beast), with a deadline on every
// operation so that a test never hangs (a timeout throws std::runtime_error), and raw-socket
// helpers for tests that send bytes by hand (slow uploads, malformed or pipelined requests).
// The Beast code is compiled once, in http_client.cpp (the unisat_test_client library): in
// every test file that included it, it cost ~45 s of compile time under the sanitizers.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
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

/// One keep-alive connection, opened again when the server has closed it.
class HttpClient {
 public:
  explicit HttpClient(std::uint16_t port, std::string host = "127.0.0.1");
  ~HttpClient();
  HttpClient(const HttpClient&) = delete;
  HttpClient& operator=(const HttpClient&) = delete;

  HttpReply request(const std::string& method, const std::string& target, const std::string& body = "",
                    const std::map<std::string, std::string>& headers = {});
  HttpReply get(const std::string& target, const std::map<std::string, std::string>& headers = {}) {
    return request("GET", target, "", headers);
  }
  /// With Content-Type application/json unless `headers` says otherwise.
  HttpReply post(const std::string& target, const std::string& body,
                 const std::map<std::string, std::string>& headers = {});
  HttpReply del(const std::string& target, const std::map<std::string, std::string>& headers = {}) {
    return request("DELETE", target, "", headers);
  }

  bool connected() const;
  void disconnect();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What WsClient's constructor throws when the server answers the upgrade with a response.
struct WsRefused : std::runtime_error {
  WsRefused(int s, std::string b);
  int status;
  std::string body;
};

class WsClient {
 public:
  /// Connects and upgrades; `receive_buffer_bytes` > 0 sets SO_RCVBUF before connecting (a
  /// small one makes the server's writes block when the test does not read).
  WsClient(std::uint16_t port, const std::string& target, const std::map<std::string, std::string>& headers = {},
           int receive_buffer_bytes = 0);
  ~WsClient();
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;

  /// The next message (text, or binary as bytes); nullopt on timeout or once closed.
  std::optional<std::string> read(std::chrono::milliseconds timeout);
  bool last_binary() const;
  void send(const std::string& text);
  /// A normal close (1000); waits for the server's close frame.
  void close();
  /// The code of the server's close frame, once the socket is closed.
  std::optional<int> close_code() const;
  bool closed() const;
  /// The headers of the server's handshake response, names in lower case.
  const std::map<std::string, std::string>& handshake_headers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A plain TCP connection for bytes sent by hand.
class RawConnection {
 public:
  explicit RawConnection(std::uint16_t port);
  ~RawConnection() { close(); }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  /// Sends all of `bytes`; false when the server has closed the connection.
  bool send(const std::string& bytes);
  /// Half-closes: the server reads the end of the stream after what was sent.
  void shutdown_write();
  /// Reads until the server closes or `timeout` passes; true when it closed. What it sent
  /// accumulates in received().
  bool wait_closed(std::chrono::milliseconds timeout);
  const std::string& received() const { return received_; }
  bool peer_closed() const { return peer_closed_; }
  void close();

 private:
  int fd_ = -1;
  std::string received_;
  bool peer_closed_ = false;
};

/// Sends `bytes` on a new connection and returns what the server answered until it closed
/// the connection or `timeout` passed.
std::string raw_exchange(std::uint16_t port, const std::string& bytes,
                         std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));

}  // namespace unisat::test
