// The mission server end to end: a real `unisat serve` process on a loopback port with a
// real SQLite file, driven over HTTP and WebSocket.
#include <catch2/catch.hpp>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "db/store.h"
#include "tests/support/cli_runner.h"
#include "tests/support/http_client.h"
#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"

using nlohmann::json;
using namespace unisat::test;
using namespace std::chrono_literals;


TEST_CASE("a simulated mission is created, stepped, resumed, paused and stopped over HTTP", "[server]") {
  ServerProcess server(fresh_db("lifecycle.db"));
  HttpClient c(server.port());

  const auto created = c.post("/api/v1/missions", short_mission(400, 0).dump());
  REQUIRE(created.status == 201);
  const json m = created.json();
  const std::string id = m.at("id");
  CHECK(created.headers.at("location") == "/api/v1/missions/" + id);
  CHECK(m.at("state") == "draft");
  CHECK(m.at("source") == "simulated");
  CHECK(m.at("planner") == "unisat");
  CHECK(m.at("seed") == 3);
  CHECK(m.at("ticks") == 0);
  CHECK(c.get("/api/v1/missions/" + id + "/tracks").json().at("t").is_null());

  // Step: one tick at a time; the mission is then paused.
  const auto s0 = c.post("/api/v1/missions/" + id + "/step", "");
  INFO(s0.body);
  REQUIRE(s0.status == 200);
  CHECK(s0.json().at("tick").at("t") == 0);
  CHECK(s0.json().at("mission").at("state") == "paused");
  const auto s1 = c.post("/api/v1/missions/" + id + "/step", "");
  CHECK(s1.json().at("tick").at("t") == 1);
  CHECK(s1.json().at("tick").at("type") == "tick");

  // Resume at 50 ticks per second, then pause: the mission stops ticking.
  const auto r = c.post("/api/v1/missions/" + id + "/resume", R"({"speed": 50})");
  REQUIRE(r.status == 200);
  CHECK(r.json().at("state") == "running");
  CHECK(r.json().at("speed") == 50.0);
  wait_for(c, id, [](const json& j) { return j.at("ticks").get<int>() >= 8; });
  REQUIRE(c.post("/api/v1/missions/" + id + "/pause", "").status == 200);
  const int paused_at = mission(c, id).at("ticks");
  std::this_thread::sleep_for(300ms);
  CHECK(mission(c, id).at("ticks") == paused_at);
  CHECK(mission(c, id).at("state") == "paused");

  // The views of the latest tick.
  const json tracks = c.get("/api/v1/missions/" + id + "/tracks").json();
  CHECK(tracks.at("t") == paused_at - 1);
  CHECK(tracks.at("tracks").is_array());
  const json belief = c.get("/api/v1/missions/" + id + "/belief").json();
  CHECK(belief.at("cardinality").size() > 1);
  CHECK(belief.at("lmb").size() > 0);
  double total = 0;
  for (double p : belief.at("cardinality")) total += p;
  CHECK(total == Approx(1.0).margin(1e-9));
  const json plan = c.get("/api/v1/missions/" + id + "/plan").json();
  // The 13 straight candidates and one per area or group of found tracks, over one common
  // horizon: the chosen path's waypoints, one per step of it.
  const json& cands = plan.at("plan").at("candidates");
  CHECK(cands.size() >= 13);
  CHECK(plan.at("plan").at("waypoints").size() >= 40);
  bool chosen = false;
  for (const auto& k : cands) chosen = chosen || k.at("action") == plan.at("plan").at("best");
  CHECK(chosen);

  // Stored ticks by range, in order; particles of a tick, cut to max.
  const json ticks = c.get("/api/v1/missions/" + id + "/ticks?from=0&to=3").json();
  REQUIRE(ticks.at("ticks").size() == 4);
  for (int t = 0; t < 4; ++t) CHECK(ticks.at("ticks")[t].at("t") == t);
  const json page = c.get("/api/v1/missions/" + id + "/ticks?from=0&limit=2").json();
  CHECK(page.at("ticks").size() == 2);
  CHECK(page.at("next") == 2);
  const json parts = c.get("/api/v1/missions/" + id + "/particles?tick=1&max=10").json();
  CHECK(parts.at("t") == 1);
  REQUIRE(parts.at("labels").size() > 0);
  for (const auto& l : parts.at("labels")) CHECK(l.at("points").size() <= 10);

  // Stop: terminal; it cannot start or step again.
  const auto stopped = c.post("/api/v1/missions/" + id + "/stop", "");
  CHECK(stopped.json().at("state") == "stopped");
  CHECK(c.post("/api/v1/missions/" + id + "/start", "").status == 409);
  CHECK(c.post("/api/v1/missions/" + id + "/step", "").status == 409);
  const json listed = c.get("/api/v1/missions?state=stopped").json();
  REQUIRE(listed.at("missions").size() == 1);
  CHECK(listed.at("missions")[0].at("id") == id);
  CHECK(server.stop() == 0);  // a clean exit (no sanitizer report in the ASan build)
}

