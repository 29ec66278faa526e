#include "server/cli_ospa2.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <variant>

#include "engine/ospa2.h"
#include "server/cli_args.h"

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

int fail(const std::string& msg) {
  spdlog::error("ospa2: {}", msg);
  std::fprintf(stderr, "%s\n", kUsage);
  return 2;
}

// Readers throw Bad (a JSON pointer and a reason); read_tracks turns it into a ParamError.
struct Bad {
  ParamError e;
};
[[noreturn]] void bad(std::string at, std::string reason) { throw Bad{{std::move(at), std::move(reason)}}; }

// One reference token of a JSON pointer (RFC 6901: "~" -> "~0", "/" -> "~1").
std::string token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

std::string at_index(const std::string& at, std::size_t i) {
  std::string out = at;
  out += '/';
  out += std::to_string(i);
  return out;
}

std::string at_key(const std::string& at, const std::string& key) {
  std::string out = at;
  out += '/';
  out += token(key);
  return out;
}

std::string kind(const json& v) {
  if (v.is_null()) return "null";
  if (v.is_number_integer()) return "an integer";
  const std::string t = v.type_name();
  return (t == "array" || t == "object" ? "an " : "a ") + t;
}

/// An object with exactly the `required` keys (no others).
const json& object(const json& v, const std::string& at, std::initializer_list<const char*> required) {
  if (!v.is_object()) bad(at, "must be an object, not " + kind(v));
  for (const auto& [key, value] : v.items()) {
    if (std::none_of(required.begin(), required.end(), [&key](const char* k) { return key == k; }))
      bad(at_key(at, key), "unknown field");
  }
  for (const char* k : required)
    if (!v.contains(k)) bad(at_key(at, k), "is required");
  return v;
}

double number(const json& v, const std::string& at) {
  if (!v.is_number()) bad(at, "must be a number, not " + kind(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) bad(at, "must be a finite number");
  return d;
}

int time_step(const json& v, const std::string& at) {
  const std::string range = "must be an integer in 0.." + std::to_string(kMaxTime);
  if (v.is_number_unsigned()) {
    if (v.get<std::uint64_t>() > static_cast<std::uint64_t>(kMaxTime)) bad(at, range);
    return static_cast<int>(v.get<std::uint64_t>());
  }
  if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (i < 0 || i > kMaxTime) bad(at, range);
    return static_cast<int>(i);
  }
  // Integral floats (3.0) are accepted, as elsewhere in the wire format; 1.5 is not.
  const double d = number(v, at);
  if (d != std::floor(d)) bad(at, "must be an integer, not " + v.dump());
  if (d < 0.0 || d > kMaxTime) bad(at, range);
  return static_cast<int>(d);
}

std::vector<TrackHistory> tracks_from_json(const json& root) {
  object(root, "", {"tracks"});
  const json& list = root.at("tracks");
  const std::string list_at = "/tracks";
  if (!list.is_array()) bad(list_at, "must be an array, not " + kind(list));
  std::vector<TrackHistory> out;
  out.reserve(list.size());
  std::map<std::string, std::size_t> id_seen;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string tr_at = at_index(list_at, i);
    const json& tr = object(list[i], tr_at, {"id", "states"});
    TrackHistory h;
    const json& id = tr.at("id");
    if (!id.is_string()) bad(tr_at + "/id", "must be a string, not " + kind(id));
    h.id = id.get<std::string>();
    if (const auto [it, fresh] = id_seen.emplace(h.id, i); !fresh)
      bad(tr_at + "/id", "duplicates the id of " + at_index(list_at, it->second));
    const json& states = tr.at("states");
    const std::string states_at = tr_at + "/states";
    if (!states.is_array()) bad(states_at, "must be an array, not " + kind(states));
    std::map<int, std::size_t> t_seen;
    for (std::size_t k = 0; k < states.size(); ++k) {
      const std::string s_at = at_index(states_at, k);
      const json& s = object(states[k], s_at, {"t", "x", "y"});
      const int t = time_step(s.at("t"), s_at + "/t");
      if (const auto [it, fresh] = t_seen.emplace(t, k); !fresh)
        bad(s_at + "/t", "duplicates the time of " + at_index(states_at, it->second));
      h.points.push_back(TrackPoint{t, Vec2(number(s.at("x"), s_at + "/x"), number(s.at("y"), s_at + "/y"))});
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
    return path + ": " + (b.e.field.empty() ? "/" : b.e.field) + ": " + b.e.reason;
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
