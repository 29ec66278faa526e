#include "server/runtime/cot_push.h"

#include <spdlog/spdlog.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <charconv>
#include <chrono>
#include <deque>
#include <optional>
#include <thread>

namespace unisat::server {

namespace asio = boost::asio;
using udp = asio::ip::udp;
using tcp = asio::ip::tcp;

struct CotPush::Impl {
  CotPush& owner;
  bool is_udp = true;
  asio::io_context ioc;
  asio::executor_work_guard<asio::io_context::executor_type> work{ioc.get_executor()};
  udp::socket usock{ioc};
  udp::endpoint uep;
  tcp::socket tsock{ioc};
  tcp::resolver::results_type tendpoints;
  asio::steady_timer retry{ioc};
  bool connected = false, connecting = false, writing = false;
  std::deque<std::string> queue;
  std::thread thread;

  explicit Impl(CotPush& o) : owner(o) {}

  void enqueue(std::string msg) {  // on the pusher's thread
    if (!is_udp && !connected) {
      owner.dropped_.fetch_add(1);
      connect();
      return;
    }
    if (queue.size() >= kQueueCap) {
      queue.pop_front();
      owner.dropped_.fetch_add(1);
    }
    queue.push_back(std::move(msg));
    pump();
  }

  void pump() {
    if (writing || queue.empty()) return;
    writing = true;
    if (is_udp) {
      usock.async_send_to(asio::buffer(queue.front()), uep, [this](boost::system::error_code ec, std::size_t) {
        done(ec);
      });
    } else {
      asio::async_write(tsock, asio::buffer(queue.front()), [this](boost::system::error_code ec, std::size_t) {
        done(ec);
      });
    }
  }

  void done(boost::system::error_code ec) {
    writing = false;
    if (ec) {
      owner.dropped_.fetch_add(queue.size());
      queue.clear();
      if (!is_udp) {
        spdlog::warn("cot-push: {}: {}: reconnecting", owner.url_, ec.message());
        boost::system::error_code ignored;
        tsock.close(ignored);
        connected = false;
        schedule_connect();
      }
      return;
    }
    owner.sent_.fetch_add(1);
    queue.pop_front();
    pump();
  }

  void connect() {
    if (connected || connecting) return;
    connecting = true;
    asio::async_connect(tsock, tendpoints, [this](boost::system::error_code ec, const tcp::endpoint&) {
      connecting = false;
      if (ec) {
        spdlog::warn("cot-push: cannot connect to {}: {}", owner.url_, ec.message());
        boost::system::error_code ignored;
        tsock.close(ignored);
        schedule_connect();
        return;
      }
      connected = true;
      spdlog::info("cot-push: connected to {}", owner.url_);
    });
  }

  void schedule_connect() {
    if (connecting) return;
    connecting = true;
    retry.expires_after(std::chrono::seconds(1));
    retry.async_wait([this](boost::system::error_code ec) {
      connecting = false;
      if (!ec) connect();
    });
  }
};

std::variant<std::unique_ptr<CotPush>, std::string> CotPush::create(const std::string& url) {
  const auto bad = [&](const std::string& why) {
    return "--cot-push " + url + ": " + why + " (expected udp://HOST:PORT or tcp://HOST:PORT)";
  };
  const auto scheme_end = url.find("://");
  if (scheme_end == std::string::npos) return bad("no scheme");
  const std::string scheme = url.substr(0, scheme_end);
  if (scheme != "udp" && scheme != "tcp") return bad("unknown scheme '" + scheme + "'");
  const std::string rest = url.substr(scheme_end + 3);
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0) return bad("no host:port");
  std::string host = rest.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  const std::string port_text = rest.substr(colon + 1);
  unsigned port = 0;
  const auto [p, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (ec != std::errc() || p != port_text.data() + port_text.size() || port == 0 || port > 65535)
    return bad("the port must be 1..65535");

  std::unique_ptr<CotPush> push(new CotPush());
  push->url_ = url;
  push->impl_ = std::make_unique<Impl>(*push);
  Impl& im = *push->impl_;
  im.is_udp = scheme == "udp";
  boost::system::error_code rec;
  if (im.is_udp) {
    udp::resolver r(im.ioc);
    const auto eps = r.resolve(host, port_text, rec);
    if (rec || eps.empty()) return bad("cannot resolve '" + host + "': " + rec.message());
    im.uep = *eps.begin();
    im.usock.open(im.uep.protocol(), rec);
    if (rec) return bad("cannot open a UDP socket: " + rec.message());
  } else {
    tcp::resolver r(im.ioc);
    im.tendpoints = r.resolve(host, port_text, rec);
    if (rec || im.tendpoints.empty()) return bad("cannot resolve '" + host + "': " + rec.message());
    asio::post(im.ioc, [&im] { im.connect(); });
  }
  im.thread = std::thread([&im] { im.ioc.run(); });
  spdlog::info("cot-push: sending the tracks of missions with an origin to {}", url);
  return push;
}

CotPush::~CotPush() {
  if (!impl_) return;
  impl_->work.reset();
  impl_->ioc.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

void CotPush::send(const std::string& events) {
  std::size_t start = 0;
  while (start < events.size()) {
    std::size_t end = events.find('\n', start);
    if (end == std::string::npos) end = events.size();
    if (end > start) {
      // TCP receivers (TAK) read events back to back; keep the newline as the separator.
      std::string msg = events.substr(start, end - start);
      if (!impl_->is_udp) msg += '\n';
      asio::post(impl_->ioc, [im = impl_.get(), msg = std::move(msg)]() mutable { im->enqueue(std::move(msg)); });
    }
    start = end + 1;
  }
}

}  // namespace unisat::server
