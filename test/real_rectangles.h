// The ground truth of ../shared/data/real_rectangles/ (README.md there), computed as its
// score_track.py computes it, with the same calibration: an RPLidar (360 beams at 1 deg, 12.6 Hz,
// about 22 % of the beams on the target without a return) on a moving 1/10 car, and a red RC car
// (a rounded rectangle 0.444 x 0.194 m, corner radius 0.057 m) driving beside, behind and past
// it; /ego_pose and /red_pose from motion capture. The truth: the car's centre and heading in the
// laser frame at the time its beams were taken. A scan has the car in view with >= 5 returns
// within 3 cm of its outline. Used by box_tracker_test (the core tracker on the bags) and
// real_tracking_replay_test (the tracker node on a played bag).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "point_push/perception/box_tracker.h"

namespace point_push {
namespace real_rectangles {

constexpr double kCarX0 = -0.16967, kCarX1 = 0.27453, kCarY0 = -0.10058, kCarY1 = 0.09316,
                 kCarR = 0.05708;
constexpr double kLaserX = -0.16482, kLaserY = -0.00798, kLaserYaw = 0.006103;
constexpr double kSweep = -0.77158 * 0.078;  // [s] beam time over one turn, from angle -pi

struct Pose {
  double t, x, y, yaw;
};

// Linear interpolation in time, clamped at the ends (numpy.interp), yaw unwrapped beforehand.
inline Pose interp(const std::vector<Pose>& v, double t) {
  if (t <= v.front().t) return v.front();
  if (t >= v.back().t) return v.back();
  const auto it =
      std::upper_bound(v.begin(), v.end(), t, [](double a, const Pose& p) { return a < p.t; });
  const Pose &b = *it, &a = *(it - 1);
  const double u = (t - a.t) / (b.t - a.t);
  return {t, a.x + u * (b.x - a.x), a.y + u * (b.y - a.y), a.yaw + u * (b.yaw - a.yaw)};
}

struct Recording {
  std::vector<Scan> scans;
  std::vector<Pose> ego, red;
};

/// Sorts a pose log by time and unwraps its yaw (for interp).
inline void sortAndUnwrap(std::vector<Pose>* v) {
  std::stable_sort(v->begin(), v->end(), [](const Pose& a, const Pose& b) { return a.t < b.t; });
  for (size_t i = 1; i < v->size(); ++i)
    (*v)[i].yaw = (*v)[i - 1].yaw + std::remainder((*v)[i].yaw - (*v)[i - 1].yaw, 2 * M_PI);
}

inline Pose laserAt(const Recording& r, double t) {
  const Pose e = interp(r.ego, t);
  const double c = std::cos(e.yaw), s = std::sin(e.yaw);
  return {t, e.x + c * kLaserX - s * kLaserY, e.y + s * kLaserX + c * kLaserY, e.yaw + kLaserYaw};
}

// The car's centre and heading in the laser frame at time t.
inline Eigen::Vector3d carInLaser(const Recording& r, double t) {
  const Pose l = laserAt(r, t), d = interp(r.red, t);
  const double cx = 0.5 * (kCarX0 + kCarX1), cy = 0.5 * (kCarY0 + kCarY1);
  const double x = d.x + std::cos(d.yaw) * cx - std::sin(d.yaw) * cy - l.x;
  const double y = d.y + std::sin(d.yaw) * cx + std::cos(d.yaw) * cy - l.y;
  return {std::cos(l.yaw) * x + std::sin(l.yaw) * y, -std::sin(l.yaw) * x + std::cos(l.yaw) * y,
          d.yaw - l.yaw};
}

inline double beamTime(double stamp, double dt, double angle) {
  return stamp + dt +
         kSweep * std::fmod(std::fmod(angle + M_PI, 2 * M_PI) + 2 * M_PI, 2 * M_PI) / (2 * M_PI);
}

// The truth for one scan; *in_view: >= 5 returns within 3 cm of the car's outline.
inline Eigen::Vector3d truth(const Recording& r, const Scan& s, double dt, bool* in_view) {
  const Eigen::Vector3d first = carInLaser(r, s.stamp + dt);
  const Eigen::Vector3d t = carInLaser(r, beamTime(s.stamp, dt, std::atan2(first.y(), first.x())));
  const double cx = 0.5 * (kCarX0 + kCarX1), cy = 0.5 * (kCarY0 + kCarY1);
  const double hx = 0.5 * (kCarX1 - kCarX0) - kCarR, hy = 0.5 * (kCarY1 - kCarY0) - kCarR;
  int near = 0;
  for (size_t i = 0; i < s.ranges.size(); ++i) {
    const double rng = s.ranges[i];
    if (!std::isfinite(rng) || rng <= s.range_min || rng >= s.range_max) continue;
    const double a = s.angle_min + i * s.angle_increment, tb = beamTime(s.stamp, dt, a);
    const Pose l = laserAt(r, tb), d = interp(r.red, tb);
    const double mx = l.x + rng * std::cos(l.yaw + a) - d.x,
                 my = l.y + rng * std::sin(l.yaw + a) - d.y;
    const double px = std::cos(d.yaw) * mx + std::sin(d.yaw) * my,
                 py = -std::sin(d.yaw) * mx + std::cos(d.yaw) * my;
    const double qx = std::abs(px - cx) - hx, qy = std::abs(py - cy) - hy;
    const double sd =
        std::hypot(std::max(qx, 0.0), std::max(qy, 0.0)) + std::min(std::max(qx, qy), 0.0) - kCarR;
    near += std::abs(sd) < 0.03;
  }
  *in_view = near >= 5;
  return t;
}

// numpy.percentile's linear interpolation.
inline double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  return i + 1 < v.size() ? v[i] + (pos - i) * (v[i + 1] - v[i]) : v.back();
}

}  // namespace real_rectangles
}  // namespace point_push
