#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "api/wire/mission_json.h"
#include "api/wire/scenario_json.h"

using nlohmann::json;
using unisat::Cluster;
using unisat::GaussianSpatial;
using unisat::Mission;
using unisat::ParamError;
using unisat::PopulationPrior;
using unisat::RandomClusters;
using unisat::Rng;
using unisat::Scenario;
namespace api = unisat::api;
namespace fs = std::filesystem;

namespace {

Scenario builtin(const std::string& name) {
  auto r = api::load_scenario(name);
  if (auto* e = std::get_if<std::string>(&r)) FAIL(*e);
  return std::get<Scenario>(r);
}

json builtin_json(const std::string& name) {
  const char* text = api::builtin_scenario_text(name);
  REQUIRE(text != nullptr);
  return json::parse(text);
}

ParamError parse_error(const json& j) {
  auto r = api::scenario_from_json(j);
  REQUIRE(std::holds_alternative<ParamError>(r));
  return std::get<ParamError>(r);
}

std::string load_error(const std::string& name_or_path) {
  auto r = api::load_scenario(name_or_path);
  REQUIRE(std::holds_alternative<std::string>(r));
  return std::get<std::string>(r);
}

Mission base_mission() {
  std::ifstream in(std::string(UNISAT_SOURCE_DIR) + "/data/missions/base.json");
  REQUIRE(in);
  auto r = api::mission_from_json(json::parse(in));
  REQUIRE(std::holds_alternative<Mission>(r));
  return std::get<Mission>(r);
}

std::vector<std::vector<double>> cardinalities(const PopulationPrior& p) {
  std::vector<std::vector<double>> out;
  for (const auto& c : p.clusters) out.push_back(c.cardinality);
  return out;
}

/// A temporary file that removes itself.
struct TempFile {
  fs::path path;
  explicit TempFile(const std::string& name, const std::string& text)
      : path(fs::temp_directory_path() / ("unisat_test_scenario_json_" + name)) {
    std::ofstream(path) << text;
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path, ec);
  }
};

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("the built-in scenarios are the paper's six, in order, then their walking family") {
  const std::vector<std::string> expected{"base",          "bimodal",         "high-variance",
                                          "overestimate",  "underestimate",   "random",
                                          "base-walking",  "bimodal-walking", "high-variance-walking",
                                          "overestimate-walking", "underestimate-walking", "random-walking"};
  CHECK(api::builtin_scenario_names() == expected);
  CHECK(api::builtin_scenario_text("nope") == nullptr);
  CHECK(api::builtin_scenario_text("") == nullptr);
}

