#include "server/cli/cli_ospa2.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <variant>

#include "api/wire/json_reader.h"
#include "engine/simulation/ospa2.h"
#include "server/cli/cli_args.h"

namespace unisat::cli {
namespace {

using json = nlohmann::json;

constexpr const char* kUsage =
    "usage: unisat ospa2 --truth TRUTH.json --estimate ESTIMATE.json [--cutoff C] [--order P] [--window W]\n"
    "  Prints the OSPA(2) distance between the true and the estimated tracks for each time step,\n"
    "  {\"ospa2\": [v_0, ..., v_{T-1}]} with T one past the largest time in either file, over a\n"
    "  sliding window of W steps (default 10), cut-off C metres (default 50) and order P (default 1).\n"
    "  A track file is {\"tracks\": [{\"id\": \"..\", \"states\": [{\"t\": 0, \"x\": .., \"y\": ..}, ...]}]}\n"
    "  with integer times t in 0..10000000, at most one state per time and distinct ids.";

/// Largest accepted time step: the output has one value per step up to it.
constexpr int kMaxTime = 10'000'000;

int fail(const std::string& msg) { return usage_error("ospa2", kUsage, msg); }

// The readers (api/wire/json_reader.h) throw Bad (a JSON pointer and a reason); read_tracks turns it
// into the message. A key a track file does not know is reported as an "unknown field".
using api::json_reader::array;
using api::json_reader::at_index;
using api::json_reader::Bad;
using api::json_reader::num;
using api::json_reader::Object;
using api::json_reader::str;
constexpr const char* kUnknownField = "unknown field";

int time_step(const json& v, const std::string& at) {
  return api::json_reader::integer_in(v, at, 0, kMaxTime);
}

std::vector<TrackHistory> tracks_from_json(const json& root) {
  const Object file = Object::exactly(root, "", {"tracks"}, kUnknownField);
  const std::string list_at = file.ptr("tracks");
  const json& list = array(file.field("tracks"), list_at);
  std::vector<TrackHistory> out;
  out.reserve(list.size());
  std::map<std::string, std::size_t> id_seen;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const Object tr =
        Object::exactly(list[i], at_index(list_at, i), {"id", "states"}, kUnknownField);
    TrackHistory h;
    h.id = tr.req("id", str);
    if (const auto [it, fresh] = id_seen.emplace(h.id, i); !fresh)
      api::json_reader::fail(tr.ptr("id"), "duplicates the id of " + at_index(list_at, it->second));
    const std::string states_at = tr.ptr("states");
    const json& states = array(tr.field("states"), states_at);
    std::map<int, std::size_t> t_seen;
    for (std::size_t k = 0; k < states.size(); ++k) {
      const Object s =
          Object::exactly(states[k], at_index(states_at, k), {"t", "x", "y"}, kUnknownField);
      const int t = s.req("t", time_step);
      if (const auto [it, fresh] = t_seen.emplace(t, k); !fresh)
        api::json_reader::fail(s.ptr("t"),
                               "duplicates the time of " + at_index(states_at, it->second));
      const double x = s.req("x", num);  // x first: a bad x is reported before a bad y
      const double y = s.req("y", num);
      h.points.push_back(TrackPoint{t, Vec2(x, y)});
    }
    std::sort(h.points.begin(), h.points.end(), [](const TrackPoint& a, const TrackPoint& b) { return a.t < b.t; });
    out.push_back(std::move(h));
  }
  return out;
}

/// Reads a track file; on error returns the message (naming the file and the field).
std::variant<std::vector<TrackHistory>, std::string> read_tracks(const std::string& what, const std::string& path) {
  std::ifstream f(path);
  if (!f) return "cannot open " + what + " file '" + path + "'";
  const json j = json::parse(f, nullptr, false);
  if (j.is_discarded()) return path + ": not valid JSON";
  try {
    return tracks_from_json(j);
  } catch (const Bad& b) {
    return path + ": " + (b.error.field.empty() ? "/" : b.error.field) + ": " + b.error.reason;
  }
}

std::optional<double> parse_double(const std::string& s) {
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<int> parse_int(const std::string& s) {
  int v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace

int run_ospa2(const std::vector<std::string>& argv) {
  std::string err;
  auto args = parse_args(argv, {"--truth", "--estimate", "--cutoff", "--order", "--window"}, {"--help"}, err);
  if (!args) return fail(err);
  if (args->has("--help")) {
    std::fprintf(stdout, "%s\n", kUsage);
    return 0;
  }
  const auto truth_path = args->get("--truth");
  const auto est_path = args->get("--estimate");
  if (!truth_path) return fail("--truth is required");
  if (!est_path) return fail("--estimate is required");

  Ospa2Params p;
  if (auto s = args->get("--cutoff")) {
    const auto v = parse_double(*s);
    if (!v) return fail("--cutoff must be a number, got '" + *s + "'");
    p.cutoff_m = *v;
  }
  if (auto s = args->get("--order")) {
    const auto v = parse_double(*s);
    if (!v) return fail("--order must be a number, got '" + *s + "'");
    p.order = *v;
  }
  if (auto s = args->get("--window")) {
    const auto v = parse_int(*s);
    if (!v) return fail("--window must be an integer, got '" + *s + "'");
    p.window = *v;
  }
  if (const auto e = p.validate()) return fail("--" + e->field.substr(1) + " " + e->reason);

  auto truth = read_tracks("truth", *truth_path);
  if (auto* e = std::get_if<std::string>(&truth)) return fail(*e);
  auto est = read_tracks("estimate", *est_path);
  if (auto* e = std::get_if<std::string>(&est)) return fail(*e);
  const auto& x = std::get<std::vector<TrackHistory>>(truth);
  const auto& y = std::get<std::vector<TrackHistory>>(est);

  int T = 0;
  for (const auto* set : {&x, &y})
    for (const auto& tr : *set)
      if (!tr.points.empty()) T = std::max(T, tr.points.back().t + 1);

  const json out = {{"ospa2", ospa2_curve(x, y, T, p)}};
  const std::string text = out.dump();
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
  spdlog::info("ospa2: {} true and {} estimated tracks, {} steps", x.size(), y.size(), T);
  return 0;
}

}  // namespace unisat::cli
