// `unisat filter` end to end: the real binary on the shipped demo scans and on bad input.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/support/cli_runner.h"

namespace fs = std::filesystem;

namespace {

using unisat::test::slurp;
using Result = unisat::test::CliResult;

Result run(const std::string& args) { return unisat::test::run_cli(args); }

fs::path write(const std::string& name, const std::string& text) { return unisat::test::write_scratch(name, text); }

const std::string kDemo = std::string(UNISAT_SOURCE_DIR) + "/data/demo/";

std::string demo_args(const std::string& extra = "") {
  return "filter --mission " + kDemo + "mission.json --scans " + kDemo + "scans.jsonl" + extra;
}

}  // namespace

TEST_CASE("filter writes one JSON line per scan with the documented fields", "[cli]") {
  const Result r = run(demo_args(" --seed 3"));
  REQUIRE(r.exit_code == 0);
  std::istringstream lines(r.out), scans(slurp(kDemo + "scans.jsonl"));
  std::string line, scan;
  int n = 0;
  while (std::getline(lines, line)) {
    REQUIRE(std::getline(scans, scan));
    const auto j = nlohmann::json::parse(line);
    CHECK(j.at("t") == nlohmann::json::parse(scan).at("t"));
    double s = 0;
    for (double p : j.at("cardinality")) s += p;
    CHECK(s == Approx(1.0).margin(1e-9));
    CHECK(j.at("entropy").is_number());
    CHECK(j.at("hypotheses").get<int>() >= 1);
    for (const auto& c : j.at("lmb")) {
      CHECK((c.at("kind") == "smc" || c.at("kind") == "gm"));
      CHECK(c.at("r").get<double>() >= 0.0);
      CHECK(c.at("r").get<double>() <= 1.0);
      CHECK(c.at("mean").size() == 2);
      CHECK(c.at("cov").size() == 2);
    }
    for (const auto& e : j.at("estimates")) CHECK(e.at("label").is_string());
    ++n;
  }
  CHECK(n == 120);
  CHECK(!std::getline(scans, scan));
}

TEST_CASE("filter output is the same for the same seed and differs for another", "[cli]") {
  const Result a = run(demo_args(" --seed 5")), b = run(demo_args(" --seed 5")), c = run(demo_args(" --seed 6"));
  REQUIRE(a.exit_code == 0);
  CHECK(a.out == b.out);
  CHECK(a.out != c.out);
}

TEST_CASE("filter finds objects of the demo scene", "[cli]") {
  const Result r = run(demo_args());
  REQUIRE(r.exit_code == 0);
  const std::string last = r.out.substr(r.out.rfind('\n', r.out.size() - 2) + 1);
  const auto j = nlohmann::json::parse(last);
  int gm = 0;
  for (const auto& c : j.at("lmb")) gm += c.at("kind") == "gm" && c.at("r").get<double>() > 0.5 ? 1 : 0;
  CHECK(gm >= 1);
}

TEST_CASE("filter rejects bad input with the field named and a non-zero exit", "[cli]") {
  const std::string good = slurp(kDemo + "mission.json");
  auto mission = nlohmann::json::parse(good);
  SECTION("a bad value") {
    mission["sensor"]["p_d"] = 1.5;
    const Result r = run("filter --mission " + write("m.json", mission.dump()).string() + " --scans " + kDemo + "scans.jsonl");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("/sensor/p_d") != std::string::npos);
    CHECK(r.out.empty());
  }
  SECTION("an unknown field") {
    mission["sensr"] = nlohmann::json::object();
    const Result r = run("filter --mission " + write("m.json", mission.dump()).string() + " --scans " + kDemo + "scans.jsonl");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("/sensr") != std::string::npos);
  }
  SECTION("a scan out of order names its line") {
    const auto scans = write("s.jsonl", "{\"t\": 0, \"agent\": {\"x\": 1, \"y\": 2}, \"detections\": []}\n"
                                        "{\"t\": 2, \"agent\": {\"x\": 1, \"y\": 2}, \"detections\": []}\n"
                                        "{\"t\": 1, \"agent\": {\"x\": 1, \"y\": 2}, \"detections\": []}\n");
    const Result r = run("filter --mission " + kDemo + "mission.json --scans " + scans.string());
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("s.jsonl:3: /t") != std::string::npos);
  }
  SECTION("a scan that is not JSON") {
    const auto scans = write("s.jsonl", "{\"t\": 0, \"agent\": {\"x\": 1, \"y\": 2}}\n{nope\n");
    const Result r = run("filter --mission " + kDemo + "mission.json --scans " + scans.string());
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("s.jsonl:2: not valid JSON") != std::string::npos);
  }
  SECTION("missing arguments and files") {
    CHECK(run("filter --scans x").exit_code == 2);
    CHECK(run("filter --mission /nonexistent.json --scans x").err.find("cannot open") != std::string::npos);
    CHECK(run("filter --mission a --scans b --seed -1").exit_code == 2);
    CHECK(run("filter --bogus").exit_code == 2);
    CHECK(run("nosuchcommand").exit_code == 2);
  }
}

TEST_CASE("filter runs a team's scans and names a bad one's aircraft", "[cli][team]") {
  nlohmann::json m = nlohmann::json::parse(slurp(kDemo + "mission.json"));
  m.erase("agent");
  m["agents"] = nlohmann::json::parse(R"([{"name": "alpha", "start": [600, 600]}, {"name": "bravo", "start": [300, 300]}])");
  const auto mission = write("team-mission.json", m.dump());
  std::string scans;
  for (int t = 0; t < 10; ++t)
    scans += nlohmann::json{{"t", t},
                            {"scans", {{{"agent", "alpha"}, {"agent_pose", {{"x", 600}, {"y", 600}}}},
                                       {{"agent", "bravo"}, {"agent_pose", {{"x", 300 + t}, {"y", 300}}}}}}}
                 .dump() + "\n";
  const Result ok = run("filter --mission " + mission.string() + " --scans " + write("team.jsonl", scans).string());
  REQUIRE(ok.exit_code == 0);
  CHECK(std::count(ok.out.begin(), ok.out.end(), '\n') == 10);
  const std::string bad = R"({"t": 0, "scans": [{"agent": "charlie", "agent_pose": {"x": 1, "y": 1}}]})";
  const Result r = run("filter --mission " + mission.string() + " --scans " + write("team-bad.jsonl", bad + "\n").string());
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("team-bad.jsonl:1: /scans/0/agent"));
  CHECK_THAT(r.err, Catch::Contains("alpha, bravo"));
}
