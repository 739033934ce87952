// rostest (test/ros/box_tracker_node.test): the box tracker node started by its own launch file.
// This node publishes the static transform odom -> laser and synthetic scans of a standing box
// (test/core/box_tracker_synthetic.h, fixed seeds), and checks what comes out: the pose in the
// fixed frame (a), refused and empty scans publishing no pose while the node goes on (b), LOST
// after lost_timeout (c), no pose but a box_state in the scan's frame without a transform, and
// the parameters the launch file put on the master. Expected values and tolerances are <param>s
// of the .test file. The frame maths (toFixedFrame) is tested first, without the node, against
// hand-computed transforms.
#include "point_push/ros/box_tracker_node.h"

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
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "../core/box_tracker_synthetic.h"
#include "point_push/BoxState.h"
#include "point_push/ros/parameters.h"

namespace {

using point_push::BoxState;
using point_push::BoxTrackerNodeParams;
using point_push::BoxTrackerParams;
using point_push::FixedFrameEstimate;
using point_push::Scan;
using point_push::TrackEstimate;

constexpr double kPi = 3.14159265358979323846;

tf2::Transform pose3d(double x, double y, double yaw, double roll = 0.0) {
  tf2::Quaternion q;
  q.setRPY(roll, 0.0, yaw);
  return tf2::Transform(q, tf2::Vector3(x, y, 0.0));
}

Eigen::Matrix2d rotation(double angle) { return Eigen::Rotation2Dd(angle).toRotationMatrix(); }

TrackEstimate trackedAt(const Eigen::Vector3d& pose, const Eigen::Vector3d& velocity) {
  TrackEstimate e;
  e.status = point_push::TrackStatus::TRACKING;
  e.has_pose = true;
  e.pose = pose;
  e.velocity = velocity;
  // A full, anisotropic covariance, so that a rotation of it shows (an isotropic one would not).
  e.covariance << 4e-4, 1e-4, 2e-5, 1e-4, 1e-4, -1e-5, 2e-5, -1e-5, 9e-4;
  return e;
}

// --------------------------------------------------------------------------------------
// Frame maths (no node). Tolerance 1e-12: the same double arithmetic computed another way
// (Eigen 2-D rotations by hand) agrees to rounding.
// --------------------------------------------------------------------------------------
TEST(ToFixedFrame, StandingUprightLaserRotatesPoseCovarianceAndVelocity) {
  const double yaw = 0.5;
  const tf2::Transform t = pose3d(1.0, 2.0, yaw);
  const TrackEstimate e = trackedAt({1.0, 0.2, 0.3}, {0.1, -0.05, 0.2});
  const FixedFrameEstimate f = point_push::toFixedFrame(e, t, t, 0.05);

  const Eigen::Vector2d centre = Eigen::Vector2d(1.0, 2.0) + rotation(yaw) * e.pose.head<2>();
  EXPECT_NEAR((f.pose.head<2>() - centre).norm(), 0.0, 1e-12);
  EXPECT_NEAR(f.pose.z(), yaw + 0.3, 1e-12);
  Eigen::Matrix3d j = Eigen::Matrix3d::Identity();
  j.topLeftCorner<2, 2>() = rotation(yaw);
  EXPECT_NEAR((f.covariance - j * e.covariance * j.transpose()).norm(), 0.0, 1e-12);
  EXPECT_GT(std::abs(f.covariance(0, 1) - e.covariance(0, 1)), 1e-5);  // it did rotate
  // A laser standing still adds no motion of its own: the relative velocity, rotated.
  EXPECT_NEAR((f.velocity - j * e.velocity).norm(), 0.0, 1e-12);
}

TEST(ToFixedFrame, UpsideDownLaserMirrorsY) {
  // Rolled by pi: the laser's y axis points right in the fixed frame and its theta counts the
  // other way (the core expects counter-clockwise beams, so such a scan was flipped upstream).
  const double yaw = 0.5;
  const tf2::Transform t = pose3d(1.0, 2.0, yaw, kPi);
  const TrackEstimate e = trackedAt({1.0, 0.2, 0.3}, {0.1, -0.05, 0.2});
  const FixedFrameEstimate f = point_push::toFixedFrame(e, t, t, 0.05);
  const Eigen::Vector2d mirrored(1.0, -0.2);
  EXPECT_NEAR((f.pose.head<2>() - (Eigen::Vector2d(1.0, 2.0) + rotation(yaw) * mirrored)).norm(),
              0.0, 1e-12);
  EXPECT_NEAR(f.pose.z(), yaw - 0.3, 1e-12);
  EXPECT_NEAR(f.velocity.z(), -0.2, 1e-12);
}

TEST(ToFixedFrame, BoxStandingStillHasZeroVelocityWhileTheLaserMoves) {
  // The laser turns at w about its own origin while that moves at u (a robot driving a curve);
  // the box stands at b in the fixed frame. In the laser's frame it then moves at
  // dp/dt = -w J p - R^T u (J the 90 deg rotation), dtheta/dt = -w, and the node must add the
  // laser's motion back: the box's velocity in the fixed frame is zero.
  const double w = 0.4, h = 0.05, t_now = 2.0;  // [rad/s], [s], [s]
  const Eigen::Vector2d u(0.3, -0.1), o0(1.0, 2.0), b(2.0, 2.5);
  auto origin = [&](double t) { return o0 + u * t; };
  auto yaw = [&](double t) { return 0.5 + w * t; };
  const Eigen::Vector2d p = rotation(-yaw(t_now)) * (b - origin(t_now));
  Eigen::Matrix2d j90;
  j90 << 0, -1, 1, 0;
  const Eigen::Vector2d dp = -w * j90 * p - rotation(-yaw(t_now)) * u;
  const TrackEstimate e = trackedAt({p.x(), p.y(), 0.1}, {dp.x(), dp.y(), -w});
  const FixedFrameEstimate f = point_push::toFixedFrame(
      e, pose3d(origin(t_now).x(), origin(t_now).y(), yaw(t_now)),
      pose3d(origin(t_now - h).x(), origin(t_now - h).y(), yaw(t_now - h)), h);
  EXPECT_NEAR((f.pose.head<2>() - b).norm(), 0.0, 1e-12);
  // The laser's turn is differenced over h: the chord instead of the arc, w^2 h r / 2 off
  // (header; 1 % for the next order); its translation and yaw rate are exact.
  const double bound = 1.01 * w * w * h * p.norm() / 2.0;  // [m/s] 3.3 mm/s here
  EXPECT_LT(f.velocity.head<2>().norm(), bound);
  EXPECT_NEAR(f.velocity.z(), 0.0, 1e-12);
  // Only rotating the relative velocity (leaving out the laser's motion) would be far outside.
  EXPECT_GT(e.velocity.head<2>().norm(), 10.0 * bound);
}

TEST(PoseMessages, CovarianceLayoutAndZeroPoseWithoutTrack) {
  const tf2::Transform t = pose3d(1.0, 2.0, 0.5);
  const TrackEstimate e = trackedAt({1.0, 0.2, 0.3}, {0.1, -0.05, 0.2});
  const FixedFrameEstimate f = point_push::toFixedFrame(e, t, t, 0.05);
  const auto pose = point_push::toPoseMsg(f, "odom", ros::Time(12.5));
  EXPECT_EQ(pose.header.frame_id, "odom");
  EXPECT_EQ(pose.header.stamp, ros::Time(12.5));
  // 6 x 6 row-major over (x, y, z, roll, pitch, yaw).
  EXPECT_EQ(pose.pose.covariance[0], f.covariance(0, 0));
  EXPECT_EQ(pose.pose.covariance[1], f.covariance(0, 1));
  EXPECT_EQ(pose.pose.covariance[5], f.covariance(0, 2));
  EXPECT_EQ(pose.pose.covariance[30], f.covariance(2, 0));
  EXPECT_EQ(pose.pose.covariance[35], f.covariance(2, 2));
  for (int i : {2, 3, 4}) EXPECT_EQ(pose.pose.covariance[7 * i], point_push::kUnestimatedVariance);
  EXPECT_EQ(pose.pose.covariance[2], 0.0);
  const auto& q = pose.pose.pose.orientation;
  EXPECT_NEAR(2.0 * std::atan2(q.z, q.w), f.pose.z(), 1e-12);

  TrackEstimate lost;
  lost.status = point_push::TrackStatus::LOST;
  const BoxState state = point_push::toBoxStateMsg(lost, nullptr, "odom", ros::Time(3.0));
  EXPECT_EQ(state.status, BoxState::LOST);
  EXPECT_EQ(state.pose.x, 0.0);
  EXPECT_EQ(state.pose.theta, 0.0);
  EXPECT_EQ(state.covariance[0], 0.0);
}

// --------------------------------------------------------------------------------------
// The node
// --------------------------------------------------------------------------------------
const Eigen::Vector3d kBoxInLaser(1.0, 0.2, 0.3);  // [m, m, rad] inside the search region
constexpr double kBoxSide = 0.3;                   // [m] config/tracker.yaml's length and width
constexpr double kRangeNoise = 0.005;              // [m] as in the core's accuracy tests

double angleModulo(double a, double period) { return std::remainder(a, period); }

class BoxTrackerNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ros::NodeHandle pnh("~");
    for (const auto& [name, value] :
         {std::pair<const char*, double*>{"startup_timeout", &startup_timeout_},
          {"message_timeout", &message_timeout_},
          {"laser_x", &laser_x_},
          {"laser_y", &laser_y_},
          {"laser_yaw", &laser_yaw_},
          {"scan_rate", &scan_rate_},
          {"position_tolerance", &position_tolerance_},
          {"heading_tolerance", &heading_tolerance_},
          {"lost_timeout", &lost_timeout_}}) {
      ASSERT_TRUE(pnh.getParam(name, *value)) << "missing <param name=\"" << name << "\">";
    }
    for (const auto& [name, value] :
         {std::pair<const char*, std::string*>{"node_namespace", &node_namespace_},
          {"markers_topic", &markers_topic_},
          {"fixed_frame", &fixed_frame_},
          {"laser_frame", &laser_frame_}}) {
      ASSERT_TRUE(pnh.getParam(name, *value)) << "missing <param name=\"" << name << "\">";
    }
    period_ = ros::Duration(1.0 / scan_rate_);

