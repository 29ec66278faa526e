#include "server/http/http_session.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <boost/asio/post.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <cctype>
#include <exception>
#include <limits>
#include <string_view>
#include <utility>

#include "api/wire/base64.h"
#include "server/http/ws_session.h"

namespace unisat::server {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = net::ip::tcp;

// How long a closing connection goes on discarding what the client still sends, so that the
// client reads our last answer instead of a reset.
constexpr std::chrono::milliseconds kLinger{500};
/// The longest request target (path and query) answered: longer is 414 (RFC 9110 15.5.15),
/// whether or not the header block fits max_header_bytes (over that, with a short target: 431).
constexpr std::size_t kMaxTargetBytes = 8u << 10;

/// The length of the request line at the front of `data` (up to its CRLF), or data's length
/// when no line end has arrived yet.
std::size_t request_line_length(std::string_view data) {
  const auto end = data.find("\r\n");
  return end == std::string_view::npos ? data.size() : end;
}

bool is_token_char(unsigned char c) {
  return std::isalnum(c) != 0 ||
         std::string_view("!#$%&'*+-.^_`|~").find(static_cast<char>(c)) != std::string_view::npos;
}

bool valid_header(const std::string& name, const std::string& value) {
  if (name.empty() || !std::all_of(name.begin(), name.end(), [](char c) {
        return is_token_char(static_cast<unsigned char>(c));
      }))
    return false;
  return value.find_first_of(std::string_view("\r\n\0", 3)) == std::string::npos;
}

std::string lower(beast::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// A handler's answer as a Beast message for the request of `slot`.
http::response<http::string_body> to_beast(const std::string& request_id, unsigned version,
                                           bool keep_alive, bool head, api::HttpResponse r) {
  if (r.status < 100 || r.status > 999) {
    spdlog::error("{}: the handler answered with the invalid status {}", request_id, r.status);
    r = api::problem(500, "internal error");
  }
  http::response<http::string_body> res;
  res.version(version);
  res.result(static_cast<unsigned>(r.status));
  res.reason(api::reason_phrase(r.status));
  res.set(http::field::server, "unisat");
  res.set("X-Request-Id", request_id);
  for (const auto& [name, value] : r.headers) {
    if (!valid_header(name, value)) {
      spdlog::error("{}: dropped the invalid response header '{}'", request_id, name);
      continue;
    }
    if (lower(name) == "connection" && lower(value).find("close") != std::string::npos)
      keep_alive = false;
    res.insert(name, value);
  }
  res.keep_alive(keep_alive);
  const bool bodiless = r.status < 200 || r.status == 204 || r.status == 304;
  if (bodiless) {
    res.prepare_payload();
    return res;
  }
  if (!r.content_type.empty()) res.set(http::field::content_type, r.content_type);
  if (head) {
    res.content_length(r.body.size());
    return res;
  }
  res.body() = std::move(r.body);
  res.prepare_payload();
  return res;
}

// The Responder's shared state: first answer wins; dropped uncalled -> 500.
struct ResponderState {
  std::shared_ptr<Gate> gate;
  std::weak_ptr<HttpSession> session;
  std::uint64_t seq = 0;
  std::string request_id;
  std::atomic<bool> called{false};

  void answer(api::HttpResponse r) {
    if (called.exchange(true)) {
      spdlog::warn("{}: the handler answered more than once; the later answer is ignored",
                   request_id);
      return;
    }
    deliver(std::move(r));
  }

  void deliver(api::HttpResponse r) {
    std::lock_guard lock(gate->m);
    if (!gate->open) return;
    if (auto s = session.lock()) s->deliver(seq, std::move(r));
  }

  ~ResponderState() {
    if (called) return;
    try {
      std::lock_guard lock(gate->m);
      if (!gate->open) return;  // dropped at shutdown: nobody waits any more
      auto s = session.lock();
      if (!s) return;
      spdlog::error("{}: the handler dropped its Responder without answering", request_id);
      s->deliver(seq, api::problem(500, "internal error"));
    } catch (...) {
    }
  }
};

}  // namespace

HttpSession::HttpSession(ServerCore& core, tcp::socket socket)
    : core_(core), ex_(socket.get_executor()), stream_(std::move(socket)), deadline_(ex_) {
  beast::error_code ec;
  const auto ep = stream_.socket().remote_endpoint(ec);
  if (!ec) remote_ = ep.address().to_string();
  stream_.socket().set_option(tcp::no_delay(true), ec);
}

void HttpSession::start() {
  net::post(ex_, [self = shared_from_this()] { self->do_read(); });
}

void HttpSession::shutdown() {
  net::post(ex_, [self = shared_from_this()] { self->close_now(); });
}

void HttpSession::abandon() { close_now(); }

void HttpSession::deliver(std::uint64_t seq, api::HttpResponse response) {
  net::post(ex_, [self = shared_from_this(), seq, r = std::move(response)]() mutable {
    self->on_response(seq, std::move(r));
  });
}

// ---- reading ----

void HttpSession::do_read() {
  if (finished_ || closing_ || reading_ || read_done_ || pending_.size() >= kMaxPipeline) return;
  parser_.emplace();
  parser_->header_limit(static_cast<std::uint32_t>(
      std::min<std::size_t>(core_.options.max_header_bytes, UINT32_MAX)));
  // Beast checks Content-Length against the body limit as the header completes: the limit
  // is set in on_header(), once the route is known.
  parser_->body_limit(std::numeric_limits<std::uint64_t>::max());  // not boost::none: 1.74 compares len > none
  reading_ = true;
  if (pending_.empty()) arm_deadline(core_.options.read_timeout);
  stream_.expires_never();  // the read deadline is deadline_, see the header
  http::async_read_header(
      stream_, buffer_, *parser_,
      [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_header(ec); });
}

void HttpSession::on_header(beast::error_code ec) {
  if (ec || finished_ || draining_ || closing_) return on_read(ec);
  if (parser_->get().target().size() > kMaxTargetBytes) return on_read(http::error::header_limit);
  body_limit_ = core_.options.max_body_bytes;
  if (core_.options.body_limit_for) {
    const auto& h = parser_->get();
    const auto method = h.method_string();
    const auto target = h.target();
    if (const std::size_t limit = core_.options.body_limit_for(std::string_view(method.data(), method.size()),
                                                               std::string_view(target.data(), target.size()));
        limit > 0)
      body_limit_ = limit;
  }
  parser_->body_limit(static_cast<std::uint64_t>(body_limit_));  // chunked bodies are counted as they come
  if (const auto length = parser_->content_length(); length && *length > body_limit_)
    return on_read(http::error::body_limit);
  if (parser_->is_done()) return on_read(ec);
  auto read_body = [self = shared_from_this()] {
    http::async_read(self->stream_, self->buffer_, *self->parser_,
                     [self](beast::error_code e, std::size_t) { self->on_read(e); });
  };
  // A client that waits for "100 Continue" before a large body (curl does above 1 MB) is told
  // to go on at once, unless answers to earlier pipelined requests are still being written.
  const auto expect = parser_->get()[http::field::expect];
  if (beast::iequals(expect, "100-continue") && !writing_ && pending_.empty()) {
    static constexpr char kContinue[] = "HTTP/1.1 100 Continue\r\n\r\n";
    writing_ = true;
    return net::async_write(stream_, net::buffer(kContinue, sizeof kContinue - 1),
                            [self = shared_from_this(), read_body](beast::error_code e, std::size_t) {
                              self->writing_ = false;
                              if (e || self->finished_ || self->closing_) return self->on_read(e ? e : net::error::operation_aborted);
                              read_body();
                            });
  }
  read_body();
}

void HttpSession::on_read(beast::error_code ec) {
  reading_ = false;
  if (finished_) return;
  if (draining_) {
    if (ec) return close_now();
    return drain();
  }
  if (closing_) return close_now();
  if (ec) return on_read_error(ec);
  disarm_deadline();
  dispatch();
  do_read();
  do_write();
}

void HttpSession::on_read_error(beast::error_code ec) {
  read_done_ = true;
  if (ec == http::error::end_of_stream) {
    // The client is done sending; answer what is pending, then close.
    if (pending_.empty()) return close_gracefully();
    return;
  }
  int status = 0;
  std::string detail;
  if (ec == http::error::body_limit) {
    status = 413;
    detail = "the request body is larger than ";
    detail.append(std::to_string(body_limit_)).append(" bytes");
  } else if (ec == http::error::header_limit) {
    // Beast parses (and consumes) the request line as soon as it is whole, before the fields:
    // then the target is the parser's; a request line that never ended is still at the front
    // of the buffer.
    const auto target = parser_ ? parser_->get().target() : beast::string_view();
    const auto& data = buffer_.cdata();
    const std::string_view pending(static_cast<const char*>(data.data()), data.size());
    const bool long_target = !target.empty() ? target.size() > kMaxTargetBytes
                                             : request_line_length(pending) > kMaxTargetBytes;
    if (long_target) {
      status = 414;
      detail = "the request target (path and query) is longer than ";
      detail.append(std::to_string(kMaxTargetBytes)).append(" bytes");
    } else {
      status = 431;
      detail = "the request header block is larger than ";
      detail.append(std::to_string(core_.options.max_header_bytes)).append(" bytes");
    }
  } else if (ec.category() == http::make_error_code(http::error::bad_target).category() &&
             ec != http::error::partial_message) {
    status = 400;
    detail = "malformed HTTP request: ";
    detail.append(ec.message());
  }
  if (status == 0) return close_now();  // reset, timeout, or the client left mid-request
  Slot& slot = push_slot(core_.next_request_id(), 11, false, false);
  spdlog::info("{}: {} from {}: {}", slot.request_id, status, remote_, detail);
  slot.response =
      to_beast(slot.request_id, slot.version, false, false, api::problem(status, detail));
  disarm_deadline();
  do_write();
}

HttpSession::Slot& HttpSession::push_slot(std::string request_id, unsigned version, bool keep_alive,
                                          bool head) {
  Slot& s = pending_.emplace_back();
  s.seq = next_seq_++;
  s.request_id = std::move(request_id);
  s.version = version;
  s.keep_alive = keep_alive;
  s.head = head;
  return s;
}

void HttpSession::dispatch() {
  auto& req = parser_->get();
  api::HttpRequest r;
  r.method = std::string(req.method_string());
  r.target = std::string(req.target());
  for (const auto& field : req) {
    auto [it, fresh] =
        r.headers.try_emplace(lower(field.name_string()), std::string(field.value()));
    if (!fresh) it->second.append(", ").append(field.value().data(), field.value().size());
  }
  r.body = std::move(req.body());
  r.remote = remote_;
  r.request_id = core_.next_request_id();
  const bool head = req.method() == http::verb::head;
  if (head) r.method = "GET";  // answered like GET, without the body
  const bool upgrade = beast::websocket::is_upgrade(req);
  Slot& slot = push_slot(r.request_id, req.version(), req.keep_alive(), head);
  const std::uint64_t seq = slot.seq;
  if (!req.keep_alive()) read_done_ = true;
  spdlog::debug("{}: {} {} from {}", r.request_id, r.method, r.target, remote_);

  if (!api::split_target(r.target, r.path, r.query)) {
    slot.response =
        to_beast(slot.request_id, slot.version, slot.keep_alive, head,
                 api::problem(400, "the request target has an invalid percent-encoding, or an encoded '/' "
                                  "or NUL (%2F, %00) in its path"));
    return;
  }
  if (upgrade) {
    // RFC 6455 4.2.1: the key is the base64 of 16 bytes; Beast would accept any text.
    const auto key = api::base64_decode(r.header("sec-websocket-key"));
    if (!key || key->size() != 16) {
      slot.response = to_beast(slot.request_id, slot.version, false, head,
                               api::problem(400, "Sec-WebSocket-Key must be the base64 of 16 bytes"));
      read_done_ = true;
      return;
    }
    slot.upgrade_request = parser_->release();
    return call_upgrade(std::move(r), seq);
  }
  call_http(std::move(r), seq);
}

api::Responder HttpSession::make_responder(std::uint64_t seq, const std::string& request_id) {
  auto state = std::make_shared<ResponderState>();
  state->gate = core_.gate;
  state->session = weak_from_this();
  state->seq = seq;
  state->request_id = request_id;
  return [state = std::move(state)](api::HttpResponse r) { state->answer(std::move(r)); };
}

void HttpSession::call_http(api::HttpRequest request, std::uint64_t seq) {
  const std::string id = request.request_id;
  if (!core_.http) return on_response(seq, api::problem(404, "no such resource"));
  api::Responder respond = make_responder(seq, id);
  std::string what = request.method;
  what.append(" ").append(request.path);
  try {
    core_.http(std::move(request), respond);
  } catch (const std::exception& e) {
    spdlog::error("{}: {}: the handler threw: {}", id, what, e.what());
    respond(api::problem(500, "internal error"));
  } catch (...) {
    spdlog::error("{}: {}: the handler threw a non-standard exception", id, what);
    respond(api::problem(500, "internal error"));
  }
}

void HttpSession::call_upgrade(api::HttpRequest request, std::uint64_t seq) {
  const std::string id = request.request_id;
  std::optional<api::WsUpgrade> answer;
  if (!core_.upgrade) {
    answer = api::problem(404, "no WebSocket at this address");
  } else {
    try {
      answer = core_.upgrade(request);
    } catch (const std::exception& e) {
      spdlog::error("{}: upgrade {}: the handler threw: {}", id, request.path, e.what());
    } catch (...) {
      spdlog::error("{}: upgrade {}: the handler threw a non-standard exception", id, request.path);
    }
    if (!answer) answer = api::problem(500, "internal error");
  }
  if (auto* refusal = std::get_if<api::HttpResponse>(&*answer))
    return on_response(seq, std::move(*refusal));
  Slot& slot = pending_.back();  // dispatch() just pushed it
  slot.upgrade = std::move(std::get<api::WsHandlers>(*answer));
  read_done_ = true;
}

// ---- writing ----

void HttpSession::on_response(std::uint64_t seq, api::HttpResponse response) {
  if (finished_ || closing_ || pending_.empty()) return;
  const std::uint64_t first = pending_.front().seq;
  if (seq < first || seq - first >= pending_.size()) return;
  Slot& slot = pending_[static_cast<std::size_t>(seq - first)];
  if (slot.response || slot.written || slot.upgrade) return;
  spdlog::debug("{}: answered {}", slot.request_id, response.status);
  slot.response =
      to_beast(slot.request_id, slot.version, slot.keep_alive, slot.head, std::move(response));
  do_write();
}

void HttpSession::do_write() {
  if (finished_ || closing_ || writing_ || pending_.empty()) return;
  Slot& slot = pending_.front();
  if (slot.upgrade) return hand_over();
  if (!slot.response || slot.written) return;
  writing_ = true;
  // The message lives in the handler: a close that clears pending_ must not free it mid-write.
  auto message = std::make_shared<Response>(std::move(*slot.response));
  slot.response.reset();
  slot.keep_alive = slot.keep_alive && message->keep_alive();
  slot.written = true;
  stream_.expires_after(core_.options.read_timeout);
  http::async_write(stream_, *message,
                    [self = shared_from_this(), message](beast::error_code ec, std::size_t) {
                      self->on_write(ec);
                    });
}

void HttpSession::on_write(beast::error_code ec) {
  writing_ = false;
  if (finished_ || closing_) return;
  if (ec) return close_now();
  const bool keep = pending_.front().keep_alive;
  pending_.pop_front();
  if (!keep || (read_done_ && pending_.empty())) return close_gracefully();
  if (pending_.empty() && reading_) arm_deadline(core_.options.read_timeout);
  do_write();
  do_read();
}

void HttpSession::hand_over() {
  Slot slot = std::move(pending_.front());
  pending_.clear();
  disarm_deadline();
  finished_ = true;
  auto self = shared_from_this();
  auto ws = std::make_shared<WsSession>(core_, std::move(stream_), std::move(slot.upgrade_request),
                                        std::move(*slot.upgrade), slot.request_id);
  if (core_.replace(this, ws))
    ws->start();
  else
    ws->abandon();  // the server is stopping
}

// ---- deadline and closing ----

void HttpSession::arm_deadline(std::chrono::steady_clock::duration d) {
  deadline_.expires_after(d);
  deadline_.async_wait(
      [self = shared_from_this()](beast::error_code ec) { self->on_deadline(ec); });
}

void HttpSession::disarm_deadline() { deadline_.expires_at(net::steady_timer::time_point::max()); }

void HttpSession::on_deadline(beast::error_code ec) {
  if (ec || finished_ || deadline_.expiry() > net::steady_timer::clock_type::now()) return;
  if (draining_ || (reading_ && pending_.empty())) {
    if (!draining_) spdlog::debug("http: closed an idle or slow connection from {}", remote_);
    close_now();
  }
}

void HttpSession::close_gracefully() {
  if (finished_ || closing_) return;
  closing_ = true;
  draining_ = true;
  pending_.clear();
  beast::error_code ec;
  stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  if (ec) return close_now();
  arm_deadline(std::min<std::chrono::steady_clock::duration>(kLinger, core_.options.read_timeout));
  if (!reading_) drain();  // else on_read drains when the pending read completes
}

void HttpSession::drain() {
  stream_.expires_never();
  reading_ = true;
  stream_.async_read_some(
      net::buffer(discard_),
      [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
}

void HttpSession::close_now() {
  if (finished_) return;
  auto self = shared_from_this();  // the registry may hold the last reference
  finished_ = true;
  closing_ = true;
  pending_.clear();
  deadline_.cancel();
  beast::error_code ec;
  stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
  stream_.close();
  core_.remove(this);
}

}  // namespace unisat::server
