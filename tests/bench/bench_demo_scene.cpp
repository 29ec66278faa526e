// The filter on the scene of the GM-GLMB demo of Vo and Vo's RFS toolbox (demo_scene.h): 100
// scans of a 2 km square seen whole, 12 objects appearing and disappearing, P_D 0.98, 30
// clutter a scan, every object entering by adaptive birth (no birth places given), and beside it
// the filter with birth places learnt, and told the demo's four (the toolbox's setting, to
// compare with its published 0.15). Per seed:
// the mean |count error| and the mean OSPA (c = 100 m, p = 1, per scan, as the demo reports)
// over the 100 scans, the count error's parts (too many and too few estimates; at the 11 scans
// of a birth or a death, bench::demo_transition, and at the others), and the step time (update
// + LMB + estimate, what a tick computes before planning; also in the thread's CPU time, which
// load on a shared machine changes least).
// Seeds 1..N draw the scans and seed the filter.
//
// usage: bench_demo_scene REPORT.json [--seeds N] [--rule spread|per-measurement]
//                         [--places none|learned|given] [--lambda-b X] [--r-b X] [--per-step]
//        bench_demo_scene --write SEED DIR
// (defaults: 10 seeds, the scene's mission as demo_scene.h states it, and five settings: the
// mission's default (spread rule, no places), places learnt, the demo's four places given
// with adaptive birth and without it (lambda_b 0, the toolbox's filter), and the rule before
// issue 31; any of --rule, --places, --lambda-b, --r-b runs that one setting). --write puts seed SEED's scene in DIR as
// mission.json, scans.jsonl and truth.jsonl, for `unisat filter --mission DIR/mission.json
// --scans DIR/scans.jsonl --seed SEED` (the same filter from the mission's empty prior: the
// same count at every scan).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/wire/mission_json.h"
#include "demo_scene.h"
#include "engine/belief/estimator.h"
#include "engine/belief/glmb_filter.h"
#include "engine/belief/lmb.h"
#include "engine/simulation/ospa.h"

using namespace unisat;

