// Synthetic feedback tables shaped like the planner's (thesis Sec. 4.2), for the feedback-table
// test and benchmark: smooth trajectories from starts on the line x = -1 m (y in [-1, 1] m,
// theta in [-pi/2, pi/2] rad) to the goal at the origin with heading 0, sampled evenly, and a
// pushing angle that varies smoothly, mostly with y and theta, as an optimal law does.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

#include "point_push/control/feedback_table.h"

namespace point_push {
namespace synthetic {

/// The field [rad]: saturating at +-0.45 rad (the plans' angle limit) like bang-bang optimal
/// controls, steered by y and theta, with a weaker dependence on the distance to go.
inline double phiField(const Eigen::Vector3d& pose) {
  return 0.45 * std::tanh(1.5 * pose.y() + pose.z() + 0.5 * pose.x() * pose.y());
}

/// One trajectory: a cubic Hermite curve from (-1, y0) heading theta0 to the origin heading 0
/// (tangent length 1.5 m), the heading being the curve's (unwrapped). Poses at t = (k + offset)
/// / (count - 1), k = 0 .. count - 1 (offset 0: both ends included; the last pose is the goal).
inline std::vector<Eigen::Vector3d> trajectory(double y0, double theta0, int count,
                                               double offset = 0.0) {
  const Eigen::Vector2d p0(-1.0, y0), p1(0.0, 0.0);
  const Eigen::Vector2d m0 = 1.5 * Eigen::Vector2d(std::cos(theta0), std::sin(theta0)),
                        m1(1.5, 0.0);
  std::vector<Eigen::Vector3d> out;
  double previous = theta0;
  for (int k = 0; k < count; ++k) {
    const double t = std::min(1.0, (k + offset) / (count - 1));
    const double t2 = t * t, t3 = t2 * t;
    const Eigen::Vector2d p = (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * m0 +
                              (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * m1;
    const Eigen::Vector2d d = (6 * t2 - 6 * t) * p0 + (3 * t2 - 4 * t + 1) * m0 +
                              (-6 * t2 + 6 * t) * p1 + (3 * t2 - 2 * t) * m1;
    double heading = std::atan2(d.y(), d.x());
    heading += 2 * M_PI * std::round((previous - heading) / (2 * M_PI));  // unwrap along the curve
    previous = heading;
    out.emplace_back(p.x(), p.y(), heading);
  }
  return out;
}

/// Random starts (fixed seed) and their trajectories' samples with phiField.
inline std::vector<TableSample> planSamples(int plans, int per_plan, unsigned seed,
                                            double offset = 0.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> y(-1.0, 1.0), theta(-M_PI / 2, M_PI / 2);
  std::vector<TableSample> out;
  out.reserve(static_cast<size_t>(plans) * per_plan);
  for (int i = 0; i < plans; ++i) {
    const double y0 = y(rng), theta0 = theta(rng);
    for (const Eigen::Vector3d& pose : trajectory(y0, theta0, per_plan, offset))
      out.push_back({pose, phiField(pose)});
  }
  return out;
}

}  // namespace synthetic
}  // namespace point_push
