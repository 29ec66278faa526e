// The tick deadline and the shutdown's cancellation (server/runtime/tick_watchdog.h and the
// engine's cancel flag): the watchdog on its own, then a real server on loopback with a real
// database file: --tick-timeout fails a mission whose tick is too slow (a step and a live
// scan answer 503 naming the tick and the deadline) while another mission keeps ticking;
// SIGTERM in the middle of the longest plan the default budget allows exits within 2 s with
// the mission interrupted; and SIGTERM mid-tick, a restart and resume give exactly the ticks
// of a run that never stopped.
#include <catch2/catch.hpp>

#include <signal.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "db/store.h"
#include "server/runtime/tick_watchdog.h"
#include "tests/support/cost_definitions.h"
#include "tests/support/http_client.h"
#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"

using namespace unisat;
using namespace unisat::test;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

/// One wide cluster of `labels` objects over the whole workspace, centred on the agent's
/// start, so that every sample point of every candidate has particles under the sensor: a
/// plan that really does the work the cost model bounds.
json wide_cluster(int labels, int particles, int headings, int horizon, int sample_interval) {
  json d = base_definition();
  std::vector<double> rho(static_cast<std::size_t>(labels) + 1, 0.0);
  rho.back() = 1.0;
  d["clusters"] = json::array({{{"spatial", {{"type", "gaussian"}, {"mean", {600, 600}}, {"cov", {{90000, 0}, {0, 90000}}}}},
                                {"cardinality", rho}}});
  d["filter"]["particles"] = particles;
  d["agent"]["headings"] = headings;
  d["planner_params"] = {{"horizon", horizon}, {"sample_interval", sample_interval}, {"replan_interval", 1}};
  // The paper's planner: its plan is exactly headings + 1 candidates of horizon / sample_interval
  // points (mission_cost.h), the arithmetic these tests size their work by.
  d["planner"] = "unisat-paper";
  return d;
}

/// The mission's stored state and error, read from the file (the server is not running).
db::MissionRow stored_row(const std::filesystem::path& db, const std::string& id) {
  auto opened = db::Store::open(db.string());
  REQUIRE(std::holds_alternative<std::unique_ptr<db::Store>>(opened));
  auto row = std::get<std::unique_ptr<db::Store>>(opened)->mission(id);
  REQUIRE(row);
  return *row;
}

}  // namespace