TEST_CASE("the same seed gives the same ticks, and a mission runs to its end and is finished", "[server]") {
  ServerProcess server(fresh_db("determinism.db"));
  HttpClient c(server.port());
  const std::string a = create(c, short_mission(30, 0, 11));
  const std::string b = create(c, short_mission(30, 0, 11));
  const std::string other = create(c, short_mission(30, 0, 12));
  for (const auto& id : {a, b, other}) REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);
  for (const auto& id : {a, b, other}) {
    const json m = wait_for(c, id, [](const json& j) { return !in_state(j, "running"); });
    CHECK(m.at("state") == "finished");
    CHECK(m.at("ticks") == 30);
  }
  const json ta = c.get("/api/v1/missions/" + a + "/ticks?limit=1000").json().at("ticks");
  const json tb = c.get("/api/v1/missions/" + b + "/ticks?limit=1000").json().at("ticks");
  const json tc = c.get("/api/v1/missions/" + other + "/ticks?limit=1000").json().at("ticks");
  REQUIRE(ta.size() == 30);
  CHECK(ta.dump() == tb.dump());
  CHECK(ta.dump() != tc.dump());
  CHECK(c.post("/api/v1/missions/" + a + "/start", "").status == 409);
  CHECK(server.stop() == 0);
}

TEST_CASE("the stream delivers every tick in order to two clients at once", "[server]") {
  ServerProcess server(fresh_db("stream.db"));
  HttpClient c(server.port());
  const std::string id = create(c, short_mission(60, 100));
  WsClient w1(server.port(), "/api/v1/missions/" + id + "/stream?particles=20");
  WsClient w2(server.port(), "/api/v1/missions/" + id + "/stream");
  REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);

  auto collect = [](WsClient& w, std::vector<int>& ticks, int& particle_frames, int& max_points, bool& finished) {
    while (auto msg = w.read(10s)) {
      const json j = json::parse(*msg);
      if (j.at("type") == "tick") ticks.push_back(j.at("t"));
      if (j.at("type") == "particles") {
        ++particle_frames;
        for (const auto& l : j.at("labels")) max_points = std::max(max_points, static_cast<int>(l.at("points").size()));
      }
      if (j.at("type") == "state" && j.at("state") == "finished") {
        finished = true;
        break;
      }
    }
  };
  std::vector<int> t1, t2;
  int p1 = 0, p2 = 0, m1 = 0, m2 = 0;
  bool f1 = false, f2 = false;
  std::thread reader([&] { collect(w2, t2, p2, m2, f2); });
  collect(w1, t1, p1, m1, f1);
  reader.join();
  CHECK(f1);
  CHECK(f2);
  for (const auto* ticks : {&t1, &t2}) {
    REQUIRE(ticks->size() == 60);
    for (int t = 0; t < 60; ++t) CHECK((*ticks)[static_cast<std::size_t>(t)] == t);
  }
  CHECK(p1 == 60);
  CHECK(m1 <= 20);
  CHECK(m1 > 0);
  CHECK(p2 == 0);
  CHECK(server.stop() == 0);
}

