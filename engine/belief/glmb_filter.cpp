#include "engine/belief/glmb_filter.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "engine/belief/association.h"
#include "engine/core/log_math.h"
#include "engine/belief/measurement_update.h"

namespace unisat {
namespace {

/// Per-scan likelihood terms of one track (science brief section 3, eq. 6).
struct TrackTerms {
  double log_miss = 0.0;        // log <1 - P_D, p>
  std::vector<double> log_det;  // log <P_D g(z_j | .), p> - log kappa(z_j)
  ParticlesInView in_view;      // SMC: particles with P_D > 0
  std::vector<double> log_pd;   // SMC: log P_D of those particles
};

TrackTerms cloud_terms(const ParticleCloud& c, const Scan& scan, const SensorModel& s) {
  TrackTerms tt;
  const std::size_t m = scan.detections_m.size();
  tt.log_det.assign(m, kNegInf);
  tt.in_view = particles_in_view(c, scan.agent_m, s);
  double detect_mass = 0.0;  // <P_D, p>
  for (std::size_t k = 0; k < tt.in_view.size(); ++k) {
    const double pd = tt.in_view.p_d[k];
    tt.log_pd.push_back(std::log(pd));
    detect_mass += std::exp(c.log_w[static_cast<std::size_t>(tt.in_view.index[k])]) * pd;
  }
  tt.log_miss = safe_log(std::max(0.0, 1.0 - detect_mass));
  if (tt.in_view.empty() || m == 0) return tt;
  std::vector<double> terms(tt.in_view.size());
  for (std::size_t j = 0; j < m; ++j) {
    const Vec2& z = scan.detections_m[j];
    for (std::size_t k = 0; k < tt.in_view.size(); ++k) {
      const auto i = static_cast<std::size_t>(tt.in_view.index[k]);
      terms[k] = c.log_w[i] + tt.log_pd[k] + s.log_likelihood(z.x(), z.y(), c.px[i], c.py[i]);
    }
    tt.log_det[j] = log_sum_exp(terms) - s.log_kappa();
  }
  return tt;
}

/// log N(z; H m, H P H' + R) for a Gaussian track.
double gaussian_log_likelihood(const Gaussian& g, const Vec2& z, const SensorModel& s) {
  const Mat2 S = g.pos_cov() + s.R();
  const Vec2 e = z - g.pos_mean();
  const Eigen::LLT<Mat2> llt(S);
  const Mat2 L = llt.matrixL();
  const double logdet = 2.0 * (std::log(L(0, 0)) + std::log(L(1, 1)));
  return -std::log(2.0 * std::numbers::pi) - 0.5 * logdet - 0.5 * e.dot(llt.solve(e));
}

TrackTerms gaussian_terms(const Gaussian& g, const Scan& scan, const SensorModel& s) {
  // P_D is evaluated at the mean, as in the GM-GLMB with state-dependent detection.
  TrackTerms tt;
  const std::size_t m = scan.detections_m.size();
  const double pd = s.p_d(scan.agent_m, g.mean(0), g.mean(1));
  tt.log_miss = safe_log(1.0 - pd);
  tt.log_det.assign(m, kNegInf);
  if (pd <= 0.0) return tt;
  for (std::size_t j = 0; j < m; ++j)
    tt.log_det[j] = std::log(pd) + gaussian_log_likelihood(g, scan.detections_m[j], s) - s.log_kappa();
  return tt;
}

TrackTerms terms_of(const TrackDensity& d, const Scan& scan, const SensorModel& s) {
  if (const auto* c = std::get_if<ParticleCloud>(&d)) return cloud_terms(*c, scan, s);
  return gaussian_terms(std::get<Gaussian>(d), scan, s);
}

/// Moment-matched conversion of a concentrated particle cloud into a Gaussian track.
std::shared_ptr<TrackDensity> maybe_to_gaussian(ParticleCloud&& c, double threshold_m) {
  const Gaussian g = c.moments();
  if (std::sqrt(std::max(0.0, g.pos_cov().trace())) < threshold_m)
    return std::make_shared<TrackDensity>(g);
  return std::make_shared<TrackDensity>(std::move(c));
}

struct KeyHash {
  std::size_t operator()(const std::vector<std::int64_t>& v) const {
    std::uint64_t h = 0x9e3779b97f4a7c15ULL ^ v.size();
    for (std::int64_t x : v) {
      h ^= static_cast<std::uint64_t>(x) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    }
    return static_cast<std::size_t>(h);
  }
};

struct Child {
  std::vector<std::int64_t> keys;  // sorted (row * (m + 1) + gamma) for every row that exists
  double log_w;
};

}  // namespace

GlmbFilter::GlmbFilter(const Mission& mission, std::uint64_t seed)
    : mission_(mission), motion_(mission.motion), sensor_(mission.sensor), rng_(seed) {
  assert(!mission.validate());
  init_ = initialise_belief(mission_.prior, mission_.filter, motion_, rng_);
  glmb_ = init_.glmb;
  init_.glmb = Glmb{};  // the summary keeps only the figures
}

GlmbFilter::GlmbFilter(const Mission& mission, Glmb belief, std::uint64_t seed)
    : mission_(mission), motion_(mission.motion), sensor_(mission.sensor), rng_(seed), glmb_(std::move(belief)) {
  assert(!mission.validate());
}

Validation GlmbFilter::step(const Scan& scan, StepSummary* summary) {
  if (auto e = scan.validate()) return e;
  if (scan.t < glmb_.t || (updates_ > 0 && scan.t == glmb_.t))
    return ParamError{"/t", "scan time " + std::to_string(scan.t) + " is not after the belief time " +
                                std::to_string(glmb_.t)};
  const FilterParams& fp = mission_.filter;
  const int steps = scan.t - glmb_.t;
  const int m = static_cast<int>(scan.detections_m.size());

  // --- Prediction of every distinct track once (eq. 3), into new densities, so that a scan
  // that is rejected below leaves the belief as it was.
  const Rng rng_before = rng_;
  auto predicted = [&](const std::shared_ptr<TrackDensity>& d) -> std::shared_ptr<TrackDensity> {
    if (steps == 0) return d;
    auto out = std::make_shared<TrackDensity>(*d);
    if (auto* c = std::get_if<ParticleCloud>(out.get())) {
      for (int s = 0; s < steps; ++s) motion_.predict_particles(c->px, c->py, c->vx, c->vy, rng_);
    } else {
      auto& g = std::get<Gaussian>(*out);
      for (int s = 0; s < steps; ++s) g = motion_.predict(g);
    }
    return out;
  };
  std::vector<std::shared_ptr<TrackDensity>> pred_density;
  pred_density.reserve(glmb_.tracks.size() + births_.size());
  for (const auto& tr : glmb_.tracks) pred_density.push_back(predicted(tr.density));
  for (const auto& b : births_) pred_density.push_back(predicted(std::make_shared<TrackDensity>(b.density)));

  // P_S(x, l) by track kind: found objects (GM) and expected ones (SMC) may differ.
  const double ps_gm = std::pow(mission_.survival, steps);
  const double ps_smc = std::pow(mission_.prior_survival, steps);

  // --- Likelihood terms of every row: table tracks first, then birth candidates.
  const int T = static_cast<int>(glmb_.tracks.size());
  const int B = static_cast<int>(births_.size());
  std::vector<TrackTerms> terms;
  terms.reserve(static_cast<std::size_t>(T + B));
  for (const auto& d : pred_density) terms.push_back(terms_of(*d, scan, sensor_));

  // --- Children of every parent hypothesis. The number of maps requested from a parent is
  // proportional to the square root of its weight (Vo, Vo and Hoang 2017).
  double sqrt_total = 0.0;
  for (const auto& h : glmb_.hyps) sqrt_total += std::exp(0.5 * h.log_w);
  std::vector<Child> children;
  std::unordered_map<std::vector<std::int64_t>, std::size_t, KeyHash> child_index;
  const std::int64_t stride = m + 1;
  AssociationProblem prob;
  prob.meas = m;
  std::vector<int> rows;
  for (const auto& h : glmb_.hyps) {
    rows.assign(h.tracks.begin(), h.tracks.end());
    for (int b = 0; b < B; ++b) rows.push_back(T + b);
    prob.rows = static_cast<int>(rows.size());
    prob.log_eta.assign(static_cast<std::size_t>(prob.rows * prob.cols()), kNegInf);
    for (int r = 0; r < prob.rows; ++r) {
      const int src = rows[static_cast<std::size_t>(r)];
      const TrackTerms& tt = terms[static_cast<std::size_t>(src)];
      double lexist, lnot;
      if (src < T) {
        const double ps = std::holds_alternative<ParticleCloud>(*pred_density[static_cast<std::size_t>(src)]) ? ps_smc : ps_gm;
        lexist = safe_log(ps);
        lnot = safe_log(1.0 - ps);
      } else {
        const double lr = births_[static_cast<std::size_t>(src - T)].log_r;
        lexist = lr;
        lnot = safe_log(-std::expm1(lr));
      }
      prob.at(r, 0) = lnot;
      prob.at(r, 1) = lexist + tt.log_miss;
      for (int j = 0; j < m; ++j) prob.at(r, 2 + j) = lexist + tt.log_det[static_cast<std::size_t>(j)];
    }
    const int want = std::max(
        1, static_cast<int>(std::ceil(fp.max_hypotheses * std::exp(0.5 * h.log_w) / sqrt_total)));
    const std::vector<AssociationMap> maps = fp.association == AssociationMethod::Gibbs
                                                 ? gibbs_associations(prob, want, rng_)
                                                 : murty_associations(prob, want);
    for (const auto& gamma : maps) {
      const double lw = h.log_w + prob.log_weight(gamma);
      if (lw == kNegInf) continue;
      std::vector<std::int64_t> keys;
      keys.reserve(gamma.size());
      for (int r = 0; r < prob.rows; ++r) {
        const int g = gamma[static_cast<std::size_t>(r)];
        if (g >= 0) keys.push_back(rows[static_cast<std::size_t>(r)] * stride + g);
      }
      std::sort(keys.begin(), keys.end());
      auto [it, fresh] = child_index.try_emplace(keys, children.size());
      if (fresh) {
        children.push_back(Child{std::move(keys), lw});
      } else {
        children[it->second].log_w = log_add(children[it->second].log_w, lw);
      }
    }
  }

  // --- Normalise, prune, cap, renormalise.
  std::vector<double> lws;
  lws.reserve(children.size());
  for (const auto& c : children) lws.push_back(c.log_w);
  const double lz = log_sum_exp(lws);
  if (lz == kNegInf) {
    // Only possible with P_D = 1: every hypothesis is contradicted by the scan.
    rng_ = rng_before;
    return ParamError{"/detections", "the scan has zero likelihood under the current belief"};
  }
  std::vector<std::size_t> order;
  const double log_thr = safe_log(fp.prune_threshold);
  for (std::size_t i = 0; i < children.size(); ++i) {
    children[i].log_w -= lz;
    if (children[i].log_w >= log_thr) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return children[a].log_w > children[b].log_w;
  });
  if (order.size() > static_cast<std::size_t>(fp.max_hypotheses))
    order.resize(static_cast<std::size_t>(fp.max_hypotheses));
  double kept = 0.0;
  for (std::size_t i : order) kept += std::exp(children[i].log_w);

