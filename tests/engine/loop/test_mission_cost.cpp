// The cost model and budget of a mission (engine/loop/mission_cost.h): its figures, the
// field and the figures each refusal names, the CLI refusing what the server refuses, and a
// real server refusing over-budget definitions at create, re-run and import (422, fast,
// nothing stored), running one just under, and staying under the memory the model predicts.
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <chrono>
#include <fstream>

#include "api/wire/mission_request.h"
#include "api/wire/scenario_json.h"
#include "engine/loop/mission_cost.h"
#include "tests/support/cli_runner.h"
#include "tests/support/cost_definitions.h"
#include "tests/support/http_client.h"
#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"

using namespace unisat;
using namespace unisat::test;
using nlohmann::json;

namespace {

api::MissionRequest request_of(const json& def) {
  auto r = api::mission_request_from_json(def);
  if (auto* e = std::get_if<ParamError>(&r)) FAIL(e->field + " " + e->reason);
  return std::get<api::MissionRequest>(std::move(r));
}

MissionCost cost_of(const json& def, std::size_t stored = 256) {
  const auto r = request_of(def);
  return mission_cost(r.scenario, r.planner, r.planner_params, stored);
}

Validation check_of(const json& def, const CostBudget& b = {}) {
  const auto r = request_of(def);
  return check_cost(mission_cost(r.scenario, r.planner, r.planner_params, 256), r.scenario, r.planner_params, b);
}

}  // namespace

TEST_CASE("the base mission's cost, figure by figure", "[mission_cost]") {
  const MissionCost c = cost_of(base_definition());
  CHECK(c.labels == 13);               // 3 + 2 + 4 + 2 + 2: the largest count of each cluster
  CHECK(c.particles == 13 * 1000);
  CHECK(c.hypotheses == 4 + 3 + 5 + 3 + 3);
  // "unisat" (the default): the 13 straight candidates, one per area (5 clusters) and up to 4
  // groups of found tracks; its common horizon at most the flight across the diagonal
  // (1730 m: 173 steps) plus H = 40, rounded up to 220 steps: 22 sample points.
  CHECK(c.candidates == 13 + 5 + 4);
  CHECK(c.sample_points == 22);
  CHECK(c.plan_work == 22 * 22 * 13000.0);
  CHECK(c.tick_bytes == CostBudget::kTickFixedBytes + 13 * (CostBudget::kTickLabelBytes + 256 * 12.0) +
                            (22 * (22 + 2) + 220) * CostBudget::kTickPointBytes);
  CHECK_FALSE(check_of(base_definition()));
  // The paper's planner: 13 candidates over horizon 40 / sample interval 10 = 4 points.
  json paper = base_definition();
  paper["planner"] = "unisat-paper";
  const MissionCost pc = cost_of(paper);
  CHECK(pc.candidates == 13);
  CHECK(pc.sample_points == 4);
  CHECK(pc.plan_work == 13 * 4 * 13000.0);
  CHECK(pc.tick_bytes == CostBudget::kTickFixedBytes + 13 * (CostBudget::kTickLabelBytes + 256 * 12.0) +
                             (13 * (4 + 2) + 40) * CostBudget::kTickPointBytes);
  // The tree (depth 3, beam 3): 13 first segments and 3 x 13 at each of the two later levels,
  // each over one segment's 4 points; its 39 leaves are 120 steps long.
  json tree = base_definition();
  tree["planner"] = "unisat-tree";
  const MissionCost tc = cost_of(tree);
  CHECK(tc.candidates == 13 * (1 + 3 * 2));
  CHECK(tc.sample_points == 4);
  CHECK(tc.plan_work == 13 * 7 * 4 * 13000.0);
  CHECK(tc.tick_bytes == CostBudget::kTickFixedBytes + 13 * (CostBudget::kTickLabelBytes + 256 * 12.0) +
                             (39 * (12 + 2) + 120) * CostBudget::kTickPointBytes);
  // The multi-objective baseline's filter starts empty: no prior particles; its plan works on
  // the occupancy grid (61 x 62 cells of 20 m).
  json mo = base_definition();
  mo["planner"] = "multiobjective";
  const MissionCost m = cost_of(mo);
  CHECK(m.particles == 0);
  CHECK(m.plan_work == 13 * 4 * (61.0 * 62.0));
  json lawn = base_definition();
  lawn["planner"] = "lawnmower";
  CHECK(cost_of(lawn).plan_work == 0);
}