TEST_CASE("a client that never reads does not slow the mission or grow the server's memory", "[server]") {
  ServerProcess server(fresh_db("slow.db"), {"--particles", "1000"});
  HttpClient c(server.port());
  const std::string id = create(c, short_mission(300, 0));
  const long rss0 = server.rss_kib();
  WsClient stalled(server.port(), "/api/v1/missions/" + id + "/stream?particles=1000");  // never read
  WsClient watcher(server.port(), "/api/v1/missions/" + id + "/stream");
  REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);
  bool finished = false;
  int ticks = 0;
  while (auto msg = watcher.read(30s)) {
    const json j = json::parse(*msg);
    if (j.at("type") == "tick") ++ticks;
    if (j.at("type") == "state" && j.at("state") == "finished") {
      finished = true;
      break;
    }
  }
  CHECK(finished);
  CHECK(ticks == 300);
  const long rss1 = server.rss_kib();
  // Without coalescing the stalled client's queue would hold 300 frames of about 600 kB.
  // Under AddressSanitizer freed memory sits in its quarantine (256 MB), so resident memory
  // says nothing there; the dropped-frame count below still shows the coalescing.
  INFO("RSS before " << rss0 << " KiB, after " << rss1 << " KiB");
#ifndef UNISAT_SANITIZED
  CHECK(rss1 - rss0 < 120 * 1024);
#endif
  const std::string metrics = c.get("/metrics").body;
  const auto at = metrics.find("\nunisat_dropped_frames_total ");
  REQUIRE(at != std::string::npos);
  CHECK(std::stod(metrics.substr(at + 29)) > 0);
  CHECK(server.stop() == 0);
}

TEST_CASE("a live mission driven by posted scans gives the same belief as unisat filter", "[server]") {
  const std::string src = UNISAT_SOURCE_DIR;
  const auto filtered = run_cli("filter --mission " + src + "/data/demo/mission.json --scans " + src +
                                "/data/demo/scans.jsonl --seed 7");
  REQUIRE(filtered.exit_code == 0);
  std::vector<json> expected;
  {
    std::istringstream in(filtered.out);
    std::string line;
    while (std::getline(in, line)) expected.push_back(json::parse(line));
  }
  ServerProcess server(fresh_db("live.db"));
  HttpClient c(server.port());
  std::ifstream mf(src + "/data/demo/mission.json");
  json def = json::parse(mf);
  def["source"] = "live";
  def["seed"] = 7;
  const std::string id = create(c, def);
  const std::string scans = "/api/v1/missions/" + id + "/scans";
  std::ifstream sf(src + "/data/demo/scans.jsonl");
  std::string line, last;
  CHECK(c.post(scans, "{\"t\": 0, \"agent\": {\"x\": 1, \"y\": 1}}").status == 409);  // not started
  REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);
  std::size_t i = 0;
  while (std::getline(sf, line)) {
    const auto r = c.post(scans, line);
    INFO("scan " << i << ": " << r.body);
    REQUIRE(r.status == 200);
    const json tick = r.json().at("tick");
    const json& e = expected.at(i);
    CHECK(tick.at("t") == e.at("t"));
    CHECK(tick.at("cardinality") == e.at("cardinality"));
    CHECK(tick.at("entropy") == e.at("entropy"));
    CHECK(tick.at("hypotheses") == e.at("hypotheses"));
    CHECK(tick.at("lmb") == e.at("lmb"));
    CHECK(tick.at("estimates") == e.at("estimates"));
    CHECK(r.json().at("plan").at("plan").at("candidates").size() >= 13);  // the straight 13 and the goals
    last = line;
    ++i;
  }
  CHECK(i == expected.size());
  // An old or a duplicate t is a conflict and changes nothing.
  const int ticks = mission(c, id).at("ticks");
  const auto dup = c.post(scans, last);
  CHECK(dup.status == 409);
  CHECK(dup.headers.at("content-type") == "application/problem+json");
  CHECK(c.post(scans, R"({"t": 3, "agent": {"x": 100, "y": 100}})").status == 409);
  CHECK(mission(c, id).at("ticks") == ticks);
  CHECK(c.post("/api/v1/missions/" + id + "/step", "").status == 409);
  CHECK(server.stop() == 0);
}

