// The network front (server/http/http_server.h) against a real server on a loopback port with toy
// handlers: the request as handlers see it, limits, keep-alive and pipelining, late, dropped
// and failing handlers, the WebSocket queues of api/routes/ws_connection.h, and shutdown. Timing
// bounds are generous liveness bounds, not performance claims.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "api/routes/http_message.h"
#include "api/routes/ws_connection.h"
#include "server/http/http_server.h"
#include "tests/support/http_client.h"

namespace {

using namespace std::chrono_literals;
using unisat::api::HttpRequest;
using unisat::api::HttpResponse;
using unisat::api::json_response;
using unisat::api::problem;
using unisat::api::Responder;
using unisat::api::WsConnection;
using unisat::api::WsHandlers;
using unisat::api::WsUpgrade;
using unisat::server::HttpServer;
using unisat::server::HttpServerOptions;
using unisat::test::HttpClient;
using unisat::test::raw_exchange;
using unisat::test::RawConnection;
using unisat::test::WsClient;
using unisat::test::WsRefused;
using json = nlohmann::json;

HttpServerOptions test_options() {
  HttpServerOptions o;
  o.host = "127.0.0.1";
  o.port = 0;
  o.threads = 2;
  return o;
}

std::string numbered(std::string prefix, int i) {
  prefix.append(std::to_string(i));
  return prefix;
}

/// Polls `done` until true or `timeout`.
template <class F>
bool eventually(F done, std::chrono::milliseconds timeout = 5000ms) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

json echo(const HttpRequest& r) {
  return {{"method", r.method},
          {"path", r.path},
          {"query", r.query},
          {"body", r.body},
          {"id", r.request_id},
          {"remote", r.remote},
          {"x_test", r.header("x-test")}};
}

HttpServer::HttpHandler echo_handler(std::atomic<int>* calls = nullptr) {
  return [calls](HttpRequest r, Responder respond) {
    if (calls) ++*calls;
    respond(json_response(200, echo(r).dump()));
  };
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// Threads that answer later; joined when it goes out of scope.
class Later {
 public:
  ~Later() {
    std::lock_guard lock(m_);
    for (auto& t : threads_) t.join();
  }
  void after(std::chrono::milliseconds delay, std::function<void()> f) {
    std::lock_guard lock(m_);
    threads_.emplace_back([delay, f = std::move(f)] {
      std::this_thread::sleep_for(delay);
      f();
    });
  }

 private:
  std::mutex m_;
  std::vector<std::thread> threads_;
};

/// An upgrade handler that accepts every WebSocket and records what happens to it.
struct WsProbe {
  std::mutex m;
  std::condition_variable cv;
  std::shared_ptr<WsConnection> conn;
  std::vector<std::string> texts;
  HttpRequest request;
  std::atomic<int> opens{0}, closes{0};
  std::string hello;  // sent from on_open when not empty

  HttpServer::UpgradeHandler upgrade() {
    return [this](const HttpRequest& r) -> WsUpgrade {
      {
        std::lock_guard lock(m);
        request = r;
      }
      WsHandlers h;
      h.on_open = [this](std::shared_ptr<WsConnection> c) {
        if (!hello.empty()) c->send_event(hello);
        std::lock_guard lock(m);
        conn = std::move(c);
        ++opens;
        cv.notify_all();
      };
      h.on_text = [this](const std::string& text) {
        std::lock_guard lock(m);
        texts.push_back(text);
        cv.notify_all();
      };
      h.on_close = [this] { ++closes; };
      return h;
    };
  }

  std::shared_ptr<WsConnection> wait_open() {
    std::unique_lock lock(m);
    REQUIRE(cv.wait_for(lock, 5s, [this] { return conn != nullptr; }));
    return conn;
  }

  bool wait_texts(std::size_t n) {
    std::unique_lock lock(m);
    return cv.wait_for(lock, 5s, [&] { return texts.size() >= n; });
  }
};

HttpServer::HttpHandler no_http() {
  return [](HttpRequest, Responder respond) { respond(problem(404, "none")); };
}

}  // namespace

// ---- api/routes/http_message ----

TEST_CASE("problem() is an RFC 9457 problem+json with the status's reason phrase", "[http]") {
  const HttpResponse p = problem(422, "must be positive", "/clusters/0/weight");
  CHECK(p.status == 422);
  CHECK(p.content_type == "application/problem+json");
  const json j = json::parse(p.body);
  CHECK(j["type"] == "about:blank");
  CHECK(j["title"] == "Unprocessable Content");
  CHECK(j["status"] == 422);
  CHECK(j["detail"] == "must be positive");
  CHECK(j["pointer"] == "/clusters/0/weight");
  const json k = json::parse(problem(413, "too big").body);
  CHECK(k["title"] == "Content Too Large");
  CHECK_FALSE(k.contains("pointer"));
  CHECK(unisat::api::reason_phrase(431) == "Request Header Fields Too Large");
  CHECK(json_response(201, "{}").content_type == "application/json");
}

TEST_CASE("split_target decodes the path and the query", "[http]") {
  std::string path;
  std::map<std::string, std::string> query;
  REQUIRE(unisat::api::split_target("/a%2eb/c%20d?x=1&y=%20z+w&flag&x=2", path, query));
  CHECK(path == "/a.b/c d");
  CHECK(query == std::map<std::string, std::string>{{"x", "2"}, {"y", " z w"}, {"flag", ""}});
  REQUIRE(unisat::api::split_target("/p+q", path, query));
  CHECK(path == "/p+q");
  CHECK(query.empty());
  // An encoded slash or NUL in the path would be another route or a truncated file name.
  CHECK_FALSE(unisat::api::split_target("/missions/m-1%2Fstart", path, query));
  CHECK_FALSE(unisat::api::split_target("/missions/m-1%2fstart", path, query));
  CHECK_FALSE(unisat::api::split_target("/a%00b", path, query));
  REQUIRE(unisat::api::split_target("/a?to=%2F%00", path, query));
  CHECK(query.at("to") == std::string("/\0", 2));
  CHECK_FALSE(unisat::api::split_target("/a%2", path, query));
  CHECK_FALSE(unisat::api::split_target("/a%zz", path, query));
  CHECK_FALSE(unisat::api::split_target("/a?x=%4", path, query));
  HttpRequest r;
  // emplace, not operator[] = "1": g++ 12 gives a false -Wrestrict there (GCC PR 105651).
  r.headers.emplace("x-a", "1");
  r.query.emplace("n", "5");
  CHECK(r.header("x-a") == "1");
  CHECK(r.header("x-b").empty());
  REQUIRE(r.param("n") != nullptr);
  CHECK(*r.param("n") == "5");
  CHECK(r.param("m") == nullptr);
}

// ---- HTTP ----

TEST_CASE("a GET is answered with the handler's body, X-Request-Id and Server headers",
          "[http_server]") {
  HttpServer server(test_options(), echo_handler(), {});
  REQUIRE(server.start().empty());
  REQUIRE(server.port() != 0);
  HttpClient client(server.port());
  const auto r = client.get("/a%20b?x=1&y=%2F", {{"X-Test", "hi"}});
  CHECK(r.status == 200);
  CHECK(r.header("content-type") == "application/json");
  CHECK(r.header("server") == "unisat");
  const json j = r.json();
  CHECK(j["method"] == "GET");
  CHECK(j["path"] == "/a b");
  CHECK(j["query"]["y"] == "/");
  CHECK(j["x_test"] == "hi");
  CHECK(j["remote"] == "127.0.0.1");
  CHECK(r.header("x-request-id") == j["id"].get<std::string>());
  CHECK(r.header("x-request-id").rfind("r-", 0) == 0);
  CHECK(r.header("content-length") == std::to_string(r.body.size()));
}

TEST_CASE("start() says why it cannot listen", "[http_server]") {
  HttpServer first(test_options(), echo_handler(), {});
  REQUIRE(first.start().empty());
  auto o = test_options();
  o.port = first.port();
  HttpServer second(o, echo_handler(), {});
  const std::string why = second.start();
  CHECK(why.find("bind") != std::string::npos);
  CHECK(why.find(std::to_string(first.port())) != std::string::npos);
  CHECK(first.start() == "the server was already started");
}

TEST_CASE("keep-alive: several requests on one connection", "[http_server]") {
  HttpServer server(test_options(), echo_handler(), {});
  REQUIRE(server.start().empty());
  HttpClient client(server.port());
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) {
    const auto r = client.post("/echo", numbered("{\"n\":", i) + "}");
    REQUIRE(r.status == 200);
    CHECK(r.json()["body"] == numbered("{\"n\":", i) + "}");
    ids.push_back(r.header("x-request-id"));
  }
  CHECK(client.del("/thing/1").json()["method"] == "DELETE");
  CHECK(server.connections() == 1);
  for (std::size_t i = 1; i < ids.size(); ++i) CHECK(ids[i - 1] < ids[i]);
}