    // The laser in odom, latched on /tf_static (once for the whole run).
    if (!broadcaster_) {
      broadcaster_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
      geometry_msgs::TransformStamped t;
      t.header.stamp = ros::Time::now();
      t.header.frame_id = fixed_frame_;
      t.child_frame_id = laser_frame_;
      t.transform.translation.x = laser_x_;
      t.transform.translation.y = laser_y_;
      tf2::Quaternion q;
      q.setRPY(0.0, 0.0, laser_yaw_);
      t.transform.rotation.x = q.x();
      t.transform.rotation.y = q.y();
      t.transform.rotation.z = q.z();
      t.transform.rotation.w = q.w();
      broadcaster_->sendTransform(t);
    }

    scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 100);
    pose_sub_ = nh_.subscribe("box_pose", 100, &BoxTrackerNodeTest::onPose, this);
    state_sub_ = nh_.subscribe("box_state", 100, &BoxTrackerNodeTest::onState, this);
    marker_sub_ = nh_.subscribe(markers_topic_, 100, &BoxTrackerNodeTest::onMarkers, this);
    ASSERT_TRUE(waitFor(
        [&] {
          return scan_pub_.getNumSubscribers() > 0 && pose_sub_.getNumPublishers() > 0 &&
                 state_sub_.getNumPublishers() > 0 && marker_sub_.getNumPublishers() > 0;
        },
        startup_timeout_))
        << "the tracker node's topics did not connect within " << startup_timeout_ << " s";
  }

  void onPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    poses_[m->header.stamp] = *m;
  }
  void onState(const BoxState::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    states_[m->header.stamp] = *m;
  }
  void onMarkers(const visualization_msgs::MarkerArray::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    markers_.push_back(*m);
  }

  /// Polls `done` (under the lock) every 10 ms for up to `timeout` [s].
  bool waitFor(const std::function<bool()>& done, double timeout) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::WallTime::now() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (done()) return true;
      }
      ros::WallDuration(0.01).sleep();
    }
    return false;
  }

  sensor_msgs::LaserScan toMsg(const Scan& s) const {
    sensor_msgs::LaserScan m;
    m.header.frame_id = laser_frame_;
    point_push::scanToMessage(s, &m);
    m.scan_time = period_.toSec();
    return m;
  }
  sensor_msgs::LaserScan boxScan() {
    Scan s = point_push::synthetic::emptyScan(0.0);
    point_push::synthetic::cast(s, point_push::synthetic::boxSides(kBoxInLaser, kBoxSide, kBoxSide),
                                kRangeNoise, rng_);
    return toMsg(s);
  }
  /// Nothing within range_max: every beam +inf (REP 117), the box out of view.
  sensor_msgs::LaserScan emptyScan() const { return toMsg(point_push::synthetic::emptyScan(0.0)); }

  /// Publishes count scans make(k) at scan_rate, stamped start + k / scan_rate (start after every
  /// stamp used so far, so the tracker never sees time go back and reset); returns the stamps.
  std::vector<ros::Time> publishScans(int count,
                                      const std::function<sensor_msgs::LaserScan(int)>& make) {
    const ros::Time start = std::max(ros::Time::now(), last_stamp_ + period_);
    std::vector<ros::Time> stamps;
    ros::WallRate rate(scan_rate_);
    for (int k = 0; k < count; ++k) {
      sensor_msgs::LaserScan m = make(k);
      m.header.stamp = start + ros::Duration(k * period_.toSec());
      stamps.push_back(m.header.stamp);
      scan_pub_.publish(m);
      rate.sleep();
    }
    last_stamp_ = stamps.back();
    return stamps;
  }

  /// Waits for the node's box_state (and, with `pose`, box_pose) on the scan stamped `stamp`,
  /// then a little longer, so that messages on the other topics for earlier scans are in too.
  bool waitForOutput(const ros::Time& stamp, bool pose) {
    const bool arrived =
        waitFor([&] { return states_.count(stamp) > 0 && (!pose || poses_.count(stamp) > 0); },
                message_timeout_);
    ros::WallDuration(0.2).sleep();
    return arrived;
  }

  /// Good scans until the node reports the box (the first scans may go before its tf listener
  /// has the transform, and a track needs confirm_detections scans).
  void startTracking() {
    const std::vector<ros::Time> stamps = publishScans(20, [&](int) { return boxScan(); });
    ASSERT_TRUE(waitForOutput(stamps.back(), true))
        << "no box_pose for a scan of a standing box after " << message_timeout_ << " s";
  }

  /// The box's true pose in the fixed frame.
  Eigen::Vector3d truthInFixedFrame() const {
    const Eigen::Vector2d c =
        Eigen::Vector2d(laser_x_, laser_y_) + rotation(laser_yaw_) * kBoxInLaser.head<2>();
    return {c.x(), c.y(), laser_yaw_ + kBoxInLaser.z()};
  }

  ros::NodeHandle nh_;
  ros::Publisher scan_pub_;
  ros::Subscriber pose_sub_, state_sub_, marker_sub_;
  std::mutex mutex_;
  std::map<ros::Time, geometry_msgs::PoseWithCovarianceStamped> poses_;
  std::map<ros::Time, BoxState> states_;
  std::vector<visualization_msgs::MarkerArray> markers_;
  std::mt19937 rng_{20240611};

  double startup_timeout_ = 0.0, message_timeout_ = 0.0;       // [s]
  double laser_x_ = 0.0, laser_y_ = 0.0, laser_yaw_ = 0.0;     // [m, m, rad]
  double scan_rate_ = 0.0;                                     // [Hz]
  double position_tolerance_ = 0.0, heading_tolerance_ = 0.0;  // [m], [rad]
  double lost_timeout_ = 0.0;                                  // [s]
  ros::Duration period_;
  std::string node_namespace_, markers_topic_, fixed_frame_, laser_frame_;

  static std::unique_ptr<tf2_ros::StaticTransformBroadcaster> broadcaster_;
  static ros::Time last_stamp_;
};

