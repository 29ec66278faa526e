// `unisat ospa2` end to end: the real binary on small track files and on bad input.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/cli_runner.h"

namespace fs = std::filesystem;

namespace {

using Result = unisat::test::CliResult;

Result run(const std::string& args) { return unisat::test::run_cli(args); }

std::string write(const std::string& name, const std::string& text) {
  return unisat::test::write_scratch(name, text).string();
}

// Truth "a" at steps 0..2 on the x axis; the estimate "b" from step 1, 3 m then 4 m off.
const char* kTruth = R"({"tracks": [{"id": "a", "states": [
  {"t": 0, "x": 0, "y": 0}, {"t": 1, "x": 10, "y": 0}, {"t": 2, "x": 20, "y": 0}]}]})";
const char* kEstimate = R"({"tracks": [{"id": "b", "states": [
  {"t": 2, "x": 20, "y": 4}, {"t": 1, "x": 10, "y": 3}]}]})";

std::string ospa2(const std::string& truth, const std::string& est, const std::string& extra = "") {
  return "ospa2 --truth " + truth + " --estimate " + est + extra;
}

std::vector<double> curve(const Result& r) {
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j.size() == 1);
  return j.at("ospa2").get<std::vector<double>>();
}

/// A truth file whose track 0 has the given states (JSON text), checked against kEstimate.
Result bad_truth(const std::string& states) {
  return run(ospa2(write("a.json", R"({"tracks": [{"id": "a", "states": [)" + states + "]}]}"),
                   write("b.json", kEstimate)));
}

}  // namespace

TEST_CASE("ospa2 prints the hand-computed curve", "[cli][ospa2]") {
  const std::string a = write("a.json", kTruth), b = write("b.json", kEstimate);
  SECTION("defaults c = 50, p = 1, W = 10") {
    const Result r = run(ospa2(a, b));
    REQUIRE(r.exit_code == 0);
    const auto v = curve(r);
    REQUIRE(v.size() == 3);
    CHECK(v[0] == Approx(50.0));          // only the truth exists
    CHECK(v[1] == Approx((50.0 + 3.0) / 2.0));  // steps 0 (truth only) and 1 (3 m)
    CHECK(v[2] == Approx((50.0 + 3.0 + 4.0) / 3.0));
  }
  SECTION("c = 10, W = 2") {
    const Result r = run(ospa2(a, b, " --cutoff 10 --window 2"));
    REQUIRE(r.exit_code == 0);
    const auto v = curve(r);
    REQUIRE(v.size() == 3);
    CHECK(v[0] == Approx(10.0));
    CHECK(v[1] == Approx(6.5));  // (10 + 3) / 2
    CHECK(v[2] == Approx(3.5));  // window 1..2: (3 + 4) / 2
  }
  SECTION("p = 2 with a false track") {
    const std::string b2 = write("b2.json", R"({"tracks": [{"id": "b", "states": [
      {"t": 0, "x": 0, "y": 0}, {"t": 1, "x": 10, "y": 0}, {"t": 2, "x": 20, "y": 0}]},
      {"id": "f", "states": [{"t": 2, "x": 500, "y": 500}]}]})");
    const Result r = run(ospa2(a, b2, " --order 2"));
    REQUIRE(r.exit_code == 0);
    const auto v = curve(r);
    REQUIRE(v.size() == 3);
    CHECK(v[0] == 0.0);
    CHECK(v[1] == 0.0);
    CHECK(v[2] == Approx(50.0 / std::sqrt(2.0)));
  }
  SECTION("T is one past the last time of either file; no states give an empty curve") {
    const std::string late = write("late.json", R"({"tracks": [{"id": "z", "states": [{"t": 5, "x": 0, "y": 0}]}]})");
    const auto v = curve(run(ospa2(a, late)));
    REQUIRE(v.size() == 6);
    CHECK(v[5] == Approx(50.0));
    const std::string none = write("none.json", R"({"tracks": []})");
    const Result r = run(ospa2(none, none));
    REQUIRE(r.exit_code == 0);
    CHECK(curve(r).empty());
  }
}