TEST_CASE("pipelined requests are answered in order when the first answers later",
          "[http_server]") {
  Later later;
  std::atomic<long long> fast_called{0}, slow_answered{0};
  auto now = [] { return std::chrono::steady_clock::now().time_since_epoch().count(); };
  HttpServer server(test_options(),
                    [&](HttpRequest r, Responder respond) {
                      if (r.path == "/slow") {
                        later.after(50ms, [respond, &slow_answered, now] {
                          slow_answered = now();
                          respond(json_response(200, "\"slow\""));
                        });
                      } else {
                        fast_called = now();
                        respond(json_response(200, "\"fast\""));
                      }
                    },
                    {});
  REQUIRE(server.start().empty());
  const std::string reply =
      raw_exchange(server.port(),
                   "GET /slow HTTP/1.1\r\nHost: t\r\n\r\n"
                   "GET /fast HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n");
  const auto slow = reply.find("\"slow\"");
  const auto fast = reply.find("\"fast\"");
  REQUIRE(slow != std::string::npos);
  REQUIRE(fast != std::string::npos);
  CHECK(slow < fast);
  CHECK(count(reply, "HTTP/1.1 200 OK") == 2);
  // The second request was handed to its handler while the first was still pending.
  CHECK(fast_called.load() < slow_answered.load());
}