TEST_CASE("random clusters are costed at their largest draw", "[mission_cost]") {
  json d = base_definition();
  d.erase("clusters");
  d["clusters"] = json::array({{{"spatial", {{"type", "gaussian"}, {"mean", {600, 600}}, {"cov", {{100, 0}, {0, 100}}}}},
                                {"cardinality", {0.5, 0.5}}}});
  d["random_clusters"] = {{"min_clusters", 1}, {"max_clusters", 6}, {"max_cardinality", 3}};
  const MissionCost c = cost_of(d);
  CHECK(c.labels == 18);
  CHECK(c.hypotheses == 24);
  CHECK(c.particles == 18000);
}

TEST_CASE("each over-budget definition names its field, its figure and the budget", "[mission_cost]") {
  SECTION("particles") {
    const auto e = check_of(hostile_particles());
    REQUIRE(e);
    CHECK(e->field == "/filter/particles");
    CHECK(e->reason == "needs 2.0e9 particles (20000 labels x 100000 per label); the budget is 1.0e6 (--max-particles)");
    // With the default particles per label, the clusters are what to change.
    const auto e2 = check_of(many_objects(100, 200, 1000));
    REQUIRE(e2);
    CHECK(e2->field == "/clusters");
  }
  SECTION("plan work") {
    const auto e = check_of(hostile_plan());
    REQUIRE(e);
    CHECK(e->field == "/planner_params/sample_interval");
    // 361 straight candidates, 5 areas and 4 groups; 173 steps across the diagonal + 10 000.
    CHECK(e->reason == "needs 4.9e10 particle evaluations per plan (370 candidates x 10173 sample points x 1.3e4 "
                       "particles or cells); the budget is 5.0e8 (--max-plan-work)");
    json heads = base_definition();
    heads["agent"]["headings"] = 360;
    CostBudget small;
    small.plan_work = 1e6;
    const auto e2 = check_of(heads, small);
    REQUIRE(e2);
    CHECK(e2->field == "/agent/headings");
  }
  SECTION("stored bytes only") {
    const MissionCost c = cost_of(hostile_bytes());
    const CostBudget b;
    CHECK(c.particles <= b.particles);
    CHECK(c.hypotheses <= b.hypotheses);
    CHECK(c.plan_work <= b.plan_work);
    const auto e = check_of(hostile_bytes());
    REQUIRE(e);
    CHECK(e->field == "/clusters");
    CHECK(e->reason == "needs 4.1e6 bytes stored per tick; the budget is 1.0e6 (--max-tick-kb)");
    json path = base_definition();
    path["planner_params"] = {{"horizon", 10000}, {"sample_interval", 10000}};
    CostBudget small;
    small.tick_bytes = 100e3;
    const auto e2 = check_of(path, small);
    REQUIRE(e2);
    CHECK(e2->field == "/planner_params/horizon");
  }
  SECTION("hypotheses") {
    json d = many_objects(2, 200, 10);
    for (auto& c : d["clusters"]) c["cardinality"] = std::vector<double>(201, 1.0 / 201);  // 201 counts each
    CostBudget small;
    small.hypotheses = 100;
    const auto e = check_of(d, small);
    REQUIRE(e);
    CHECK(e->field == "/clusters");
    CHECK(e->reason.find("needs 4.0e2 initial hypotheses") == 0);
  }
}

TEST_CASE("a definition at the budget passes and one over it does not", "[mission_cost]") {
  json d = base_definition();
  d["filter"]["particles"] = 76923;  // 13 labels: 999 999 particles
  CHECK_FALSE(check_of(d));
  d["filter"]["particles"] = 76924;  // 1 000 012
  const auto e = check_of(d);
  REQUIRE(e);
  CHECK(e->field == "/filter/particles");
}