std::unique_ptr<tf2_ros::StaticTransformBroadcaster> BoxTrackerNodeTest::broadcaster_;
ros::Time BoxTrackerNodeTest::last_stamp_;

// (a)
TEST_F(BoxTrackerNodeTest, StandingBoxGivesItsPoseInTheFixedFrame) {
  const std::vector<ros::Time> stamps = publishScans(40, [&](int) { return boxScan(); });
  ASSERT_TRUE(waitForOutput(stamps.back(), true))
      << "no box_pose for the last of 40 scans of a standing box";
  std::lock_guard<std::mutex> lock(mutex_);
  const Eigen::Vector3d truth = truthInFixedFrame();
  const auto& pose = poses_.at(stamps.back());
  EXPECT_EQ(pose.header.frame_id, fixed_frame_);
  const auto& p = pose.pose.pose;
  EXPECT_LT(std::hypot(p.position.x - truth.x(), p.position.y - truth.y()), position_tolerance_)
      << "box_pose (" << p.position.x << ", " << p.position.y << "), truth (" << truth.x() << ", "
      << truth.y() << ")";
  // A square's heading is known modulo pi/2.
  const double yaw = 2.0 * std::atan2(p.orientation.z, p.orientation.w);
  EXPECT_LT(std::abs(angleModulo(yaw - truth.z(), kPi / 2)), heading_tolerance_) << yaw;
  EXPECT_GT(pose.pose.covariance[0], 0.0);
  EXPECT_EQ(pose.pose.covariance[14], point_push::kUnestimatedVariance);

  // box_state on the same scan says the same, and box_pose came exactly for the TRACKING states.
  const BoxState& state = states_.at(stamps.back());
  EXPECT_EQ(state.header.frame_id, fixed_frame_);
  EXPECT_EQ(state.status, BoxState::TRACKING);
  EXPECT_TRUE(state.matched);
  EXPECT_EQ(state.pose.x, p.position.x);
  EXPECT_EQ(state.pose.y, p.position.y);
  EXPECT_NEAR(angleModulo(state.pose.theta - yaw, 2 * kPi), 0.0, 1e-9);
  EXPECT_EQ(state.covariance[0], pose.pose.covariance[0]);
  EXPECT_EQ(state.covariance[8], pose.pose.covariance[35]);
  // [m/s], [rad/s]: a standing box; the filter's velocity after 1 s of 5 mm noise is a few cm/s
  // at most (1 cm / 1 s would be a consistent drift of the whole track).
  EXPECT_LT(std::hypot(state.velocity.x, state.velocity.y), 0.05);
  int tracking = 0;
  for (const ros::Time& t : stamps) {
    const auto s = states_.find(t);
    if (s != states_.end() && s->second.status == BoxState::TRACKING) ++tracking;
    const bool tracked = s != states_.end() && s->second.status == BoxState::TRACKING;
    EXPECT_EQ(poses_.count(t), tracked ? 1u : 0u) << "stamp " << t;
  }
  EXPECT_GE(tracking, 30);  // all but the warm-up scans

  // ~markers: the footprint around the pose, in the fixed frame, green (matched).
  ASSERT_FALSE(markers_.empty());
  const auto& last = markers_.back().markers;
  ASSERT_EQ(last.size(), 3u);
  EXPECT_EQ(last[0].ns, "footprint");
  EXPECT_EQ(last[0].header.frame_id, fixed_frame_);
  EXPECT_EQ(last[0].header.stamp, stamps.back());
  ASSERT_EQ(last[0].points.size(), 5u);
  double cx = 0.0, cy = 0.0;
  for (int i = 0; i < 4; ++i) {
    cx += last[0].points[i].x / 4;
    cy += last[0].points[i].y / 4;
  }
  EXPECT_NEAR(cx, p.position.x, 1e-9);
  EXPECT_NEAR(cy, p.position.y, 1e-9);
  EXPECT_GT(last[0].color.g, 0.5f);
  EXPECT_LT(last[0].color.r, 0.5f);
}