TEST_CASE("a body over max_body_bytes gets 413 and the handler is not called", "[http_server]") {
  auto o = test_options();
  o.max_body_bytes = 1024;
  std::atomic<int> calls{0};
  HttpServer server(o, echo_handler(&calls), {});
  REQUIRE(server.start().empty());
  HttpClient client(server.port());
  const auto r = client.post("/echo", std::string(4096, 'a'));
  CHECK(r.status == 413);
  CHECK(r.header("content-type") == "application/problem+json");
  CHECK(r.json()["status"] == 413);
  CHECK(r.json()["title"] == "Content Too Large");
  CHECK(r.header("connection") == "close");
  // A chunked body is counted as it arrives.
  std::string chunked =
      "POST /echo HTTP/1.1\r\nHost: t\r\nTransfer-Encoding: chunked\r\n\r\n800\r\n";
  chunked.append(2048, 'b').append("\r\n0\r\n\r\n");
  CHECK(raw_exchange(server.port(), chunked).rfind("HTTP/1.1 413", 0) == 0);
  CHECK(calls == 0);
  CHECK(client.post("/echo", std::string(1024, 'a')).status == 200);
  CHECK(calls == 1);
}

TEST_CASE("a header block over max_header_bytes gets 431", "[http_server]") {
  auto o = test_options();
  o.max_header_bytes = 1024;
  std::atomic<int> calls{0};
  HttpServer server(o, echo_handler(&calls), {});
  REQUIRE(server.start().empty());
  HttpClient client(server.port());
  const auto r = client.get("/x", {{"X-Big", std::string(4096, 'h')}});
  CHECK(r.status == 431);
  CHECK(r.header("content-type") == "application/problem+json");
  CHECK(r.json()["status"] == 431);
  CHECK(calls == 0);
  CHECK(client.get("/x", {{"X-Small", "s"}}).status == 200);
}

