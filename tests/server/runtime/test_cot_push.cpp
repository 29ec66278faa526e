// The CoT push of a real server (server/runtime/cot_push.h): `--cot-push udp://...` sends one
// datagram per event of every tick of a mission with an origin to a listener on loopback,
// `tcp://...` writes them on one connection; missions without an origin send nothing; a bad
// URL stops the server at start.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/cli_runner.h"
#include "tests/support/http_client.h"
#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"

using nlohmann::json;
using namespace unisat::test;

namespace {

// A loopback socket bound to a free port (UDP, or a listening TCP one).
struct Listener {
  int fd = -1;
  int port = 0;
  explicit Listener(int type) {
    fd = socket(AF_INET, type, 0);
    REQUIRE(fd >= 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
    socklen_t len = sizeof a;
    REQUIRE(getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0);
    port = ntohs(a.sin_port);
    if (type == SOCK_STREAM) REQUIRE(listen(fd, 4) == 0);
  }
  ~Listener() { close(fd); }
};

// Reads from `fd` until `enough(text)` or the deadline; returns what arrived.
template <class Enough>
std::string read_until(int fd, Enough enough, std::chrono::seconds timeout = std::chrono::seconds(30)) {
  std::string text;
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!enough(text) && std::chrono::steady_clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 200) <= 0) continue;
    char buf[65536];
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    text += '\n';  // datagram boundary (TCP lines carry their own)
  }
  return text;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = 0; (at = text.find(what, at)) != std::string::npos; at += what.size()) ++n;
  return n;
}

json with_origin(int duration) {
  json def = short_mission(duration, 0);
  def["origin"] = {{"lat", -33.9}, {"lon", 18.4}};
  return def;
}

std::size_t estimates_of(HttpClient& c, const std::string& id, int ticks) {
  std::size_t n = 0;
  const json page = c.get("/api/v1/missions/" + id + "/ticks?from=0&to=" + std::to_string(ticks - 1) + "&limit=1000").json();
  for (const auto& t : page.at("ticks")) n += t.at("estimates").size();
  return n;
}

}  // namespace

TEST_CASE("the CoT push sends every event of every tick as a UDP datagram", "[cot]") {
  Listener udp(SOCK_DGRAM);
  ServerProcess server(fresh_db("cot-udp.db"), {"--cot-push", "udp://127.0.0.1:" + std::to_string(udp.port)});
  HttpClient c(server.port());
  const std::string plain = create(c, short_mission(5, 0));  // no origin: nothing sent
  REQUIRE(c.post("/api/v1/missions/" + plain + "/start", "").status == 200);
  wait_for(c, plain, [](const json& m) { return in_state(m, "finished"); });
  const std::string id = create(c, with_origin(20));
  REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);
  wait_for(c, id, [](const json& m) { return in_state(m, "finished"); });
  const std::size_t estimates = estimates_of(c, id, 20);
  REQUIRE(estimates > 0);
  const std::size_t expected = estimates + 20;  // and the aircraft's event of every tick
  const std::string got = read_until(udp.fd, [&](const std::string& t) { return count(t, "<event ") >= expected; });
  CHECK(count(got, "<event ") == expected);
  CHECK(count(got, "uid=\"unisat-" + id + "-") == expected);
  CHECK(got.find("unisat-" + plain) == std::string::npos);
  CHECK(count(got, "type=\"a-u-G\"") == estimates);
  CHECK(count(got, "uid=\"unisat-" + id + "-agent-uav1\" type=\"a-f-A-M-F-Q\"") == 20);
  const std::string metrics = c.get("/metrics").body;
  CHECK(metrics.find("unisat_cot_events_sent_total " + std::to_string(expected) + "\n") != std::string::npos);
  CHECK(metrics.find("unisat_cot_events_dropped_total 0\n") != std::string::npos);
}

TEST_CASE("the CoT push over TCP writes the events on one connection", "[cot]") {
  Listener tcp(SOCK_STREAM);
  ServerProcess server(fresh_db("cot-tcp.db"), {"--cot-push", "tcp://127.0.0.1:" + std::to_string(tcp.port)});
  pollfd p{tcp.fd, POLLIN, 0};
  REQUIRE(poll(&p, 1, 10000) == 1);  // the server connects at start
  const int conn = accept(tcp.fd, nullptr, nullptr);
  REQUIRE(conn >= 0);
  HttpClient c(server.port());
  const std::string id = create(c, with_origin(15));
  REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);
  wait_for(c, id, [](const json& m) { return in_state(m, "finished"); });
  const std::size_t expected = estimates_of(c, id, 15) + 15;  // and the aircraft's event of every tick
  const std::string got = read_until(conn, [&](const std::string& t) { return count(t, "</event>") >= expected; });
  close(conn);
  CHECK(count(got, "</event>") == expected);
  CHECK(count(got, "uid=\"unisat-" + id + "-") == expected);
}

TEST_CASE("a bad --cot-push URL stops the server at start", "[cot]") {
  for (const char* url : {"http://127.0.0.1:1", "udp://127.0.0.1", "udp://127.0.0.1:0", "tcp://:80", "udp://no.such.host.invalid:9"}) {
    INFO(url);
    const auto r = run_cli(std::string("serve --port 0 --db ") + (scratch_dir() / "cot-bad.db").string() + " --cot-push " + url);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--cot-push") != std::string::npos);
  }
}