// (b) Refused scans: each spoils a scan that shows the box, so a node that tracked it anyway
// would publish a pose. Each kind is sent five times in a row (a repeated bad scan must not get
// through either).
TEST_F(BoxTrackerNodeTest, RefusedScansPublishNothingAndKeepTheTrack) {
  startTracking();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<std::pair<const char*, std::function<void(sensor_msgs::LaserScan&)>>> kinds = {
      {"zero angle_increment", [](sensor_msgs::LaserScan& m) { m.angle_increment = 0.0f; }},
      {"negative angle_increment",
       [](sensor_msgs::LaserScan& m) { m.angle_increment = -m.angle_increment; }},
      {"NaN angle_min", [nan](sensor_msgs::LaserScan& m) { m.angle_min = nan; }},
      {"one range short of the angles", [](sensor_msgs::LaserScan& m) { m.ranges.pop_back(); }},
      {"angle_max not the last beam's", [](sensor_msgs::LaserScan& m) { m.angle_max = 0.0f; }},
      {"intensities not one per range",
       [](sensor_msgs::LaserScan& m) { m.intensities.assign(m.ranges.size() / 2, 1.0f); }},
      {"range_max below range_min", [](sensor_msgs::LaserScan& m) { m.range_max = 0.05f; }},
      {"no ranges", [](sensor_msgs::LaserScan& m) {
         m.ranges.clear();
         m.angle_max = m.angle_min;
       }}};
  constexpr int kRepeats = 5;
  const std::vector<ros::Time> refused =
      publishScans(static_cast<int>(kinds.size()) * kRepeats, [&](int k) {
        sensor_msgs::LaserScan m = boxScan();
        kinds[k / kRepeats].second(m);
        return m;
      });
  // The track was left as it was (refused scans are as good as not received): the first good
  // scan after them, 1 s later, is matched and TRACKING at once.
  const std::vector<ros::Time> after = publishScans(1, [&](int) { return boxScan(); });
  ASSERT_TRUE(waitForOutput(after.back(), true))
      << "no box_pose for the good scan after the refused ones (node dead or track reset?)";
  std::lock_guard<std::mutex> lock(mutex_);
  EXPECT_TRUE(states_.at(after.back()).matched);
  for (size_t k = 0; k < refused.size(); ++k) {
    SCOPED_TRACE(kinds[k / kRepeats].first);
    EXPECT_EQ(poses_.count(refused[k]), 0u);
    EXPECT_EQ(states_.count(refused[k]), 0u);
    for (const auto& array : markers_)
      for (const auto& m : array.markers) EXPECT_NE(m.header.stamp, refused[k]);
  }
}

