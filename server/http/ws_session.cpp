#include "server/http/ws_session.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/post.hpp>
#include <exception>
#include <utility>

#include "server/telemetry/log_format.h"

namespace unisat::server {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;

// How long the close handshake of stop() may take before the socket is torn down.
constexpr std::chrono::milliseconds kStopGrace{500};
// The least time any other close we start may take (a slow client must first take in the
// message being written before it can see the close frame).
constexpr std::chrono::milliseconds kMinCloseGrace{2000};

// The first subprotocol the client offered ("a, b" -> "a"), or "".
std::string first_protocol(const WsSession::Request& req) {
  const auto it = req.find(http::field::sec_websocket_protocol);
  if (it == req.end()) return "";
  std::string v(it->value());
  v.erase(std::min(v.find(','), v.size()));
  const auto b = v.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  v.erase(0, b);
  v.erase(v.find_last_not_of(" \t") + 1);
  return v;
}

websocket::close_reason make_reason(std::uint16_t code, const std::string& reason) {
  websocket::close_reason cr(code);
  cr.reason.assign(reason.data(), std::min(reason.size(), cr.reason.max_size()));
  return cr;
}

// What the route handlers hold: reaches the session through the gate and a weak pointer.
class WsHandle final : public api::WsConnection {
 public:
  WsHandle(std::shared_ptr<Gate> gate, std::weak_ptr<WsSession> session,
           std::shared_ptr<WsShared> shared)
      : gate_(std::move(gate)), session_(std::move(session)), shared_(std::move(shared)) {}

  void send_event(std::string text) override {
    if (shared_->open) with([&](WsSession& s) { s.enqueue_event(std::move(text)); });
  }
  void send_frame(int channel, std::string payload, bool binary) override {
    if (shared_->open)
      with([&](WsSession& s) { s.enqueue_frame(channel, std::move(payload), binary); });
  }
  void close(std::uint16_t code, std::string reason) override {
    const bool was_open = shared_->open.exchange(false);
    if (was_open) with([&](WsSession& s) { s.request_close(code, std::move(reason)); });
  }
  bool is_open() const override { return shared_->open; }
  std::uint64_t dropped() const override { return shared_->dropped; }

 private:
  template <class F>
  void with(F&& f) {
    std::lock_guard lock(gate_->m);
    if (!gate_->open) return;
    if (auto s = session_.lock()) f(*s);
  }

  std::shared_ptr<Gate> gate_;
  std::weak_ptr<WsSession> session_;
  std::shared_ptr<WsShared> shared_;
};

}  // namespace

WsSession::WsSession(ServerCore& core, beast::tcp_stream stream, Request request,
                     api::WsHandlers handlers, std::string request_id)
    : core_(core),
      ex_(stream.get_executor()),
      ws_(std::move(stream)),
      request_(std::move(request)),
      handlers_(std::move(handlers)),
      request_id_(std::move(request_id)),
      write_timer_(ex_),
      close_timer_(ex_) {}

