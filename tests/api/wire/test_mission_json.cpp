#include <catch2/catch.hpp>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "api/wire/mission_json.h"

using nlohmann::json;
using unisat::AssociationMethod;
using unisat::BirthRule;
using unisat::GaussianSpatial;
using unisat::GridSpatial;
using unisat::Mission;
using unisat::MixtureSpatial;
using unisat::MotionKind;
using unisat::ParamError;
using unisat::Scan;
using unisat::SmcEntropy;
using unisat::UniformPolygonSpatial;
using unisat::Vec2;
using unisat::TeamScan;
namespace api = unisat::api;

namespace {

const char* kExample = R"({"name": "base",
 "workspace": {"width": 1216, "height": 1230},
 "clusters": [{"name": "north",
               "spatial": {"type": "gaussian", "mean": [300, 900], "cov": [[2500, 0], [0, 2500]]},
               "cardinality": [0.1, 0.2, 0.4, 0.3]}],
 "motion": {"model": "random_walk", "sigma": 1.0, "dt": 1.0, "velocity_sigma": 1.0},
 "survival": 0.99,
 "prior_survival": 1.0,
 "sensor": {"p_d": 0.8825, "r_in": 80, "r_out": 120, "sigma": 5, "clutter_rate": 0.01},
 "birth": {"enabled": true, "rule": "spread", "places": [], "learn_places": false, "r_b": 0.05, "lambda_b": 0.1,
           "sigma": 0},
 "agent": {"start": [600, 600], "speed": 10, "headings": 12},
 "filter": {"particles": 1000, "max_hypotheses": 1000, "association": "gibbs",
            "prune_threshold": 1e-9, "gm_threshold": 10, "resample_ess_ratio": 0.5, "smc_entropy": "weights", "entropy_cell": 10,
            "gate": 0.999},
 "duration": 500})";

json example() { return json::parse(kExample); }

Mission parse_ok(const json& j, const std::vector<std::string>& extra = {}) {
  auto r = api::mission_from_json(j, extra);
  if (auto* e = std::get_if<ParamError>(&r))
    FAIL("unexpected error " << e->field << ": " << e->reason);
  return std::get<Mission>(r);
}

ParamError parse_err(const json& j) {
  auto r = api::mission_from_json(j);
  REQUIRE(std::holds_alternative<ParamError>(r));
  return std::get<ParamError>(r);
}

/// n mixtures nested inside each other around a Gaussian (built in place: no deep copies).
json nested_mixture(int n) {
  json root;
  json* cur = &root;
  for (int i = 0; i < n; ++i) {
    (*cur)["type"] = "mixture";
    (*cur)["components"][0]["weight"] = 1;
    cur = &(*cur)["components"][0]["spatial"];
  }
  *cur = json::parse(R"({"type": "gaussian", "mean": [300, 900], "cov": [[100, 0], [0, 100]]})");
  return root;
}

json& spatial0(json& j) { return j["clusters"][0]["spatial"]; }

}  // namespace

TEST_CASE("mission_from_json reads the documented example") {
  const Mission m = parse_ok(example());
  CHECK(m.name == "base");
  CHECK(m.workspace.width_m == 1216.0);
  CHECK(m.workspace.height_m == 1230.0);
  REQUIRE(m.prior.clusters.size() == 1);
  const auto& c = m.prior.clusters[0];
  CHECK(c.name == "north");
  CHECK(c.cardinality == std::vector<double>{0.1, 0.2, 0.4, 0.3});
  const auto* g = std::get_if<GaussianSpatial>(&c.spatial);
  REQUIRE(g);
  CHECK(g->mean_m == Vec2(300, 900));
  CHECK(g->cov_m2(0, 0) == 2500.0);
  CHECK(g->cov_m2(0, 1) == 0.0);
  CHECK(g->cov_m2(1, 0) == 0.0);
  CHECK(g->cov_m2(1, 1) == 2500.0);
  CHECK(m.motion.model == MotionKind::RandomWalk);
  CHECK(m.motion.sigma == 1.0);
  CHECK(m.motion.dt == 1.0);
  CHECK(m.motion.velocity_sigma == 1.0);
  CHECK(m.survival == 0.99);
  CHECK(m.sensor.p_d == 0.8825);
  CHECK(m.sensor.r_in == 80.0);
  CHECK(m.sensor.r_out == 120.0);
  CHECK(m.sensor.sigma == 5.0);
  CHECK(m.sensor.clutter_rate == 0.01);
  CHECK(m.birth.enabled);
  CHECK(m.birth.rule == BirthRule::Spread);
  CHECK(m.birth.r_b == 0.05);
  CHECK(m.birth.lambda_b == 0.1);
  CHECK(m.birth.sigma_m == 0.0);
  CHECK(m.agents[0].start_m == Vec2(600, 600));
  CHECK(m.agents[0].speed_mps == 10.0);
  CHECK(m.agents[0].headings == 12);
  CHECK(m.filter.particles == 1000);
  CHECK(m.filter.max_hypotheses == 1000);
  CHECK(m.filter.association == AssociationMethod::Gibbs);
  CHECK(m.filter.prune_threshold == 1e-9);
  CHECK(m.filter.gm_threshold_m == 10.0);
  CHECK(m.filter.resample_ess_ratio == 0.5);
  CHECK(m.filter.entropy_cell_m == 10.0);
  CHECK(m.duration_steps == 500);
}