// (b) Scans without a single valid return are valid scans of nothing (REP 117: NaN a measurement
// error, -inf too close, and out-of-limits values are skipped one by one): box_state SEARCHING for
// each, never a pose, and the node goes on to find the box.
TEST_F(BoxTrackerNodeTest, ScansWithoutValidReturnsGiveNoPoseAndTheNodeGoesOn) {
  // No track to coast on: nothing in view for longer than lost_timeout (LOST, then SEARCHING).
  publishScans(static_cast<int>(std::ceil(2.0 * lost_timeout_ * scan_rate_)),
               [&](int) { return emptyScan(); });
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<std::pair<const char*, float>> kinds = {
      {"NaN everywhere", std::numeric_limits<float>::quiet_NaN()},
      {"+inf everywhere", inf},
      {"-inf everywhere", -inf},
      {"negative everywhere", -1.0f},
      {"0 everywhere (no echo)", 0.0f},
      {"beyond range_max everywhere", 1000.0f}};
  constexpr int kRepeats = 5;
  const std::vector<ros::Time> empty =
      publishScans(static_cast<int>(kinds.size()) * kRepeats, [&](int k) {
        sensor_msgs::LaserScan m = emptyScan();
        std::fill(m.ranges.begin(), m.ranges.end(), kinds[k / kRepeats].second);
        return m;
      });
  const std::vector<ros::Time> good = publishScans(10, [&](int) { return boxScan(); });
  ASSERT_TRUE(waitForOutput(good.back(), true)) << "no box_pose for the box after the empty scans";
  std::lock_guard<std::mutex> lock(mutex_);
  for (size_t k = 0; k < empty.size(); ++k) {
    SCOPED_TRACE(kinds[k / kRepeats].first);
    ASSERT_EQ(states_.count(empty[k]), 1u) << "no box_state for an accepted scan";
    EXPECT_EQ(states_.at(empty[k]).status, BoxState::SEARCHING);
    EXPECT_EQ(poses_.count(empty[k]), 0u);
  }
}

