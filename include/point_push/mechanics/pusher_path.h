// A logged pusher motion: times and positions of the pusher tip's centre in the world, as a
// natural cubic spline (C2) so that the replayed contact forces stay finite between samples.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

#include "point_push/util/error.h"

namespace point_push {

class PusherPath {
 public:
  /// Samples must have strictly increasing, finite times and finite positions (>= 2 samples).
  PusherPath(std::vector<double> t, std::vector<Eigen::Vector2d> p);

  /// Reads a CSV with header `t,x,y` ([s], [m], [m]); throws PathError naming the line.
  static PusherPath fromCsv(const std::string& path);

  double startTime() const { return t_.front(); }
  double endTime() const { return t_.back(); }

  /// Position [m], velocity [m/s] and acceleration [m/s^2] at time t (clamped to the ends).
  void evaluate(double t, Eigen::Vector2d& p, Eigen::Vector2d& v, Eigen::Vector2d& a) const;

 private:
  std::vector<double> t_;
  std::vector<Eigen::Vector2d> p_;
  std::vector<Eigen::Vector2d> m_;  // second derivatives at the knots
};

}  // namespace point_push
