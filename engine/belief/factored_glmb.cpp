#include "engine/belief/factored_glmb.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "engine/core/log_math.h"

namespace unisat {

std::vector<double> FactoredGlmb::cardinality() const {
  std::vector<double> pmf{1.0};
  for (const auto& f : factors) {
    const std::vector<double> p = f.cardinality();
    std::vector<double> out(pmf.size() + p.size() - 1, 0.0);
    for (std::size_t a = 0; a < pmf.size(); ++a) {
      if (pmf[a] == 0.0) continue;
      for (std::size_t b = 0; b < p.size(); ++b) out[a + b] += pmf[a] * p[b];
    }
    pmf = std::move(out);
  }
  return pmf;
}

int FactoredGlmb::hypotheses() const {
  int n = 0;
  for (const auto& f : factors) n += static_cast<int>(f.hyps.size());
  return n;
}

int FactoredGlmb::tracks() const {
  int n = 0;
  for (const auto& f : factors) n += static_cast<int>(f.tracks.size());
  return n;
}

double FactoredGlmb::joint_hypotheses() const {
  double n = 1.0;
  for (const auto& f : factors) n *= static_cast<double>(f.hyps.size());
  return n;
}

namespace {

struct Node {
  double log_w;
  std::vector<int> idx;  // per factor: rank of its hypothesis by weight
  std::size_t from;      // first coordinate a successor may increment
  bool operator<(const Node& o) const {
    if (log_w != o.log_w) return log_w < o.log_w;
    return idx > o.idx;  // deterministic tie-break: lower ranks first
  }
};

}  // namespace

Glmb glmb_product(const std::vector<const Glmb*>& factors, int cap, double* dropped) {
  Glmb out;
  out.t = factors.empty() ? 0 : factors.front()->t;
  // Track tables one after the other; each factor's hypotheses ranked by weight.
  std::vector<int> offset;
  std::vector<std::vector<int>> rank(factors.size());
  for (std::size_t f = 0; f < factors.size(); ++f) {
    offset.push_back(static_cast<int>(out.tracks.size()));
    out.tracks.insert(out.tracks.end(), factors[f]->tracks.begin(), factors[f]->tracks.end());
    auto& r = rank[f];
    r.resize(factors[f]->hyps.size());
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = static_cast<int>(i);
    const auto& hyps = factors[f]->hyps;
    std::stable_sort(r.begin(), r.end(), [&](int a, int b) {
      return hyps[static_cast<std::size_t>(a)].log_w > hyps[static_cast<std::size_t>(b)].log_w;
    });
    if (r.empty()) {  // a factor without hypotheses has zero mass: so has the product
      out.tracks.clear();
      if (dropped) *dropped = 1.0;
      return out;
    }
  }
  auto weight_of = [&](const std::vector<int>& idx) {
    double w = 0.0;
    for (std::size_t f = 0; f < idx.size(); ++f)
      w += factors[f]->hyps[static_cast<std::size_t>(rank[f][static_cast<std::size_t>(idx[f])])].log_w;
    return w;
  };
  // Best-first enumeration: a successor increments one coordinate, and only coordinates at or
  // after the one its parent incremented, so every combination is reached exactly once.
  std::priority_queue<Node> pq;
  std::vector<int> start(factors.size(), 0);
  pq.push(Node{weight_of(start), start, 0});
  double kept = 0.0;
  while (!pq.empty() && static_cast<int>(out.hyps.size()) < cap) {
    Node node = pq.top();
    pq.pop();
    Hypothesis h;
    h.log_w = node.log_w;
    for (std::size_t f = 0; f < node.idx.size(); ++f) {
      const Hypothesis& part = factors[f]->hyps[static_cast<std::size_t>(rank[f][static_cast<std::size_t>(node.idx[f])])];
      for (int t : part.tracks) h.tracks.push_back(t + offset[f]);
    }
    kept += std::exp(h.log_w);
    out.hyps.push_back(std::move(h));
    for (std::size_t f = node.from; f < node.idx.size(); ++f) {
      if (static_cast<std::size_t>(node.idx[f]) + 1 >= rank[f].size()) continue;
      Node next{0.0, node.idx, f};
      ++next.idx[f];
      next.log_w = weight_of(next.idx);
      pq.push(std::move(next));
    }
  }
  if (dropped) *dropped = std::max(0.0, 1.0 - kept);
  if (!pq.empty()) out.normalise();
  return out;
}

Glmb joint_glmb(const FactoredGlmb& g, int cap, double* dropped) {
  std::vector<const Glmb*> f;
  for (const auto& x : g.factors) f.push_back(&x);
  Glmb out = glmb_product(f, cap, dropped);
  out.t = g.t;
  // Tracks no kept hypothesis uses are dropped from the table.
  std::vector<int> remap(out.tracks.size(), -1);
  for (const auto& h : out.hyps)
    for (int t : h.tracks) remap[static_cast<std::size_t>(t)] = 0;
  std::vector<Track> table;
  for (std::size_t t = 0; t < out.tracks.size(); ++t)
    if (remap[t] == 0) {
      remap[t] = static_cast<int>(table.size());
      table.push_back(out.tracks[t]);
    }
  for (auto& h : out.hyps)
    for (int& t : h.tracks) t = remap[static_cast<std::size_t>(t)];
  out.tracks = std::move(table);
  return out;
}

}  // namespace unisat
