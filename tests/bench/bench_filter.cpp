// Filter step benchmark: median time of one joint prediction-update on base-config sizes
// (5 clusters, 1000 particles per label, up to 1000 hypotheses), peak memory, and how the
// step time grows with particles, labels and the hypothesis cap; then a cluttered scene
// (clutter_scene.h: the sensor over the whole 2 km square, P_D 0.98, objects entering by
// adaptive birth) over the clutter rate and the objects in view, each series in a process of
// its own so that its peak resident memory is its own, with the mean count error against the
// truth.
//
// usage: bench_filter MISSION.json REPORT.json [steps [clutter_seed]]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "api/wire/mission_json.h"
#include "clutter_scene.h"
#include "engine/belief/estimator.h"
#include "engine/belief/glmb_filter.h"
#include "engine/belief/lmb.h"
#include "scene.h"

using namespace unisat;

namespace {

struct Figures {
  double median_ms = 0, p90_ms = 0, max_ms = 0, mean_hyps = 0, mean_tracks = 0, mean_factors = 0;
  int labels = 0;
};

Figures run(const Mission& m, int steps, std::uint64_t seed) {
  const bench::RecordedScene scene = bench::record_scene(m, steps, seed);
  GlmbFilter f(m, seed);
  Figures fig;
  fig.labels = f.belief().tracks();
  std::vector<double> ms;
  double hyps = 0, tracks = 0, factors = 0;
  for (const Scan& s : scene.scans) {
    StepSummary sum;
    const auto t0 = std::chrono::steady_clock::now();
    if (f.step(s, &sum)) std::abort();
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    hyps += sum.hypotheses;
    tracks += sum.tracks;
    factors += sum.factors;
  }
  std::sort(ms.begin(), ms.end());
  fig.median_ms = ms[ms.size() / 2];
  fig.p90_ms = ms[ms.size() * 9 / 10];
  fig.max_ms = ms.back();
  fig.mean_hyps = hyps / static_cast<double>(ms.size());
  fig.mean_tracks = tracks / static_cast<double>(ms.size());
  fig.mean_factors = factors / static_cast<double>(ms.size());
  return fig;
}

nlohmann::json to_json(const Figures& f) {
  return {{"median_ms", f.median_ms}, {"p90_ms", f.p90_ms}, {"max_ms", f.max_ms},
          {"mean_hypotheses", f.mean_hyps}, {"mean_tracks", f.mean_tracks}, {"mean_factors", f.mean_factors},
          {"labels", f.labels}};
}

struct ClutterFigures {
  double median_ms = 0, p90_ms = 0, max_ms = 0, mean_hyps = 0, mean_tracks = 0, mean_factors = 0;
  double count_error = 0, mean_detections = 0, peak_rss_mb = 0;
};

/// One cluttered series: the filter from an empty belief over the scene's scans; the step time
/// covers the update, the LMB and the estimate (what a tick computes before planning).
ClutterFigures run_cluttered(int objects, double clutter, int steps, std::uint64_t seed) {
  const bench::ClutterScene scene = bench::clutter_scene(objects, clutter, steps, seed);
  Glmb empty;
  empty.hyps.push_back(Hypothesis{{}, 0.0});
  GlmbFilter f(scene.mission, empty, seed);
  ClutterFigures fig;
  std::vector<double> ms;
  for (std::size_t t = 0; t < scene.scans.size(); ++t) {
    StepSummary sum;
    const auto t0 = std::chrono::steady_clock::now();
    if (f.step(scene.scans[t], &sum)) std::abort();
    const Lmb lmb = to_lmb(f.belief());
    const auto est = estimate(f.belief(), lmb);
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    fig.mean_hyps += sum.hypotheses;
    fig.mean_tracks += sum.tracks;
    fig.mean_factors += sum.factors;
    fig.mean_detections += static_cast<double>(scene.scans[t].detections_m.size());
    fig.count_error += std::abs(static_cast<double>(est.size()) - scene.alive[t]);
  }
  const auto n = static_cast<double>(ms.size());
  std::sort(ms.begin(), ms.end());
  fig.median_ms = ms[ms.size() / 2];
  fig.p90_ms = ms[ms.size() * 9 / 10];
  fig.max_ms = ms.back();
  fig.mean_hyps /= n;
  fig.mean_tracks /= n;
  fig.mean_factors /= n;
  fig.mean_detections /= n;
  fig.count_error /= n;
  return fig;
}

/// run_cluttered in a child process; its peak RSS from wait4.
ClutterFigures run_cluttered_apart(int objects, double clutter, int steps, std::uint64_t seed) {
  int fd[2];
  if (pipe(fd) != 0) std::abort();
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    const ClutterFigures f = run_cluttered(objects, clutter, steps, seed);
    if (write(fd[1], &f, sizeof f) != static_cast<ssize_t>(sizeof f)) _exit(1);
    _exit(0);
  }
  close(fd[1]);
  ClutterFigures f;
  const ssize_t got = read(fd[0], &f, sizeof f);
  close(fd[0]);
  int status = 0;
  struct rusage ru {};
  wait4(pid, &status, 0, &ru);
  if (got != static_cast<ssize_t>(sizeof f) || !WIFEXITED(status) || WEXITSTATUS(status) != 0) std::abort();
  f.peak_rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;
  return f;
}