TEST_CASE("mission_from_json fills defaults") {
  const Mission m = parse_ok(json::parse(R"({"workspace": {},
    "clusters": [{"spatial": {"type": "grid", "weights": [[1, 2], [3, 4]]}, "cardinality": [0, 1]},
                 {"spatial": {"type": "mixture", "components": [{"spatial":
                   {"type": "uniform_polygon", "vertices": [[0, 0], [10, 0], [0, 10]]}}]},
                  "cardinality": [1]}]})"));
  const Mission d;
  CHECK(m.name == d.name);
  CHECK(m.workspace.width_m == d.workspace.width_m);
  CHECK(m.workspace.height_m == d.workspace.height_m);
  REQUIRE(m.prior.clusters.size() == 2);
  CHECK(m.prior.clusters[0].name == "cluster0");
  CHECK(m.prior.clusters[1].name == "cluster1");
  const auto* g = std::get_if<GridSpatial>(&m.prior.clusters[0].spatial);
  REQUIRE(g);
  CHECK(g->origin_m == Vec2::Zero());
  CHECK(g->cell_m == GridSpatial{}.cell_m);
  CHECK(g->weights == std::vector<std::vector<double>>{{1, 2}, {3, 4}});
  const auto* mix = std::get_if<std::shared_ptr<MixtureSpatial>>(&m.prior.clusters[1].spatial);
  REQUIRE(mix);
  REQUIRE((*mix)->components.size() == 1);
  CHECK((*mix)->components[0].weight == 1.0);
  CHECK(std::get<UniformPolygonSpatial>((*mix)->components[0].density).vertices_m.size() == 3);
  CHECK(m.motion.model == d.motion.model);
  CHECK(m.motion.sigma == d.motion.sigma);
  CHECK(m.motion.dt == d.motion.dt);
  CHECK(m.motion.velocity_sigma == d.motion.velocity_sigma);
  CHECK(m.survival == d.survival);
  CHECK(m.prior_survival == d.prior_survival);
  CHECK(m.sensor.p_d == d.sensor.p_d);
  CHECK(m.sensor.r_in == d.sensor.r_in);
  CHECK(m.sensor.r_out == d.sensor.r_out);
  CHECK(m.sensor.sigma == d.sensor.sigma);
  CHECK(m.sensor.clutter_rate == d.sensor.clutter_rate);
  CHECK(m.birth.enabled == d.birth.enabled);
  CHECK(m.birth.rule == d.birth.rule);
  CHECK(m.birth.r_b == d.birth.r_b);
  CHECK(m.birth.lambda_b == d.birth.lambda_b);
  CHECK(m.birth.sigma_m == d.birth.sigma_m);
  CHECK(m.agents[0].start_m == d.agents[0].start_m);
  CHECK(m.agents[0].speed_mps == d.agents[0].speed_mps);
  CHECK(m.agents[0].headings == d.agents[0].headings);
  CHECK(m.filter.particles == d.filter.particles);
  CHECK(m.filter.max_hypotheses == d.filter.max_hypotheses);
  CHECK(m.filter.association == d.filter.association);
  CHECK(m.filter.prune_threshold == d.filter.prune_threshold);
  CHECK(m.filter.gm_threshold_m == d.filter.gm_threshold_m);
  CHECK(m.filter.resample_ess_ratio == d.filter.resample_ess_ratio);
  CHECK(m.filter.entropy_cell_m == d.filter.entropy_cell_m);
  CHECK(m.duration_steps == d.duration_steps);

  // mission_to_json writes every field; with the example's values it is the example.
  const json full = api::mission_to_json(parse_ok(example()));
  CHECK(full == example());
  const json dj = api::mission_to_json(m);
  for (const char* k : {"name", "workspace", "clusters", "motion", "survival", "prior_survival", "sensor", "birth",
                        "agent", "filter", "duration"})
    CHECK(dj.contains(k));
  CHECK(dj["filter"].size() == 9);
  CHECK(dj["clusters"][0]["spatial"]["cell"] == 10.0);
}

