#include "engine/belief/glmb_filter.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include "engine/belief/adaptive_birth.h"
#include "engine/belief/association.h"
#include "engine/belief/measurement_update.h"
#include "engine/core/cancel.h"
#include "engine/core/log_math.h"

namespace unisat {
namespace {

/// Per-scan likelihood terms of one row (science brief section 3, eq. 6).
struct TrackTerms {
  double log_miss = 0.0;        // log <1 - P_D, p>
  std::vector<double> log_det;  // log <P_D g(z_j | .), p> - log kappa(z_j); -inf outside the gate
  ParticlesInView in_view;      // SMC: particles with P_D > 0
  std::vector<double> log_pd;   // SMC: log P_D of those particles
  bool seen = false;            // P_D > 0 somewhere on the density
};

TrackTerms cloud_terms(const ParticleCloud& c, const Scan& scan, const SensorModel& s, double gate_d2) {
  TrackTerms tt;
  const std::size_t m = scan.detections_m.size();
  tt.log_det.assign(m, kNegInf);
  tt.in_view = particles_in_view(c, scan.agent_m, s);
  tt.seen = !tt.in_view.empty();
  double detect_mass = 0.0;  // <P_D, p>
  tt.log_pd.reserve(tt.in_view.size());
  for (std::size_t k = 0; k < tt.in_view.size(); ++k) {
    const double pd = tt.in_view.p_d[k];
    tt.log_pd.push_back(std::log(pd));
    detect_mass += std::exp(c.log_w[static_cast<std::size_t>(tt.in_view.index[k])]) * pd;
  }
  tt.log_miss = safe_log(std::max(0.0, 1.0 - detect_mass));
  if (tt.in_view.empty() || m == 0) return tt;
  const double inv_var = 1.0 / (s.params().sigma * s.params().sigma);
  std::vector<double> terms(tt.in_view.size());
  for (std::size_t j = 0; j < m; ++j) {
    const Vec2& z = scan.detections_m[j];
    double min_d2 = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < tt.in_view.size(); ++k) {
      const auto i = static_cast<std::size_t>(tt.in_view.index[k]);
      const double dx = z.x() - c.px[i], dy = z.y() - c.py[i];
      min_d2 = std::min(min_d2, (dx * dx + dy * dy) * inv_var);
      terms[k] = c.log_w[i] + tt.log_pd[k] + s.log_likelihood(z.x(), z.y(), c.px[i], c.py[i]);
    }
    if (min_d2 <= gate_d2) tt.log_det[j] = log_sum_exp(terms) - s.log_kappa();
  }
  return tt;
}

TrackTerms gaussian_terms(const Gaussian& g, const Scan& scan, const SensorModel& s, double gate_d2) {
  // P_D is evaluated at the mean, as in the GM-GLMB with state-dependent detection.
  TrackTerms tt;
  const std::size_t m = scan.detections_m.size();
  const double pd = s.p_d(scan.agent_m, g.mean(0), g.mean(1));
  tt.log_miss = safe_log(1.0 - pd);
  tt.log_det.assign(m, kNegInf);
  tt.seen = pd > 0.0;
  if (pd <= 0.0) return tt;
  // log N(z; H m, H P H' + R), gated on the Mahalanobis distance e' S^-1 e (S^-1 of the 2x2
  // written out: a detection costs a few multiplications, and most are outside the gate).
  const Mat2 S = g.pos_cov() + s.R();
  const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
  const double ia = S(1, 1) / det, ib = -0.5 * (S(0, 1) + S(1, 0)) / det, ic = S(0, 0) / det;
  const double lnorm = -std::log(2.0 * std::numbers::pi) - 0.5 * std::log(det);
  const double base = std::log(pd) + lnorm - s.log_kappa();
  const double mx = g.mean(0), my = g.mean(1);
  // The gate's bounding box: |e_x| <= sqrt(gate S_xx), |e_y| <= sqrt(gate S_yy).
  const double bx = std::sqrt(gate_d2 * S(0, 0)), by = std::sqrt(gate_d2 * S(1, 1));
  for (std::size_t j = 0; j < m; ++j) {
    const double ex = scan.detections_m[j].x() - mx, ey = scan.detections_m[j].y() - my;
    if (std::abs(ex) > bx || std::abs(ey) > by) continue;
    const double d2 = ia * ex * ex + 2.0 * ib * ex * ey + ic * ey * ey;
    if (d2 <= gate_d2) tt.log_det[j] = base - 0.5 * d2;
  }
  return tt;
}

TrackTerms terms_of(const TrackDensity& d, const Scan& scan, const SensorModel& s, double gate_d2) {
  if (const auto* c = std::get_if<ParticleCloud>(&d)) return cloud_terms(*c, scan, s, gate_d2);
  return gaussian_terms(std::get<Gaussian>(d), scan, s, gate_d2);
}

/// Moment-matched conversion of a concentrated particle cloud into a Gaussian track.
std::shared_ptr<TrackDensity> maybe_to_gaussian(ParticleCloud&& c, double threshold_m) {
  if (std::sqrt(std::max(0.0, c.position_spread2())) < threshold_m) return std::make_shared<TrackDensity>(c.moments());
  return std::make_shared<TrackDensity>(std::move(c));
}

/// The distinct children of a group's update: each a sorted list of keys (local row * (m + 1)
/// + gamma, for every row that exists), stored one after the other, found again by an open
/// hash table, their weights summed (identical children are one hypothesis).
class ChildTable {
 public:
  struct Child {
    std::size_t off;
    std::uint32_t len;
    double log_w;
  };