TEST_CASE("a bad percent-encoding or a malformed request gets 400 without the handler",
          "[http_server]") {
  std::atomic<int> calls{0};
  HttpServer server(test_options(), echo_handler(&calls), {});
  REQUIRE(server.start().empty());
  HttpClient client(server.port());
  const auto r = client.get("/a%zz");
  CHECK(r.status == 400);
  CHECK(r.header("content-type") == "application/problem+json");
  CHECK(client.get("/a?limit=%4").status == 400);
  CHECK(raw_exchange(server.port(), "NOT A REQUEST\r\n\r\n").rfind("HTTP/1.1 400", 0) == 0);
  CHECK(calls == 0);
  CHECK(client.get("/fine").status == 200);
}

TEST_CASE("HEAD is answered like GET without the body", "[http_server]") {
  HttpServer server(test_options(), echo_handler(), {});
  REQUIRE(server.start().empty());
  const std::string reply =
      raw_exchange(server.port(), "HEAD /h HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n");
  REQUIRE(reply.rfind("HTTP/1.1 200", 0) == 0);
  const auto end = reply.find("\r\n\r\n");
  REQUIRE(end != std::string::npos);
  CHECK(end + 4 == reply.size());
  CHECK(reply.find("Content-Length: ") != std::string::npos);
  CHECK(reply.find("Content-Length: 0\r\n") == std::string::npos);
}

TEST_CASE("a slow upload is closed after read_timeout in total and others are still served",
          "[http_server]") {
  auto o = test_options();
  o.read_timeout = 300ms;
  std::atomic<int> calls{0};
  HttpServer server(o, echo_handler(&calls), {});
  REQUIRE(server.start().empty());
  RawConnection slow(server.port());
  const auto t0 = std::chrono::steady_clock::now();
  REQUIRE(slow.send("POST /echo HTTP/1.1\r\nHost: t\r\n"));
  bool closed = false;
  const std::string trickle(200, 'a');
  for (char c : trickle) {  // one header byte every 25 ms: 5 s if never closed
    if (!slow.send(std::string(1, c)) || slow.wait_closed(25ms)) {
      closed = true;
      break;
    }
  }
  CHECK(closed);
  CHECK(std::chrono::steady_clock::now() - t0 < 3s);
  CHECK(calls == 0);
  HttpClient other(server.port());
  CHECK(other.get("/after").status == 200);
  // An idle keep-alive connection is closed too; the client reconnects.
  REQUIRE(eventually([&] { return server.connections() == 0; }));
  CHECK(other.get("/again").status == 200);
}

TEST_CASE("a handler that throws gets 500 without the exception text", "[http_server]") {
  HttpServer server(test_options(),
                    [](HttpRequest r, Responder respond) {
                      if (r.path == "/throw") throw std::runtime_error("secret database detail");
                      respond(json_response(200, "{}"));
                    },
                    {});
  REQUIRE(server.start().empty());
  HttpClient client(server.port());
  const auto r = client.get("/throw");
  CHECK(r.status == 500);
  CHECK(r.header("content-type") == "application/problem+json");
  CHECK(r.json()["detail"] == "internal error");
  CHECK(r.body.find("secret") == std::string::npos);
  CHECK(client.get("/ok").status == 200);
}