TEST_CASE("bad input gets its status and a problem naming the field, and changes nothing", "[server]") {
  const auto db = fresh_db("bad.db");
  ServerProcess server(db);
  HttpClient c(server.port());
  const std::string sim = create(c, short_mission(5, 0));
  REQUIRE(c.post("/api/v1/missions/" + sim + "/start", "").status == 200);
  wait_for(c, sim, [](const json& j) { return in_state(j, "finished"); });
  const auto before = counts(db);
  const std::string list_before = c.get("/api/v1/missions").body;

  json unknown = short_mission(5, 0);
  unknown["colour"] = "red";
  json bad_pd = short_mission(5, 0);
  bad_pd["sensor"]["p_d"] = 1.5;
  json bad_card = short_mission(5, 0);
  bad_card["clusters"][0]["cardinality"] = json::array({0.5, -0.5, 1.0});
  std::string deep(200, '[');
  deep += std::string(200, ']');
  struct Case {
    std::string what, method, target, body;
    std::map<std::string, std::string> headers;
    int status;
    std::string pointer;
  };
  const std::vector<Case> cases{
      {"malformed JSON", "POST", "/api/v1/missions", "{\"name\": ", {}, 400, ""},
      {"deep nesting", "POST", "/api/v1/missions", deep, {}, 400, ""},
      {"unknown field", "POST", "/api/v1/missions", unknown.dump(), {}, 422, "/colour"},
      {"invalid value", "POST", "/api/v1/missions", bad_pd.dump(), {}, 422, "/sensor/p_d"},
      {"negative probability", "POST", "/api/v1/missions", bad_card.dump(), {}, 422, "/clusters/0/cardinality/1"},
      {"unknown scenario", "POST", "/api/v1/missions", R"({"scenario": "nowhere"})", {}, 422, "/scenario"},
      {"truth on a live mission", "POST", "/api/v1/missions",
       [] { json j = short_mission(5, 0); j["source"] = "live"; j["truth"] = {{"clusters", j["clusters"]}}; return j.dump(); }(),
       {}, 422, "/truth"},
      {"wrong content type", "POST", "/api/v1/missions", short_mission(5, 0).dump(), {{"Content-Type", "text/plain"}}, 415, "Content-Type"},
      {"body over the limit", "POST", "/api/v1/missions", std::string(5u << 20, ' '), {}, 413, ""},
      {"unknown mission", "GET", "/api/v1/missions/m-nope", "", {}, 404, ""},
      {"unknown route", "GET", "/api/v1/nothing", "", {}, 404, ""},
      {"wrong method", "PUT", "/api/v1/missions", "{}", {}, 405, ""},
      {"start a finished mission", "POST", "/api/v1/missions/" + sim + "/start", "", {}, 409, ""},
      {"scans to a simulated mission", "POST", "/api/v1/missions/" + sim + "/scans",
       R"({"t": 9, "agent": {"x": 1, "y": 1}})", {}, 409, ""},
      {"bad scan", "POST", "/api/v1/missions/" + sim + "/scans", R"({"t": -1, "agent": {"x": 1, "y": 1}})", {}, 422, "/t"},
      {"a scan of an aircraft the mission does not have", "POST", "/api/v1/missions/" + sim + "/scans",
       R"({"t": 9, "scans": [{"agent": "nobody", "agent_pose": {"x": 1, "y": 1}}]})", {}, 422, "/scans/0/agent"},
      {"a team with a bad aircraft", "POST", "/api/v1/missions",
       [] {
         json j = short_mission(5, 0);
         j.erase("agent");
         j["agents"] = json::parse(R"([{"name": "a", "start": [600, 600]}, {"name": "b", "speed": -3}])");
         return j.dump();
       }(),
       {}, 422, "/agents/1/speed"},
      {"bad speed", "POST", "/api/v1/missions/" + sim + "/resume", R"({"speed": -2})", {}, 422, "/speed"},
      {"unknown query parameter", "GET", "/api/v1/missions?colour=red", "", {}, 422, "?colour"},
      {"bad limit", "GET", "/api/v1/missions?limit=0", "", {}, 422, "?limit"},
      {"bad state filter", "GET", "/api/v1/missions?state=flying", "", {}, 422, "?state"},
      {"bad cursor", "GET", "/api/v1/missions?cursor=xyz", "", {}, 422, "?cursor"},
      {"tick range", "GET", "/api/v1/missions/" + sim + "/ticks?from=5&to=2", "", {}, 422, "?to"},
      {"particles of a missing tick", "GET", "/api/v1/missions/" + sim + "/particles?tick=99", "", {}, 404, "?tick"},
      {"delete an unknown mission", "DELETE", "/api/v1/missions/m-nope", "", {}, 404, ""},
  };
  for (const auto& k : cases) {
    auto headers = k.headers;
    if (!k.body.empty() && !headers.count("Content-Type")) headers["Content-Type"] = "application/json";
    HttpClient fresh(server.port());  // the 413 closes its connection
    const auto r = fresh.request(k.method, k.target, k.body, headers);
    INFO(k.what << ": " << r.status << " " << r.body);
    CHECK(r.status == k.status);
    CHECK(r.headers.at("content-type") == "application/problem+json");
    const json p = json::parse(r.body, nullptr, false);
    REQUIRE(p.is_object());
    CHECK(p.at("status") == k.status);
    CHECK(p.at("detail").get<std::string>().size() > 5);
    if (!k.pointer.empty()) CHECK(p.value("pointer", "") == k.pointer);
  }
  CHECK(counts(db) == before);
  CHECK(c.get("/api/v1/missions").body == list_before);
  CHECK(c.get("/healthz").status == 200);
  CHECK(server.stop() == 0);
}

