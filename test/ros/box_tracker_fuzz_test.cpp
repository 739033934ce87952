// rostest (test/ros/box_tracker_fuzz.test): the box tracker node under a seeded stream of hostile
// LaserScans. The scans go out in batches smaller than the node's scan queue, each followed by a
// valid probe scan whose box_state says the node has taken the batch (messages on one connection
// arrive in order), so no scan is dropped unseen. Checked: every number the node publishes on
// box_pose, box_state and ~markers is finite; the node is still registered and connected at the
// end; and clean scans of a standing box are then tracked to the usual accuracy.
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../core/box_tracker_synthetic.h"
#include "point_push/BoxState.h"

namespace {

using point_push::BoxState;

constexpr double kPi = 3.14159265358979323846;
// The laser in odom (published here): away from the identity, so that a lost transform shows.
constexpr double kLaserX = 1.0, kLaserY = 2.0, kLaserYaw = 0.5;  // [m, m, rad]
const Eigen::Vector3d kBoxInLaser(1.0, 0.2, 0.3);  // [m, m, rad] inside the search region
constexpr double kBoxSide = 0.3;                   // [m] config/tracker.yaml's length and width
constexpr double kRangeNoise = 0.005;              // [m] as in box_tracker_node_test
constexpr int kBatch =
    8;  // hostile scans per probe: with the probe, within the node's 10-scan queue
constexpr double kScanPeriod = 1.0 / 40.0;  // [s] the stamps' step (config/tracker.yaml: 40 Hz)

/// What the node published, checked as it arrives.
struct Received {
  std::mutex mutex;
  std::set<ros::Time> state_stamps;
  std::map<ros::Time, geometry_msgs::PoseWithCovarianceStamped> poses;
  long states = 0, pose_count = 0, marker_arrays = 0, non_finite = 0;
  std::string first_non_finite;