TEST_CASE("every built-in scenario parses, validates and has the paper's setup") {
  const Mission base = base_mission();
  for (const auto& name : api::builtin_scenario_names()) {
    INFO(name);
    const Scenario s = builtin(name);
    CHECK(!s.validate());
    CHECK(s.name == name);
    CHECK(s.mission.name == name);
    CHECK(s.mission.workspace.width_m == 1216.0);
    CHECK(s.mission.workspace.height_m == 1230.0);
    CHECK(s.mission.duration_steps == 500);
    CHECK(s.mission.filter.particles == 1000);
    CHECK(s.mission.sensor.p_d == 0.8825);
    CHECK(s.mission.sensor.clutter_rate == 0.01);
    CHECK(s.mission.agents[0].headings == 12);
    CHECK(s.random_start);
    // The file the text was embedded from says the same.
    std::ifstream in(std::string(UNISAT_SOURCE_DIR) + "/data/scenarios/" + name + ".json");
    REQUIRE(in);
    CHECK(json::parse(in) == builtin_json(name));
    // The world and the model agree: objects that do not leave, drifting slowly (the paper's
    // six) or walking (their family), and nothing told to the filter differs from the world.
    const bool walking = name.ends_with("-walking");
    CHECK(s.mission.motion.model == unisat::MotionKind::RandomWalk);
    CHECK(s.mission.motion.sigma == (walking ? 1.0 : 0.1));
    CHECK(s.mission.survival == 1.0);
    CHECK(s.mission.prior_survival == 1.0);
    CHECK(!s.truth_motion);
    CHECK(!s.truth_survival);
    CHECK(!s.mismatched_world());
    if (walking) {
      // The same scenario as its slow twin but for the name and the objects' sigma.
      json twin = builtin_json(name.substr(0, name.size() - std::string("-walking").size()));
      twin["name"] = name;
      twin["motion"]["sigma"] = 1.0;
      CHECK(twin == builtin_json(name));
    }

    if (name.starts_with("random")) {
      REQUIRE(s.random_clusters);
      continue;
    }
    CHECK(!s.random_clusters);
    for (const PopulationPrior* p : {&s.mission.prior, &s.truth}) {
      REQUIRE(p->clusters.size() == 5);
      double hypotheses = 1.0;
      for (std::size_t c = 0; c < 5; ++c) {
        const Cluster& cl = p->clusters[c];
        CHECK(cl.name == base.prior.clusters[c].name);
        REQUIRE(std::holds_alternative<GaussianSpatial>(cl.spatial));
        const auto& g = std::get<GaussianSpatial>(cl.spatial);
        const auto& g0 = std::get<GaussianSpatial>(base.prior.clusters[c].spatial);
        CHECK(g.mean_m == g0.mean_m);
        CHECK(g.cov_m2 == g0.cov_m2);
        CHECK(cl.max_cardinality() <= 6);
        hypotheses *= cl.max_cardinality() + 1;
      }
      // Every initial hypothesis fits under the filter's cap: no prior mass is dropped.
      CHECK(hypotheses <= s.mission.filter.max_hypotheses);
    }
  }
}

TEST_CASE("the built-in cardinalities have the stated expected totals") {
  const Scenario base = builtin("base"), bimodal = builtin("bimodal"), hv = builtin("high-variance"),
                 over = builtin("overestimate"), under = builtin("underestimate");

  SECTION("prior = truth where the paper says so") {
    CHECK(cardinalities(base.mission.prior) == cardinalities(base_mission().prior));
    for (const Scenario* s : {&base, &bimodal, &hv})
      CHECK(cardinalities(s->mission.prior) == cardinalities(s->truth));
  }

  SECTION("high variance, overestimate and underestimate share the truth E = 5.95") {
    CHECK(hv.truth.expected_cardinality() == Approx(5.95).margin(1e-9));
    CHECK(cardinalities(over.truth) == cardinalities(hv.truth));
    CHECK(cardinalities(under.truth) == cardinalities(hv.truth));
    CHECK(over.truth.expected_cardinality() == Approx(5.95).margin(1e-9));
    CHECK(under.truth.expected_cardinality() == Approx(5.95).margin(1e-9));
    CHECK(over.mission.prior.expected_cardinality() == Approx(8.63).margin(1e-9));
    CHECK(under.mission.prior.expected_cardinality() == Approx(3.60).margin(1e-9));
  }

  SECTION("the total pmf agrees with the expectation and sums to one") {
    for (const Scenario* s : {&base, &bimodal, &hv, &over, &under})
      for (const PopulationPrior* p : {&s->mission.prior, &s->truth}) {
        const auto pmf = p->total_cardinality();
        double total = 0.0, mean = 0.0;
        for (std::size_t n = 0; n < pmf.size(); ++n) {
          total += pmf[n];
          mean += static_cast<double>(n) * pmf[n];
        }
        CHECK(total == Approx(1.0).margin(1e-9));
        CHECK(mean == Approx(p->expected_cardinality()).margin(1e-9));
      }
  }

  SECTION("high variance spreads the counts more than base") {
    auto variance = [](const PopulationPrior& p) {
      const auto pmf = p.total_cardinality();
      const double mean = p.expected_cardinality();
      double v = 0.0;
      for (std::size_t n = 0; n < pmf.size(); ++n) v += pmf[n] * (static_cast<double>(n) - mean) * (static_cast<double>(n) - mean);
      return v;
    };
    CHECK(variance(hv.truth) > 1.5 * variance(base.truth));
  }

  SECTION("bimodal: two peaks separated by a dip at least 20% below the smaller one") {
    const auto pmf = bimodal.truth.total_cardinality();
    std::vector<std::size_t> peaks;
    for (std::size_t n = 0; n < pmf.size(); ++n) {
      const bool left = n == 0 || pmf[n] > pmf[n - 1];
      const bool right = n + 1 == pmf.size() || pmf[n] > pmf[n + 1];
      if (left && right) peaks.push_back(n);
    }
    REQUIRE(peaks.size() == 2);
    double dip = 1.0;
    for (std::size_t n = peaks[0]; n <= peaks[1]; ++n) dip = std::min(dip, pmf[n]);
    const double smaller = std::min(pmf[peaks[0]], pmf[peaks[1]]);
    CHECK(dip <= 0.8 * smaller);
    CHECK(peaks[1] - peaks[0] >= 3);
  }
}

