#include "server/cli/cli_filter.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "api/wire/belief_json.h"
#include "api/wire/mission_json.h"
#include "engine/belief/entropy.h"
#include "engine/belief/estimator.h"
#include "engine/belief/glmb_filter.h"
#include "engine/belief/lmb.h"
#include "engine/loop/mission_engine.h"
#include "server/cli/budget_flags.h"
#include "server/cli/cli_args.h"

namespace unisat::cli {
namespace {

constexpr const char* kUsage =
    "usage: unisat filter --mission MISSION.json --scans SCANS.jsonl [--seed N] [--format json|summary]\n"
    "  Runs the UniSaT GLMB filter over recorded scans and writes one JSON line per scan\n"
    "  to stdout (--format summary: one human-readable line per scan instead). The filter\n"
    "  draws from the same stream as a server mission with seed N (default 1). A mission over the\n"
    "  cost budget is refused (exit 2): [--max-particles N] [--max-hypotheses N] [--max-tick-kb N].";

int fail(const std::string& msg) { return usage_error("filter", kUsage, msg); }

std::string summary_line(const FactoredGlmb& g, const std::vector<Estimate>& est, double h, const StepSummary& s) {
  const auto pmf = g.cardinality();
  double mean = 0.0;
  for (std::size_t n = 0; n < pmf.size(); ++n) mean += static_cast<double>(n) * pmf[n];
  int gm = 0;
  for (const auto& e : est) gm += e.kind == TrackKind::Gm ? 1 : 0;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "t=%4d  hypotheses=%4d  factors=%2zu  tracks=%3d  E[n]=%6.3f  MAP n=%2d  found(gm)=%2d  entropy=%9.3f",
                g.t, g.hypotheses(), g.factors.size(), s.tracks, mean, map_cardinality(pmf), gm, h);
  return buf;
}

}  // namespace

int run_filter(const std::vector<std::string>& argv) {
  std::string err;
  std::set<std::string> with_value{"--mission", "--scans", "--seed", "--format"};
  with_value.insert(budget_flags().begin(), budget_flags().end());
  auto args = parse_args(argv, with_value, {"--help"}, err);
  if (!args) return fail(err);
  if (args->has("--help")) {
    std::fprintf(stdout, "%s\n", kUsage);
    return 0;
  }
  const auto mission_path = args->get("--mission");
  const auto scans_path = args->get("--scans");
  if (!mission_path) return fail("--mission is required");
  if (!scans_path) return fail("--scans is required");
  std::uint64_t seed = 1;
  if (auto e = read_seed(*args, seed)) return fail(*e);
  const std::string format = args->get("--format").value_or("json");
  if (format != "json" && format != "summary") return fail("--format must be json or summary");

  std::ifstream mf(*mission_path);
  if (!mf) return fail("cannot open mission file '" + *mission_path + "'");
  nlohmann::json mj = nlohmann::json::parse(mf, nullptr, false);
  if (mj.is_discarded()) return fail(*mission_path + ": not valid JSON");
  auto parsed = api::mission_from_json(mj);
  if (auto* e = std::get_if<ParamError>(&parsed))
    return fail(*mission_path + ": " + (e->field.empty() ? "/" : e->field) + ": " + e->reason);
  const Mission& mission = std::get<Mission>(parsed);
  CostBudget budget;
  if (auto e = read_budget(*args, budget)) return fail(*e);
  {
    // The filter alone: particles, hypotheses and the tick's bytes count, no plan.
    Scenario sc;
    sc.mission = mission;
    PlannerParams pp;
    if (auto e = check_cost(mission_cost(sc, "lawnmower", pp, 0), sc, pp, budget))
      return fail(*mission_path + ": " + e->field + ": " + e->reason);
  }

  std::ifstream sf(*scans_path);
  if (!sf) return fail("cannot open scans file '" + *scans_path + "'");

  GlmbFilter filter(mission, filter_seed(seed));
  spdlog::info("filter: mission '{}', {} clusters, {} initial hypotheses in {} factors (the joint GLMB would hold {:.4g}; "
               "the cap dropped {:.3g} of the prior mass), seed {}",
               mission.name, mission.prior.clusters.size(), filter.belief().hypotheses(), filter.belief().factors.size(),
               filter.init_info().full_hypotheses, filter.init_info().dropped_mass, seed);
  std::string line;
  int line_no = 0;
  int scans = 0;
  while (std::getline(sf, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = *scans_path + ":" + std::to_string(line_no);
    nlohmann::json sj = nlohmann::json::parse(line, nullptr, false);
    if (sj.is_discarded()) return fail(where + ": not valid JSON");
    // A scan line of a team of one, or a team's {"t", "scans": [...]} (api/wire/mission_json.h).
    auto scan = api::team_scan_from_json(sj, mission);
    if (auto* e = std::get_if<ParamError>(&scan)) return fail(where + ": " + e->field + ": " + e->reason);
    StepSummary summary;
    if (auto e = filter.step(std::get<TeamScan>(scan), &summary)) {
      // A team of one's scan line gets the line's pointers ("/detections"), as before teams.
      const ParamError shown = sj.contains("scans") ? *e : as_scan_error(*e);
      return fail(where + ": " + shown.field + ": " + shown.reason);
    }
    const FactoredGlmb& g = filter.belief();
    const Lmb lmb = to_lmb(g);
    const auto est = estimate(g, lmb);
    const double h = lmb_entropy(lmb, EntropyParams::of(mission.filter));
    const std::string out = format == "json" ? api::belief_line_json(g, lmb, est, h).dump()
                                             : summary_line(g, est, h, summary);
    std::fwrite(out.data(), 1, out.size(), stdout);
    std::fputc('\n', stdout);
    ++scans;
  }
  std::fflush(stdout);
  spdlog::info("filter: {} scans processed", scans);
  return 0;
}

}  // namespace unisat::cli