  void check(bool finite, const std::string& what) {
    if (finite) return;
    if (non_finite++ == 0) first_non_finite = what;
  }
};

template <class Array>
bool allFinite(const Array& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}
bool finite(const geometry_msgs::Point& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}
bool finite(const geometry_msgs::Quaternion& q) {
  return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
}
bool finite(const geometry_msgs::Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

// --------------------------------------------------------------------------------------
// The hostile scans
// --------------------------------------------------------------------------------------
class HostileScans {
 public:
  HostileScans(unsigned seed, int max_beams) : rng_(seed), max_beams_(max_beams) {}

  /// A scan in the laser frame, stamped `stamp` unless the stamp is one of the corruptions: a
  /// clean UTM-30LX geometry, mostly with the box in it (so that tracks start, and the tracking
  /// code sees corrupted scans too), then one to three corruptions, a third of them of single
  /// ranges (which leave the scan valid).
  sensor_msgs::LaserScan next(const ros::Time& stamp) {
    point_push::Scan s = point_push::synthetic::emptyScan(0.0);
    if (coin(0.85)) {
      // Mostly where the search region finds it, sometimes anywhere near.
      const Eigen::Vector3d pose =
          coin(0.9) ? kBoxInLaser + Eigen::Vector3d(uniform(-0.05, 0.05), uniform(-0.05, 0.05),
                                                    uniform(-0.1, 0.1))
                    : Eigen::Vector3d(uniform(-5, 5), uniform(-5, 5), uniform(-kPi, kPi));
      point_push::synthetic::cast(s, point_push::synthetic::boxSides(pose, kBoxSide, kBoxSide),
                                  kRangeNoise, rng_);
    }
    sensor_msgs::LaserScan m;
    m.header.stamp = stamp;
    m.header.frame_id = "laser";
    point_push::scanToMessage(s, &m);
    m.scan_time = static_cast<float>(kScanPeriod);
    const int corruptions = 1 + static_cast<int>(rng_() % 3);
    for (int k = 0; k < corruptions; ++k) corrupt(m);
    return m;
  }

 private:
  bool coin(double p) { return std::bernoulli_distribution(p)(rng_); }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  template <class T>
  T pick(const std::vector<T>& options) {
    return options[rng_() % options.size()];
  }
  float special() {
    const float inf = std::numeric_limits<float>::infinity();
    return pick<float>({std::numeric_limits<float>::quiet_NaN(), inf, -inf, -1.0f, -1e30f, 0.0f,
                        1e30f, std::numeric_limits<float>::max(),
                        std::numeric_limits<float>::lowest(),
                        std::numeric_limits<float>::denorm_min(), 1e-30f, 31.0f,
                        static_cast<float>(uniform(0.0, 40.0))});
  }
  float badAngle() {
    const float inf = std::numeric_limits<float>::infinity();
    return pick<float>({std::numeric_limits<float>::quiet_NaN(), inf, -inf, 1e30f, -1e30f, 0.0f,
                        std::numeric_limits<float>::denorm_min(), 100.0f, -100.0f,
                        static_cast<float>(uniform(-10.0, 10.0))});
  }

  void corrupt(sensor_msgs::LaserScan& m) {
    const size_t n = m.ranges.size();
    switch (rng_() % 15) {
      case 0:  // a share of the beams invalid (NaN, inf, negative, huge, denormal, beyond limits)
      case 1:
      case 12:
      case 13:
      case 14: {
        const double share = pick<double>({0.001, 0.01, 0.1, 0.5, 1.0});
        for (float& r : m.ranges)
          if (coin(share)) r = special();
        break;
      }
      case 2:  // the ranges' count disagrees with the angles
        m.ranges.resize(std::uniform_int_distribution<size_t>(0, 2 * n + 2)(rng_), 1.0f);
        break;
      case 3:  // intensities of any count (sometimes the right one)
        m.intensities.assign(
            coin(0.3) ? m.ranges.size() : std::uniform_int_distribution<size_t>(0, 2 * n)(rng_),
            special());
        break;
      case 4:  // the increment zero, negative, non-finite, tiny or huge
        m.angle_increment = pick<float>({0.0f, -m.angle_increment, badAngle(), 1e-30f, 1e30f,
                                         -std::numeric_limits<float>::denorm_min()});
        break;
      case 5:  // the angle limits non-finite, huge, swapped
        if (coin(0.3)) {
          std::swap(m.angle_min, m.angle_max);
        } else {
          (coin(0.5) ? m.angle_min : m.angle_max) = badAngle();
        }
        break;
      case 6:  // range limits non-finite, negative, crossed, equal
        switch (rng_() % 5) {
          case 0:
            m.range_min = std::numeric_limits<float>::quiet_NaN();
            break;
          case 1:
            m.range_min = -1.0f;
            break;
          case 2:
            m.range_max = std::numeric_limits<float>::infinity();
            break;
          case 3:
            std::swap(m.range_min, m.range_max);
            break;
          default:
            m.range_min = m.range_max = pick<float>({0.0f, 1.0f, 1e38f});
            break;
        }
        break;
      case 7:  // empty, with or without matching angles
        m.ranges.clear();
        if (coin(0.5)) m.angle_max = m.angle_min;
        break;
      case 8: {  // up to max_beams beams, with the angles made to agree, over up to a full turn
        const int beams = std::uniform_int_distribution<int>(1, max_beams_)(rng_);
        const double fov = uniform(1e-3, 2.0 * kPi);
        m.angle_min = static_cast<float>(-0.5 * fov);
        m.angle_increment = static_cast<float>(beams > 1 ? fov / (beams - 1) : 0.01);
        m.angle_max = m.angle_min + static_cast<float>(beams - 1) * m.angle_increment;
        m.ranges.resize(static_cast<size_t>(beams));
        for (float& r : m.ranges)
          r = coin(0.9) ? static_cast<float>(uniform(0.1, 30.0)) : special();
        break;
      }
      case 9:  // frames the node has no transform for, or cannot name
        m.header.frame_id = pick<std::string>({"", "/laser", "no_such_laser", "laser laser",
                                               std::string(10000, 'x'), "odom", "\xff\xfe"});
        break;
      case 10:  // the other fields the tracker does not use, garbage
        m.scan_time = special();
        m.time_increment = special();
        break;
      default: {  // any stamp: 0, time going back, the end of ros::Time, unnormalised nanoseconds
        const uint32_t max = std::numeric_limits<uint32_t>::max();
        m.header.stamp.sec =
            pick<uint32_t>({0u, 1u, static_cast<uint32_t>(uniform(0.0, 3e9)), max});
        m.header.stamp.nsec = pick<uint32_t>({0u, static_cast<uint32_t>(uniform(0.0, 1e9)), max});
        break;
      }
    }
  }

  std::mt19937 rng_;
  int max_beams_;
};

/// A valid scan of the standing box, in the laser frame: the probe after each batch (it keeps a
/// track going, so that the hostile scans meet the tracking code too), and the clean scans after.
sensor_msgs::LaserScan boxScan(const ros::Time& stamp, std::mt19937& rng) {
  point_push::Scan s = point_push::synthetic::emptyScan(0.0);
  point_push::synthetic::cast(s, point_push::synthetic::boxSides(kBoxInLaser, kBoxSide, kBoxSide),
                              kRangeNoise, rng);
  sensor_msgs::LaserScan m;
  m.header.stamp = stamp;
  m.header.frame_id = "laser";
  point_push::scanToMessage(s, &m);
  return m;
}

bool waitFor(Received& received, const std::function<bool()>& done, double timeout) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::WallTime::now() < end) {
    {
      std::lock_guard<std::mutex> lock(received.mutex);
      if (done()) return true;
    }
    ros::WallDuration(0.001).sleep();
  }
  return false;
}