  // --- Association probability of every measurement, for adaptive birth.
  std::vector<double> r_u(static_cast<std::size_t>(m), 0.0);
  for (std::size_t i : order) {
    const double w = std::exp(children[i].log_w) / kept;
    for (std::int64_t key : children[i].keys)
      if (const auto g = static_cast<int>(key % stride); g > 0) r_u[static_cast<std::size_t>(g - 1)] += w;
  }

  // --- Materialise the tracks the surviving hypotheses use.
  std::vector<std::int64_t> used;
  for (std::size_t i : order) used.insert(used.end(), children[i].keys.begin(), children[i].keys.end());
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  std::vector<Track> table;
  table.reserve(used.size());
  int births_used = 0;
  for (std::int64_t key : used) {
    const int src = static_cast<int>(key / stride);
    const int g = static_cast<int>(key % stride);
    const TrackTerms& tt = terms[static_cast<std::size_t>(src)];
    const bool is_birth = src >= T;
    births_used += is_birth ? 1 : 0;
    const Label label = is_birth ? births_[static_cast<std::size_t>(src - T)].label
                                 : glmb_.tracks[static_cast<std::size_t>(src)].label;
    const std::shared_ptr<TrackDensity>& pred = pred_density[static_cast<std::size_t>(src)];
    std::shared_ptr<TrackDensity> post;
    if (const auto* c = std::get_if<ParticleCloud>(pred.get())) {
      if (g == 0 && tt.in_view.empty()) {
        post = pred;  // nothing under the sensor: the negative observation changes nothing
      } else if (g == 0) {
        ParticleCloud nc = *c;
        for (std::size_t k = 0; k < tt.in_view.size(); ++k) {
          const auto i = static_cast<std::size_t>(tt.in_view.index[k]);
          nc.log_w[i] += safe_log(-std::expm1(tt.log_pd[k]));  // 1 - P_D(x_i)
        }
        nc.normalise();
        if (nc.ess() < fp.resample_ess_ratio * static_cast<double>(nc.size()))
          nc.resample(static_cast<std::size_t>(fp.particles), rng_);
        post = maybe_to_gaussian(std::move(nc), fp.gm_threshold_m);
      } else {
        // Only particles under the sensor can explain a detection; the posterior is
        // resampled back to N particles.
        const Vec2& z = scan.detections_m[static_cast<std::size_t>(g - 1)];
        ParticleCloud nc = detected_particles(*c, tt.in_view, tt.log_pd, z, sensor_);
        nc.normalise();
        nc.resample(static_cast<std::size_t>(fp.particles), rng_);
        post = maybe_to_gaussian(std::move(nc), fp.gm_threshold_m);
      }
    } else {
      const auto& gauss = std::get<Gaussian>(*pred);
      post = g == 0 ? pred
                    : std::make_shared<TrackDensity>(
                          kalman_update(gauss, scan.detections_m[static_cast<std::size_t>(g - 1)], sensor_));
    }
    table.push_back(Track{label, std::move(post)});
  }