TEST_CASE("mission_to_json -> mission_from_json round-trips exactly") {
  Mission m;
  m.name = "round trip";
  m.workspace = {1000.0 / 3.0, 0.1 + 0.2 + 500.0, {{0.0, 0.0}, {1000.0 / 3.0, 1.0 / 7.0}, {5.0, 400.0 / 3.0}, {0.0, 400.0 / 3.0}}};
  auto inner = std::make_shared<MixtureSpatial>();
  inner->components = {{0.25, GaussianSpatial{Vec2(1.0 / 3.0, 2.0 / 7.0),
                                              (unisat::Mat2() << 7.1, 0.3, 0.3, 2.9).finished()}},
                       {0.75, UniformPolygonSpatial{
                                  {Vec2(0, 0), Vec2(100.5, 0), Vec2(100.5, 1e-3), Vec2(0.1, 50)}}}};
  auto outer = std::make_shared<MixtureSpatial>();
  outer->components = {
      {0.1, inner},
      {0.9, GridSpatial{Vec2(-5.5, 1e-300), 2.5, {{0.1, 0.2, 0.0}, {1e-12, 3.0, 4.5}}}}};
  m.prior.clusters = {
      {"a", outer, {1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0}},
      {"b", GaussianSpatial{Vec2(10, 20), unisat::Mat2::Identity() * 12.5}, {0.0, 1.0}}};
  m.motion = {MotionKind::NearConstantVelocity, 0.123456789012345, 0.7, 2.25};
  m.survival = 0.95 + 1e-15;
  m.prior_survival = 0.999;
  m.sensor = {0.7, 33.3, 99.9, 4.4, 1e-6};
  m.birth = {false, BirthRule::PerMeasurement, {Vec2(3, 4), Vec2(1.0 / 3.0, 7)}, true, 0.0123, 0.37, 7.7};
  m.agents[0].start_m = Vec2(1.0 / 7.0, 100.0 / 3.0);
  m.agents[0].speed_mps = 12.345;
  m.agents[0].headings = 7;
  m.filter = {321, 77, AssociationMethod::Murty, 1e-12, 3.3, 0.25, SmcEntropy::Histogram, 2.5, 0.99};
  m.duration_steps = 42;
  REQUIRE_FALSE(m.validate());

  const json j = api::mission_to_json(m);
  const Mission back = parse_ok(j);
  CHECK(api::mission_to_json(back) == j);
  // Through text as well: doubles survive dump/parse.
  const Mission back2 = parse_ok(json::parse(j.dump()));
  CHECK(api::mission_to_json(back2) == j);
  CHECK(back2.workspace.width_m == m.workspace.width_m);
  CHECK(back2.agents[0].start_m == m.agents[0].start_m);
  CHECK(back2.motion.sigma == m.motion.sigma);
  CHECK(back2.survival == m.survival);
  CHECK(back2.prior_survival == m.prior_survival);
  CHECK(back2.motion.model == MotionKind::NearConstantVelocity);
  CHECK(back2.filter.association == AssociationMethod::Murty);
  CHECK(back2.filter.smc_entropy == SmcEntropy::Histogram);
  CHECK(back2.filter.gate == 0.99);
  CHECK(!back2.birth.enabled);
  CHECK(back2.birth.rule == BirthRule::PerMeasurement);
  CHECK(back2.birth.lambda_b == 0.37);
  CHECK(back2.birth.places_m == m.birth.places_m);
  CHECK(back2.birth.learn_places);
  CHECK(back2.prior.clusters[0].cardinality == m.prior.clusters[0].cardinality);
  const auto& o = std::get<std::shared_ptr<MixtureSpatial>>(back2.prior.clusters[0].spatial);
  const auto& in = std::get<std::shared_ptr<MixtureSpatial>>(o->components[0].density);
  const auto& g = std::get<GaussianSpatial>(in->components[0].density);
  CHECK(g.mean_m == Vec2(1.0 / 3.0, 2.0 / 7.0));
  CHECK(g.cov_m2 == (unisat::Mat2() << 7.1, 0.3, 0.3, 2.9).finished());
  CHECK(std::get<UniformPolygonSpatial>(in->components[1].density).vertices_m ==
        std::get<UniformPolygonSpatial>(inner->components[1].density).vertices_m);
  const auto& grid = std::get<GridSpatial>(o->components[1].density);
  CHECK(grid.origin_m == Vec2(-5.5, 1e-300));
  CHECK(grid.cell_m == 2.5);
  CHECK(grid.weights == std::get<GridSpatial>(outer->components[1].density).weights);
}