  void add(const std::int64_t* keys, std::uint32_t len, double log_w) {
    if (2 * (children_.size() + 1) > slots_.size()) grow();
    const std::uint64_t h = hash(keys, len);
    for (std::size_t s = h & (slots_.size() - 1);; s = (s + 1) & (slots_.size() - 1)) {
      const std::int32_t c = slots_[s];
      if (c < 0) {
        slots_[s] = static_cast<std::int32_t>(children_.size());
        hashes_.push_back(h);
        children_.push_back(Child{arena_.size(), len, log_w});
        arena_.insert(arena_.end(), keys, keys + len);
        return;
      }
      const Child& ch = children_[static_cast<std::size_t>(c)];
      if (hashes_[static_cast<std::size_t>(c)] == h && ch.len == len &&
          std::equal(keys, keys + len, arena_.begin() + static_cast<std::ptrdiff_t>(ch.off))) {
        children_[static_cast<std::size_t>(c)].log_w = log_add(ch.log_w, log_w);
        return;
      }
    }
  }
  std::vector<Child>& children() { return children_; }
  const std::int64_t* keys(const Child& c) const { return arena_.data() + c.off; }

 private:
  static std::uint64_t hash(const std::int64_t* k, std::uint32_t len) {
    std::uint64_t h = 0x9e3779b97f4a7c15ULL ^ len;
    for (std::uint32_t i = 0; i < len; ++i) h ^= static_cast<std::uint64_t>(k[i]) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    return h * 0xbf58476d1ce4e5b9ULL;
  }
  void grow() {
    slots_.assign(std::max<std::size_t>(64, 2 * slots_.size()), -1);
    for (std::size_t c = 0; c < children_.size(); ++c)
      for (std::size_t s = hashes_[c] & (slots_.size() - 1);; s = (s + 1) & (slots_.size() - 1))
        if (slots_[s] < 0) {
          slots_[s] = static_cast<std::int32_t>(c);
          break;
        }
  }
  std::vector<Child> children_;
  std::vector<std::uint64_t> hashes_;
  std::vector<std::int64_t> arena_;
  std::vector<std::int32_t> slots_;
};

/// Disjoint sets over the units (factors, then birth candidates) that detections couple.
struct UnionFind {
  std::vector<int> up;
  explicit UnionFind(int n) : up(static_cast<std::size_t>(n)) { std::iota(up.begin(), up.end(), 0); }
  int find(int a) {
    while (up[static_cast<std::size_t>(a)] != a) a = up[static_cast<std::size_t>(a)];
    return a;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) up[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
};

/// Factors and births updated jointly this step.
struct Group {
  std::vector<int> factors;  // indices into the belief's factors, ascending
  std::vector<int> births;   // indices into the birth candidates, ascending
};

/// What a group's update produced.
struct GroupResult {
  Glmb factor;
  int children = 0;
  double removed = 0.0;  // mass removed by the merge, pruning and capping
  int births_used = 0;
};

/// Gate of FilterParams::gate: the chi-square quantile with 2 degrees of freedom,
/// -2 ln(1 - p); no gate at p = 1.
double gate_d2_of(double p) { return p >= 1.0 ? std::numeric_limits<double>::infinity() : -2.0 * std::log1p(-p); }

}  // namespace

GlmbFilter::GlmbFilter(const Mission& mission, std::uint64_t seed)
    : mission_(mission), motion_(mission.motion), rng_(seed) {
  assert(!mission.validate());
  for (int i = 0; i < mission_.team_size(); ++i) sensors_.emplace_back(mission_.sensor_of(i));
  for (const Vec2& p : mission_.birth.places_m) places_.push_back(BirthPlace{p, 0, true});
  init_ = initialise_belief(mission_.prior, mission_.filter, motion_, rng_);
  glmb_ = std::move(init_.glmb);
  init_.glmb = FactoredGlmb{};  // the summary keeps only the figures
}

GlmbFilter::GlmbFilter(const Mission& mission, FactoredGlmb belief, std::uint64_t seed)
    : mission_(mission), motion_(mission.motion), rng_(seed), glmb_(std::move(belief)) {
  assert(!mission.validate());
  for (int i = 0; i < mission_.team_size(); ++i) sensors_.emplace_back(mission_.sensor_of(i));
  for (const Vec2& p : mission_.birth.places_m) places_.push_back(BirthPlace{p, 0, true});
}

namespace {

FactoredGlmb one_factor(Glmb g) {
  FactoredGlmb out;
  out.t = g.t;
  // One hypothesis without tracks is the empty set for sure: no factor at all.
  const bool empty_only = g.hyps.size() == 1 && g.hyps.front().tracks.empty();
  if (!empty_only) out.factors.push_back(std::move(g));
  return out;
}

}  // namespace

GlmbFilter::GlmbFilter(const Mission& mission, Glmb belief, std::uint64_t seed)
    : GlmbFilter(mission, one_factor(std::move(belief)), seed) {}

Validation GlmbFilter::step(const Scan& scan, StepSummary* summary, const std::atomic<bool>* cancel) {
  if (auto e = scan.validate()) return e;
  if (auto e = step(TeamScan::of(scan), summary, cancel)) return as_scan_error(*e);
  return std::nullopt;
}

Validation GlmbFilter::step(const TeamScan& ts, StepSummary* summary, const std::atomic<bool>* cancel) {
  if (auto e = ts.validate(mission_.team_size())) return e;
  if (ts.t < glmb_.t || (updates_ > 0 && ts.t == glmb_.t))
    return ParamError{"/t", "scan time " + std::to_string(ts.t) + " is not after the belief time " +
                                std::to_string(glmb_.t)};
  // A team's later updates change the belief after the first: keep what to put back.
  std::optional<FactoredGlmb> belief_before;
  std::vector<BirthCandidate> births_before;
  const Rng rng_before = rng_;
  if (ts.scans.size() > 1) {
    belief_before = glmb_;
    births_before = births_;
  }
  const std::size_t pending = births_.size();
  offered_places_.clear();
  if (mission_.birth.enabled && !places_.empty()) add_place_births(ts);
  const auto restore = [&] {
    if (belief_before) {
      glmb_ = std::move(*belief_before);
      births_ = std::move(births_before);
    }
    births_.resize(pending);  // without the place candidates
    rng_ = rng_before;
  };
  std::vector<BirthCandidate> next;
  std::vector<double> unexplained;  // u(z) of each candidate in next
  UpdateTally tally;
  int offset = 0;
  try {
    for (std::size_t k = 0; k < ts.scans.size(); ++k) {
      const Scan& scan = ts.scans[k];
      const int steps = k == 0 ? scan.t - glmb_.t : 0;
      if (auto e = update(scan, steps, k == 0, offset, next, unexplained, tally, cancel)) {
        restore();
        return e->prefixed("/scans/" + std::to_string(k));
      }
      offset += static_cast<int>(scan.detections_m.size());
    }
  } catch (const Cancelled&) {
    restore();
    throw;
  }
  if (mission_.birth.enabled && mission_.birth.learn_places) learn_places(births_);
  // The candidates' existences, over the whole tick's measurements (adaptive_birth.h); the
  // negligible ones are dropped.
  const std::vector<double> r_b = birth_existence(mission_.birth, unexplained);
  births_.clear();
  for (std::size_t i = 0; i < next.size(); ++i) {
    if (r_b[i] < 1e-6) continue;
    next[i].log_r = std::log(r_b[i]);
    births_.push_back(std::move(next[i]));
  }
  ++updates_;
  if (summary) {
    summary->t = ts.t;
    summary->children = tally.children;
    summary->hypotheses = glmb_.hypotheses();
    summary->pruned_mass = std::max(0.0, 1.0 - tally.kept);
    summary->births_used = tally.births_used;
    summary->births_next = static_cast<int>(births_.size());
    summary->tracks = glmb_.tracks();
    summary->factors = static_cast<int>(glmb_.factors.size());
    summary->groups = tally.groups;
  }
  return std::nullopt;
}

double GlmbFilter::birth_sigma(const SensorModel& sensor) const {
  return mission_.birth.sigma_m > 0.0 ? mission_.birth.sigma_m : sensor.params().sigma;
}

Gaussian GlmbFilter::birth_density(const SensorModel& sensor, const Vec2& at) const {
  const double sb = birth_sigma(sensor);
  const double sv = motion_.has_velocity() ? mission_.motion.velocity_sigma : 0.0;
  Gaussian g;
  g.mean << at.x(), at.y(), 0.0, 0.0;
  g.cov = Vec4(sb * sb, sb * sb, sv * sv, sv * sv).asDiagonal();
  return g;
}

void GlmbFilter::add_place_births(const TeamScan& ts) {
  const Scan& scan = ts.scans.front();
  // Labels b<t>:<k>, t this tick's time and k after this tick's detections (whose candidates,
  // for the next tick, are b<t>:0 ..): unique whatever the steps between ticks.
  int first = 0;
  for (const Scan& s : ts.scans) first += static_cast<int>(s.detections_m.size());
  const SensorModel& sensor = sensors_[static_cast<std::size_t>(scan.agent)];
  for (std::size_t i = 0; i < places_.size(); ++i) {
    const Vec2& at = places_[i].at_m;
    if (sensor.p_d(scan.agent_m, at.x(), at.y()) <= 0.0) continue;
    const double r = places_[i].existence(mission_.birth.r_b);
    BirthCandidate bc;
    bc.label = Label::birth(ts.t, first + static_cast<int>(i));
    bc.density = birth_density(sensor, at);
    bc.log_r = std::log(r);
    births_.push_back(bc);
    offered_places_.push_back(i);
  }
}

void GlmbFilter::learn_places(const std::vector<BirthCandidate>& used) {
  for (std::size_t i : offered_places_) ++places_[i].scans_seen;
  offered_places_.clear();  // indices into places_, which the next line may shorten
  // A learnt place whose rate of starts has fallen below r_b / 10 is forgotten (birth_places.h).
  std::erase_if(places_, [&](const BirthPlace& p) { return p.forgotten(mission_.birth.r_b); });
  // The existence of every birth label of the belief: the weight of the hypotheses holding it.
  std::map<Label, double> r;
  for (const Glmb& f : glmb_.factors)
    for (const Hypothesis& h : f.hyps)
      for (int i : h.tracks)
        if (const Label& l = f.tracks[static_cast<std::size_t>(i)].label; l.kind == Label::Kind::Birth)
          r[l] += std::exp(h.log_w);
  const double sb = birth_sigma(sensors_.front());
  // Two starts of one place, each a measurement, differ by the gate's bound at most.
  const double merge_m = std::sqrt(2.0 * gate_d2_of(mission_.filter.gate)) * sb;
  for (const auto& [label, existence] : r) {
    auto it = origins_.find(label);
    if (it == origins_.end()) {
      const auto c = std::find_if(used.begin(), used.end(), [&](const BirthCandidate& b) { return b.label == label; });
      if (c == used.end()) continue;  // not born this step nor known: cannot happen
      it = origins_.emplace(label, BirthOrigin{Vec2(c->density.mean(0), c->density.mean(1))}).first;
    }
    if (!it->second.learnt && existence > 0.5) {
      learn_birth_place(places_, it->second.at_m, merge_m, BirthParams::kMaxPlaces);
      it->second.learnt = true;
    }
  }
  std::erase_if(origins_, [&](const auto& kv) { return !r.contains(kv.first); });
}

Validation GlmbFilter::update(const Scan& scan, int steps, bool use_births, int birth_offset,
                              std::vector<BirthCandidate>& next, std::vector<double>& next_unexplained,
                              UpdateTally& tally, const std::atomic<bool>* cancel) {
  const FilterParams& fp = mission_.filter;
  const SensorModel& sensor = sensors_[static_cast<std::size_t>(scan.agent)];
  const int m = static_cast<int>(scan.detections_m.size());
  const double gate_d2 = gate_d2_of(fp.gate);

  // --- Prediction of every distinct track once (eq. 3), into new densities, so that a scan
  // that is rejected below leaves the belief as it was. Rows: the factors' tracks, factor by
  // factor, then the birth candidates.
  // Nothing of the filter's own changes before the new belief is assembled but the random
  // stream, which step() puts back when this throws Cancelled or fails.
  const auto check_cancel = [&] {
    if (is_cancelled(cancel)) throw Cancelled();
  };
  auto predicted = [&](const std::shared_ptr<TrackDensity>& d) -> std::shared_ptr<TrackDensity> {
    if (steps == 0) return d;
    check_cancel();
    auto out = std::make_shared<TrackDensity>(*d);
    if (auto* c = std::get_if<ParticleCloud>(out.get())) {
      for (int s = 0; s < steps; ++s) motion_.predict_particles(c->px, c->py, c->vx, c->vy, rng_);
    } else {
      auto& g = std::get<Gaussian>(*out);
      for (int s = 0; s < steps; ++s) g = motion_.predict(g);
    }
    return out;
  };
  const int F = static_cast<int>(glmb_.factors.size());
  const int B = use_births ? static_cast<int>(births_.size()) : 0;
  std::vector<int> row_base(static_cast<std::size_t>(F) + 1, 0);
  std::vector<std::shared_ptr<TrackDensity>> pred;
  std::vector<int> unit_of;  // factor index, or F + birth index
  for (int f = 0; f < F; ++f) {
    row_base[static_cast<std::size_t>(f)] = static_cast<int>(pred.size());
    for (const auto& tr : glmb_.factors[static_cast<std::size_t>(f)].tracks) {
      pred.push_back(predicted(tr.density));
      unit_of.push_back(f);
    }
  }
  row_base[static_cast<std::size_t>(F)] = static_cast<int>(pred.size());
  const int birth_row0 = row_base[static_cast<std::size_t>(F)];
  for (int b = 0; b < B; ++b) {
    pred.push_back(predicted(std::make_shared<TrackDensity>(births_[static_cast<std::size_t>(b)].density)));
    unit_of.push_back(F + b);
  }
  const int R = static_cast<int>(pred.size());

  // P_S(x, l) by track kind: found objects (GM) and expected ones (SMC) may differ.
  const double ps_gm = std::pow(mission_.survival, steps);
  const double ps_smc = std::pow(mission_.prior_survival, steps);

  // --- Likelihood terms and existence factors of every row.
  std::vector<TrackTerms> terms;
  terms.reserve(static_cast<std::size_t>(R));
  std::vector<double> lexist(static_cast<std::size_t>(R)), lnot(static_cast<std::size_t>(R));
  for (int r = 0; r < R; ++r) {
    const auto ur = static_cast<std::size_t>(r);
    if ((r & 63) == 0) check_cancel();
    terms.push_back(terms_of(*pred[ur], scan, sensor, gate_d2));
    if (r < birth_row0) {
      const double ps = std::holds_alternative<ParticleCloud>(*pred[ur]) ? ps_smc : ps_gm;
      lexist[ur] = safe_log(ps);
      lnot[ur] = safe_log(1.0 - ps);
    } else {
      const double lr = births_[static_cast<std::size_t>(r - birth_row0)].log_r;
      lexist[ur] = lr;
      lnot[ur] = safe_log(-std::expm1(lr));
    }
  }

  // --- Groups: the units one detection couples (both gate it), and every unit that changes
  // at all (a row the sensor can see, a row that can die, a birth candidate). A factor in no
  // group keeps its weights: every row's only option is "missed" with eta = 1.
  UnionFind uf(F + B);
  for (int j = 0; j < m; ++j) {
    int first = -1;
    for (int r = 0; r < R; ++r) {
      if (terms[static_cast<std::size_t>(r)].log_det[static_cast<std::size_t>(j)] == kNegInf) continue;
      if (first < 0) first = unit_of[static_cast<std::size_t>(r)];
      else uf.unite(first, unit_of[static_cast<std::size_t>(r)]);
    }
  }
  std::vector<char> active(static_cast<std::size_t>(F + B), 0);
  for (int r = 0; r < R; ++r) {
    const auto ur = static_cast<std::size_t>(r);
    if (r >= birth_row0 || terms[ur].seen || lnot[ur] > kNegInf) active[static_cast<std::size_t>(unit_of[ur])] = 1;
  }
  std::vector<Group> groups;
  std::vector<int> group_of_root(static_cast<std::size_t>(F + B), -1);
  std::vector<int> group_of_unit(static_cast<std::size_t>(F + B), -1);
  for (int u = 0; u < F + B; ++u) {
    if (!active[static_cast<std::size_t>(u)]) continue;
    int& gi = group_of_root[static_cast<std::size_t>(uf.find(u))];
    if (gi < 0) {
      gi = static_cast<int>(groups.size());
      groups.emplace_back();
    }
    group_of_unit[static_cast<std::size_t>(u)] = gi;
    auto& g = groups[static_cast<std::size_t>(gi)];
    if (u < F) g.factors.push_back(u);
    else g.births.push_back(u - F);
  }

  // --- The joint prediction-update of every group (Vo, Vo and Hoang 2017), on the product of
  // its factors' hypotheses, with the detections its rows gate.
  std::vector<double> r_u(static_cast<std::size_t>(m), 0.0);  // association probability of z_j
  std::vector<GroupResult> results(groups.size());
  int children_total = 0;
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const Group& grp = groups[gi];
    GroupResult& res = results[gi];
    std::vector<const Glmb*> fs;
    for (int f : grp.factors) fs.push_back(&glmb_.factors[static_cast<std::size_t>(f)]);
    Glmb merged;
    double merge_dropped = 0.0;
    const Glmb* parents = nullptr;
    if (fs.size() == 1) {
      parents = fs.front();
    } else {
      merged = glmb_product(fs, fp.max_hypotheses, &merge_dropped);
      parents = &merged;
    }
    // Local rows: the parents' track table (the factors' tables one after the other), then
    // the group's births.
    std::vector<int> row_of;  // local row -> global row
    for (int f : grp.factors) {
      const int n = static_cast<int>(glmb_.factors[static_cast<std::size_t>(f)].tracks.size());
      for (int i = 0; i < n; ++i) row_of.push_back(row_base[static_cast<std::size_t>(f)] + i);
    }
    const int T = static_cast<int>(row_of.size());
    for (int b : grp.births) row_of.push_back(birth_row0 + b);
    const int L = static_cast<int>(row_of.size());
    // The detections the group's rows gate, ascending.
    std::vector<int> dets;
    for (int j = 0; j < m; ++j)
      for (int r : row_of)
        if (terms[static_cast<std::size_t>(r)].log_det[static_cast<std::size_t>(j)] > kNegInf) {
          dets.push_back(j);
          break;
        }
    const int mg = static_cast<int>(dets.size());
    const std::int64_t stride = mg + 1;

    // Children of every parent hypothesis. The number of maps requested from a parent is
    // proportional to the square root of its weight (Vo, Vo and Hoang 2017).
    double sqrt_total = 0.0;
    for (const auto& h : parents->hyps) sqrt_total += std::exp(0.5 * h.log_w);
    ChildTable table;
    AssociationProblem prob;
    prob.meas = mg;
    std::vector<int> rows;  // local rows of this parent
    AssociationMaps maps;
    std::vector<std::int64_t> keys;
    for (const auto& h : parents->hyps) {
      check_cancel();
      rows.assign(h.tracks.begin(), h.tracks.end());
      for (int b = T; b < L; ++b) rows.push_back(b);
      prob.rows = static_cast<int>(rows.size());
      prob.log_eta.assign(static_cast<std::size_t>(prob.rows * prob.cols()), kNegInf);
      for (int r = 0; r < prob.rows; ++r) {
        const auto src = static_cast<std::size_t>(row_of[static_cast<std::size_t>(rows[static_cast<std::size_t>(r)])]);
        const TrackTerms& tt = terms[src];
        prob.at(r, 0) = lnot[src];
        prob.at(r, 1) = lexist[src] + tt.log_miss;
        for (int j = 0; j < mg; ++j) prob.at(r, 2 + j) = lexist[src] + tt.log_det[static_cast<std::size_t>(dets[static_cast<std::size_t>(j)])];
      }
      const int want = std::max(1, static_cast<int>(std::ceil(fp.max_hypotheses * std::exp(0.5 * h.log_w) / sqrt_total)));
      // A problem with at most `want` maps gets all of them; a larger one the sampler's.
      if (!all_associations(prob, want, maps)) {
        if (fp.association == AssociationMethod::Gibbs) gibbs_associations(prob, want, rng_, maps);
        else murty_associations(prob, want, maps);
      }
      for (std::size_t k = 0; k < maps.count; ++k) {
        const int* gamma = maps[k];
        const double lw = h.log_w + prob.log_weight(gamma);
        if (lw == kNegInf) continue;
        keys.clear();
        for (int r = 0; r < prob.rows; ++r)
          if (gamma[r] >= 0) keys.push_back(rows[static_cast<std::size_t>(r)] * stride + gamma[r]);
        std::sort(keys.begin(), keys.end());
        table.add(keys.data(), static_cast<std::uint32_t>(keys.size()), lw);
      }
    }
    auto& children = table.children();
    children_total += static_cast<int>(children.size());

    // Normalise, prune, cap, renormalise.
    std::vector<double> lws;
    lws.reserve(children.size());
    for (const auto& c : children) lws.push_back(c.log_w);
    const double lz = log_sum_exp(lws);
    if (lz == kNegInf) {
      // Only possible with P_D = 1: every hypothesis is contradicted by the scan.
      return ParamError{"/detections", "the scan has zero likelihood under the current belief"};
    }
    std::vector<std::size_t> order;
    const double log_thr = safe_log(fp.prune_threshold);
    for (std::size_t i = 0; i < children.size(); ++i) {
      children[i].log_w -= lz;
      if (children[i].log_w >= log_thr) order.push_back(i);
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return children[a].log_w > children[b].log_w; });
    if (order.size() > static_cast<std::size_t>(fp.max_hypotheses)) order.resize(static_cast<std::size_t>(fp.max_hypotheses));
    double kept = 0.0;
    for (std::size_t i : order) kept += std::exp(children[i].log_w);
    res.removed = 1.0 - (1.0 - merge_dropped) * std::min(1.0, kept);
    res.children = static_cast<int>(children.size());

