#include "engine/models/motion_model.h"

#include <cassert>
#include <cmath>

namespace unisat {

Validation MotionParams::validate() const {
  if (!is_finite(sigma) || sigma < 0.0) return ParamError{"/sigma", "must be a finite number >= 0"};
  if (!is_finite(dt) || dt <= 0.0) return ParamError{"/dt", "must be a finite number > 0"};
  if (!is_finite(velocity_sigma) || velocity_sigma < 0.0)
    return ParamError{"/velocity_sigma", "must be a finite number >= 0"};
  return std::nullopt;
}

MotionModel::MotionModel(const MotionParams& p) : p_(p) {
  F_.setIdentity();
  Q_.setZero();
  const double s2 = p.sigma * p.sigma;
  if (p.model == MotionKind::RandomWalk) {
    Q_(0, 0) = Q_(1, 1) = s2;
    q_chol_ << p.sigma, 0.0, 0.0, 0.0;
  } else {
    const double dt = p.dt;
    F_(0, 2) = F_(1, 3) = dt;
    Eigen::Matrix2d blk;
    blk << dt * dt * dt / 3.0, dt * dt / 2.0, dt * dt / 2.0, dt;
    blk *= s2;
    for (int a = 0; a < 2; ++a) {
      Q_(a, a) = blk(0, 0);
      Q_(a, a + 2) = Q_(a + 2, a) = blk(0, 1);
      Q_(a + 2, a + 2) = blk(1, 1);
    }
    if (s2 > 0.0) {
      q_chol_ = blk.llt().matrixL();
    } else {
      q_chol_.setZero();
    }
  }
}

Gaussian MotionModel::predict(const Gaussian& g) const {
  Gaussian out;
  out.mean = F_ * g.mean;
  out.cov = F_ * g.cov * F_.transpose() + Q_;
  out.cov = 0.5 * (out.cov + out.cov.transpose());
  return out;
}

MotionModel::Transition MotionModel::transition(int steps) const {
  Transition t;
  t.F.setIdentity();
  t.Q.setZero();
  for (int i = 0; i < steps; ++i) {
    t.Q = F_ * t.Q * F_.transpose() + Q_;
    t.F = F_ * t.F;
  }
  t.Q = 0.5 * (t.Q + t.Q.transpose());
  return t;
}

Gaussian MotionModel::predict(const Gaussian& g, const Transition& tr) {
  Gaussian out;
  out.mean = tr.F * g.mean;
  out.cov = tr.F * g.cov * tr.F.transpose() + tr.Q;
  out.cov = 0.5 * (out.cov + out.cov.transpose());
  return out;
}

void MotionModel::predict_particles(std::span<double> px, std::span<double> py,
                                    std::span<double> vx, std::span<double> vy, Rng& rng) const {
  assert(px.size() == py.size() && vx.size() == px.size() && vy.size() == px.size());
  const std::size_t n = px.size();
  if (p_.model == MotionKind::RandomWalk) {
    const double s = p_.sigma;
    for (std::size_t i = 0; i < n; ++i) {
      px[i] += s * rng.normal();
      py[i] += s * rng.normal();
    }
    return;
  }
  const double dt = p_.dt;
  const double l00 = q_chol_(0, 0), l10 = q_chol_(1, 0), l11 = q_chol_(1, 1);
  for (std::size_t i = 0; i < n; ++i) {
    const double ex0 = rng.normal(), ex1 = rng.normal();
    const double ey0 = rng.normal(), ey1 = rng.normal();
    px[i] += dt * vx[i] + l00 * ex0;
    vx[i] += l10 * ex0 + l11 * ex1;
    py[i] += dt * vy[i] + l00 * ey0;
    vy[i] += l10 * ey0 + l11 * ey1;
  }
}

}  // namespace unisat