void WsSession::start() {
  beast::get_lowest_layer(ws_).expires_never();  // the websocket stream has its own timeouts
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.read_message_max(core_.options.ws_max_message_bytes);
  ws_.auto_fragment(false);  // one frame per message: large payloads in few writes
  ws_.set_option(websocket::stream_base::decorator(
      [protocol = first_protocol(request_), id = request_id_](websocket::response_type& res) {
        res.set(http::field::server, "unisat");
        res.set("X-Request-Id", id);
        if (!protocol.empty()) res.set(http::field::sec_websocket_protocol, protocol);
      }));
  ws_.async_accept(request_,
                   [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
}

void WsSession::shutdown() {
  net::post(ex_, [self = shared_from_this()] {
    self->begin_close(websocket::close_code::going_away, "server stopping", kStopGrace);
  });
}

void WsSession::abandon() { finish(net::error::operation_aborted); }

void WsSession::on_accept(beast::error_code ec) {
  if (finished_) return;
  if (ec) {
    spdlog::debug("{}: websocket handshake failed: {}", request_id_, ec.message());
    return finish(ec);
  }
  opened_ = true;
  ++core_.websockets;
  shared_->open = true;
  spdlog::debug("{}: websocket {} open", request_id_, std::string(request_.target()));
  do_read();
  if (!handlers_.on_open) return;
  const ScopedRequestId scoped(request_id_);  // the handlers' lines, and the work they post, carry it
  try {
    handlers_.on_open(std::make_shared<WsHandle>(core_.gate, weak_from_this(), shared_));
  } catch (const std::exception& e) {
    spdlog::error("{}: websocket on_open threw: {}", request_id_, e.what());
    begin_close(websocket::close_code::internal_error, "internal error", kMinCloseGrace);
  } catch (...) {
    spdlog::error("{}: websocket on_open threw a non-standard exception", request_id_);
    begin_close(websocket::close_code::internal_error, "internal error", kMinCloseGrace);
  }
}

// ---- reading ----

void WsSession::do_read() {
  ws_.async_read(
      rbuf_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
}

void WsSession::on_read(beast::error_code ec) {
  if (finished_) return;
  if (ec) return finish(ec);
  const bool text = ws_.got_text();
  std::string message = beast::buffers_to_string(rbuf_.data());
  rbuf_.consume(rbuf_.size());
  if (!close_started_ && !text) {
    begin_close(websocket::close_code::unknown_data, "binary messages are not accepted",
                kMinCloseGrace);
  } else if (!close_started_ && handlers_.on_text) {
    const ScopedRequestId scoped(request_id_);
    try {
      handlers_.on_text(message);
    } catch (const std::exception& e) {
      spdlog::error("{}: websocket on_text threw: {}", request_id_, e.what());
    } catch (...) {
      spdlog::error("{}: websocket on_text threw a non-standard exception", request_id_);
    }
  }
  if (!finished_) do_read();
}

// ---- the queues ----

void WsSession::enqueue_event(std::string text) {
  std::size_t backlog = 0;
  {
    std::lock_guard lock(qm_);
    if (stopped_) return;
    events_.push_back({next_seq_++, std::move(text), false});
    backlog = events_.size();
    if (backlog <= core_.options.ws_event_cap) return wake_locked();
    stopped_ = true;
    clear_locked();
  }
  shared_->open = false;
  spdlog::warn("{}: websocket client too slow ({} events pending): closing with 1008", request_id_,
               backlog);
  net::post(ex_, [self = shared_from_this()] {
    self->begin_close(websocket::close_code::policy_error, "too slow", kMinCloseGrace);
  });
}

void WsSession::enqueue_frame(int channel, std::string payload, bool binary) {
  std::lock_guard lock(qm_);
  if (stopped_) return;
  auto& q = frames_[channel];
  q.push_back({next_seq_++, std::move(payload), binary});
  if (q.size() > std::max<std::size_t>(1, core_.options.ws_channel_depth)) {
    q.pop_front();
    ++shared_->dropped;
    ++core_.dropped_frames;
  }
  core_.note_backlog(q.size());
  wake_locked();
}

void WsSession::request_close(std::uint16_t code, std::string reason) {
  net::post(ex_, [self = shared_from_this(), code, reason = std::move(reason)] {
    self->begin_close(code, reason, kMinCloseGrace);
  });
}

bool WsSession::pick_locked(Item& out) {
  std::deque<Item>* best = events_.empty() ? nullptr : &events_;
  for (auto& [channel, q] : frames_)
    if (!q.empty() && (best == nullptr || q.front().seq < best->front().seq)) best = &q;
  if (best == nullptr) return false;
  out = std::move(best->front());
  best->pop_front();
  std::erase_if(frames_, [](const auto& kv) { return kv.second.empty(); });
  return true;
}

void WsSession::clear_locked() {
  events_.clear();
  frames_.clear();
}

void WsSession::wake_locked() {
  if (awake_) return;
  awake_ = true;
  net::post(ex_, [self = shared_from_this()] { self->write_next(); });
}

// ---- writing ----

void WsSession::write_next() {
  {
    std::lock_guard lock(qm_);
    if (finished_ || stopped_ || !pick_locked(inflight_)) {
      awake_ = false;
      return;
    }
  }
  writing_ = true;
  ws_.binary(inflight_.binary);
  const std::uint64_t gen = ++write_gen_;
  write_timer_.expires_after(core_.options.ws_write_timeout);
  write_timer_.async_wait([self = shared_from_this(), gen](beast::error_code ec) {
    if (ec || !self->writing_ || self->write_gen_ != gen || self->finished_) return;
    spdlog::warn("{}: websocket write not done after {} ms: closing with 1008", self->request_id_,
                 self->core_.options.ws_write_timeout.count());
    self->begin_close(websocket::close_code::policy_error, "write timeout", kMinCloseGrace);
  });
  ws_.async_write(
      net::buffer(inflight_.payload),
      [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec); });
}

void WsSession::on_write(beast::error_code ec) {
  writing_ = false;
  write_timer_.cancel();
  inflight_.payload = std::string();
  if (finished_) return;
  if (ec) return teardown();  // the read loop then fails and finishes
  write_next();
}

// ---- closing ----

void WsSession::begin_close(std::uint16_t code, std::string reason,
                            std::chrono::milliseconds grace) {
  if (finished_ || close_started_) return;
  close_started_ = true;
  shared_->open = false;
  {
    std::lock_guard lock(qm_);
    stopped_ = true;
    clear_locked();
  }
  if (!opened_ || !ws_.is_open()) return teardown();
  ws_.async_close(make_reason(code, reason), [self = shared_from_this()](beast::error_code ec) {
    if (ec) self->teardown();
  });
  close_timer_.expires_after(std::max(grace, std::chrono::milliseconds(0)));
  close_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (ec || self->finished_) return;
    spdlog::debug("{}: websocket close handshake not done in time: closing the socket",
                  self->request_id_);
    self->teardown();
  });
}

void WsSession::teardown() {
  beast::error_code ec;
  auto& layer = beast::get_lowest_layer(ws_);
  layer.socket().shutdown(net::ip::tcp::socket::shutdown_both, ec);
  layer.close();
}

void WsSession::finish(beast::error_code ec) {
  if (finished_) return;
  auto self = shared_from_this();  // the registry may hold the last reference
  finished_ = true;
  shared_->open = false;
  {
    std::lock_guard lock(qm_);
    stopped_ = true;
    clear_locked();
  }
  write_timer_.cancel();
  close_timer_.cancel();
  teardown();
  // The handlers are the routes' code: released here, on the strand, not in a destructor.
  api::WsHandlers handlers = std::move(handlers_);
  handlers_ = {};
  if (opened_) {
    --core_.websockets;
    spdlog::debug("{}: websocket closed ({})", request_id_, ec.message());
    if (handlers.on_close) {
      const ScopedRequestId scoped(request_id_);
      try {
        handlers.on_close();
      } catch (const std::exception& e) {
        spdlog::error("{}: websocket on_close threw: {}", request_id_, e.what());
      } catch (...) {
        spdlog::error("{}: websocket on_close threw a non-standard exception", request_id_);
      }
    }
  }
  core_.remove(this);
}

}  // namespace unisat::server