TEST_CASE("mission_from_json rejects bad input with the exact pointer") {
  struct Case {
    const char* what;
    std::function<void(json&)> edit;
    std::string pointer;
  };
  const json second =
      json::parse(R"({"spatial": {"type": "gaussian", "mean": [1, 2], "cov": [[4, 1], [1.5, 4]]},
                                       "cardinality": [1]})");
  const std::vector<Case> cases = {
      {"unknown top-level field", [](json& j) { j["colour"] = "red"; }, "/colour"},
      {"unknown nested field", [](json& j) { j["sensor"]["pd"] = 0.9; }, "/sensor/pd"},
      {"unknown spatial field", [](json& j) { spatial0(j)["sd"] = 1; }, "/clusters/0/spatial/sd"},
      {"unknown key escaped", [](json& j) { j["clusters"][0]["a/b~c"] = 1; },
       "/clusters/0/a~1b~0c"},
      {"missing workspace", [](json& j) { j.erase("workspace"); }, "/workspace"},
      {"missing clusters", [](json& j) { j.erase("clusters"); }, "/clusters"},
      {"empty clusters", [](json& j) { j["clusters"] = json::array(); }, "/clusters"},
      {"clusters not an array", [](json& j) { j["clusters"] = json::object(); }, "/clusters"},
      {"more than 100 clusters",
       [](json& j) {
         for (int i = 0; i < 100; ++i) j["clusters"].push_back(j["clusters"][0]);
       },
       "/clusters"},
      {"missing cardinality", [](json& j) { j["clusters"][0].erase("cardinality"); },
       "/clusters/0/cardinality"},
      {"missing spatial", [](json& j) { j["clusters"][0].erase("spatial"); },
       "/clusters/0/spatial"},
      {"missing spatial type", [](json& j) { spatial0(j).erase("type"); },
       "/clusters/0/spatial/type"},
      {"missing gaussian mean", [](json& j) { spatial0(j).erase("mean"); },
       "/clusters/0/spatial/mean"},
      {"cardinality negative",
       [](json& j) {
         j["clusters"][0]["cardinality"] = {0.1, 0.2, -0.1, 0.8};
       },
       "/clusters/0/cardinality/2"},
      {"cardinality sums to 0.9",
       [](json& j) {
         j["clusters"][0]["cardinality"] = {0.1, 0.2, 0.3, 0.3};
       },
       "/clusters/0/cardinality"},
      {"cardinality too long",
       [](json& j) {
         j["clusters"][0]["cardinality"] =
             std::vector<double>(unisat::kMaxClusterCardinality + 2, 0.0);
       },
       "/clusters/0/cardinality"},
      {"cardinality entry a string", [](json& j) { j["clusters"][0]["cardinality"][1] = "0.2"; },
       "/clusters/0/cardinality/1"},
      {"cov not symmetric", [&](json& j) { j["clusters"].push_back(second); },
       "/clusters/1/spatial/cov"},
      {"cov not positive definite",
       [](json& j) {
         spatial0(j)["cov"] = {{1, 2}, {2, 1}};
       },
       "/clusters/0/spatial/cov"},
      {"cov row of three",
       [](json& j) {
         spatial0(j)["cov"][1] = {0, 1, 2};
       },
       "/clusters/0/spatial/cov/1"},
      {"cov not 2x2",
       [](json& j) {
         spatial0(j)["cov"] = {1, 0, 0, 1};
       },
       "/clusters/0/spatial/cov"},
      {"mean of three",
       [](json& j) {
         spatial0(j)["mean"] = {1, 2, 3};
       },
       "/clusters/0/spatial/mean"},
      {"unknown spatial type", [](json& j) { spatial0(j)["type"] = "cauchy"; },
       "/clusters/0/spatial/type"},
      {"bow-tie polygon",
       [](json& j) {
         spatial0(j) = {{"type", "uniform_polygon"},
                        {"vertices", {{0, 0}, {100, 100}, {100, 0}, {0, 100}}}};
       },
       "/clusters/0/spatial/vertices"},
      {"polygon vertex not a pair",
       [](json& j) {
         spatial0(j) = {{"type", "uniform_polygon"}, {"vertices", {{0, 0}, {100, 100}, {100}}}};
       },
       "/clusters/0/spatial/vertices/2"},
      {"grid not rectangular",
       [](json& j) {
         spatial0(j) = {{"type", "grid"}, {"weights", {{1, 2}, {3}}}};
       },
       "/clusters/0/spatial/weights/1"},
      {"grid negative weight",
       [](json& j) {
         spatial0(j) = {{"type", "grid"}, {"weights", {{1, 2}, {3, -4}}}};
       },
       "/clusters/0/spatial/weights/1/1"},
      {"grid cell zero",
       [](json& j) {
         spatial0(j) = {{"type", "grid"}, {"cell", 0}, {"weights", {{1}}}};
       },
       "/clusters/0/spatial/cell"},
      {"mixture weights sum to 0.9",
       [](json& j) {
         const json g = spatial0(j);
         spatial0(j) = {{"type", "mixture"},
                        {"components",
                         {{{"weight", 0.5}, {"spatial", g}}, {{"weight", 0.4}, {"spatial", g}}}}};
       },
       "/clusters/0/spatial/components"},
      {"mixture weight zero",
       [](json& j) {
         const json g = spatial0(j);
         spatial0(j) = {
             {"type", "mixture"},
             {"components", {{{"weight", 1}, {"spatial", g}}, {{"weight", 0}, {"spatial", g}}}}};
       },
       "/clusters/0/spatial/components/1/weight"},
      {"mixture component unknown field",
       [](json& j) {
         spatial0(j) = {{"type", "mixture"},
                        {"components", {{{"weight", 1}, {"spatial", spatial0(j)}, {"w", 1}}}}};
       },
       "/clusters/0/spatial/components/0/w"},
      {"mixture inner spatial bad",
       [](json& j) {
         json g = spatial0(j);
         g["cov"] = {{-1, 0}, {0, 1}};
         spatial0(j) = {{"type", "mixture"}, {"components", {{{"spatial", g}}}}};
       },
       "/clusters/0/spatial/components/0/spatial/cov"},
      {"mixtures nested 10 deep", [](json& j) { spatial0(j) = nested_mixture(10); },
       "/clusters/0/spatial/components/0/spatial/components/0/spatial/components/0/spatial/"
       "components/0/spatial/"
       "components/0/spatial/components/0/spatial/components/0/spatial/components/0/spatial/"
       "components/0/spatial"},
      {"string instead of number", [](json& j) { j["sensor"]["p_d"] = "high"; }, "/sensor/p_d"},
      {"null instead of number", [](json& j) { j["survival"] = nullptr; }, "/survival"},
      {"bool instead of number", [](json& j) { j["workspace"]["width"] = true; },
       "/workspace/width"},
      {"1.5 particles", [](json& j) { j["filter"]["particles"] = 1.5; }, "/filter/particles"},
      {"particles beyond int", [](json& j) { j["filter"]["particles"] = 3000000000LL; },
       "/filter/particles"},
      {"duration beyond int (unsigned)", [](json& j) { j["duration"] = 18000000000000000000ULL; },
       "/duration"},
      {"headings 1e20", [](json& j) { j["agent"]["headings"] = 1e20; }, "/agent/headings"},
      {"particles zero", [](json& j) { j["filter"]["particles"] = 0; }, "/filter/particles"},
      {"NaN survival", [](json& j) { j["survival"] = std::numeric_limits<double>::quiet_NaN(); },
       "/survival"},
      {"prior_survival above 1", [](json& j) { j["prior_survival"] = 1.5; }, "/prior_survival"},
      {"infinite cov entry",
       [](json& j) { spatial0(j)["cov"][0][1] = std::numeric_limits<double>::infinity(); },
       "/clusters/0/spatial/cov/0/1"},
      {"p_d above 1", [](json& j) { j["sensor"]["p_d"] = 1.5; }, "/sensor/p_d"},
      {"r_out below r_in", [](json& j) { j["sensor"]["r_out"] = 50; }, "/sensor/r_out"},
      {"workspace width zero", [](json& j) { j["workspace"]["width"] = 0; }, "/workspace/width"},
      {"agent outside workspace",
       [](json& j) {
         j["agent"]["start"] = {2000, 10};
       },
       "/agent/start"},
      {"agent start not a pair", [](json& j) { j["agent"]["start"] = 600; }, "/agent/start"},
      {"agent start element a string", [](json& j) { j["agent"]["start"][1] = "600"; },
       "/agent/start/1"},
      {"gm_threshold negative", [](json& j) { j["filter"]["gm_threshold"] = -1; },
       "/filter/gm_threshold"},
      {"entropy_cell zero", [](json& j) { j["filter"]["entropy_cell"] = 0; },
       "/filter/entropy_cell"},
      {"smc_entropy unknown", [](json& j) { j["filter"]["smc_entropy"] = "kde"; }, "/filter/smc_entropy"},
      {"gate zero", [](json& j) { j["filter"]["gate"] = 0; }, "/filter/gate"},
      {"gate above one", [](json& j) { j["filter"]["gate"] = 1.5; }, "/filter/gate"},
      {"birth sigma negative", [](json& j) { j["birth"]["sigma"] = -1; }, "/birth/sigma"},
      {"birth enabled a string", [](json& j) { j["birth"]["enabled"] = "yes"; }, "/birth/enabled"},
      {"birth rule unknown", [](json& j) { j["birth"]["rule"] = "poisson"; }, "/birth/rule"},
      {"birth places not a list", [](json& j) { j["birth"]["places"] = "gate"; }, "/birth/places"},
      {"birth place not a point", [](json& j) { j["birth"]["places"] = json::array({json::array({1.0})}); }, "/birth/places/0"},
      {"birth place outside the workspace",
       [](json& j) { j["birth"]["places"] = json::array({json::array({10.0, 10.0}), json::array({-5.0, 10.0})}); },
       "/birth/places/1"},
      {"birth learn_places a string", [](json& j) { j["birth"]["learn_places"] = "yes"; }, "/birth/learn_places"},
      {"birth places with r_b 0",
       [](json& j) {
         j["birth"]["places"] = json::array({json::array({10.0, 10.0})});
         j["birth"]["r_b"] = 0;
       },
       "/birth/r_b"},
      {"birth lambda_b negative", [](json& j) { j["birth"]["lambda_b"] = -0.1; }, "/birth/lambda_b"},
      {"birth lambda_b a string", [](json& j) { j["birth"]["lambda_b"] = "0.1"; }, "/birth/lambda_b"},
      {"motion model unknown", [](json& j) { j["motion"]["model"] = "brownian"; }, "/motion/model"},
      {"motion dt zero", [](json& j) { j["motion"]["dt"] = 0; }, "/motion/dt"},
      {"association unknown", [](json& j) { j["filter"]["association"] = "jpda"; },
       "/filter/association"},
      {"duration zero", [](json& j) { j["duration"] = 0; }, "/duration"},
      {"name a number", [](json& j) { j["name"] = 7; }, "/name"},
      {"cluster name a number", [](json& j) { j["clusters"][0]["name"] = 7; }, "/clusters/0/name"},
      {"sensor not an object", [](json& j) { j["sensor"] = json::array(); }, "/sensor"},
      {"cluster not an object", [](json& j) { j["clusters"][0] = 1; }, "/clusters/0"},
      {"top level not an object", [](json& j) { j = json::array({j}); }, ""},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    json j = example();
    c.edit(j);
    const ParamError e = parse_err(j);
    CHECK(e.field == c.pointer);
    CHECK(!e.reason.empty());
  }
}