// (c) The box leaves view: predicted (TRACKING, not matched) until lost_timeout after the last
// scan that saw it, LOST on the first scan at or past that (within one scan period: the scans
// are that far apart), SEARCHING after it, and the markers deleted.
TEST_F(BoxTrackerNodeTest, BoxLeavingViewIsLostAfterLostTimeout) {
  startTracking();
  ros::Time seen;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    seen = states_.rbegin()->first;
    ASSERT_TRUE(states_.rbegin()->second.matched);
  }
  const std::vector<ros::Time> gone =
      publishScans(static_cast<int>(std::ceil(2.0 * lost_timeout_ * scan_rate_)),
                   [&](int) { return emptyScan(); });
  ASSERT_TRUE(waitForOutput(gone.back(), false));
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<ros::Time> lost;
  for (const ros::Time& t : gone) {
    ASSERT_EQ(states_.count(t), 1u)
        << "no box_state for the scan at " << (t - seen).toSec() << " s";
    const BoxState& s = states_.at(t);
    const double since = (t - seen).toSec();
    if (!lost && since < lost_timeout_ - 1e-6) {  // 1 us: ros::Time's ns rounding of the stamps
      EXPECT_EQ(s.status, BoxState::TRACKING) << since << " s after the last sight";
      EXPECT_FALSE(s.matched);
      EXPECT_EQ(poses_.count(t), 1u) << "no predicted box_pose " << since << " s after";
    } else if (!lost) {
      EXPECT_EQ(s.status, BoxState::LOST) << since << " s after the last sight";
      EXPECT_LE(since, lost_timeout_ + period_.toSec() + 1e-6);
      EXPECT_EQ(poses_.count(t), 0u);
      EXPECT_EQ(s.pose.x, 0.0);  // no pose to report
      lost = t;
    } else {
      EXPECT_EQ(s.status, BoxState::SEARCHING) << since << " s after the last sight";
      EXPECT_EQ(poses_.count(t), 0u);
    }
  }
  ASSERT_TRUE(lost) << "never LOST";
  // The LOST box drawn red, then deleted once the search starts again.
  bool red = false, deleted = false;
  for (const auto& array : markers_) {
    if (array.markers.empty()) continue;
    const auto& m = array.markers.front();
    if (m.header.stamp == *lost) red = m.color.r > 0.5f && m.color.g < 0.5f;
    if (m.header.stamp > *lost)
      deleted = deleted || m.action == visualization_msgs::Marker::DELETEALL;
  }
  EXPECT_TRUE(red);
  EXPECT_TRUE(deleted);
}