    // Association probability of the group's measurements, for adaptive birth.
    for (std::size_t i : order) {
      const double w = std::exp(children[i].log_w) / kept;
      const std::int64_t* ck = table.keys(children[i]);
      for (std::uint32_t q = 0; q < children[i].len; ++q)
        if (const auto g = static_cast<int>(ck[q] % stride); g > 0) r_u[static_cast<std::size_t>(dets[static_cast<std::size_t>(g - 1)])] += w;
    }

    // Materialise the tracks the surviving hypotheses use.
    std::vector<std::int64_t> used;
    for (std::size_t i : order) used.insert(used.end(), table.keys(children[i]), table.keys(children[i]) + children[i].len);
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    Glmb& out = res.factor;
    out.t = scan.t;
    out.tracks.reserve(used.size());
    for (std::int64_t key : used) {
      check_cancel();
      const int local = static_cast<int>(key / stride);
      const int g = static_cast<int>(key % stride);
      const auto src = static_cast<std::size_t>(row_of[static_cast<std::size_t>(local)]);
      const TrackTerms& tt = terms[src];
      const bool is_birth = local >= T;
      res.births_used += is_birth ? 1 : 0;
      const Label label = is_birth ? births_[static_cast<std::size_t>(static_cast<int>(src) - birth_row0)].label
                                   : parents->tracks[static_cast<std::size_t>(local)].label;
      const std::shared_ptr<TrackDensity>& pd = pred[src];
      std::shared_ptr<TrackDensity> post;
      if (const auto* c = std::get_if<ParticleCloud>(pd.get())) {
        if (g == 0 && tt.in_view.empty()) {
          post = pd;  // nothing under the sensor: the negative observation changes nothing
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
          const Vec2& z = scan.detections_m[static_cast<std::size_t>(dets[static_cast<std::size_t>(g - 1)])];
          ParticleCloud nc = detected_particles(*c, tt.in_view, tt.log_pd, z, sensor);
          nc.normalise();
          nc.resample(static_cast<std::size_t>(fp.particles), rng_);
          post = maybe_to_gaussian(std::move(nc), fp.gm_threshold_m);
        }
      } else {
        const auto& gauss = std::get<Gaussian>(*pd);
        post = g == 0 ? pd
                      : std::make_shared<TrackDensity>(kalman_update(
                            gauss, scan.detections_m[static_cast<std::size_t>(dets[static_cast<std::size_t>(g - 1)])],
                            sensor));
      }
      out.tracks.push_back(Track{label, std::move(post)});
    }
    out.hyps.reserve(order.size());
    for (std::size_t i : order) {
      Hypothesis h;
      h.log_w = children[i].log_w - std::log(kept);
      h.tracks.reserve(children[i].len);
      const std::int64_t* ck = table.keys(children[i]);
      for (std::uint32_t q = 0; q < children[i].len; ++q)
        h.tracks.push_back(static_cast<int>(std::lower_bound(used.begin(), used.end(), ck[q]) - used.begin()));
      std::sort(h.tracks.begin(), h.tracks.end());
      out.hyps.push_back(std::move(h));
    }
  }

  // --- The new factors: a factor in no group with its predicted densities and its weights, a
  // group's result where its first factor was, groups of births only at the end. A factor
  // whose one hypothesis is the empty set holds nothing and is dropped.
  auto holds_something = [](const Glmb& g) { return !(g.hyps.size() == 1 && g.hyps.front().tracks.empty()); };
  FactoredGlmb next_belief;
  next_belief.t = scan.t;
  for (const auto& r : results) {
    tally.kept *= 1.0 - r.removed;
    tally.births_used += r.births_used;
  }
  tally.children += children_total;
  tally.groups += static_cast<int>(groups.size());
  for (int f = 0; f < F; ++f) {
    const int gi = group_of_unit[static_cast<std::size_t>(f)];
    if (gi < 0) {
      Glmb g = std::move(glmb_.factors[static_cast<std::size_t>(f)]);
      g.t = scan.t;
      for (std::size_t i = 0; i < g.tracks.size(); ++i)
        g.tracks[i].density = pred[static_cast<std::size_t>(row_base[static_cast<std::size_t>(f)]) + i];
      next_belief.factors.push_back(std::move(g));
    } else if (groups[static_cast<std::size_t>(gi)].factors.front() == f) {
      if (holds_something(results[static_cast<std::size_t>(gi)].factor))
        next_belief.factors.push_back(std::move(results[static_cast<std::size_t>(gi)].factor));
    }
  }
  for (std::size_t gi = 0; gi < groups.size(); ++gi)
    if (groups[gi].factors.empty() && holds_something(results[gi].factor))
      next_belief.factors.push_back(std::move(results[gi].factor));

  // --- Adaptive birth for the next step (adaptive_birth.h): a candidate per measurement
  // inside the search area, carrying how unexplained it is, u(z) = 1 - r_U(z), until step()
  // has every sensor's candidates and gives them their existence.
  if (mission_.birth.enabled && mission_.birth.r_b > 0.0) {
    for (int j = 0; j < m; ++j) {
      const Vec2& z = scan.detections_m[static_cast<std::size_t>(j)];
      const double u = std::clamp(1.0 - r_u[static_cast<std::size_t>(j)], 0.0, 1.0);
      if (u <= 0.0 || !mission_.workspace.contains(z)) continue;
      BirthCandidate bc;
      bc.label = Label::birth(scan.t, birth_offset + j);
      bc.density = birth_density(sensor, z);
      next.push_back(bc);
      next_unexplained.push_back(u);
    }
  }

  glmb_ = std::move(next_belief);
  return std::nullopt;
}

}  // namespace unisat
