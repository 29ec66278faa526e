// tracks.csv: the header, one CRLF row per estimate, numbers that read back exactly, and
// RFC 4180 quoting only where needed.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "api/formats/tracks_csv.h"

using nlohmann::json;
using namespace unisat::api;

namespace {

json estimate(const std::string& label, const char* kind, double r, double x, double y, json cov) {
  return {{"label", label}, {"kind", kind}, {"r", r}, {"mean", {x, y}}, {"cov", std::move(cov)}};
}

/// A tick message of the stored shape (api/wire/tick_json.h), with the given estimates.
json tick(int t, json estimates) {
  return {{"type", "tick"},
          {"t", t},
          {"agent", {{"x", 600.0}, {"y", 600.0}}},
          {"action", 3},
          {"action_name", "east"},
          {"replanned", false},
          {"plan", nullptr},
          {"detections", json::array({{610.5, 598.25}})},
          {"estimates", std::move(estimates)},
          {"lmb", json::array()},
          {"cardinality", {0.1, 0.9}},
          {"entropy", 1.5},
          {"hypotheses", 4}};
}

/// Splits CSV text without quoted fields into rows of fields, checking every line ends in CRLF.
std::vector<std::vector<std::string>> rows_of(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::size_t at = 0;
  while (at < csv.size()) {
    const auto end = csv.find("\r\n", at);
    REQUIRE(end != std::string::npos);
    const std::string line = csv.substr(at, end - at);
    REQUIRE(line.find('\n') == std::string::npos);
    std::vector<std::string> fields;
    std::size_t f = 0;
    for (auto comma = line.find(',');; comma = line.find(',', f)) {
      fields.push_back(line.substr(f, comma == std::string::npos ? std::string::npos : comma - f));
      if (comma == std::string::npos) break;
      f = comma + 1;
    }
    rows.push_back(std::move(fields));
    at = end + 2;
  }
  return rows;
}

}  // namespace

TEST_CASE("the header and one row per estimate", "[tracks_csv]") {
  CHECK(tracks_csv_header() == "t,time_s,label,kind,r,x,y,var_x,cov_xy,var_y\r\n");
  std::string out = tracks_csv_header();
  append_tracks_csv(
      out,
      tick(7,
           json::array({estimate("c0:1", "smc", 0.5, 600.0, 612.25, {{100.0, -2.5}, {-2.5, 81.0}}),
                        estimate("b3:0", "gm", 1.0, 10.0, 20.0, {{4.0, 0.0}, {0.0, 4.0}})})),
      0.5);
  CHECK(out ==
        "t,time_s,label,kind,r,x,y,var_x,cov_xy,var_y\r\n"
        "7,3.5,c0:1,smc,0.5,600,612.25,100,-2.5,81\r\n"
        "7,3.5,b3:0,gm,1,10,20,4,0,4\r\n");
  const auto rows = rows_of(out);
  REQUIRE(rows.size() == 3);
  for (const auto& r : rows) CHECK(r.size() == 10);
}

TEST_CASE("a tick without estimates adds nothing, and rows append", "[tracks_csv]") {
  std::string out = "kept\r\n";
  append_tracks_csv(out, tick(0, json::array()), 1.0);
  CHECK(out == "kept\r\n");
  append_tracks_csv(
      out, tick(1, json::array({estimate("c0:1", "smc", 0.25, 1, 2, {{1, 0}, {0, 1}})})), 1.0);
  append_tracks_csv(
      out, tick(2, json::array({estimate("c0:1", "smc", 0.75, 3, 4, {{1, 0}, {0, 1}})})), 1.0);
  CHECK(out == "kept\r\n1,1,c0:1,smc,0.25,1,2,1,0,1\r\n2,2,c0:1,smc,0.75,3,4,1,0,1\r\n");
}

TEST_CASE("numbers read back as the same doubles", "[tracks_csv]") {
  const double awkward[] = {0.1 + 0.2,
                            1.0 / 3.0,
                            1e300,
                            5e-324,
                            -123456.789012345678,
                            1e-9,
                            std::numeric_limits<double>::max(),
                            2.0 / 3.0 * 1e-7};
  for (double v : awkward) {
    INFO(v);
    std::string out;
    append_tracks_csv(
        out,
        tick(3, json::array({estimate("c0:1", "smc", v, v, -v, {{v, v / 7}, {v / 7, v * 3}})})),
        0.1);
    const auto rows = rows_of(out);
    REQUIRE(rows.size() == 1);
    const auto& r = rows[0];
    REQUIRE(r.size() == 10);
    CHECK(std::strtod(r[1].c_str(), nullptr) == 3 * 0.1);
    CHECK(std::strtod(r[4].c_str(), nullptr) == v);
    CHECK(std::strtod(r[5].c_str(), nullptr) == v);
    CHECK(std::strtod(r[6].c_str(), nullptr) == -v);
    CHECK(std::strtod(r[7].c_str(), nullptr) == v);
    CHECK(std::strtod(r[8].c_str(), nullptr) == v / 7);
    CHECK(std::strtod(r[9].c_str(), nullptr) == v * 3);
    for (const auto& f : r) CHECK(f.size() <= 24);  // shortest forms, not %.17g padding
  }
  std::string out;
  append_tracks_csv(
      out, tick(1, json::array({estimate("c0:1", "smc", 0.1, 0.3, 1e21, {{1e-5, 0}, {0, 123.0}})})),
      0.1);
  CHECK(out == "1,0.1,c0:1,smc,0.1,0.3,1e+21,1e-05,0,123\r\n");
}

TEST_CASE("text is quoted only when RFC 4180 needs it, and a null number is an empty field",
          "[tracks_csv]") {
  std::string out;
  append_tracks_csv(
      out,
      tick(0,
           json::array({estimate("a,b", "smc", 1, 0, 0, {{1, 0}, {0, 1}}),
                        estimate("say \"hi\"", "gm", 1, 0, 0, {{1, 0}, {0, 1}}),
                        estimate("two\nlines", "gm", 1, 0, 0, {{1, 0}, {0, 1}}),
                        estimate("plain label; with: spaces", "gm", 1, 0, 0, {{1, 0}, {0, 1}})})),
      1.0);
  CHECK(out ==
        "0,0,\"a,b\",smc,1,0,0,1,0,1\r\n"
        "0,0,\"say \"\"hi\"\"\",gm,1,0,0,1,0,1\r\n"
        "0,0,\"two\nlines\",gm,1,0,0,1,0,1\r\n"
        "0,0,plain label; with: spaces,gm,1,0,0,1,0,1\r\n");

  // nlohmann writes a NaN as null: the stored tick then has a null where a number was.
  json t = tick(4, json::array({estimate("c0:2", "smc", 0.5, 1, 2, {{1, 0}, {0, 1}})}));
  t["estimates"][0]["cov"][0][1] = nullptr;
  t["estimates"][0]["r"] = nullptr;
  out.clear();
  CHECK_NOTHROW(append_tracks_csv(out, t, 2.0));
  CHECK(out == "4,8,c0:2,smc,,1,2,1,,1\r\n");
}
