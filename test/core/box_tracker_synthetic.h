// Synthetic Hokuyo scans for the box tracker's test and benchmark: ray-cast rectangles (the box)
// and wall segments, seeded noise. Not a test itself (the test glob takes *_test.cpp only).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "point_push/perception/box_tracker.h"

namespace point_push {
namespace synthetic {

struct Wall {
  Eigen::Vector2d a, b;  ///< [m] end points in the scan frame
};

// Hokuyo UTM-30LX geometry: 1081 beams over 270 deg (0.25 deg steps), 0.1 .. 30 m.
inline Scan emptyScan(double stamp, int beams = 1081, double fov = 270.0 * M_PI / 180.0) {
  Scan s;
  s.stamp = stamp;
  s.angle_min = -0.5 * fov;
  s.angle_increment = fov / (beams - 1);
  s.angle_max = 0.5 * fov;
  s.range_min = 0.1;
  s.range_max = 30.0;
  s.ranges.assign(beams, std::numeric_limits<float>::infinity());
  return s;
}

// Ray from the origin along u against segment a-b: distance, or +inf.
inline double hit(const Eigen::Vector2d& u, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double den = u.x() * (-e.y()) - u.y() * (-e.x());
  if (std::abs(den) < 1e-12) return std::numeric_limits<double>::infinity();
  const double t = (a.x() * (-e.y()) - a.y() * (-e.x())) / den;
  const double s = (u.x() * a.y() - u.y() * a.x()) / den;
  return (t > 0 && s >= 0 && s <= 1) ? t : std::numeric_limits<double>::infinity();
}

inline std::vector<Wall> boxSides(const Eigen::Vector3d& pose, double length, double width) {
  const Eigen::Vector2d c = pose.head<2>();
  const Eigen::Vector2d d(std::cos(pose.z()), std::sin(pose.z())), n(-d.y(), d.x());
  const Eigen::Vector2d p[4] = {
      c + 0.5 * length * d + 0.5 * width * n, c - 0.5 * length * d + 0.5 * width * n,
      c - 0.5 * length * d - 0.5 * width * n, c + 0.5 * length * d - 0.5 * width * n};
  return {{p[0], p[1]}, {p[1], p[2]}, {p[2], p[3]}, {p[3], p[0]}};
}

// Casts every beam of scan against the walls; noise sigma [m] on each range that hits.
inline void cast(Scan& scan, const std::vector<Wall>& walls, double sigma, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, sigma);
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = scan.angle_min + i * scan.angle_increment;
    const Eigen::Vector2d u(std::cos(a), std::sin(a));
    double r = std::numeric_limits<double>::infinity();
    for (const auto& w : walls) r = std::min(r, hit(u, w.a, w.b));
    if (std::isfinite(r)) {
      r += sigma > 0 ? noise(rng) : 0.0;
      scan.ranges[i] =
          r > scan.range_max ? std::numeric_limits<float>::infinity() : static_cast<float>(r);
    }
  }
}

// A room: the axis-aligned rectangle [x0, x1] x [y0, y1] (the sensor inside).
inline std::vector<Wall> room(double x0, double x1, double y0, double y1) {
  return {{{x0, y0}, {x1, y0}}, {{x1, y0}, {x1, y1}}, {{x1, y1}, {x0, y1}}, {{x0, y1}, {x0, y0}}};
}

}  // namespace synthetic
}  // namespace point_push