TEST_CASE("bearer tokens: roles are enforced, and without tokens only loopback is served", "[server]") {
  const auto tokens = write_scratch("tokens.json", R"({"tokens": [
    {"name": "watch", "token": "viewer-token-0123456789", "role": "viewer"},
    {"name": "ops", "token": "operator-token-0123456789", "role": "operator"},
    {"name": "boss", "token": "admin-token-0123456789ab", "role": "admin"}]})");
  ServerProcess server(fresh_db("auth.db"), {"--tokens", tokens.string()});
  HttpClient c(server.port());
  auto bearer = [](const std::string& t) { return std::map<std::string, std::string>{{"Authorization", "Bearer " + t}}; };
  CHECK(c.get("/api/v1/missions").status == 401);
  CHECK(c.get("/api/v1/missions", bearer("not-a-token-at-all-000")).status == 401);
  CHECK(c.get("/api/v1/missions", bearer("viewer-token-0123456789")).status == 200);
  CHECK(c.post("/api/v1/missions", short_mission(5, 0).dump(), bearer("viewer-token-0123456789")).status == 403);
  const auto made = c.post("/api/v1/missions", short_mission(5, 0).dump(), bearer("operator-token-0123456789"));
  REQUIRE(made.status == 201);
  const std::string id = made.json().at("id");
  CHECK(c.del("/api/v1/missions/" + id, bearer("operator-token-0123456789")).status == 403);
  CHECK(c.get("/healthz").status == 200);  // probes need no token
  // A browser passes its token as a WebSocket subprotocol.
  WsClient ws(server.port(), "/api/v1/missions/" + id + "/stream",
              {{"Sec-WebSocket-Protocol", "bearer.viewer-token-0123456789"}});
  const auto hello = ws.read(5s);
  REQUIRE(hello);
  CHECK(json::parse(*hello).at("type") == "hello");
  CHECK_THROWS(WsClient(server.port(), "/api/v1/missions/" + id + "/stream"));
  CHECK(c.del("/api/v1/missions/" + id, bearer("admin-token-0123456789ab")).status == 200);
  CHECK(c.get("/api/v1/missions/" + id, bearer("admin-token-0123456789ab")).status == 404);

  const auto refused = run_cli("serve --host 0.0.0.0 --port 0 --db " + (scratch_dir() / "never.db").string());
  CHECK(refused.exit_code == 2);
  CHECK(refused.err.find("--tokens") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(scratch_dir() / "never.db"));
  CHECK(server.stop() == 0);
}