// No transform from the scan's frame: the tracker runs, but no box_pose is published (the
// controller must not act on a pose it cannot place) and no markers; box_state still comes for
// every scan, TRACKING, in the scan's own frame (its header says so) with the pose the tracker
// has there.
TEST_F(BoxTrackerNodeTest, ScansFromAFrameWithoutTransformGiveAStateInTheScansFrame) {
  startTracking();
  // 8 scans: each waits transform_timeout (50 ms) in the node; well inside its 10-scan queue.
  const std::vector<ros::Time> unknown = publishScans(8, [&](int) {
    sensor_msgs::LaserScan m = boxScan();
    m.header.frame_id = "no_such_laser";
    return m;
  });
  const std::vector<ros::Time> good = publishScans(1, [&](int) { return boxScan(); });
  ASSERT_TRUE(waitForOutput(good.back(), true)) << "no box_pose after the unknown-frame scans";
  std::lock_guard<std::mutex> lock(mutex_);
  for (const ros::Time& t : unknown) {
    EXPECT_EQ(poses_.count(t), 0u);
    for (const auto& array : markers_)
      for (const auto& m : array.markers) EXPECT_NE(m.header.stamp, t);
    ASSERT_EQ(states_.count(t), 1u) << "no box_state for an accepted scan without a transform";
    const BoxState& s = states_.at(t);
    EXPECT_EQ(s.header.frame_id, "no_such_laser");
    EXPECT_EQ(s.status, BoxState::TRACKING);
    EXPECT_TRUE(s.matched);
    // The same tolerances as in the fixed frame: the tracker's own estimate, untransformed.
    EXPECT_LT(std::hypot(s.pose.x - kBoxInLaser.x(), s.pose.y - kBoxInLaser.y()),
              position_tolerance_);
    EXPECT_LT(std::abs(angleModulo(s.pose.theta - kBoxInLaser.z(), kPi / 2)), heading_tolerance_);
    EXPECT_GT(s.covariance[0], 0.0);
  }
  // The good scan after them is back in the fixed frame.
  EXPECT_EQ(states_.at(good.back()).header.frame_id, fixed_frame_);
}