TEST_CASE("the CLI refuses what the server refuses, and takes the same limits", "[mission_cost][cli]") {
  json hp = hostile_plan();
  for (const char* k : {"source", "speed", "seed", "planner_params"}) hp.erase(k);
  const std::string path = write_scratch("cost_hostile_plan.json", hp.dump()).string();
  // 361 candidates x 4 sample points x 13 000 particles = 1.9e7 evaluations per plan.
  const CliResult r = run_cli("simulate --scenario " + path + " --planner unisat --seed 1 --steps 1 --max-plan-work 1e6");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("/agent/headings: needs") != std::string::npos);
  CHECK(r.err.find("the budget is 1.0e6 (--max-plan-work)") != std::string::npos);
  const CliResult bad = run_cli("simulate --scenario base --planner unisat --seed 1 --steps 1 --max-particles many");
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--max-particles must be a positive number") != std::string::npos);
  const CliResult ok = run_cli("simulate --scenario base --planner unisat --seed 1 --steps 1 --max-particles 2e4");
  CHECK(ok.exit_code == 0);
  const CliResult small = run_cli("simulate --scenario base --planner unisat --seed 1 --steps 1 --max-particles 1e3");
  CHECK(small.exit_code == 2);
  CHECK(small.err.find("particles") != std::string::npos);
}

TEST_CASE("a server refuses over-budget definitions with 422 in under 100 ms, and stores nothing", "[mission_cost][server]") {
  const auto db = fresh_db("cost_refused.db");
  ServerProcess server(db);
  HttpClient c(server.port());
  const std::string base_id = create(c, base_definition());
  const auto before = counts(db);
  struct Case {
    const char* name;
    json def;
    const char* pointer;
    const char* detail;
  };
  const std::vector<Case> cases{
      {"100 clusters of 200 objects, 1e5 particles each", hostile_particles(), "/filter/particles",
       "/filter/particles needs 2.0e9 particles (20000 labels x 100000 per label); the budget is 1.0e6 (--max-particles)"},
      {"360 headings, horizon 10000 sampled at every step", hostile_plan(), "/planner_params/sample_interval",
       "the budget is 5.0e8 (--max-plan-work)"},
      {"over on the stored bytes only", hostile_bytes(), "/clusters",
       "/clusters needs 4.1e6 bytes stored per tick; the budget is 1.0e6 (--max-tick-kb)"},
  };
  for (const auto& k : cases) {
    const std::string body = k.def.dump();
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = c.post("/api/v1/missions", body);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    INFO(k.name << ": " << r.body);
    CHECK(r.status == 422);
    CHECK(r.header("content-type").rfind("application/problem+json", 0) == 0);
    const json p = r.json();
    CHECK(p.at("pointer") == k.pointer);
    CHECK(p.at("detail").get<std::string>().find(k.detail) != std::string::npos);
    // The bound of issue 20; measured 2 to 10 ms here with builds beside it (the body of the
    // first is 80 KB), so it holds under load.
    CHECK(ms < 100.0);
    std::fprintf(stderr, "test_mission_cost: '%s' refused in %.1f ms\n", k.name, ms);
  }
  // Re-run with parameters over the budget: the pointer is into the request's overrides.
  const auto rr = c.post("/api/v1/missions/" + base_id + "/rerun",
                         R"({"planner_params": {"horizon": 10000, "sample_interval": 1}})");
  INFO(rr.body);
  CHECK(rr.status == 422);
  CHECK(rr.json().at("pointer") == "/planner_params/sample_interval");
  // Import of a bundle whose definition is over the budget: the pointer is into the bundle.
  json bundle = c.get("/api/v1/missions/" + base_id + "/export").json();
  bundle["definition"]["clusters"] = hostile_particles()["clusters"];
  bundle["definition"]["filter"]["particles"] = 100000;
  const auto ri = c.post("/api/v1/missions/import", bundle.dump());
  INFO(ri.body);
  CHECK(ri.status == 422);
  CHECK(ri.json().at("pointer") == "/definition/filter/particles");
  CHECK(counts(db) == before);
  CHECK(server.stop() == 0);
}

