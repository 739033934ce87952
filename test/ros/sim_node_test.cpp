// sim_node.test: what the sim node publishes and how it drives.
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>
#include <limits>

namespace {

double yaw(const geometry_msgs::Quaternion& q) {
  return std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
}

class SimNodeTest : public testing::Test {
 protected:
  void SetUp() override {
    scan_sub_ = nh_.subscribe<sensor_msgs::LaserScan>(
        "scan", 10, [this](const sensor_msgs::LaserScan::ConstPtr& m) {
          scan_ = *m;
          ++scans_;
        });
    odom_sub_ = nh_.subscribe<nav_msgs::Odometry>("odom", 10,
                                                  [this](const nav_msgs::Odometry::ConstPtr& m) {
                                                    odom_ = *m;
                                                    ++odoms_;
                                                  });
    truth_sub_ = nh_.subscribe<geometry_msgs::PoseStamped>(
        "ground_truth/box_pose", 10,
        [this](const geometry_msgs::PoseStamped::ConstPtr& m) { truth_ = *m; });
    cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 10);
    ASSERT_TRUE(waitFor([this] { return scans_ > 2 && odoms_ > 2; }, 20.0))
        << "no scan or odom from the sim node";
  }

  template <class Condition>
  bool waitFor(Condition done, double wall_seconds) {
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(wall_seconds);
    while (ros::ok() && !done() && ros::WallTime::now() < give_up)
      ros::WallDuration(0.005).sleep(), ros::spinOnce();
    return done();
  }

  // Publishes (v, omega) at 20 Hz of simulated time for `seconds` of simulated time.
  void drive(double v, double omega, double seconds) {
    geometry_msgs::Twist t;
    t.linear.x = v;
    t.angular.z = omega;
    const ros::Time end = ros::Time::now() + ros::Duration(seconds);
    while (ros::ok() && ros::Time::now() < end) {
      cmd_pub_.publish(t);
      const ros::Time next = ros::Time::now() + ros::Duration(0.05);
      waitFor([&] { return ros::Time::now() >= next; }, 5.0);
    }
  }

  ros::NodeHandle nh_;
  ros::Subscriber scan_sub_, odom_sub_, truth_sub_;
  ros::Publisher cmd_pub_;
  sensor_msgs::LaserScan scan_;
  nav_msgs::Odometry odom_;
  geometry_msgs::PoseStamped truth_;
  int scans_ = 0, odoms_ = 0;
};

TEST_F(SimNodeTest, PublishesAScanOdomTfAndTheTruth) {
  // The URG-04LX preset of config/world.yaml, REP 117 values only.
  EXPECT_EQ(scan_.header.frame_id, "laser");
  EXPECT_EQ(scan_.ranges.size(), 682u);
  EXPECT_NEAR(scan_.angle_min + scan_.angle_increment * 681, scan_.angle_max, 1e-5);
  EXPECT_FLOAT_EQ(scan_.scan_time, 0.1f);
  for (float r : scan_.ranges)
    EXPECT_TRUE(std::isnan(r) || std::isinf(r) || (r >= scan_.range_min && r <= scan_.range_max))
        << r;
  EXPECT_EQ(odom_.header.frame_id, "odom");
  EXPECT_EQ(odom_.child_frame_id, "base_link");
  // The box where the overlay put it, at rest on its supports (0.1 mm, 1 mrad: settling).
  EXPECT_EQ(truth_.header.frame_id, "odom");
  EXPECT_NEAR(truth_.pose.position.x, 1.5, 1e-4);
  EXPECT_NEAR(truth_.pose.position.y, 0.0, 1e-4);
  EXPECT_NEAR(yaw(truth_.pose.orientation), 0.3, 1e-3);
  // A scan's stamp is on the sim's clock: tf has odom -> base_link -> laser at it.
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  std::string error;
  EXPECT_TRUE(
      waitFor([&] { return buffer.canTransform("odom", "laser", ros::Time(0), &error); }, 10.0))
      << error;
  const auto t = buffer.lookupTransform("base_link", "laser", ros::Time(0));
  EXPECT_NEAR(t.transform.translation.z, 0.1, 1e-9);  // config/world.yaml's mount
}

TEST_F(SimNodeTest, DrivesOnCmdVelAndStopsWithoutIt) {
  const double x0 = odom_.pose.pose.position.x;
  drive(0.2, 0.0, 2.0);
  // 0.2 m/s for about 2 s (the command stream's start and the 1 m/s^2 ramp: +-3 cm).
  EXPECT_NEAR(odom_.twist.twist.linear.x, 0.2, 2e-3);
  EXPECT_NEAR(odom_.pose.pose.position.x - x0, 0.4, 0.03);
  EXPECT_NEAR(odom_.pose.pose.position.y, 0.0, 1e-3);
  // No command for longer than cmd_vel_timeout (0.5 s): the robot stops (0.2 m/s in 0.2 s).
  const ros::Time wait_until = ros::Time::now() + ros::Duration(1.0);
  waitFor([&] { return ros::Time::now() >= wait_until; }, 10.0);
  EXPECT_NEAR(odom_.twist.twist.linear.x, 0.0, 1e-3);
}

TEST_F(SimNodeTest, ANanCommandIsRefusedAndStopsTheRobot) {
  drive(0.2, 0.3, 1.0);
  EXPECT_GT(odom_.twist.twist.linear.x, 0.15);
  drive(std::numeric_limits<double>::quiet_NaN(), 0.0, 1.0);
  EXPECT_NEAR(odom_.twist.twist.linear.x, 0.0, 1e-3);
  EXPECT_NEAR(odom_.twist.twist.angular.z, 0.0, 1e-2);
  EXPECT_TRUE(std::isfinite(odom_.pose.pose.position.x));
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_node_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