TEST_CASE("mission_from_json reasons are plain English") {
  json j = example();
  j["filter"]["particles"] = 1.5;
  CHECK(parse_err(j).reason == "must be an integer, not 1.5");
  j = example();
  j["sensor"]["p_d"] = "high";
  CHECK(parse_err(j).reason == "must be a number, not a string");
  j = example();
  j["colour"] = 1;
  CHECK(parse_err(j).reason == "is not a known field");
  j = example();
  j.erase("workspace");
  CHECK(parse_err(j).reason == "is required");
  j = example();
  j["motion"]["model"] = "brownian";
  CHECK(parse_err(j).reason ==
        "must be one of \"random_walk\", \"near_constant_velocity\" (got \"brownian\")");
}

TEST_CASE("mission_from_json accepts integral floats for integers and listed extra keys") {
  json j = example();
  j["filter"]["particles"] = 2000.0;
  j["duration"] = 1e3;
  const Mission m = parse_ok(j);
  CHECK(m.filter.particles == 2000);
  CHECK(m.duration_steps == 1000);

  j = example();
  j["seed"] = 7;
  j["source"] = {{"anything", "goes"}};
  CHECK(parse_err(j).field == "/seed");
  const Mission x = parse_ok(j, {"source", "planner", "seed", "truth"});
  CHECK(x.name == "base");
}