TEST_CASE("browser origins: other sites cannot open streams or change missions, and no CORS header is sent", "[server]") {
  ServerProcess server(fresh_db("origins.db"), {"--allowed-origins", "https://ops.example:8443, http://c2.example"});
  HttpClient c(server.port());
  const std::string own = "http://127.0.0.1:" + std::to_string(server.port());
  auto from = [](const std::string& origin) { return std::map<std::string, std::string>{{"Origin", origin}}; };
  const auto before = c.get("/api/v1/missions").json().at("missions").size();

  // A page elsewhere may not create, and its refusal says why; nothing was created.
  const auto evil = c.post("/api/v1/missions", short_mission(5, 0).dump(), from("http://evil.example"));
  CHECK(evil.status == 403);
  CHECK(evil.json().at("detail").get<std::string>().find("http://evil.example") != std::string::npos);
  CHECK(c.post("/api/v1/missions", short_mission(5, 0).dump(), from("null")).status == 403);
  CHECK(c.get("/api/v1/missions").json().at("missions").size() == before);
  // The server's own page and a listed origin (default port spelled out) may.
  const auto mine = c.post("/api/v1/missions", short_mission(5, 0).dump(), from(own));
  REQUIRE(mine.status == 201);
  const std::string id = mine.json().at("id");
  CHECK(c.post("/api/v1/missions/" + id + "/step", "{}", from("HTTP://C2.Example:80")).status == 200);
  CHECK(c.del("/api/v1/missions/" + id, from("https://ops.example")).status == 403);  // port differs
  // Reads carry no CORS grant, for any origin, and a preflight is not answered with one.
  const auto read = c.get("/api/v1/missions/" + id, from("http://evil.example"));
  CHECK(read.status == 200);
  CHECK(read.header("access-control-allow-origin").empty());
  const auto preflight = c.request("OPTIONS", "/api/v1/missions", "",
                                   {{"Origin", "http://evil.example"}, {"Access-Control-Request-Method", "POST"}});
  CHECK(preflight.status >= 400);
  CHECK(preflight.header("access-control-allow-origin").empty());
  CHECK(preflight.header("access-control-allow-methods").empty());

  // WebSockets: no Origin (a tool), the server's own and a listed one open; another is refused.
  const std::string stream = "/api/v1/missions/" + id + "/stream";
  for (const std::string& origin : {std::string(), own, std::string("https://ops.example:8443")}) {
    INFO("origin '" << origin << "'");
    WsClient ws(server.port(), stream, origin.empty() ? std::map<std::string, std::string>{} : from(origin));
    const auto hello = ws.read(5s);
    REQUIRE(hello);
    CHECK(json::parse(*hello).at("type") == "hello");
    ws.close();
  }
  CHECK_THROWS(WsClient(server.port(), stream, from("http://evil.example")));
  CHECK_THROWS(WsClient(server.port(), stream, from("http://127.0.0.1:1")));
  CHECK(server.log().find("refused: Origin http://evil.example") != std::string::npos);
  CHECK(c.get("/healthz").status == 200);
  CHECK(server.stop() == 0);

  const auto bad = run_cli("serve --port 0 --allowed-origins ftp://x --db " + (scratch_dir() / "never2.db").string());
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--allowed-origins") != std::string::npos);
  CHECK(bad.err.find("ftp://x") != std::string::npos);
}

