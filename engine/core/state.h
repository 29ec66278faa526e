// Single-object state x = [px, py, vx, vy] in the mission's planar frame: metres, x east,
// y north, velocities in metres per second.
#pragma once

#include <Eigen/Dense>

namespace unisat {

using Vec2 = Eigen::Vector2d;
using Vec4 = Eigen::Vector4d;
using Mat2 = Eigen::Matrix2d;
using Mat4 = Eigen::Matrix4d;

/// A Gaussian single-object density N(x; mean, cov) on the 4-D state.
struct Gaussian {
  Vec4 mean = Vec4::Zero();
  Mat4 cov = Mat4::Identity();

  Vec2 pos_mean() const { return mean.head<2>(); }
  Mat2 pos_cov() const { return cov.topLeftCorner<2, 2>(); }
};

}  // namespace unisat