TEST_CASE("mission_from_json nesting limit of mixtures") {
  json j = example();
  spatial0(j) = nested_mixture(9);
  parse_ok(j);
  // Deep hostile nesting stops at the limit instead of recursing.
  spatial0(j) = nested_mixture(5000);
  const ParamError e = parse_err(j);
  CHECK(e.reason == "mixtures nest deeper than 8");
  CHECK(e.field.size() == std::string("/clusters/0/spatial").size() +
                              9 * std::string("/components/0/spatial").size());
}

TEST_CASE("scan_from_json parses and round-trips") {
  auto r = api::scan_from_json(
      json::parse(R"({"t": 3, "agent": {"x": 1.5, "y": 2}, "detections": [[1, 2], [3.25, 4]]})"));
  REQUIRE(std::holds_alternative<Scan>(r));
  const Scan s = std::get<Scan>(r);
  CHECK(s.t == 3);
  CHECK(s.agent_m == Vec2(1.5, 2));
  REQUIRE(s.detections_m.size() == 2);
  CHECK(s.detections_m[1] == Vec2(3.25, 4));
  const json j = api::scan_to_json(s);
  CHECK(j ==
        json::parse(
            R"({"t": 3, "agent": {"x": 1.5, "y": 2.0}, "detections": [[1.0, 2.0], [3.25, 4.0]]})"));
  auto back = api::scan_from_json(json::parse(j.dump()));
  REQUIRE(std::holds_alternative<Scan>(back));
  CHECK(api::scan_to_json(std::get<Scan>(back)) == j);

  auto d = api::scan_from_json(json::parse(R"({"t": 0, "agent": {"x": 0, "y": 0}})"));
  REQUIRE(std::holds_alternative<Scan>(d));
  CHECK(std::get<Scan>(d).detections_m.empty());
}