// The launch file loaded config/tracker.yaml: every parameter is there, and its values are the
// core's defaults (config/tracker.yaml says so; the defaults live in box_tracker.h only).
TEST_F(BoxTrackerNodeTest, LaunchedParametersAreCompleteAndTheCoreDefaults) {
  const ros::NodeHandle node(node_namespace_);
  BoxTrackerNodeParams read;
  // Start from values no parameter has, so that one the YAML lacks shows as a mismatch.
  BoxTrackerParams& t = read.tracker;
  for (double* v : {&t.length,
                    &t.width,
                    &t.length_tolerance,
                    &t.width_tolerance,
                    &t.corner_radius,
                    &t.min_return_fraction,
                    &t.side_tolerance,
                    &t.corner_angle_tolerance,
                    &t.outline_tolerance,
                    &t.max_fit_rms,
                    &t.breakpoint_lambda,
                    &t.range_sigma,
                    &t.split_distance,
                    &t.search_x_min,
                    &t.search_x_max,
                    &t.search_y_min,
                    &t.search_y_max,
                    &t.gate_distance,
                    &t.gate_angle,
                    &t.lost_timeout,
                    &t.accel_sigma,
                    &t.angular_accel_sigma,
                    &t.measurement_sigma_xy,
                    &t.measurement_sigma_theta,
                    &t.heading_huber,
                    &t.initial_speed_sigma,
                    &t.initial_angular_speed_sigma,
                    &read.transform_timeout,
                    &read.frame_velocity_interval,
                    &read.marker_lifetime})
    *v = -12345.0;
  t.min_segment_points = t.confirm_detections = -12345;
  read.fixed_frame = "unset";
  // readParameters validates too: -12345 left anywhere is refused, naming it.
  ASSERT_EQ(point_push::readParameters(node, &read), "");
  const BoxTrackerNodeParams d;
  const BoxTrackerParams& c = d.tracker;
  EXPECT_DOUBLE_EQ(t.length, c.length);
  EXPECT_DOUBLE_EQ(t.width, c.width);
  EXPECT_DOUBLE_EQ(t.length_tolerance, c.length_tolerance);
  EXPECT_DOUBLE_EQ(t.width_tolerance, c.width_tolerance);
  EXPECT_DOUBLE_EQ(t.corner_radius, c.corner_radius);
  EXPECT_DOUBLE_EQ(t.min_return_fraction, c.min_return_fraction);
  EXPECT_DOUBLE_EQ(t.side_tolerance, c.side_tolerance);
  EXPECT_DOUBLE_EQ(t.corner_angle_tolerance, c.corner_angle_tolerance);
  EXPECT_DOUBLE_EQ(t.outline_tolerance, c.outline_tolerance);
  EXPECT_DOUBLE_EQ(t.max_fit_rms, c.max_fit_rms);
  EXPECT_DOUBLE_EQ(t.breakpoint_lambda, c.breakpoint_lambda);
  EXPECT_DOUBLE_EQ(t.range_sigma, c.range_sigma);
  EXPECT_DOUBLE_EQ(t.split_distance, c.split_distance);
  EXPECT_EQ(t.min_segment_points, c.min_segment_points);
  EXPECT_DOUBLE_EQ(t.search_x_min, c.search_x_min);
  EXPECT_DOUBLE_EQ(t.search_x_max, c.search_x_max);
  EXPECT_DOUBLE_EQ(t.search_y_min, c.search_y_min);
  EXPECT_DOUBLE_EQ(t.search_y_max, c.search_y_max);
  EXPECT_DOUBLE_EQ(t.gate_distance, c.gate_distance);
  EXPECT_DOUBLE_EQ(t.gate_angle, c.gate_angle);
  EXPECT_DOUBLE_EQ(t.lost_timeout, c.lost_timeout);
  EXPECT_EQ(t.confirm_detections, c.confirm_detections);
  EXPECT_DOUBLE_EQ(t.accel_sigma, c.accel_sigma);
  EXPECT_DOUBLE_EQ(t.angular_accel_sigma, c.angular_accel_sigma);
  EXPECT_DOUBLE_EQ(t.measurement_sigma_xy, c.measurement_sigma_xy);
  EXPECT_DOUBLE_EQ(t.measurement_sigma_theta, c.measurement_sigma_theta);
  EXPECT_DOUBLE_EQ(t.heading_huber, c.heading_huber);
  EXPECT_DOUBLE_EQ(t.initial_speed_sigma, c.initial_speed_sigma);
  EXPECT_DOUBLE_EQ(t.initial_angular_speed_sigma, c.initial_angular_speed_sigma);
  EXPECT_EQ(read.fixed_frame, fixed_frame_);  // the launch file's argument
  EXPECT_DOUBLE_EQ(read.transform_timeout, d.transform_timeout);
  EXPECT_DOUBLE_EQ(read.frame_velocity_interval, d.frame_velocity_interval);
  EXPECT_DOUBLE_EQ(read.marker_lifetime, d.marker_lifetime);
  // This test's lost_timeout <param> is the one the node runs with.
  EXPECT_DOUBLE_EQ(t.lost_timeout, lost_timeout_);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "box_tracker_node_test");
  ros::NodeHandle keep_node_up;  // the node shuts down when its last NodeHandle goes
  ros::AsyncSpinner spinner(1);  // the subscriptions' callbacks while a test publishes or waits
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