TEST(BoxTrackerFuzz, HostileScansLeaveTheNodeUpWithFiniteOutputAndStillTracking) {
  ros::NodeHandle nh, pnh("~");
  int seed = 0, scans = 0, max_beams = 0;
  double startup_timeout = 0.0, message_timeout = 0.0, position_tolerance = 0.0,
         heading_tolerance = 0.0;
  std::string node_name, markers_topic;
  ASSERT_TRUE(pnh.getParam("seed", seed) && pnh.getParam("scans", scans) &&
              pnh.getParam("max_beams", max_beams) &&
              pnh.getParam("startup_timeout", startup_timeout) &&
              pnh.getParam("message_timeout", message_timeout) &&
              pnh.getParam("position_tolerance", position_tolerance) &&
              pnh.getParam("heading_tolerance", heading_tolerance) &&
              pnh.getParam("node_name", node_name) && pnh.getParam("markers_topic", markers_topic))
      << "a <param> of box_tracker_fuzz.test is missing";

  tf2_ros::StaticTransformBroadcaster broadcaster;
  geometry_msgs::TransformStamped t;
  t.header.frame_id = "odom";
  t.child_frame_id = "laser";
  t.transform.translation.x = kLaserX;
  t.transform.translation.y = kLaserY;
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, kLaserYaw);
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  broadcaster.sendTransform(t);

  Received received;
  ros::Subscriber states =
      nh.subscribe<BoxState>("box_state", 1000, [&](const BoxState::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(received.mutex);
        ++received.states;
        received.state_stamps.insert(m->header.stamp);
        received.check(finite(m->pose) && finite(m->velocity) && allFinite(m->covariance) &&
                           std::isfinite(m->residual),
                       "box_state");
      });
  ros::Subscriber poses = nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
      "box_pose", 1000, [&](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(received.mutex);
        ++received.pose_count;
        received.poses[m->header.stamp] = *m;
        received.check(finite(m->pose.pose.position) && finite(m->pose.pose.orientation) &&
                           allFinite(m->pose.covariance),
                       "box_pose");
      });
  ros::Subscriber markers = nh.subscribe<visualization_msgs::MarkerArray>(
      markers_topic, 1000, [&](const visualization_msgs::MarkerArray::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(received.mutex);
        ++received.marker_arrays;
        for (const auto& marker : m->markers) {
          bool ok = finite(marker.pose.position) && finite(marker.pose.orientation) &&
                    std::isfinite(marker.scale.x) && std::isfinite(marker.scale.y) &&
                    std::isfinite(marker.scale.z);
          for (const auto& p : marker.points) ok = ok && finite(p);
          received.check(ok, "~markers (" + marker.ns + ")");
        }
      });
  ros::Publisher scan_pub = nh.advertise<sensor_msgs::LaserScan>("scan", 100);
  ASSERT_TRUE(waitFor(
      received,
      [&] {
        return scan_pub.getNumSubscribers() > 0 && states.getNumPublishers() > 0 &&
               poses.getNumPublishers() > 0 && markers.getNumPublishers() > 0;
      },
      startup_timeout))
      << "the tracker node's topics did not connect within " << startup_timeout << " s";

  // The scans' clock: increasing from 1000 s, except where a corruption sets the stamp.
  ros::Time clock(1000.0);
  const auto tick = [&] { return clock += ros::Duration(kScanPeriod); };
  // The probe, answered: every scan before it on this connection has been taken.
  std::mt19937 probe_rng(static_cast<unsigned>(seed) + 1);
  const auto probe = [&]() -> bool {
    const ros::Time stamp = tick();
    scan_pub.publish(boxScan(stamp, probe_rng));
    return waitFor(
        received, [&] { return received.state_stamps.count(stamp) > 0; }, message_timeout);
  };
  ASSERT_TRUE(probe()) << "no box_state for the first probe scan";

  HostileScans hostile(static_cast<unsigned>(seed), max_beams);
  const ros::WallTime start = ros::WallTime::now();
  for (int sent = 0; sent < scans;) {
    for (int k = 0; k < kBatch && sent < scans; ++k, ++sent) scan_pub.publish(hostile.next(tick()));
    ASSERT_TRUE(probe()) << "no box_state for the probe after hostile scan " << sent << " (seed "
                         << seed << "): the node died or hangs";
  }
  const double fuzz_seconds = (ros::WallTime::now() - start).toSec();
  long fuzz_poses = 0;
  {
    std::lock_guard<std::mutex> lock(received.mutex);
    fuzz_poses = received.pose_count;
  }

  // Still up: registered, and the connections it had are still there.
  std::vector<std::string> nodes;
  ASSERT_TRUE(ros::master::getNodes(nodes));
  EXPECT_NE(std::find(nodes.begin(), nodes.end(), node_name), nodes.end())
      << node_name << " is gone";
  EXPECT_GT(scan_pub.getNumSubscribers(), 0u);

  // Clean scans of a standing box after the fuzz: tracked (a stamp that went back resets the
  // track; the confirmation needs a few scans) to the usual accuracy.
  ros::Time last;
  for (int k = 0; k < 20; ++k) {
    scan_pub.publish(boxScan(last = tick(), probe_rng));
    ros::WallDuration(kScanPeriod).sleep();  // the node's queue is 10 scans
  }
  ASSERT_TRUE(waitFor(
      received, [&] { return received.poses.count(last) > 0; }, message_timeout))
      << "no box_pose for clean scans of the box after the fuzz";

  std::lock_guard<std::mutex> lock(received.mutex);
  EXPECT_EQ(received.non_finite, 0) << "non-finite output, first on " << received.first_non_finite;
  const auto& p = received.poses.at(last).pose.pose;
  const Eigen::Vector2d truth =
      Eigen::Vector2d(kLaserX, kLaserY) + Eigen::Rotation2Dd(kLaserYaw) * kBoxInLaser.head<2>();
  EXPECT_LT(std::hypot(p.position.x - truth.x(), p.position.y - truth.y()), position_tolerance);
  const double yaw = 2.0 * std::atan2(p.orientation.z, p.orientation.w);
  // A square's heading is known modulo pi/2.
  EXPECT_LT(std::abs(std::remainder(yaw - (kLaserYaw + kBoxInLaser.z()), kPi / 2)),
            heading_tolerance);
  std::cout << scans << " hostile scans (seed " << seed << ") in " << fuzz_seconds
            << " s: " << received.states << " box_state, " << fuzz_poses << " box_pose, "
            << received.marker_arrays << " ~markers (with the clean scans after)" << std::endl;
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "box_tracker_fuzz_test");
  ros::NodeHandle keep_node_up;  // the node shuts down when its last NodeHandle goes
  ros::AsyncSpinner spinner(1);  // the subscriptions' callbacks while the test publishes or waits
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