TEST_CASE("scenario_to_json round-trips through scenario_from_json") {
  for (const auto& name : api::builtin_scenario_names()) {
    INFO(name);
    const Scenario s = builtin(name);
    const json j = api::scenario_to_json(s);
    auto back = api::scenario_from_json(j);
    if (auto* e = std::get_if<ParamError>(&back)) FAIL(e->field + ": " + e->reason);
    const Scenario& t = std::get<Scenario>(back);
    CHECK(api::scenario_to_json(t) == j);
    CHECK(t.name == s.name);
    CHECK(t.random_start == s.random_start);
    CHECK(cardinalities(t.truth) == cardinalities(s.truth));
    CHECK(cardinalities(t.mission.prior) == cardinalities(s.mission.prior));
    CHECK(t.random_clusters.has_value() == s.random_clusters.has_value());
    CHECK(api::mission_to_json(t.mission) == api::mission_to_json(s.mission));
  }

  SECTION("non-default scenario fields survive") {
    json j = builtin_json("random");
    j["random_start"] = false;
    j["random_clusters"] = {{"min_clusters", 2}, {"max_clusters", 4}, {"buffer", 50.5},
                            {"min_sigma", 3}, {"max_sigma", 20}, {"max_correlation", 0.5},
                            {"max_cardinality", 5}};
    auto r = api::scenario_from_json(j);
    REQUIRE(std::holds_alternative<Scenario>(r));
    const Scenario& s = std::get<Scenario>(r);
    CHECK(!s.random_start);
    REQUIRE(s.random_clusters);
    CHECK(s.random_clusters->min_clusters == 2);
    CHECK(s.random_clusters->max_clusters == 4);
    CHECK(s.random_clusters->buffer_m == 50.5);
    CHECK(s.random_clusters->min_sigma_m == 3.0);
    CHECK(s.random_clusters->max_sigma_m == 20.0);
    CHECK(s.random_clusters->max_correlation == 0.5);
    CHECK(s.random_clusters->max_cardinality == 5);
    const json out = api::scenario_to_json(s);
    CHECK(out.at("random_clusters") == j.at("random_clusters"));
    CHECK(out.at("random_start") == false);
    CHECK(!out.contains("truth"));
  }
}