TEST_CASE("scan_from_json rejects bad scans with the exact pointer") {
  const std::vector<std::pair<json, std::string>> cases = {
      {json::parse(R"({"t": 1, "agent": {"x": "1", "y": 2}})"), "/agent/x"},
      {json::parse(R"({"t": 1, "agent": {"x": "a", "y": "b"}})"), "/agent/x"},
      {json::parse(R"({"agent": {"x": 1, "y": 2}})"), "/t"},
      {json::parse(R"({"t": -1, "agent": {"x": 1, "y": 2}})"), "/t"},
      {json::parse(R"({"t": 1.5, "agent": {"x": 1, "y": 2}})"), "/t"},
      {json::parse(R"({"t": 1})"), "/agent"},
      {json::parse(R"({"t": 1, "agent": {"x": 1}})"), "/agent/y"},
      {json::parse(R"({"t": 1, "agent": {"x": 1, "y": 2, "z": 3}})"), "/agent/z"},
      {json::parse(R"({"t": 1, "agent": [1, 2]})"), "/agent"},
      {json::parse(R"({"t": 1, "agent": {"x": 1, "y": 2}, "detections": [[1, 2], [3]]})"),
       "/detections/1"},
      {json::parse(R"({"t": 1, "agent": {"x": 1, "y": 2}, "detections": [[1, 2], [3, 4, 5]]})"),
       "/detections/1"},
      {json::parse(R"({"t": 1, "agent": {"x": 1, "y": 2}, "detections": [[1, "2"]]})"),
       "/detections/0/1"},
      {json::parse(R"({"t": 1, "agent": {"x": 1, "y": 2}, "detections": {}})"), "/detections"},
      {json::parse(R"({"t": 1, "agent": {"x": 1, "y": 2}, "extra": 0})"), "/extra"},
      {json::parse(R"([1, 2])"), ""},
      {json{{"t", 1}, {"agent", {{"x", 1.0}, {"y", std::numeric_limits<double>::quiet_NaN()}}}},
       "/agent/y"},
  };
  for (const auto& [j, pointer] : cases) {
    INFO(j.dump());
    auto r = api::scan_from_json(j);
    REQUIRE(std::holds_alternative<ParamError>(r));
    CHECK(std::get<ParamError>(r).field == pointer);
    CHECK(!std::get<ParamError>(r).reason.empty());
  }
}

namespace {

json team_example() {
  json j = example();
  j.erase("agent");
  j["agents"] = json::parse(R"([{"name": "alpha", "start": [600, 600], "speed": 10, "headings": 12},
     {"name": "bravo", "start": [100, 100], "speed": 15, "headings": 8,
      "sensor": {"p_d": 0.9, "r_in": 60, "r_out": 100, "sigma": 3, "clutter_rate": 0.02}},
     {"start": [900, 900]}])");
  return j;
}

}  // namespace

TEST_CASE("a team's mission: agents with names, their own sensors, round-trips", "[team]") {
  const Mission m = parse_ok(team_example());
  REQUIRE(m.team_size() == 3);
  CHECK(m.agents[0].name == "alpha");
  CHECK(m.agents[1].name == "bravo");
  CHECK(m.agents[2].name == "uav3");  // the default name is its place in the team
  CHECK(m.agents[1].speed_mps == 15);
  CHECK(m.agents[1].headings == 8);
  CHECK(m.agents[2].start_m == Vec2(900, 900));
  CHECK_FALSE(m.agents[0].sensor);
  REQUIRE(m.agents[1].sensor);
  CHECK(m.sensor_of(1).r_out == 100);
  CHECK(m.sensor_of(0).r_out == 120);  // the mission's
  CHECK(m.agent_index("bravo") == 1);
  CHECK(m.agent_index("charlie") == -1);
  const json j = api::mission_to_json(m);
  CHECK(j.contains("agents"));
  CHECK_FALSE(j.contains("agent"));
  CHECK(api::mission_to_json(parse_ok(json::parse(j.dump()))) == j);
  // A team of one stays "agent", as every mission stored before teams.
  const json one = api::mission_to_json(parse_ok(example()));
  CHECK(one.contains("agent"));
  CHECK_FALSE(one.contains("agents"));
  CHECK(one.at("agent") == example().at("agent"));
  // A one-item "agents" with a name of its own keeps its form.
  json named = example();
  named.erase("agent");
  named["agents"] = json::parse(R"([{"name": "solo", "start": [600, 600]}])");
  CHECK(api::mission_to_json(parse_ok(named)).at("agents").at(0).at("name") == "solo");
}

TEST_CASE("a bad team is refused with the pointer of the bad agent's field", "[team]") {
  const std::vector<std::pair<std::function<void(json&)>, std::string>> cases = {
      {[](json& j) { j["agents"][1]["speed"] = -1; }, "/agents/1/speed"},
      {[](json& j) { j["agents"][2]["start"] = json::array({5000, 5}); }, "/agents/2/start"},
      {[](json& j) { j["agents"][1]["headings"] = 0; }, "/agents/1/headings"},
      {[](json& j) { j["agents"][1]["sensor"]["p_d"] = 1.5; }, "/agents/1/sensor/p_d"},
      {[](json& j) { j["agents"][1]["sensor"]["range"] = 1; }, "/agents/1/sensor/range"},
      {[](json& j) { j["agents"][1]["colour"] = "red"; }, "/agents/1/colour"},
      {[](json& j) { j["agents"][2]["name"] = "alpha"; }, "/agents/2/name"},
      {[](json& j) { j["agents"][0]["name"] = ""; }, "/agents/0/name"},
      {[](json& j) { j["agents"][0]["name"] = 7; }, "/agents/0/name"},
      {[](json& j) { j["agents"] = json::array(); }, "/agents"},
      {[](json& j) { j["agents"] = json::object(); }, "/agents"},
      {[](json& j) {
         for (int i = 0; i < 6; ++i) j["agents"].push_back(json{{"start", {10 * i + 10, 10}}});
       },
       "/agents"},
      {[](json& j) { j["agent"] = json{{"start", {1, 1}}}; }, "/agent"},
  };
  for (const auto& [edit, pointer] : cases) {
    json j = team_example();
    edit(j);
    INFO(j.at("agents").dump());
    auto r = api::mission_from_json(j);
    REQUIRE(std::holds_alternative<ParamError>(r));
    CHECK(std::get<ParamError>(r).field == pointer);
    CHECK(!std::get<ParamError>(r).reason.empty());
  }
  // A team of one given as "agent" keeps its pointers.
  json j = example();
  j["agent"]["speed"] = -1;
  auto r = api::mission_from_json(j);
  REQUIRE(std::holds_alternative<ParamError>(r));
  CHECK(std::get<ParamError>(r).field == "/agent/speed");
}

