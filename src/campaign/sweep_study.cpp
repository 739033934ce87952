#include "point_push/campaign/sweep_study.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "point_push/campaign/campaign.h"
#include "point_push/control/push_controller.h"
#include "point_push/perception/box_tracker.h"

namespace point_push {

std::string SweepStudyParams::validate() const {
  if (!(turn_rate > 0.0 && turn_rate <= 10.0)) return "turn_rate: must be in (0, 10] rad/s";
  if (!(swing >= 0.0 && swing <= 1.5)) return "swing: must be in [0, 1.5] rad";
  if (!(distance >= 0.3 && distance <= 5.0)) return "distance: must be in [0.3, 5] m";
  if (!(duration > 0.0 && duration <= 3600.0)) return "duration: must be in (0, 3600] s";
  if (!(settle >= 0.0 && settle < duration)) return "settle: must be in [0, duration) s";
  return "";
}

SweepStudyResult runSweepStudy(const Body& body, const WorldConfig& config,
                               const SweepStudyParams& p) {
  if (const std::string e = p.validate(); !e.empty()) throw SimError("sweep study: " + e);
  WorldConfig c = config;
  c.laser.spec.sweep = true;
  c.robot_start = Eigen::Vector3d::Zero();
  c.walls.clear();  // the box alone in view: what is measured is the skew, not the clutter
  // The box ahead of the laser, turned so that two faces show (the general view).
  c.box_start = Eigen::Vector3d(c.laser.position.x() + p.distance, c.laser.position.y(), 0.3);
  World world(body, c);
  BoxTrackerParams tp;
  tp.length = body.footprint().x();
  tp.width = body.footprint().y();
  BoxTracker tracker(tp);
  const double dt = world.timestep(), period = symmetryPeriod(body);
  const long scan_every = std::max(1L, std::lround(1.0 / (c.laser.spec.rate * dt)));
  const double bearing = world.laserPose().z();
  double omega = p.turn_rate;
  std::vector<double> centre, heading, measured_centre, measured_heading;
  std::optional<Eigen::Vector3d> last_stamp_pose;  // the laser at the previous scan's stamp
  SweepStudyResult r;
  for (long k = 1; k * dt <= p.duration; ++k) {
    // Back and forth across the box: the turn reverses at +-swing from facing it (0: on and on,
    // the box in view part of each turn).
    const double off = std::remainder(world.laserPose().z() - bearing, 2.0 * M_PI);
    if (p.swing > 0.0 && off > p.swing) omega = -p.turn_rate;
    if (p.swing > 0.0 && off < -p.swing) omega = p.turn_rate;
    world.command(0.0, omega);
    world.step();
    if (k % scan_every != 0) continue;
    Scan s = world.scan();
    const Eigen::Vector3d at_stamp = world.laserPoseAt(s.stamp);
    if (p.deskew) {
      s.sensor_velocity = sensorVelocity(at_stamp, world.laserPose(), world.time() - s.stamp);
      if (last_stamp_pose) s.sensor_motion = sensorMotion(*last_stamp_pose, at_stamp);
      last_stamp_pose = at_stamp;
    }
    const TrackEstimate e = tracker.update(s);
    if (world.time() < p.settle) continue;
    ++r.scans;
    const Eigen::Vector3d truth = world.boxPose();
    auto error = [&](const Eigen::Vector3d& in_scan) {
      return (composePose(at_stamp, in_scan).head<2>() - truth.head<2>()).norm();
    };
    auto headingError = [&](const Eigen::Vector3d& in_scan) {
      return std::abs(std::remainder(composePose(at_stamp, in_scan).z() - truth.z(), period));
    };
    if (e.status == TrackStatus::TRACKING && e.has_pose) {
      ++r.tracked;
      centre.push_back(error(e.pose));
      heading.push_back(headingError(e.pose));
    }
    // The box alone in view: the scan's candidate nearest the truth is the box.
    const std::vector<BoxCandidate> found = findBoxes(s, segmentScan(s, tp), tp);
    const BoxCandidate* best = nullptr;
    for (const BoxCandidate& b : found)
      if (!best || error(b.pose) < error(best->pose)) best = &b;
    if (best) {
      ++r.measured;
      measured_centre.push_back(error(best->pose));
      measured_heading.push_back(headingError(best->pose));
    }
  }
  auto spread = [](const std::vector<double>& v) {
    ErrorSpread x;
    if (v.empty()) return x;
    x.median = nearestRankPercentile(v, 0.5);
    x.p95 = nearestRankPercentile(v, 0.95);
    x.max = nearestRankPercentile(v, 1.0);
    return x;
  };
  r.centre = spread(centre);
  r.heading = spread(heading);
  r.measured_centre = spread(measured_centre);
  r.measured_heading = spread(measured_heading);
  return r;
}

}  // namespace point_push
