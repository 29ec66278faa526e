// A WebSocket client as the stream handlers see it (server/ws_session implements it). Every
// method is thread-safe and never blocks: it queues and returns.
//
// Two kinds of outgoing messages, so that a slow client never grows an unbounded queue:
//  - events (state changes, errors, hello): never dropped; when more than the session's
//    event cap are pending the client is closed with 1008 (policy violation) "too slow";
//  - frames on a numbered channel (0 = ticks, 1 = particles, ...): each channel holds at
//    most its depth of pending frames; a new frame beyond that drops the oldest pending one
//    (counted in dropped()). A frame being written is never dropped.
// A client whose single write has not completed within the write timeout is closed with 1008.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <variant>

#include "api/routes/http_message.h"

namespace unisat::api {

class WsConnection {
 public:
  virtual ~WsConnection() = default;
  virtual void send_event(std::string text) = 0;
  /// Binary frames when `binary`, text otherwise.
  virtual void send_frame(int channel, std::string payload, bool binary = false) = 0;
  virtual void close(std::uint16_t code, std::string reason) = 0;
  virtual bool is_open() const = 0;
  /// Frames dropped by coalescing so far.
  virtual std::uint64_t dropped() const = 0;
};

/// What a route does with an accepted WebSocket: callbacks run on the connection's strand.
struct WsHandlers {
  std::function<void(std::shared_ptr<WsConnection>)> on_open;
  std::function<void(const std::string& text)> on_text;  ///< commands from the client
  std::function<void()> on_close;                        ///< once, after the socket closed
};

/// The answer to an upgrade request: a refusal (any HTTP response, sent instead of the
/// handshake) or the handlers of the accepted socket.
using WsUpgrade = std::variant<HttpResponse, WsHandlers>;

}  // namespace unisat::api
