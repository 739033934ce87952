// Dubins paths: the shortest curves of bounded curvature between two poses, made of at most three
// pieces, each an arc of the minimum radius (L: counter-clockwise, R: clockwise) or a straight line
// (S). They are an initial guess for the pushing planner: a pushed object behaves like a car whose
// curvature is set by the pushing angle (thesis, ch. 2.7), so its tightest turn plays the role of
// the minimum radius. The six candidate words LSL, RSR, LSR, RSL, RLR, LRL are solved in closed
// form (Shkel & Lumelsky, "Classification of the Dubins set", Robotics and Autonomous Systems 34,
// 2001; LaValle, Planning Algorithms, Sec. 15.3.1) in coordinates scaled by the radius; the
// shortest is optimal among all curvature-bounded paths (Dubins 1957).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "point_push/util/error.h"

namespace point_push {

struct DubinsPath {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< (x [m], y [m], heading [rad])
  std::string word;                                 ///< "LSL", "RSR", "LSR", "RSL", "RLR" or "LRL"
  double segment_lengths[3] = {0.0, 0.0, 0.0};      ///< [m] arc lengths of the three pieces, >= 0
  double radius = 1.0;                              ///< [m] radius of the arcs

  /// [m] total length.
  double length() const;
  /// [1/m] curvature at arc length s [m]: +1/radius on an L piece, -1/radius on an R piece, 0 on S.
  /// s is clamped to [0, length()]; at a junction the later piece's curvature, at the end the last
  /// piece of nonzero length's (0 for a path of zero length).
  double curvature(double s) const;
  /// Pose at arc length s [m] (clamped to [0, length()]), from start by the exact arc and line
  /// formulas. The heading is not wrapped: it is start(2) + the integral of the curvature, so it is
  /// continuous in s and equals the goal heading only modulo 2 pi.
  Eigen::Vector3d poseAt(double s) const;
};

/// All words that connect start to goal with arcs of radius min_radius [m], in the order LSL, RSR,
/// LSR, RSL, RLR, LRL (CSC words need the two circles far enough apart, CCC words close enough).
/// Arc pieces turn by [0, 2 pi); the CCC words take the solution with the middle arc > pi (the only
/// one that can be optimal; 0 when the end circles coincide). Throws like shortestDubinsPath().
std::vector<DubinsPath> allDubinsPaths(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                       double min_radius);

/// The shortest Dubins path from start to goal (poses (x [m], y [m], heading [rad])) with minimum
/// turning radius min_radius [m]. On a tie (within 1e-12 of the radius) the earlier word in the
/// order above wins, so the result is deterministic. A goal equal to the start gives "LSL" of zero
/// length. Throws PlanningError for a non-positive or non-finite radius or a non-finite pose.
DubinsPath shortestDubinsPath(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                              double min_radius);

}  // namespace point_push