TEST_CASE("Responders: late, dropped, twice, after the client left, after stop", "[http_server]") {
  std::mutex m;
  std::vector<Responder> held;
  HttpServer server(test_options(),
                    [&](HttpRequest r, Responder respond) {
                      if (r.path == "/hold") {
                        std::lock_guard lock(m);
                        held.push_back(std::move(respond));
                      } else if (r.path == "/drop") {
                        // dropped uncalled: the server answers 500
                      } else if (r.path == "/twice") {
                        respond(json_response(200, "\"first\""));
                        respond(json_response(201, "\"second\""));
                      } else {
                        respond(json_response(200, "{}"));
                      }
                    },
                    {});
  REQUIRE(server.start().empty());
  auto held_count = [&] {
    std::lock_guard lock(m);
    return held.size();
  };
  HttpClient client(server.port());
  CHECK(client.get("/drop").status == 500);
  const auto twice = client.get("/twice");
  CHECK(twice.status == 200);
  CHECK(twice.body == "\"first\"");
  CHECK(client.get("/ok").status == 200);  // the connection is still in step

  SECTION("called after the client disconnected") {
    {
      RawConnection c(server.port());
      REQUIRE(c.send("GET /hold HTTP/1.1\r\nHost: t\r\n\r\n"));
      REQUIRE(eventually([&] { return held_count() == 1; }));
    }
    std::this_thread::sleep_for(100ms);
    held[0](json_response(200, "{}"));
    held.clear();
    CHECK(eventually([&] { return server.connections() == 1; }));  // only `client`'s
    CHECK(client.get("/ok").status == 200);
  }
  SECTION("called after the server stopped") {
    RawConnection c(server.port());
    REQUIRE(c.send("GET /hold HTTP/1.1\r\nHost: t\r\n\r\n"));
    REQUIRE(eventually([&] { return held_count() == 1; }));
    server.stop();
    CHECK(server.connections() == 0);
    held[0](json_response(200, "{}"));
    held.clear();
  }
}

TEST_CASE("beyond max_connections new connections are closed at once", "[http_server]") {
  auto o = test_options();
  o.max_connections = 2;
  HttpServer server(o, echo_handler(), {});
  REQUIRE(server.start().empty());
  auto a = std::make_unique<RawConnection>(server.port());
  RawConnection b(server.port());
  REQUIRE(eventually([&] { return server.connections() == 2; }));
  RawConnection c(server.port());
  CHECK(c.wait_closed(5s));
  CHECK(c.received().empty());
  a.reset();
  REQUIRE(eventually([&] { return server.connections() == 1; }));
  HttpClient client(server.port());
  CHECK(client.get("/x").status == 200);
}

// Not in the sanitizer build: its runtime needs file descriptors of its own (UBSan's vptr
// check probes memory through a pipe), so running out of them there reports false errors.
#if !defined(__SANITIZE_ADDRESS__)
TEST_CASE("an accept error (out of file descriptors) does not stop the accept loop",
          "[http_server]") {
  HttpServer server(test_options(), echo_handler(), {});
  REQUIRE(server.start().empty());
  int highest = 0;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd"))
    highest = std::max(highest, std::stoi(e.path().filename().string()));
  rlimit saved{};
  REQUIRE(::getrlimit(RLIMIT_NOFILE, &saved) == 0);
  rlimit low = saved;
  low.rlim_cur = static_cast<rlim_t>(highest) + 8;
  REQUIRE(::setrlimit(RLIMIT_NOFILE, &low) == 0);
  std::vector<int> filler;
  for (int fd; (fd = ::open("/dev/null", O_RDONLY)) >= 0;) filler.push_back(fd);
  REQUIRE(!filler.empty());
  ::close(filler.back());  // room for the client's socket only: the server's accept fails
  filler.pop_back();
  // Not always 0 (seen once as 1 under ctest -j2): most likely a test process beside this one
  // connected to this port number, which a server of its own had before, in time to be
  // accepted before the descriptors ran out.
  const std::size_t before = server.connections();
  auto client = std::make_unique<RawConnection>(server.port());
  std::this_thread::sleep_for(300ms);
  const std::size_t while_full = server.connections();
  for (int fd : filler) ::close(fd);
  REQUIRE(::setrlimit(RLIMIT_NOFILE, &saved) == 0);
  CHECK(while_full <= before);  // nothing accepted while no descriptor was free
  // Room again: the accept loop goes on (retrying every 100 ms) and the client is served.
  REQUIRE(client->send("GET /x HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n"));
  client->wait_closed(5s);
  CHECK(client->received().rfind("HTTP/1.1 200", 0) == 0);
}
#endif

// ---- WebSocket ----