TEST_CASE("a scenario's world is the model unless its truth states a mismatch") {
  SECTION("no truth section: the world moves and lasts as the filter is told") {
    const Scenario s = builtin("base");
    CHECK(s.world_motion().sigma == s.mission.motion.sigma);
    CHECK(s.world_motion().model == s.mission.motion.model);
    CHECK(s.world_survival() == s.mission.survival);
    CHECK(!s.mismatched_world());
  }
  SECTION("a mission's survival is the world's and, unless set apart, the expected objects' too") {
    json j = builtin_json("base");
    j["survival"] = 0.99;
    const Scenario s = std::get<Scenario>(api::scenario_from_json(j));
    CHECK(s.mission.survival == 0.99);
    CHECK(s.mission.prior_survival == 0.99);
    CHECK(s.world_survival() == 0.99);
    CHECK(!s.mismatched_world());
    j["prior_survival"] = 1.0;  // told that expected objects never leave: a mismatch
    const Scenario t = std::get<Scenario>(api::scenario_from_json(j));
    CHECK(t.mission.prior_survival == 1.0);
    CHECK(t.mismatched_world());
  }
  SECTION("truth/motion and truth/survival are the world's; missing motion fields are the mission's") {
    json j = builtin_json("base");
    j["truth"] = {{"motion", {{"sigma", 1.0}}}, {"survival", 0.999}};
    const Scenario s = std::get<Scenario>(api::scenario_from_json(j));
    REQUIRE(s.truth_motion);
    CHECK(s.world_motion().sigma == 1.0);
    CHECK(s.world_motion().model == s.mission.motion.model);
    CHECK(s.world_motion().dt == s.mission.motion.dt);
    CHECK(s.mission.motion.sigma == 0.1);  // the filter is still told 0.1
    CHECK(s.world_survival() == 0.999);
    CHECK(s.mission.survival == 1.0);
    CHECK(s.mismatched_world());
    // The truth's clusters stay the prior's, and the round trip keeps the stated world only.
    CHECK(cardinalities(s.truth) == cardinalities(s.mission.prior));
    const json out = api::scenario_to_json(s);
    CHECK(out.at("truth").at("survival") == 0.999);
    CHECK(out.at("truth").at("motion").at("sigma") == 1.0);
    const Scenario back = std::get<Scenario>(api::scenario_from_json(out));
    CHECK(back.world_survival() == 0.999);
    CHECK(back.world_motion().sigma == 1.0);
    CHECK(!api::scenario_to_json(builtin("base")).at("truth").contains("motion"));
    CHECK(!api::scenario_to_json(builtin("base")).at("truth").contains("survival"));
  }
  SECTION("a random scenario may state its world without clusters") {
    json j = builtin_json("random");
    j["truth"] = {{"survival", 0.995}};
    const Scenario s = std::get<Scenario>(api::scenario_from_json(j));
    CHECK(s.world_survival() == 0.995);
    CHECK(api::scenario_to_json(s).at("truth") == json{{"survival", 0.995}});
  }
  SECTION("an empty truth section states nothing") {
    json j = builtin_json("base");
    j["truth"] = json::object();
    const Scenario s = std::get<Scenario>(api::scenario_from_json(j));
    CHECK(!s.mismatched_world());
    CHECK(cardinalities(s.truth) == cardinalities(s.mission.prior));
  }
}

TEST_CASE("scenario defaults") {
  json j = builtin_json("base");
  j.erase("random_start");
  auto r = api::scenario_from_json(j);
  REQUIRE(std::holds_alternative<Scenario>(r));
  const Scenario& s = std::get<Scenario>(r);
  CHECK(s.random_start);
  CHECK(!s.random_clusters);
  CHECK(cardinalities(s.truth) == cardinalities(s.mission.prior));
  CHECK(api::scenario_to_json(s).contains("truth"));

  SECTION("random clusters with every field defaulted and no clusters get a placeholder") {
    json rj = builtin_json("random");
    rj.erase("clusters");
    rj["random_clusters"] = json::object();
    auto rr = api::scenario_from_json(rj);
    if (auto* e = std::get_if<ParamError>(&rr)) FAIL(e->field + ": " + e->reason);
    const Scenario& rs = std::get<Scenario>(rr);
    REQUIRE(rs.random_clusters);
    const RandomClusters d;
    CHECK(rs.random_clusters->min_clusters == d.min_clusters);
    CHECK(rs.random_clusters->max_clusters == d.max_clusters);
    CHECK(rs.random_clusters->buffer_m == d.buffer_m);
    CHECK(rs.random_clusters->max_sigma_m == d.max_sigma_m);
    CHECK(rs.random_clusters->max_cardinality == d.max_cardinality);
    REQUIRE(rs.mission.prior.clusters.size() == 1);
    CHECK(rs.mission.prior.clusters[0].name == "placeholder");
    CHECK(rs.mission.prior.expected_cardinality() == 0.0);
    CHECK(std::get<GaussianSpatial>(rs.mission.prior.clusters[0].spatial).mean_m == unisat::Vec2(608, 615));
  }

  SECTION("the paper's random settings") {
    const Scenario rs = builtin("random");
    REQUIRE(rs.random_clusters);
    CHECK(rs.random_clusters->min_clusters == 1);
    CHECK(rs.random_clusters->max_clusters == 6);
    CHECK(rs.random_clusters->buffer_m == 100.0);
    CHECK(rs.random_clusters->max_sigma_m == 64.0);
    CHECK(rs.random_clusters->max_cardinality == 3);
  }
}

