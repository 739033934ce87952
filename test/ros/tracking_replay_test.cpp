// tracking_replay.test: the tracker node's box_pose (fixed frame odom, through tf2) on the replayed
// simulated bag, against the bag's ground_truth/box_pose at the same stamps (the sim publishes the
// truth at every scan's stamp). The tracker issue's tolerances: median <= 1 cm and <= 1 deg, 95th
// percentile <= 2 cm and <= 3 deg; the box is always in view, so at least 95 % of the scans must
// give a pose (the first scans before the track is confirmed do not).
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kScans = 1050;  // in bags/sim_tracking.bag (rosbag info)

double yaw(const geometry_msgs::Quaternion& q) {
  return std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
}

struct Pose {
  double x, y, theta;
};

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(
      std::min<double>(v.size() - 1, std::floor(p * (v.size() - 1) + 0.5)))];
}

TEST(TrackingReplay, PosesMatchTheGroundTruth) {
  ros::NodeHandle nh;
  std::map<long, Pose> tracked, truth;
  auto key = [](const ros::Time& t) { return std::lround(t.toSec() * 1000.0); };
  ros::Subscriber a = nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
      "box_pose", 100, [&](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
        EXPECT_EQ(m->header.frame_id, "odom");
        tracked[key(m->header.stamp)] = {m->pose.pose.position.x, m->pose.pose.position.y,
                                         yaw(m->pose.pose.orientation)};
      });
  ros::Subscriber b = nh.subscribe<geometry_msgs::PoseStamped>(
      "ground_truth/box_pose", 200, [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        truth[key(m->header.stamp)] = {m->pose.position.x, m->pose.position.y,
                                       yaw(m->pose.orientation)};
      });
  // Until the bag's last truth (t = 105 s) or 90 s of wall time (the bag plays for about 28 s).
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(90.0);
  while (ros::ok() && ros::WallTime::now() < give_up &&
         (truth.empty() || truth.rbegin()->first < 104900))
    ros::WallDuration(0.01).sleep(), ros::spinOnce();
  ros::WallDuration(1.0).sleep();
  ros::spinOnce();
  ASSERT_FALSE(truth.empty()) << "no ground truth: did the bag play?";

  std::vector<double> position, angle;
  for (const auto& [stamp, p] : tracked) {
    const auto t = truth.find(stamp);
    if (t == truth.end()) continue;
    position.push_back(std::hypot(p.x - t->second.x, p.y - t->second.y));
    // The square box's pose is defined up to quarter turns.
    const double d = std::remainder(p.theta - t->second.theta, 0.5 * kPi);
    angle.push_back(std::abs(d));
  }
  ASSERT_GE(position.size(), static_cast<size_t>(0.95 * kScans)) << "poses matched to the truth";
  const double pm = percentile(position, 0.5), p95 = percentile(position, 0.95);
  const double am = percentile(angle, 0.5) * 180 / kPi, a95 = percentile(angle, 0.95) * 180 / kPi;
  std::printf(
      "tracking_replay: %zu poses; position median %.4f m, p95 %.4f m; angle median %.2f deg, p95 "
      "%.2f deg\n",
      position.size(), pm, p95, am, a95);
  EXPECT_LE(pm, 0.01);
  EXPECT_LE(p95, 0.02);
  EXPECT_LE(am, 1.0);
  EXPECT_LE(a95, 3.0);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "tracking_replay_test");
  ros::NodeHandle nh;  // starts the node (and its sim-time clock subscription)
  return RUN_ALL_TESTS();
}