TEST_CASE("a refused upgrade reaches the client as the handler's HTTP response",
          "[http_server][ws]") {
  HttpServer server(test_options(), no_http(), [](const HttpRequest& r) -> WsUpgrade {
    if (r.path == "/throw") throw std::runtime_error("secret");
    return problem(403, "no such token");
  });
  REQUIRE(server.start().empty());
  int status = 0;
  std::string body;
  try {
    WsClient c(server.port(), "/ws");
  } catch (const WsRefused& e) {
    status = e.status;
    body = e.body;
  }
  CHECK(status == 403);
  CHECK(json::parse(body)["detail"] == "no such token");
  status = 0;
  try {
    WsClient c(server.port(), "/throw");
  } catch (const WsRefused& e) {
    status = e.status;
    body = e.body;
  }
  CHECK(status == 500);
  CHECK(body.find("secret") == std::string::npos);
  CHECK(server.websockets() == 0);
}

TEST_CASE("an accepted WebSocket: on_open, ordered messages, on_text, on_close once",
          "[http_server][ws]") {
  WsProbe probe;
  probe.hello = "hello";
  HttpServer server(test_options(), no_http(), probe.upgrade());
  REQUIRE(server.start().empty());
  WsClient client(server.port(), "/ws/missions/7?since=3",
                  {{"Sec-WebSocket-Protocol", "bearer.tok, unisat"}});
  CHECK(client.handshake_headers().at("sec-websocket-protocol") == "bearer.tok");
  auto conn = probe.wait_open();
  {
    std::lock_guard lock(probe.m);
    CHECK(probe.request.path == "/ws/missions/7");
    CHECK(probe.request.query.at("since") == "3");
    CHECK(probe.request.header("sec-websocket-protocol") == "bearer.tok, unisat");
  }
  CHECK(conn->is_open());
  CHECK(server.websockets() == 1);
  conn->send_event("e1");
  conn->send_frame(0, "tick", false);
  conn->send_frame(1, std::string("\x01\x02", 2), true);
  conn->send_event("e2");
  CHECK(client.read(5s) == "hello");
  CHECK(client.read(5s) == "e1");
  CHECK(client.read(5s) == "tick");
  CHECK_FALSE(client.last_binary());
  CHECK(client.read(5s) == std::string("\x01\x02", 2));
  CHECK(client.last_binary());
  CHECK(client.read(5s) == "e2");
  CHECK_FALSE(client.read(50ms).has_value());  // nothing more, still open
  client.send("{\"cmd\":\"pause\"}");
  REQUIRE(probe.wait_texts(1));
  CHECK(probe.texts[0] == "{\"cmd\":\"pause\"}");
  client.close();
  CHECK(client.close_code() == 1000);
  REQUIRE(eventually([&] { return probe.closes == 1; }));
  CHECK(eventually([&] { return server.websockets() == 0 && server.connections() == 0; }));
  std::this_thread::sleep_for(50ms);
  CHECK(probe.closes == 1);
  CHECK_FALSE(conn->is_open());
  conn->send_event("late");  // harmless
  conn->close(1000, "late");
}

TEST_CASE("a WebSocket message over ws_max_message_bytes closes with 1009", "[http_server][ws]") {
  auto o = test_options();
  o.ws_max_message_bytes = 1024;
  WsProbe probe;
  HttpServer server(o, no_http(), probe.upgrade());
  REQUIRE(server.start().empty());
  WsClient client(server.port(), "/ws");
  probe.wait_open();
  client.send(std::string(4096, 'm'));
  CHECK_FALSE(client.read(5s).has_value());
  CHECK(client.close_code() == 1009);
  CHECK(eventually([&] { return probe.closes == 1; }));
  CHECK(probe.texts.empty());
}