TEST_CASE("scenario_from_json errors name the field") {
  SECTION("a bad truth cardinality") {
    json j = builtin_json("overestimate");
    j["truth"]["clusters"][2]["cardinality"][1] = -0.5;
    const ParamError e = parse_error(j);
    CHECK(e.field == "/truth/clusters/2/cardinality/1");
  }
  SECTION("a truth cardinality that does not sum to one") {
    json j = builtin_json("overestimate");
    j["truth"]["clusters"][0]["cardinality"] = {0.5, 0.4};
    CHECK(parse_error(j).field == "/truth/clusters/0/cardinality");
  }
  SECTION("a wrongly typed truth field") {
    json j = builtin_json("underestimate");
    j["truth"]["clusters"][1]["spatial"]["mean"] = "here";
    CHECK(parse_error(j).field == "/truth/clusters/1/spatial/mean");
  }
  SECTION("unknown fields") {
    json j = builtin_json("base");
    j["truth"] = {{"clusters", j["clusters"]}, {"weights", 1}};
    CHECK(parse_error(j).field == "/truth/weights");
    j = builtin_json("base");
    j["colour"] = "blue";
    CHECK(parse_error(j).field == "/colour");
    j = builtin_json("random");
    j["random_clusters"]["a/b"] = 1;
    CHECK(parse_error(j).field == "/random_clusters/a~1b");
  }
  SECTION("truth is an object") {
    json j = builtin_json("base");
    j["truth"] = json::array();
    CHECK(parse_error(j).field == "/truth");
  }
  SECTION("a bad world") {
    json j = builtin_json("base");
    j["truth"] = {{"survival", 1.5}};
    CHECK(parse_error(j).field == "/truth/survival");
    j["truth"] = {{"survival", "always"}};
    CHECK(parse_error(j).field == "/truth/survival");
    j["truth"] = {{"motion", {{"sigma", -1}}}};
    CHECK(parse_error(j).field == "/truth/motion/sigma");
    j["truth"] = {{"motion", {{"model", "teleport"}}}};
    CHECK(parse_error(j).field == "/truth/motion/model");
    j["truth"] = {{"motion", {{"dt", 2}}}};
    CHECK(parse_error(j).field == "/truth/motion/dt");
  }
  SECTION("scenario-only fields") {
    json j = builtin_json("base");
    j["random_start"] = 1;
    CHECK(parse_error(j).field == "/random_start");
    j = builtin_json("random");
    j["random_clusters"]["max_cardinality"] = 2.5;
    CHECK(parse_error(j).field == "/random_clusters/max_cardinality");
    j = builtin_json("random");
    j["random_clusters"]["max_sigma"] = 0.5;  // below min_sigma: RandomClusters::validate
    CHECK(parse_error(j).field == "/random_clusters/max_sigma");
    j = builtin_json("random");
    j["random_clusters"]["buffer"] = 700;
    CHECK(parse_error(j).field == "/random_clusters/buffer");
    j = builtin_json("random");
    j["truth"] = {{"clusters", j["clusters"]}};
    CHECK(parse_error(j).field == "/truth/clusters");
  }
  SECTION("mission errors keep their pointers") {
    json j = builtin_json("bimodal");
    j["sensor"]["p_d"] = 2;
    CHECK(parse_error(j).field == "/sensor/p_d");
    j = builtin_json("base");
    j.erase("clusters");
    CHECK(parse_error(j).field == "/clusters");
    CHECK(parse_error(json::array()).field.empty());
  }
}

