#include "server/http/http_server.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "server/http/http_session.h"
#include "server/http/server_core.h"

namespace unisat::server {
namespace {

namespace net = boost::asio;
using tcp = net::ip::tcp;
using error_code = boost::system::error_code;

// After an accept error that is not about one connection (out of file descriptors, memory).
constexpr std::chrono::milliseconds kAcceptRetry{100};
// How long stop() lets connections close cleanly before it stops the I/O threads.
constexpr std::chrono::milliseconds kStopWait{2000};

}  // namespace

struct HttpServer::Impl {
  Impl(HttpServerOptions o, HttpHandler h, UpgradeHandler u)
      : ioc(std::max(1, o.threads)),
        core(std::move(o), std::move(h), std::move(u)),
        acceptor(net::make_strand(ioc)),
        retry(acceptor.get_executor()) {}

  void accept();
  void on_accept(error_code ec, tcp::socket socket);
  void run_thread();

  net::io_context ioc;  // first: destroyed last, after everything that uses it
  ServerCore core;
  tcp::acceptor acceptor;
  net::steady_timer retry;
  std::optional<net::executor_work_guard<net::io_context::executor_type>> work;
  std::vector<std::thread> threads;
  std::uint16_t port = 0;
  std::mutex lifecycle;  // start() and stop()
  bool started = false;
  bool stopped = false;
};

void HttpServer::Impl::accept() {
  acceptor.async_accept(net::make_strand(ioc), [this](error_code ec, tcp::socket socket) {
    on_accept(ec, std::move(socket));
  });
}

void HttpServer::Impl::on_accept(error_code ec, tcp::socket socket) {
  if (!acceptor.is_open() || ec == net::error::operation_aborted) return;
  if (ec && ec != net::error::connection_aborted) {
    // EMFILE and the like: not this connection's fault; wait a little and go on accepting.
    spdlog::warn("http: accept failed: {}; retrying in {} ms", ec.message(), kAcceptRetry.count());
    retry.expires_after(kAcceptRetry);
    retry.async_wait([this](error_code e) {
      if (!e && acceptor.is_open()) accept();
    });
    return;
  }
  if (!ec) {
    if (core.connections() >= core.options.max_connections) {
      spdlog::warn("http: {} connections open, refusing one more", core.connections());
      error_code ignored;
      socket.close(ignored);
    } else {
      try {
        auto session = std::make_shared<HttpSession>(core, std::move(socket));
        if (core.add(session)) session->start();  // else the server is stopping: dropped
      } catch (const std::exception& e) {
        spdlog::error("http: could not start a connection: {}", e.what());
      }
    }
  }
  accept();
}

void HttpServer::Impl::run_thread() {
  for (;;) {
    try {
      ioc.run();
      return;
    } catch (const std::exception& e) {
      spdlog::error("http: an I/O callback threw: {}", e.what());
    } catch (...) {
      spdlog::error("http: an I/O callback threw a non-standard exception");
    }
  }
}

HttpServer::HttpServer(HttpServerOptions options, HttpHandler http, UpgradeHandler upgrade)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(http), std::move(upgrade))) {}

HttpServer::~HttpServer() { stop(); }

std::string HttpServer::start() {
  Impl& m = *impl_;
  std::lock_guard lock(m.lifecycle);
  if (m.started) return "the server was already started";
  const auto& o = m.core.options;
  std::string where = o.host;
  where.append(":").append(std::to_string(o.port));
  error_code ec;
  tcp::resolver resolver(m.ioc);
  const auto found = resolver.resolve(o.host, std::to_string(o.port), tcp::resolver::passive, ec);
  if (ec || found.empty()) {
    std::string out = "cannot resolve ";
    out.append(where).append(": ").append(ec ? ec.message() : "no address");
    return out;
  }
  const tcp::endpoint endpoint = found.begin()->endpoint();
  auto fail = [&](const char* what) {
    error_code ignored;
    m.acceptor.close(ignored);
    std::string out = "cannot ";
    out.append(what).append(" ").append(where).append(": ").append(ec.message());
    return out;
  };
  if (m.acceptor.open(endpoint.protocol(), ec)) return fail("open a socket for");
  if (m.acceptor.set_option(net::socket_base::reuse_address(true), ec)) return fail("configure");
  if (m.acceptor.bind(endpoint, ec)) return fail("bind");
  if (m.acceptor.listen(net::socket_base::max_listen_connections, ec)) return fail("listen on");
  m.port = m.acceptor.local_endpoint(ec).port();
  m.work.emplace(net::make_work_guard(m.ioc));
  net::post(m.acceptor.get_executor(), [&m] { m.accept(); });
  const int n = std::max(1, o.threads);
  for (int i = 0; i < n; ++i) m.threads.emplace_back([&m] { m.run_thread(); });
  m.started = true;
  spdlog::info("http: listening on {}:{} with {} I/O threads", o.host, m.port, n);
  return "";
}

std::uint16_t HttpServer::port() const { return impl_->port; }

void HttpServer::stop() {
  Impl& m = *impl_;
  std::lock_guard lock(m.lifecycle);
  if (!m.started || m.stopped) return;
  m.stopped = true;
  {
    std::lock_guard gate(m.core.gate->m);
    m.core.gate->open = false;
  }
  net::post(m.acceptor.get_executor(), [&m] {
    error_code ignored;
    m.acceptor.close(ignored);
    m.retry.cancel();
  });
  for (const auto& c : m.core.stop_accepting()) c->shutdown();
  if (!m.core.wait_empty(std::chrono::steady_clock::now() + kStopWait))
    spdlog::warn("http: {} connections still open after {} ms; closing them", m.core.connections(),
                 kStopWait.count());
  m.work.reset();
  m.ioc.stop();
  for (auto& t : m.threads) t.join();
  m.threads.clear();
  error_code ignored;
  m.acceptor.close(ignored);
  for (const auto& c : m.core.snapshot()) c->abandon();
  spdlog::info("http: stopped");
}

std::size_t HttpServer::connections() const { return impl_->core.connections(); }
std::size_t HttpServer::websockets() const { return impl_->core.websockets.load(); }
std::uint64_t HttpServer::dropped_frames() const { return impl_->core.dropped_frames.load(); }
std::size_t HttpServer::ws_frame_backlog_peak() const {
  return impl_->core.frame_backlog_peak.load();
}

}  // namespace unisat::server