TEST_CASE("a client that does not read: frames are coalesced, events all arrive in order",
          "[http_server][ws]") {
  auto o = test_options();
  o.ws_channel_depth = 4;
  o.ws_write_timeout = 30s;
  WsProbe probe;
  HttpServer server(o, no_http(), probe.upgrade());
  REQUIRE(server.start().empty());
  WsClient client(server.port(), "/ws", {}, 64 << 10);
  auto conn = probe.wait_open();
  const std::string big(256 << 10, 'x');
  for (int i = 0; i < 200; ++i) {  // 50 MiB: far more than the socket buffers hold
    if (i % 20 == 0) conn->send_event(numbered("e", i / 20));
    std::string frame = numbered("", i);
    frame.append(":").append(big);
    conn->send_frame(1, std::move(frame), true);
  }
  const std::uint64_t dropped = conn->dropped();
  CHECK(dropped > 0);
  CHECK(server.dropped_frames() == dropped);
  CHECK(server.ws_frame_backlog_peak() <= 4);
  CHECK(conn->is_open());

  std::vector<std::string> events;
  std::vector<int> frames;
  while (frames.empty() || frames.back() != 199) {
    const auto m = client.read(5s);
    REQUIRE(m.has_value());
    if (client.last_binary())
      frames.push_back(std::stoi(m->substr(0, m->find(':'))));
    else
      events.push_back(*m);
  }
  std::vector<std::string> expected;
  for (int k = 0; k < 10; ++k) expected.push_back(numbered("e", k));
  CHECK(events == expected);
  for (std::size_t i = 1; i < frames.size(); ++i) CHECK(frames[i - 1] < frames[i]);
  CHECK(frames.size() + conn->dropped() == 200);
  CHECK(server.ws_frame_backlog_peak() <= 4);
}

TEST_CASE("a client that does not read huge events is closed with 1008", "[http_server][ws]") {
  auto o = test_options();
  o.ws_write_timeout = 300ms;
  WsProbe probe;
  HttpServer server(o, no_http(), probe.upgrade());
  REQUIRE(server.start().empty());

  SECTION("after ws_write_timeout") {
    WsClient client(server.port(), "/ws", {}, 64 << 10);
    auto conn = probe.wait_open();
    const std::string big(1 << 20, 'y');
    for (int i = 0; i < 16; ++i) conn->send_event(big);  // 16 MiB: the write blocks
    REQUIRE(eventually([&] { return !conn->is_open(); }, 10s));
    int got = 0;
    while (client.read(5s)) ++got;
    CHECK(got < 16);
    CHECK(client.close_code() == 1008);
  }
  SECTION("when more than ws_event_cap events are pending") {
    auto o2 = test_options();
    o2.ws_event_cap = 3;
    WsProbe probe2;
    HttpServer capped(o2, no_http(), probe2.upgrade());
    REQUIRE(capped.start().empty());
    WsClient client(capped.port(), "/ws", {}, 64 << 10);
    auto conn = probe2.wait_open();
    const std::string big(1 << 20, 'y');
    for (int i = 0; i < 16; ++i) conn->send_event(big);
    CHECK_FALSE(conn->is_open());
    int got = 0;
    while (client.read(5s)) ++got;
    CHECK(got < 16);
    CHECK(client.close_code() == 1008);
    CHECK(eventually([&] { return probe2.closes == 1; }));
  }
  CHECK(eventually([&] { return server.websockets() == 0; }));
}

TEST_CASE("stop() closes WebSockets with 1001 and returns promptly", "[http_server][ws]") {
  WsProbe probe;
  auto server = std::make_unique<HttpServer>(test_options(), echo_handler(), probe.upgrade());
  REQUIRE(server->start().empty());
  WsClient ws(server->port(), "/ws");
  auto conn = probe.wait_open();
  HttpClient http(server->port());
  REQUIRE(http.get("/idle").status == 200);  // an idle keep-alive connection
  CHECK(server->connections() == 2);
  const auto t0 = std::chrono::steady_clock::now();
  server->stop();
  CHECK(std::chrono::steady_clock::now() - t0 < 5s);
  CHECK(probe.closes == 1);
  CHECK(server->connections() == 0);
  CHECK(server->websockets() == 0);
  CHECK_FALSE(conn->is_open());
  conn->send_event("after stop");  // a no-op
  server->stop();                  // idempotent
  server.reset();
  conn->send_event("after the server is gone");
  CHECK_FALSE(ws.read(5s).has_value());
  CHECK(ws.close_code() == 1001);
}
