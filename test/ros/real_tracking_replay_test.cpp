// real_tracking_replay.test: the tracker node on a real recording, datmo_parallel.bag of
// ../shared/data/real_rectangles/ (an RPLidar on a moving car, a rounded 0.444 x 0.194 m RC car
// beside it, motion capture of both), played with rosbag and its clock. The node's box_pose comes
// out in the motion capture's frame (map) through tf: the bag's map <- ego_pose and the laser's
// mount, published by our static_frames node from the recordings' calibration; so the node also
// gives the tracker the laser's own motion between scans (Scan::sensor_motion). Each pose is
// brought back into the laser frame (the scanning car's motion capture and the same mount, at the
// scan's stamp) and scored against the truth at the time the car's beams were taken
// (../real_rectangles.h, score_track.py's), as the core tracker is scored offline on the same bag
// (box_tracker_test): a pose within 0.25 m of the truth is a detection, any other a false pose.
//
// Tolerances: the tracker issue's targets, all of which the tracker meets on this bag (219 scans,
// all with the car in view; measured through the node with the laser's motion: 94.5 % detected,
// no false pose, centre median 9.2 mm and p95 23.9 mm, heading median 0.88 deg and p95
// 2.49 deg): detected >= 90 % of the scans with the car in view, false poses <= 1 % of the scans,
// centre median <= 15 mm and p95 <= 40 mm, heading median <= 1.5 deg and p95 <= 5 deg. The node
// sees the same scans (at most 2 lost in the replay).
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "../real_rectangles.h"
#include "point_push/ros/conversions.h"

namespace {

using namespace point_push;
using namespace point_push::real_rectangles;

constexpr double kBeamDelay = 0.05031;  // [s] this bag's beam time offset (README, score_track.py)
constexpr int kScans = 219;             // in datmo_parallel.bag (rosbag info)

TEST(RealTrackingReplay, PosesInTheMotionCaptureFrameMatchIt) {
  ros::NodeHandle nh;
  Recording r;
  std::map<long, Eigen::Vector3d> tracked;  // by scan stamp [ms], map frame
  auto key = [](const ros::Time& t) { return std::lround(t.toSec() * 1000.0); };
  ros::WallTime last_scan;
  ros::Subscriber scans = nh.subscribe<sensor_msgs::LaserScan>(
      "scan", 100, [&](const sensor_msgs::LaserScan::ConstPtr& m) {
        r.scans.push_back(scanFromMessage(*m));
        last_scan = ros::WallTime::now();
      });
  auto poses = [&](std::vector<Pose>* v) {
    return [v](const geometry_msgs::PoseStamped::ConstPtr& m) {
      v->push_back({m->header.stamp.toSec(), m->pose.position.x, m->pose.position.y,
                    quaternionToYaw(m->pose.orientation)});
    };
  };
  ros::Subscriber ego = nh.subscribe<geometry_msgs::PoseStamped>("ego_pose", 500, poses(&r.ego));
  ros::Subscriber red = nh.subscribe<geometry_msgs::PoseStamped>("red_pose", 500, poses(&r.red));
  ros::Subscriber box = nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
      "box_pose", 100, [&](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
        EXPECT_EQ(m->header.frame_id, "map");
        tracked[key(m->header.stamp)] = {m->pose.pose.position.x, m->pose.pose.position.y,
                                         quaternionToYaw(m->pose.pose.orientation)};
      });
  // Until 3 s (wall) after the last scan, or 90 s: the bag plays for about 18 s.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(90.0);
  while (ros::ok() && ros::WallTime::now() < give_up &&
         (r.scans.empty() || ros::WallTime::now() - last_scan < ros::WallDuration(3.0)))
    ros::WallDuration(0.01).sleep(), ros::spinOnce();
  ASSERT_FALSE(r.scans.empty())
      << "no scans: did the bag play? (../shared/data/real_rectangles/ beside the repository)";
  ASSERT_FALSE(r.ego.empty() || r.red.empty()) << "no motion capture poses";
  sortAndUnwrap(&r.ego);
  sortAndUnwrap(&r.red);

  int in_view = 0, detected = 0, false_poses = 0;
  std::vector<double> position, heading;  // [m], [deg]
  for (const Scan& scan : r.scans) {
    bool seen = false;
    const Eigen::Vector3d truth_now = truth(r, scan, kBeamDelay, &seen);
    in_view += seen;
    const auto t = tracked.find(std::lround(scan.stamp * 1000.0));
    if (t == tracked.end()) continue;
    // map -> laser frame: the laser's pose at the stamp (the scanning car's motion capture and
    // the mount static_frames publishes).
    const Pose l = laserAt(r, scan.stamp);
    const double c = std::cos(l.yaw), s = std::sin(l.yaw);
    const double dx = t->second.x() - l.x, dy = t->second.y() - l.y;
    const Eigen::Vector3d in_laser(c * dx + s * dy, -s * dx + c * dy, t->second.z() - l.yaw);
    const double err = (in_laser.head<2>() - truth_now.head<2>()).norm();
    if (err >= 0.25) {
      ++false_poses;
      continue;
    }
    detected += seen;
    double h = std::fmod(in_laser.z() - truth_now.z(), M_PI);
    if (h < 0) h += M_PI;
    position.push_back(err);
    heading.push_back(std::min(h, M_PI - h) * 180.0 / M_PI);
  }
  ASSERT_FALSE(position.empty()) << "no pose near the truth";
  const double pm = percentile(position, 0.5), p95 = percentile(position, 0.95);
  const double hm = percentile(heading, 0.5), h95 = percentile(heading, 0.95);
  std::printf(
      "real_tracking_replay: %zu scans (%d in the bag), %d in view, %zu poses, %d detected (%.1f "
      "%%), %d false; centre median %.1f mm p95 %.1f mm; heading median %.2f deg p95 %.2f deg\n",
      r.scans.size(), kScans, in_view, tracked.size(), detected, 100.0 * detected / in_view,
      false_poses, 1e3 * pm, 1e3 * p95, hm, h95);
  EXPECT_GE(r.scans.size(), static_cast<size_t>(kScans - 2)) << "scans lost in the replay";
  EXPECT_GE(detected, 0.9 * in_view);
  EXPECT_LE(false_poses, 0.01 * r.scans.size());
  EXPECT_LE(pm, 0.015);
  EXPECT_LE(hm, 1.5);
  EXPECT_LE(p95, 0.040);
  EXPECT_LE(h95, 5.0);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "real_tracking_replay_test");
  ros::NodeHandle nh;  // starts the node (and its sim-time clock subscription)
  return RUN_ALL_TESTS();
}