TEST_CASE("missions survive a restart: finished ones keep their ticks, running ones are interrupted", "[server]") {
  const auto db = fresh_db("restart.db");
  std::string done, running;
  json done_tracks;
  {
    ServerProcess server(db);
    HttpClient c(server.port());
    done = create(c, short_mission(12, 0));
    running = create(c, short_mission(10000, 5));
    REQUIRE(c.post("/api/v1/missions/" + done + "/start", "").status == 200);
    REQUIRE(c.post("/api/v1/missions/" + running + "/start", "").status == 200);
    wait_for(c, done, [](const json& j) { return in_state(j, "finished"); });
    wait_for(c, running, [](const json& j) { return j.at("ticks").get<int>() >= 2; });
    done_tracks = c.get("/api/v1/missions/" + done + "/tracks").json();
    CHECK(server.stop() == 0);  // SIGTERM: clean shutdown
  }
  ServerProcess again(db);
  HttpClient c(again.port());
  const json d = mission(c, done);
  CHECK(d.at("state") == "finished");
  CHECK(d.at("ticks") == 12);
  CHECK(c.get("/api/v1/missions/" + done + "/tracks").json() == done_tracks);
  CHECK(c.get("/api/v1/missions/" + done + "/ticks?limit=100").json().at("ticks").size() == 12);
  const json r = mission(c, running);
  CHECK(r.at("state") == "interrupted");
  CHECK(r.at("ticks").get<int>() >= 2);
  CHECK(c.get("/api/v1/missions").json().at("missions").size() == 2);
}

TEST_CASE("a mission's stored definition is served with every default, and creates the same mission again", "[server]") {
  ServerProcess server(fresh_db("definition.db"));
  HttpClient c(server.port());
  const std::string id = create(c, short_mission(30, 0));
  const auto r = c.get("/api/v1/missions/" + id + "/definition");
  REQUIRE(r.status == 200);
  CHECK(r.header("content-type") == "application/json");
  const json def = r.json();
  CHECK(def.at("seed") == 3);
  CHECK(def.at("workspace").contains("width"));
  CHECK(def.at("sensor").at("r_out").is_number());  // a default filled in
  CHECK(def.at("planner_params").at("horizon").is_number());
  // POST it back: the same definition again (the stored form is a valid request).
  const std::string again = create(c, def);
  CHECK(c.get("/api/v1/missions/" + again + "/definition").json() == def);
  CHECK(c.get("/api/v1/missions/m-0000000000000000/definition").status == 404);
  CHECK(c.get("/api/v1/missions/" + id + "/definition?x=1").status == 422);
}

TEST_CASE("/metrics counts requests by method, route and status, and times filter and plan", "[server]") {
  const auto db = fresh_db("metrics.db");
  ServerProcess server(db);
  HttpClient c(server.port());
  const std::string id = create(c, short_mission(12, 0));
  REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);
  wait_for(c, id, [](const json& m) { return in_state(m, "finished"); });
  CHECK(c.get("/api/v1/missions/m-0000000000000000").status == 404);
  CHECK(c.get("/no/such/path").status == 404);
  const std::string m = c.get("/metrics").body;
  INFO(m);
  CHECK(m.find("unisat_http_requests_total{method=\"POST\",route=\"/api/v1/missions\",status=\"201\"} 1\n") !=
        std::string::npos);
  CHECK(m.find("unisat_http_requests_total{method=\"POST\",route=\"/api/v1/missions/{id}/start\",status=\"200\"} 1\n") !=
        std::string::npos);
  CHECK(m.find("unisat_http_requests_total{method=\"GET\",route=\"/api/v1/missions/{id}\",status=\"404\"} 1\n") !=
        std::string::npos);
  CHECK(m.find("status=\"404\"} 1\n") != std::string::npos);
  CHECK(m.find("unisat_filter_seconds_count 12\n") != std::string::npos);
  CHECK(m.find("unisat_plan_seconds_count 2\n") != std::string::npos);  // t = 0 and 10 (replan every 10)
  CHECK(m.find("unisat_missions{state=\"finished\"} 1\n") != std::string::npos);
  create(c, short_mission(12, 0));  // a draft
  REQUIRE(server.stop() == 0);

  // Restarted: missions by state count the stored ones, loaded or not.
  ServerProcess again(db);
  HttpClient c2(again.port());
  const std::string m2 = c2.get("/metrics").body;
  INFO(m2);
  CHECK(m2.find("unisat_missions{state=\"finished\"} 1\n") != std::string::npos);
  CHECK(m2.find("unisat_missions{state=\"draft\"} 1\n") != std::string::npos);
  CHECK(m2.find("unisat_missions{state=\"running\"} 0\n") != std::string::npos);
}