TEST_CASE("team scans: by agent name, any subset, in any order, and a bad one names its field", "[team]") {
  const Mission m = parse_ok(team_example());
  auto r = api::team_scan_from_json(json::parse(R"({"t": 4, "scans": [
      {"agent": "uav3", "agent_pose": {"x": 900, "y": 910}, "detections": [[901, 905]]},
      {"agent": "alpha", "agent_pose": {"x": 600, "y": 610}}]})"), m);
  REQUIRE(std::holds_alternative<TeamScan>(r));
  const TeamScan ts = std::get<TeamScan>(r);
  CHECK(ts.t == 4);
  REQUIRE(ts.scans.size() == 2);
  CHECK(ts.scans[0].agent == 0);  // in the team's order
  CHECK(ts.scans[0].agent_m == Vec2(600, 610));
  CHECK(ts.scans[0].detections_m.empty());
  CHECK(ts.scans[1].agent == 2);
  CHECK(ts.scans[1].t == 4);
  CHECK(ts.scans[1].detections_m == std::vector<Vec2>{Vec2(901, 905)});
  const json stored = api::team_scan_to_json(ts, m);
  auto back = api::team_scan_from_json(json::parse(stored.dump()), m);
  REQUIRE(std::holds_alternative<TeamScan>(back));
  CHECK(api::team_scan_to_json(std::get<TeamScan>(back), m) == stored);

  const std::vector<std::pair<const char*, std::string>> bad = {
      {R"({"t": 4, "scans": [{"agent": "charlie", "agent_pose": {"x": 1, "y": 1}}]})", "/scans/0/agent"},
      {R"({"t": 4, "scans": [{"agent": "alpha", "agent_pose": {"x": 1, "y": 1}},
                              {"agent": "alpha", "agent_pose": {"x": 1, "y": 1}}]})", "/scans/1/agent"},
      {R"({"t": 4, "scans": [{"agent": "alpha"}]})", "/scans/0/agent_pose"},
      {R"({"t": 4, "scans": [{"agent": "alpha", "agent_pose": {"x": 1}}]})", "/scans/0/agent_pose/y"},
      {R"({"t": 4, "scans": [{"agent": "bravo", "agent_pose": {"x": 1, "y": 1}, "detections": [[1]]}]})",
       "/scans/0/detections/0"},
      {R"({"t": 4, "scans": [{"agent": "bravo", "agent_pose": {"x": 1, "y": 1}, "when": 3}]})", "/scans/0/when"},
      {R"({"t": 4, "scans": []})", "/scans"},
      {R"({"scans": [{"agent": "alpha", "agent_pose": {"x": 1, "y": 1}}]})", "/t"},
      {R"({"t": 4, "agent": {"x": 1, "y": 1}})", "/scans"},  // one agent's line, for a team
  };
  for (const auto& [text, pointer] : bad) {
    INFO(text);
    auto e = api::team_scan_from_json(json::parse(text), m);
    REQUIRE(std::holds_alternative<ParamError>(e));
    CHECK(std::get<ParamError>(e).field == pointer);
  }
  // A team of one reads its scan line as before, and a team scan naming its one agent.
  const Mission solo = parse_ok(example());
  const json line = json::parse(R"({"t": 2, "agent": {"x": 1.5, "y": 2.0}, "detections": [[1.0, 2.0]]})");
  auto one = api::team_scan_from_json(line, solo);
  REQUIRE(std::holds_alternative<TeamScan>(one));
  CHECK(api::team_scan_to_json(std::get<TeamScan>(one), solo) == line);  // stored as before teams
  auto named = api::team_scan_from_json(json::parse(R"({"t": 2, "scans": [{"agent": "uav1", "agent_pose": {"x": 1, "y": 2}}]})"), solo);
  REQUIRE(std::holds_alternative<TeamScan>(named));
  CHECK(std::get<TeamScan>(named).scans.at(0).agent == 0);
}