namespace {

struct SeedFigures {
  double count_error = 0, ospa = 0, ospa_loc = 0, ospa_card = 0;
  double median_ms = 0, p90_ms = 0, max_ms = 0, mean_ms = 0;
  double excess = 0, missing = 0;  // the count error's parts: too many, too few estimates
  /// The count error's parts by scan: at an object's first two scans or the scan after its
  /// last (bench::demo_transition), and at the other scans; they add up to count_error.
  double at_transitions = 0, elsewhere = 0;
  std::vector<int> est_count, true_count;
  std::vector<double> ospa_per_step;
  std::vector<double> ms;  ///< every step's time, sorted
  double cpu_mean_ms =
      0;  ///< the mean step in the thread's CPU time (what load on the machine changes least)
};

/// The calling thread's CPU time in milliseconds.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

SeedFigures run(std::uint64_t seed, const BirthParams& birth) {
  bench::DemoScene scene = bench::demo_scene(seed);
  scene.mission.birth = birth;
  Glmb empty;
  empty.hyps.push_back(Hypothesis{{}, 0.0});
  GlmbFilter f(scene.mission, empty, seed);
  SeedFigures fig;
  std::vector<double> ms;
  for (std::size_t t = 0; t < scene.scans.size(); ++t) {
    const double c0 = thread_cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    if (f.step(scene.scans[t])) std::abort();
    const Lmb lmb = to_lmb(f.belief());
    const auto est = estimate(f.belief(), lmb);
    const auto t1 = std::chrono::steady_clock::now();
    fig.cpu_mean_ms += thread_cpu_ms() - c0;
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    std::vector<Vec2> pos;
    for (const auto& e : est) pos.push_back(e.moments.pos_mean());
    const auto& truth = scene.truth[t];
    const Ospa o = ospa(truth, pos, 100.0, 1.0);
    fig.ospa += o.distance;
    fig.ospa_loc += o.localisation;
    fig.ospa_card += o.cardinality;
    const int n_est = static_cast<int>(pos.size()), n_true = static_cast<int>(truth.size());
    fig.count_error += std::abs(n_est - n_true);
    fig.excess += std::max(0, n_est - n_true);
    fig.missing += std::max(0, n_true - n_est);
    (bench::demo_transition(static_cast<int>(t) + 1) ? fig.at_transitions : fig.elsewhere) +=
        std::abs(n_est - n_true);
    fig.est_count.push_back(n_est);
    fig.true_count.push_back(n_true);
    fig.ospa_per_step.push_back(o.distance);
  }
  const auto n = static_cast<double>(ms.size());
  fig.count_error /= n;
  fig.excess /= n;
  fig.missing /= n;
  fig.at_transitions /= n;
  fig.elsewhere /= n;
  fig.ospa /= n;
  fig.ospa_loc /= n;
  fig.ospa_card /= n;
  for (double v : ms) fig.mean_ms += v / n;
  fig.cpu_mean_ms /= n;
  std::sort(ms.begin(), ms.end());
  fig.median_ms = ms[ms.size() / 2];
  fig.p90_ms = ms[ms.size() * 9 / 10];
  fig.max_ms = ms.back();
  fig.ms = std::move(ms);
  return fig;
}

const char* places_name(const BirthParams& b) {
  return b.learn_places ? "learned" : b.places_m.empty() ? "none" : "given";
}

const char* rule_name(BirthRule r) { return r == BirthRule::Spread ? "spread" : "per-measurement"; }

/// The table of one birth rule over the seeds; its figures into `out`.
void run_rule(const BirthParams& birth, int seeds, bool per_step, nlohmann::json& out) {
  std::printf("\nbirth rule %s, r_b %.3g", rule_name(birth.rule), birth.r_b);
  if (birth.rule == BirthRule::Spread) std::printf(", lambda_b %.3g", birth.lambda_b);
  std::printf(", places %s", places_name(birth));
  std::printf("\n%6s %10s %6s %6s %7s %7s %8s %8s %8s %10s %10s %10s %10s %10s\n", "seed",
              "count err", "excess", "missing", "transit", "other", "OSPA", "loc", "card", "median ms", "mean ms", "p90 ms",
              "max ms", "cpu ms");
  out = {{"rule", rule_name(birth.rule)},
         {"places", places_name(birth)},
         {"r_b", birth.r_b},
         {"lambda_b", birth.lambda_b}};
  double ce = 0, ex = 0, mi = 0, tr = 0, el = 0, os = 0, cpu = 0;
  std::vector<double> all_ms;
  for (int s = 1; s <= seeds; ++s) {
    const SeedFigures f = run(static_cast<std::uint64_t>(s), birth);
    std::printf("%6d %10.3f %6.3f %6.3f %7.3f %7.3f %8.2f %8.2f %8.2f %10.3f %10.3f %10.3f %10.3f "
                "%10.3f\n",
                s, f.count_error, f.excess, f.missing, f.at_transitions, f.elsewhere, f.ospa, f.ospa_loc, f.ospa_card, f.median_ms,
                f.mean_ms, f.p90_ms, f.max_ms, f.cpu_mean_ms);
    if (per_step)
      for (std::size_t t = 0; t < f.est_count.size(); ++t)
        std::printf("  k %3zu  true %2d  est %2d  ospa %6.2f\n", t + 1, f.true_count[t],
                    f.est_count[t], f.ospa_per_step[t]);
    ce += f.count_error / seeds;
    ex += f.excess / seeds;
    mi += f.missing / seeds;
    tr += f.at_transitions / seeds;
    el += f.elsewhere / seeds;
    os += f.ospa / seeds;
    cpu += f.cpu_mean_ms / seeds;
    all_ms.insert(all_ms.end(), f.ms.begin(), f.ms.end());
    out["seeds"].push_back({{"seed", s},
                            {"count_error", f.count_error},
                            {"excess", f.excess},
                            {"missing", f.missing},
                            {"at_transitions", f.at_transitions},
                            {"elsewhere", f.elsewhere},
                            {"ospa", f.ospa},
                            {"ospa_localisation", f.ospa_loc},
                            {"ospa_cardinality", f.ospa_card},
                            {"median_ms", f.median_ms},
                            {"mean_ms", f.mean_ms},
                            {"p90_ms", f.p90_ms},
                            {"max_ms", f.max_ms},
                            {"cpu_mean_ms", f.cpu_mean_ms},
                            {"estimated_count", f.est_count},
                            {"ospa_per_step", f.ospa_per_step}});
  }
  // The step time over every step of every seed.
  std::sort(all_ms.begin(), all_ms.end());
  double mean_ms = 0;
  for (double v : all_ms) mean_ms += v / static_cast<double>(all_ms.size());
  const double median_ms = all_ms[all_ms.size() / 2], p90_ms = all_ms[all_ms.size() * 9 / 10];
  std::printf("%6s %10.3f %6.3f %6.3f %7.3f %7.3f %8.2f %8s %8s %10.3f %10.3f %10.3f %10.3f %10.3f\n",
              "all", ce, ex, mi, tr, el, os, "", "", median_ms, mean_ms, p90_ms, all_ms.back(), cpu);
  out["mean"] = {
      {"count_error", ce},      {"excess", ex},       {"missing", mi},    {"at_transitions", tr}, {"elsewhere", el}, {"ospa", os},
      {"median_ms", median_ms}, {"mean_ms", mean_ms}, {"p90_ms", p90_ms}, {"max_ms", all_ms.back()},
      {"cpu_mean_ms", cpu}};
}

int usage() {
  std::fprintf(stderr,
               "usage: bench_demo_scene REPORT.json [--seeds N] [--rule spread|per-measurement] "
               "[--places none|learned|given] [--lambda-b X] [--r-b X] [--per-step]\n"
               "       bench_demo_scene --write SEED DIR\n");
  return 2;
}

/// Seed `seed`'s scene as the files of `unisat filter`: DIR/mission.json, DIR/scans.jsonl and
/// DIR/truth.jsonl (per scan its t and the true positions).
int write_scene(std::uint64_t seed, const std::string& dir) {
  const bench::DemoScene scene = bench::demo_scene(seed);
  std::ofstream mission(dir + "/mission.json"), scans(dir + "/scans.jsonl"),
      truth(dir + "/truth.jsonl");
  if (!mission || !scans || !truth) {
    std::fprintf(stderr, "bench_demo_scene: cannot write into %s\n", dir.c_str());
    return 2;
  }
  mission << api::mission_to_json(scene.mission).dump(2) << "\n";
  for (std::size_t t = 0; t < scene.scans.size(); ++t) {
    scans << api::scan_to_json(scene.scans[t]).dump() << "\n";
    nlohmann::json objs = nlohmann::json::array();
    for (const Vec2& x : scene.truth[t]) objs.push_back({x.x(), x.y()});
    truth << nlohmann::json{{"t", scene.scans[t].t}, {"objects", objs}}.dump() << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  if (std::string(argv[1]) == "--write") {
    if (argc != 4) return usage();
    try {
      return write_scene(std::stoull(argv[2]), argv[3]);
    } catch (const std::exception&) {
      return usage();
    }
  }
  int seeds = 10;
  bool per_step = false, one_rule = false;
  BirthParams birth = bench::demo_mission().birth;
  try {
    for (int i = 2; i < argc; ++i) {
      const std::string a = argv[i];
      const bool has_value = i + 1 < argc;
      if (a == "--per-step") {
        per_step = true;
      } else if (a == "--seeds" && has_value) {
        seeds = std::stoi(argv[++i]);
      } else if (a == "--rule" && has_value) {
        const std::string r = argv[++i];
        if (r != "spread" && r != "per-measurement") return usage();
        birth.rule = r == "spread" ? BirthRule::Spread : BirthRule::PerMeasurement;
        one_rule = true;
      } else if (a == "--places" && has_value) {
        const std::string r = argv[++i];
        if (r != "none" && r != "learned" && r != "given") return usage();
        birth.learn_places = r == "learned";
        birth.places_m = r == "given" ? bench::demo_birth_places() : std::vector<Vec2>{};
        one_rule = true;
      } else if (a == "--lambda-b" && has_value) {
        birth.lambda_b = std::stod(argv[++i]);
        one_rule = true;
      } else if (a == "--r-b" && has_value) {
        birth.r_b = std::stod(argv[++i]);
        one_rule = true;
      } else {
        return usage();
      }
    }
  } catch (const std::exception&) {
    return usage();
  }
  if (seeds < 1) {
    std::fprintf(stderr, "bench_demo_scene: --seeds must be >= 1\n");
    return 2;
  }
  if (auto e = birth.validate()) {
    std::fprintf(stderr, "bench_demo_scene: birth%s: %s\n", e->field.c_str(), e->reason.c_str());
    return 2;
  }
  nlohmann::json report;
  report["scene"] = "GM-GLMB demo of the RFS tracking toolbox (tests/bench/demo_scene.h)";
  report["ospa"] = {{"cutoff_m", 100.0}, {"order", 1.0}};
  report["seeds"] = seeds;
  for (int k = 1; k <= bench::kDemoScans; ++k)
    report["true_count"].push_back(bench::demo_truth(k).size());
  std::printf("GM-GLMB demo scene: 100 scans, adaptive birth, OSPA c = 100 m, p = 1, seeds 1..%d\n",
              seeds);
  std::vector<BirthParams> rules{birth};
  if (!one_rule) {
    BirthParams learnt = birth, given = birth, toolbox = birth, before = birth;
    learnt.learn_places = true;
    given.places_m = bench::demo_birth_places();
    toolbox.places_m = bench::demo_birth_places();
    toolbox.lambda_b = 0.0;
    before.rule = BirthRule::PerMeasurement;
    rules = {birth, learnt, given, toolbox, before};
  }
  for (const BirthParams& b : rules) {
    nlohmann::json r;
    run_rule(b, seeds, per_step, r);
    report["rules"].push_back(r);
  }
  std::ofstream(argv[1]) << report.dump(2) << "\n";
  return 0;
}