TEST_CASE("ospa2 rejects bad input naming the file and the field", "[cli][ospa2]") {
  SECTION("a non-integer time") {
    const Result r = bad_truth(R"({"t": 0, "x": 0, "y": 0}, {"t": 1, "x": 0, "y": 0}, {"t": 2, "x": 0, "y": 0},
                                  {"t": 2.5, "x": 0, "y": 0})");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("a.json: /tracks/0/states/3/t: ") != std::string::npos);
    CHECK(r.out.empty());
  }
  SECTION("a negative time") {
    const Result r = bad_truth(R"({"t": -1, "x": 0, "y": 0})");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("a.json: /tracks/0/states/0/t: ") != std::string::npos);
  }
  SECTION("a time that is a string") {
    const Result r = bad_truth(R"({"t": "0", "x": 0, "y": 0})");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("a.json: /tracks/0/states/0/t: ") != std::string::npos);
  }
  SECTION("a duplicate time within a track") {
    const Result r = bad_truth(R"({"t": 4, "x": 0, "y": 0}, {"t": 1, "x": 0, "y": 0}, {"t": 4, "x": 1, "y": 0})");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("a.json: /tracks/0/states/2/t: ") != std::string::npos);
    CHECK(r.err.find("/tracks/0/states/0") != std::string::npos);
  }
  SECTION("an unknown field in a state, a track and the root") {
    Result r = bad_truth(R"({"t": 0, "x": 0, "y": 0, "z": 1})");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("a.json: /tracks/0/states/0/z: ") != std::string::npos);
    r = run(ospa2(write("a.json", R"({"tracks": [{"id": "a", "states": [], "colour": "red"}]})"),
                  write("b.json", kEstimate)));
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("a.json: /tracks/0/colour: ") != std::string::npos);
    r = run(ospa2(write("a.json", R"({"tracks": [], "trakcs": []})"), write("b.json", kEstimate)));
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("a.json: /trakcs: ") != std::string::npos);
  }
  SECTION("missing and mistyped fields") {
    Result r = bad_truth(R"({"t": 0, "y": 0})");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("a.json: /tracks/0/states/0/x: ") != std::string::npos);
    r = bad_truth(R"({"t": 0, "x": 0, "y": null})");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("a.json: /tracks/0/states/0/y: ") != std::string::npos);
    r = run(ospa2(write("a.json", R"({"tracks": {}})"), write("b.json", kEstimate)));
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("a.json: /tracks: ") != std::string::npos);
    r = run(ospa2(write("a.json", R"([1, 2])"), write("b.json", kEstimate)));
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("a.json: /: ") != std::string::npos);
  }
  SECTION("duplicate ids, reported in the estimate file") {
    const Result r = run(ospa2(write("a.json", kTruth), write("b.json", R"({"tracks": [
      {"id": "b", "states": []}, {"id": "c", "states": []}, {"id": "b", "states": []}]})")));
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("b.json: /tracks/2/id: ") != std::string::npos);
    CHECK(r.err.find("/tracks/0") != std::string::npos);
  }
  SECTION("invalid JSON and missing files") {
    Result r = run(ospa2(write("a.json", "{\"tracks\": ["), write("b.json", kEstimate)));
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("a.json: not valid JSON") != std::string::npos);
    r = run(ospa2("/nonexistent/a.json", write("b.json", kEstimate)));
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("cannot open truth file '/nonexistent/a.json'") != std::string::npos);
    r = run(ospa2(write("a.json", kTruth), "/nonexistent/b.json"));
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("cannot open estimate file") != std::string::npos);
  }
  SECTION("bad flags") {
    const std::string a = write("a.json", kTruth), b = write("b.json", kEstimate);
    const struct {
      const char* extra;
      const char* message;
    } cases[] = {
        {" --cutoff 0", "--cutoff"},     {" --cutoff -3", "--cutoff"},   {" --cutoff abc", "--cutoff"},
        {" --cutoff nan", "--cutoff"},   {" --order 0.5", "--order"},    {" --order x", "--order"},
        {" --window 0", "--window"},     {" --window 1.5", "--window"},  {" --window -2", "--window"},
        {" --window", "--window"},       {" --bogus 1", "--bogus"},
    };
    for (const auto& c : cases) {
      INFO(c.extra);
      const Result r = run(ospa2(a, b, c.extra));
      CHECK(r.exit_code == 2);
      CHECK(r.err.find(c.message) != std::string::npos);
      CHECK(r.out.empty());
    }
    CHECK(run("ospa2 --truth " + a).exit_code == 2);
    CHECK(run("ospa2 --estimate " + b).exit_code == 2);
  }
}