  std::vector<Hypothesis> hyps;
  hyps.reserve(order.size());
  for (std::size_t i : order) {
    Hypothesis h;
    h.log_w = children[i].log_w - std::log(kept);
    h.tracks.reserve(children[i].keys.size());
    for (std::int64_t key : children[i].keys)
      h.tracks.push_back(static_cast<int>(std::lower_bound(used.begin(), used.end(), key) - used.begin()));
    std::sort(h.tracks.begin(), h.tracks.end());
    hyps.push_back(std::move(h));
  }

  // --- Adaptive birth for the next step: one candidate per measurement inside the
  // workspace, with existence r_b (1 - r_U(z)) (Reuter et al. 2014, section IV).
  std::vector<BirthCandidate> next;
  if (mission_.birth.enabled && mission_.birth.r_b > 0.0) {
    const double sb = mission_.birth.sigma_m > 0.0 ? mission_.birth.sigma_m : mission_.sensor.sigma;
    const double sv = motion_.has_velocity() ? mission_.motion.velocity_sigma : 0.0;
    for (int j = 0; j < m; ++j) {
      const Vec2& z = scan.detections_m[static_cast<std::size_t>(j)];
      const double r = mission_.birth.r_b * std::clamp(1.0 - r_u[static_cast<std::size_t>(j)], 0.0, 1.0);
      if (r < 1e-6 || !mission_.workspace.contains(z)) continue;
      BirthCandidate bc;
      bc.label = Label::birth(scan.t, j);
      bc.density.mean << z.x(), z.y(), 0.0, 0.0;
      bc.density.cov = Vec4(sb * sb, sb * sb, sv * sv, sv * sv).asDiagonal();
      bc.log_r = std::log(r);
      next.push_back(bc);
    }
  }

  if (summary) {
    summary->t = scan.t;
    summary->children = static_cast<int>(children.size());
    summary->hypotheses = static_cast<int>(hyps.size());
    summary->pruned_mass = std::max(0.0, 1.0 - kept);
    summary->births_used = births_used;
    summary->births_next = static_cast<int>(next.size());
    summary->tracks = static_cast<int>(table.size());
  }
  glmb_.tracks = std::move(table);
  glmb_.hyps = std::move(hyps);
  glmb_.t = scan.t;
  births_ = std::move(next);
  ++updates_;
  return std::nullopt;
}

}  // namespace unisat