TEST_CASE("the watchdog sets a flag at its deadline, and not once disarmed", "[tick_watchdog]") {
  server::TickWatchdog w;
  std::atomic<bool> a{false}, a_fired{false}, b{false};
  const auto t0 = Clock::now();
  w.arm(&a, &a_fired, t0 + std::chrono::milliseconds(50));
  const auto id_b = w.arm(&b, nullptr, t0 + std::chrono::milliseconds(100));
  w.disarm(id_b);
  while (!a && Clock::now() - t0 < std::chrono::seconds(10)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  CHECK(a);
  CHECK(a_fired);
  CHECK(Clock::now() - t0 >= std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  CHECK_FALSE(b);
}

TEST_CASE("a tick past --tick-timeout fails its mission with 503, and another mission keeps ticking", "[tick_watchdog][server]") {
  const auto db = fresh_db("deadline.db");
  // The slow definition is within this server's budget (plan work raised for it).
  ServerProcess server(db, {"--tick-timeout", "0.2", "--workers", "2", "--max-plan-work", "1e11"});
  HttpClient c(server.port());
  json other = base_definition();
  other["duration"] = 200;
  other["speed"] = 50;
  // The paper's planner: a plan of the goal-directed one (the default) can pass 0.2 s in the
  // sanitizer build on a loaded machine, and this mission must stay well inside the deadline.
  other["planner"] = "unisat-paper";
  const std::string steady = create(c, other);
  REQUIRE(c.post("/api/v1/missions/" + steady + "/start", "").status == 200);

  const json slow_def = wide_cluster(10, 30000, 36, 100, 1);  // 37 x 100 x 3e5 = 1.1e9 evaluations a plan
  const std::string slow = create(c, slow_def);
  const auto t0 = Clock::now();
  const auto r = c.post("/api/v1/missions/" + slow + "/step", "");
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  INFO(r.body);
  CHECK(r.status == 503);
  CHECK(r.header("content-type").rfind("application/problem+json", 0) == 0);
  const std::string detail = r.json().at("detail").get<std::string>();
  CHECK(detail.find("tick 0 did not finish within the tick deadline of 0.2 s (--tick-timeout)") == 0);
  CHECK(detail.find("std::") == std::string::npos);
  std::fprintf(stderr, "test_tick_watchdog: the step answered 503 after %.2f s\n", s);
  const json m = mission(c, slow);
  CHECK(m.at("state") == "failed");
  CHECK(m.at("error").get<std::string>().find("tick 0 did not finish within the tick deadline of 0.2 s") == 0);
  CHECK(m.at("ticks") == 0);

  // A live mission of the same definition: its scan is answered the same way.
  json live_def = slow_def;
  live_def["source"] = "live";
  const std::string live = create(c, live_def);
  REQUIRE(c.post("/api/v1/missions/" + live + "/start", "").status == 200);
  const auto rs = c.post("/api/v1/missions/" + live + "/scans", R"({"t": 0, "agent": {"x": 600, "y": 600}, "detections": []})");
  INFO(rs.body);
  CHECK(rs.status == 503);
  CHECK(rs.json().at("detail").get<std::string>().find("tick 0 did not finish within the tick deadline") == 0);
  CHECK(mission(c, live).at("state") == "failed");

  // The other mission went on ticking meanwhile and after, to its end.
  const json done = wait_for(c, steady, [](const json& x) { return x.at("state") != "running"; }, 120s);
  CHECK(done.at("state") == "finished");
  CHECK(done.at("ticks") == 200);
  CHECK(server.stop() == 0);
  // The failure is an event of the mission, naming the tick and the deadline.
  auto opened = db::Store::open(db.string());
  REQUIRE(std::holds_alternative<std::unique_ptr<db::Store>>(opened));
  bool named = false;
  for (const auto& e : std::get<std::unique_ptr<db::Store>>(opened)->events(slow))
    named = named || e.json.find("tick 0 did not finish within the tick deadline of 0.2 s") != std::string::npos;
  CHECK(named);
}

TEST_CASE("SIGTERM in the middle of the longest plan the budget allows exits within 2 s", "[tick_watchdog][server][shutdown]") {
  const auto db = fresh_db("shutdown_long_plan.db");
  std::string id;
  int ticks_at_signal = 0;
  {
    // The default budget, the deadline out of the way: 13 candidates x 400 sample points x
    // 96 150 particles = 5.0e8 evaluations, just under --max-plan-work's default, and a plan
    // every tick. The wide cluster keeps particles under the sensor at every sample point, so
    // the plan does about the work the model bounds (about a second here on two threads).
    ServerProcess server(db, {"--tick-timeout", "600"});
    HttpClient c(server.port());
    id = create(c, wide_cluster(10, 9615, 12, 400, 1));
    REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);
    ticks_at_signal = wait_for(c, id, [](const json& x) { return x.at("ticks").get<int>() >= 1; }, 120s)
                          .at("ticks")
                          .get<int>();
    std::this_thread::sleep_for(std::chrono::milliseconds(150));  // into the next tick's plan
    const auto t0 = Clock::now();
    const int code = server.signal_and_wait(SIGTERM, std::chrono::seconds(30));
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::fprintf(stderr, "test_tick_watchdog: SIGTERM mid-plan: exit %d after %.2f s\n", code, s);
    CHECK(code == 0);
    CHECK(s < 2.0);  // the bound of issue 20: a check of the flag is never far
    CHECK(server.log().find("cancelled by the shutdown") != std::string::npos);
  }
  const db::MissionRow row = stored_row(db, id);
  CHECK(row.state == "interrupted");
  CHECK(row.ticks >= ticks_at_signal);
  CHECK(row.ticks <= ticks_at_signal + 1);
}

TEST_CASE("SIGTERM mid-tick, a restart and resume give the ticks of a run that never stopped", "[tick_watchdog][server][shutdown]") {
  const auto db = fresh_db("shutdown_resume.db");
  // Each tick plans (replan_interval 1), for about half a second: 13 x 400 x 38 460 = 2.0e8
  // evaluations.
  json d = wide_cluster(10, 3846, 12, 400, 1);
  d["duration"] = 8;
  std::string id;
  {
    ServerProcess server(db);
    HttpClient c(server.port());
    id = create(c, d);
    REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);
    wait_for(c, id, [](const json& x) { return x.at("ticks").get<int>() >= 3; }, 120s);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // into the next tick's plan
    const auto t0 = Clock::now();
    CHECK(server.signal_and_wait(SIGTERM, std::chrono::seconds(30)) == 0);
    CHECK(std::chrono::duration<double>(Clock::now() - t0).count() < 2.0);
    const std::string log = server.log();
    if (log.find("cancelled by the shutdown") == std::string::npos)
      WARN("the signal came between two ticks this time (no tick was cancelled)");
  }
  const db::MissionRow row = stored_row(db, id);
  CHECK(row.state == "interrupted");
  CHECK(row.ticks >= 3);
  CHECK(row.ticks < 8);
  ServerProcess server(db);
  HttpClient c(server.port());
  const auto r = c.post("/api/v1/missions/" + id + "/resume", "");
  INFO(r.body);
  REQUIRE(r.status == 200);
  CHECK(wait_for(c, id, [](const json& x) { return x.at("state") != "running"; }, 300s).at("state") == "finished");
  const std::string again = create(c, d);
  REQUIRE(c.post("/api/v1/missions/" + again + "/start", "").status == 200);
  CHECK(wait_for(c, again, [](const json& x) { return x.at("state") != "running"; }, 300s).at("state") == "finished");
  const auto resumed = stored_ticks(c, id), straight = stored_ticks(c, again);
  REQUIRE(resumed.size() == 8);
  REQUIRE(straight.size() == 8);
  for (std::size_t t = 0; t < 8; ++t) CHECK(resumed[t] == straight[t]);
}
