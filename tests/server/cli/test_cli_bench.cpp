// `unisat simulate` and `unisat bench` end to end: the real binary.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>
#include <fstream>
#include <sstream>

#include "tests/support/cli_runner.h"

using unisat::test::run_cli;
using unisat::test::scratch_dir;
using unisat::test::slurp;

TEST_CASE("simulate writes a line per step and a summary, the same for the same seed", "[cli][simulate]") {
  const auto a = run_cli("simulate --scenario base --planner unisat --seed 4 --steps 25");
  REQUIRE(a.exit_code == 0);
  std::istringstream in(a.out);
  std::string line;
  int steps = 0;
  nlohmann::json last;
  while (std::getline(in, line)) {
    last = nlohmann::json::parse(line);
    if (last.contains("summary")) break;
    CHECK(last.at("t") == steps);
    CHECK(last.at("agent").contains("x"));
    // The 13 straight candidates, then one per area or group of found tracks (candidate_paths.h).
    const auto& cands = last.at("candidates");
    CHECK(cands.size() >= 13);
    for (std::size_t k = 0; k < cands.size(); ++k) {
      CHECK(cands[k].at("action") == k);
      CHECK(!cands[k].at("action_name").get<std::string>().empty());
    }
    CHECK(cands[0].at("action_name") == "stay");
    CHECK(last.at("ospa2").get<double>() >= 0.0);
    CHECK(last.at("estimates").is_array());
    if (steps % 10 == 0) {
      // One common horizon: every path as long, and at least the paper's 40 steps.
      CHECK(cands[0].at("path").size() >= 40);
      for (const auto& c : cands) CHECK(c.at("path").size() == cands[0].at("path").size());
    }
    ++steps;
  }
  CHECK(steps == 25);
  const auto& s = last.at("summary");
  for (const char* k : {"ospa2_final", "ospa2_mean", "found", "truth"}) CHECK(s.contains(k));
  CHECK(run_cli("simulate --scenario base --planner unisat --seed 4 --steps 25").out == a.out);
  CHECK(run_cli("simulate --scenario base --planner unisat --seed 5 --steps 25").out != a.out);
}

TEST_CASE("simulate rejects a bad planner, scenario or seed", "[cli][simulate]") {
  auto r = run_cli("simulate --scenario base --planner greedy --seed 1");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("/planner") != std::string::npos);
  r = run_cli("simulate --scenario nosuch --planner unisat --seed 1");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("nosuch") != std::string::npos);
  CHECK(run_cli("simulate --scenario base --seed x").exit_code == 2);
}

TEST_CASE("bench shards merge to the single-run result", "[cli][bench]") {
  const auto d = scratch_dir();
  const std::string common = "bench --scenario base underestimate --planners unisat,multiobjective --runs 4 --seed 9 --steps 30 ";
  const auto whole = run_cli(common + "--jobs 2 --out " + (d / "whole.json").string() + " --svg " + (d / "whole.svg").string());
  REQUIRE(whole.exit_code == 0);
  CHECK(whole.out.find("final OSPA(2)") != std::string::npos);
  REQUIRE(run_cli(common + "--shard 0/3 --out " + (d / "s0.json").string()).exit_code == 0);
  REQUIRE(run_cli(common + "--shard 1/3 --out " + (d / "s1.json").string()).exit_code == 0);
  REQUIRE(run_cli(common + "--shard 2/3 --jobs 1 --out " + (d / "s2.json").string()).exit_code == 0);
  const auto merged = run_cli("bench merge " + (d / "s2.json").string() + " " + (d / "s0.json").string() + " " +
                              (d / "s1.json").string() + " --out " + (d / "merged.json").string());
  REQUIRE(merged.exit_code == 0);
  const auto w = nlohmann::json::parse(slurp(d / "whole.json"));
  const auto m = nlohmann::json::parse(slurp(d / "merged.json"));
  REQUIRE(w.at("results").size() == 4);  // 2 scenarios x 2 planners
  CHECK(w.at("results") == m.at("results"));
  for (const auto& a : w.at("results")) {
    CHECK(a.at("runs") == 4);
    CHECK(a.at("ospa2_curve_mean").size() == 30);
    CHECK(a.at("ospa2_final_ci95").get<double>() >= 0.0);
    CHECK(a.at("p_all_found_final_mean").get<double>() >= 0.0);
    CHECK(a.at("p_all_found_final_mean").get<double>() <= 1.0);
  }
  for (const auto& r : w.at("runs")) CHECK(r.at("p_all_found_final").get<double>() >= 0.0);
  CHECK(merged.out == whole.out);
  CHECK(slurp(d / "whole.svg").find("<svg") == 0);
  // A shard given twice is refused.
  const auto twice = run_cli("bench merge " + (d / "s0.json").string() + " " + (d / "s0.json").string());
  CHECK(twice.exit_code == 2);
  CHECK(twice.err.find("two shards") != std::string::npos);
  // A shard without the final P(all found) (written before it existed) is refused, named.
  auto old = nlohmann::json::parse(slurp(d / "s1.json"));
  for (auto& r : old.at("runs")) r.erase("p_all_found_final");
  std::ofstream(d / "old.json") << old.dump();
  const auto mixed = run_cli("bench merge " + (d / "s0.json").string() + " " + (d / "old.json").string() + " " +
                             (d / "s2.json").string());
  CHECK(mixed.exit_code == 2);
  CHECK(mixed.err.find("p_all_found_final") != std::string::npos);
}

TEST_CASE("bench rejects bad arguments", "[cli][bench]") {
  CHECK(run_cli("bench --scenario base --runs 0").exit_code == 2);
  CHECK(run_cli("bench --scenario base --runs 2 --shard 2/2").exit_code == 2);
  CHECK(run_cli("bench --scenario base --runs 2 --planners unisat,nope").exit_code == 2);
  CHECK(run_cli("bench --runs 2").exit_code == 2);
  CHECK(run_cli("bench merge /nonexistent.json").exit_code == 2);
}