TEST_CASE("load_scenario by name and by path") {
  SECTION("a built-in name") {
    auto r = api::load_scenario("underestimate");
    REQUIRE(std::holds_alternative<Scenario>(r));
    CHECK(std::get<Scenario>(r).mission.prior.expected_cardinality() == Approx(3.6).margin(1e-9));
  }
  SECTION("a file") {
    json j = builtin_json("high-variance");
    j["name"] = "my-scenario";
    const TempFile f("ok.json", j.dump(2));
    auto r = api::load_scenario(f.path.string());
    if (auto* e = std::get_if<std::string>(&r)) FAIL(*e);
    CHECK(std::get<Scenario>(r).name == "my-scenario");
    CHECK(std::get<Scenario>(r).truth.expected_cardinality() == Approx(5.95).margin(1e-9));
  }
  SECTION("the data file of a built-in") {
    auto r = api::load_scenario(std::string(UNISAT_SOURCE_DIR) + "/data/scenarios/overestimate.json");
    REQUIRE(std::holds_alternative<Scenario>(r));
    CHECK(std::get<Scenario>(r).mission.prior.expected_cardinality() == Approx(8.63).margin(1e-9));
  }
  SECTION("an unknown name") {
    const std::string e = load_error("no-such-scenario");
    CHECK(contains(e, "no-such-scenario"));
    CHECK(contains(e, "base, bimodal, high-variance, overestimate, underestimate, random"));
  }
  SECTION("a missing file") {
    const std::string path = (fs::temp_directory_path() / "unisat_no_such_dir" / "x.json").string();
    CHECK(contains(load_error(path), path));
  }
  SECTION("a directory") {
    const std::string path = fs::temp_directory_path().string();
    CHECK(contains(load_error(path), path));
  }
  SECTION("invalid JSON") {
    const TempFile f("bad.json", "{\"name\": \"x\",");
    const std::string e = load_error(f.path.string());
    CHECK(contains(e, f.path.string() + ": invalid JSON"));
  }
  SECTION("a bad truth field names the file, the pointer and the reason") {
    json j = builtin_json("overestimate");
    j["truth"]["clusters"][2]["cardinality"][1] = -0.5;
    const TempFile f("truth.json", j.dump());
    const std::string e = load_error(f.path.string());
    CHECK(contains(e, f.path.string() + ": /truth/clusters/2/cardinality/1: "));
    CHECK(contains(e, ">= 0"));
  }
  SECTION("an error at the top level") {
    const TempFile f("array.json", "[1, 2]");
    CHECK(contains(load_error(f.path.string()), f.path.string() + ": /: must be an object"));
  }
}

TEST_CASE("RandomClusters draws valid environments of 1..6 clusters inside the buffer") {
  const Scenario s = builtin("random");
  REQUIRE(s.random_clusters);
  const RandomClusters& rc = *s.random_clusters;
  const auto& ws = s.mission.workspace;
  std::vector<int> seen(7, 0);
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    Rng rng(seed);
    const PopulationPrior p = rc.draw(ws, rng);
    REQUIRE(p.clusters.size() >= 1);
    REQUIRE(p.clusters.size() <= 6);
    ++seen[p.clusters.size()];
    CHECK(!p.validate());
    for (const auto& c : p.clusters) {
      CHECK(!unisat::validate(c.spatial));
      REQUIRE(std::holds_alternative<GaussianSpatial>(c.spatial));
      const auto& g = std::get<GaussianSpatial>(c.spatial);
      CHECK(g.mean_m.x() >= 100.0);
      CHECK(g.mean_m.x() <= ws.width_m - 100.0);
      CHECK(g.mean_m.y() >= 100.0);
      CHECK(g.mean_m.y() <= ws.height_m - 100.0);
      CHECK(std::sqrt(g.cov_m2(0, 0)) <= 64.0);
      CHECK(std::sqrt(g.cov_m2(1, 1)) <= 64.0);
      CHECK(g.cov_m2.determinant() > 0.0);
      CHECK(c.cardinality.size() == 4);
    }
    // The drawn prior is a valid scenario too (the simulation uses it as prior and truth).
    Scenario drawn = s;
    drawn.mission.prior = p;
    drawn.truth = p;
    CHECK(!drawn.validate());
  }
  for (int n = 1; n <= 6; ++n) CHECK(seen[static_cast<std::size_t>(n)] > 0);
}