nlohmann::json to_json(const ClutterFigures& f) {
  return {{"median_ms", f.median_ms},       {"p90_ms", f.p90_ms},           {"max_ms", f.max_ms},
          {"mean_hypotheses", f.mean_hyps}, {"mean_tracks", f.mean_tracks}, {"mean_factors", f.mean_factors},
          {"count_error", f.count_error},   {"mean_detections", f.mean_detections}, {"peak_rss_mb", f.peak_rss_mb}};
}

void print_clutter_row(const char* what, int value, const ClutterFigures& f) {
  std::printf("%-16s %8d %8.1f %10.1f %8.1f %10.1f %10.3f %10.3f %10.3f %9.3f %8.1f\n", what, value, f.mean_detections,
              f.mean_hyps, f.mean_factors, f.mean_tracks, f.median_ms, f.p90_ms, f.max_ms, f.count_error, f.peak_rss_mb);
}

void print_row(const char* what, const std::string& value, const Figures& f) {
  std::printf("%-16s %8s %7d %10.1f %8.1f %10.1f %10.3f %10.3f %10.3f\n", what, value.c_str(), f.labels,
              f.mean_hyps, f.mean_factors, f.mean_tracks, f.median_ms, f.p90_ms, f.max_ms);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_filter MISSION.json REPORT.json [steps [clutter_seed]]\n");
    return 2;
  }
  const auto loaded = bench::load_mission(argv[1]);
  if (!loaded) return 2;
  const Mission base = *loaded;
  const int steps = argc > 3 ? std::stoi(argv[3]) : 500;
  // The cluttered scene's seed (its truth, scans and filter): 1 unless given.
  const std::uint64_t clutter_seed = argc > 4 ? std::stoull(argv[4]) : 1;
  const int scale_steps = std::min(steps, 200);
  nlohmann::json report;

  std::printf("%-16s %8s %7s %10s %8s %10s %10s %10s %10s\n", "series", "value", "labels", "hyps",
              "factors", "tracks", "median ms", "p90 ms", "max ms");
  const Figures b = run(base, steps, 1);
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  const double peak_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;
  print_row("base", std::to_string(steps) + " st", b);
  report["base"] = to_json(b);
  report["base"]["steps"] = steps;
  report["base"]["peak_rss_mb"] = peak_mb;

  for (int n : {250, 500, 1000, 2000}) {
    Mission m = base;
    m.filter.particles = n;
    const Figures f = run(m, scale_steps, 1);
    print_row("particles", std::to_string(n), f);
    report["particles"][std::to_string(n)] = to_json(f);
  }
  for (int copies : {1, 2, 3}) {
    // More labels: the clusters repeated, shifted so that they do not overlap.
    Mission m = base;
    for (int k = 1; k < copies; ++k)
      for (const auto& c : base.prior.clusters) {
        Cluster cc = c;
        if (auto* g = std::get_if<GaussianSpatial>(&cc.spatial)) g->mean_m = Vec2(g->mean_m.x() + 60.0 * k, g->mean_m.y() - 60.0 * k);
        cc.name.append("-").append(std::to_string(k));
        m.prior.clusters.push_back(cc);
      }
    const Figures f = run(m, scale_steps, 1);
    print_row("clusters", std::to_string(5 * copies), f);
    report["labels"][std::to_string(f.labels)] = to_json(f);
  }
  for (int h : {100, 300, 1000, 3000}) {
    Mission m = base;
    m.filter.max_hypotheses = h;
    const Figures f = run(m, scale_steps, 1);
    print_row("max_hypotheses", std::to_string(h), f);
    report["max_hypotheses"][std::to_string(h)] = to_json(f);
  }
  std::printf("peak RSS after the base run: %.1f MB\n", peak_mb);

  // The cluttered scene: 200 steps per series.
  const int clutter_steps = std::min(steps, 200);
  std::printf("\ncluttered scene (%d steps; step = update + LMB + estimate)\n", clutter_steps);
  std::printf("%-16s %8s %8s %10s %8s %10s %10s %10s %10s %9s %8s\n", "series", "value", "dets", "hyps", "factors",
              "tracks", "median ms", "p90 ms", "max ms", "count err", "RSS MB");
  for (int c : {0, 1, 10, 30, 100}) {
    const ClutterFigures f = run_cluttered_apart(10, c, clutter_steps, clutter_seed);
    print_clutter_row("clutter (10 obj)", c, f);
    report["cluttered"]["clutter"][std::to_string(c)] = to_json(f);
  }
  for (int n : {1, 5, 10, 20}) {
    const ClutterFigures f = run_cluttered_apart(n, 30, clutter_steps, clutter_seed);
    print_clutter_row("objects (30 cl)", n, f);
    report["cluttered"]["objects"][std::to_string(n)] = to_json(f);
  }
  std::ofstream(argv[2]) << report.dump(2) << "\n";
  return 0;
}