TEST_CASE("a definition just under the budget runs, under the memory the model predicts for it", "[mission_cost][server][memory]") {
  // The largest mission of the default budget: 13 labels x 76 923 particles = 999 999, with the
  // default planner. The server's peak resident memory while it ticks must stay under the
  // model's figure for it (which counts the server's own share in kBaseBytes).
  const auto db = fresh_db("cost_largest.db");
  ServerProcess server(db);
  HttpClient c(server.port());
  json d = base_definition();
  d["filter"]["particles"] = 76923;
  d["duration"] = 12;
  const MissionCost cost = cost_of(d);
  REQUIRE(cost.particles == 999999);
  const long idle_kib = server.peak_rss_kib();
  const std::string id = create(c, d);
  for (int k = 0; k < 3; ++k) {
    const auto r = c.post("/api/v1/missions/" + id + "/step", "");
    INFO(r.body);
    REQUIRE(r.status == 200);
  }
  REQUIRE(c.post("/api/v1/missions/" + id + "/resume", "").status == 200);
  const json m = wait_for(c, id, [](const json& x) { return x.at("state") != "running"; }, 300s);
  CHECK(m.at("state") == "finished");
  const long peak_kib = server.peak_rss_kib();
  const double predicted_kib = cost.memory_bytes / 1024.0;
  std::fprintf(stderr,
               "test_mission_cost: %.0f particles: server peak RSS %ld KiB (idle %ld KiB), the model predicted %.0f KiB\n",
               cost.particles, peak_kib, idle_kib, predicted_kib);
  CHECK(peak_kib > 0);
#if defined(__SANITIZE_ADDRESS__)
  // Under AddressSanitizer (make asan: the server too) the shadow memory, redzones and the
  // freed-memory quarantine about double the resident memory (572 MB against 284 MB measured):
  // the model is the Release server's, so the bound is checked in the Release tree only.
  WARN("AddressSanitizer build: peak RSS " << peak_kib << " KiB not compared with the model's " << predicted_kib);
#else
  CHECK(static_cast<double>(peak_kib) < predicted_kib);
#endif
  // What a tick stored is within the model's bytes: the tick message and the particle samples.
  const auto ticks = stored_ticks(c, id);
  REQUIRE(ticks.size() == 12);
  std::size_t largest = 0;
  for (const auto& t : ticks) largest = std::max(largest, t.size());
  const double samples = 13 * 256 * CostBudget::kSampleBytes;
  std::fprintf(stderr, "test_mission_cost: largest tick %zu bytes + %.0f bytes of samples, the model predicted %.0f\n",
               largest, samples, cost.tick_bytes);
  CHECK(static_cast<double>(largest) + samples <= cost.tick_bytes);
  CHECK(server.stop() == 0);
}

TEST_CASE("the server's default budget is the model's, and its flags are checked", "[mission_cost][cli]") {
  const CliResult help = run_cli("serve --help-markdown");
  REQUIRE(help.exit_code == 0);
  const CostBudget b;
  const auto default_of = [&](const std::string& flag) {
    const auto row = help.out.find("| `" + flag + "` |");
    REQUIRE(row != std::string::npos);
    const std::string line = help.out.substr(row, help.out.find('\n', row) - row);
    // | flag | environment | file key | default | meaning |: the fourth cell, in backquotes.
    std::size_t at = 0;
    for (int cell = 0; cell < 3; ++cell) at = line.find('|', at + 1);  // the 4th bar opens the default
    const auto open = line.find('`', at), close = line.find('`', open + 1);
    return std::stod(line.substr(open + 1, close - open - 1));
  };
  CHECK(default_of("--max-particles") == b.particles);
  CHECK(default_of("--max-hypotheses") == b.hypotheses);
  CHECK(default_of("--max-plan-work") == b.plan_work);
  CHECK(default_of("--max-tick-kb") * 1024 == b.tick_bytes);
  const CliResult bad = run_cli("serve --port 0 --db /nonexistent/x.db --max-plan-work -3");
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--max-plan-work must be a positive number") != std::string::npos);
  const CliResult env = run_cli("serve --port 0 --db /nonexistent/x.db", "UNISAT_TICK_TIMEOUT=0");
  CHECK(env.exit_code == 2);
  CHECK(env.err.find("--tick-timeout must be a number of seconds in [0.01, 86400] (from UNISAT_TICK_TIMEOUT)") !=
        std::string::npos);
}
