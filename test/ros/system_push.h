// The whole system's rostests (system_push_*.test): sim.launch (MuJoCo world, simulated Hokuyo,
// box tracker, planner, controller) without its push_goal client; the test node calls push_to,
// follows push_status to DONE or STOPPED, and measures the box's true pose (ground_truth/box_pose,
// which nothing in the loop reads: the controller sees the box only through the laser tracker).
// Issue 7's tolerance: within 5 cm and 0.1 rad of the goal.
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <string>

#include "point_push/PushStatus.h"
#include "point_push/PushTo.h"

namespace point_push {
namespace system_test {

inline double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
}

/// Pushes to goal (odom) and checks the outcome; the box and robot starts are the .test's.
inline void expectDelivered(double gx, double gy, double gtheta) {
  ros::NodeHandle nh;
  PushStatus status;
  bool have_status = false;
  geometry_msgs::PoseStamped truth;
  bool have_truth = false;
  ros::Subscriber a =
      nh.subscribe<PushStatus>("push_status", 10, [&](const PushStatus::ConstPtr& m) {
        status = *m;
        have_status = true;
      });
  ros::Subscriber b = nh.subscribe<geometry_msgs::PoseStamped>(
      "ground_truth/box_pose", 10, [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        truth = *m;
        have_truth = true;
      });
  ros::ServiceClient client = nh.serviceClient<PushTo>("push_to");
  ASSERT_TRUE(client.waitForExistence(ros::Duration(30.0))) << "no push_to service";
  PushTo srv;
  srv.request.goal.header.frame_id = "odom";
  srv.request.goal.pose.position.x = gx;
  srv.request.goal.pose.position.y = gy;
  srv.request.goal.pose.orientation.z = std::sin(gtheta / 2);
  srv.request.goal.pose.orientation.w = std::cos(gtheta / 2);
  // The tracker confirms the box after a few scans: retry until the controller accepts.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
  while (ros::ok() && ros::WallTime::now() < give_up) {
    if (client.call(srv) && srv.response.success) break;
    ros::WallDuration(0.2).sleep();
  }
  ASSERT_TRUE(srv.response.success) << "push_to: " << srv.response.message;
  const ros::Time accepted = ros::Time::now();
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(90.0);
  while (ros::ok() && ros::WallTime::now() < deadline &&
         !(have_status && status.header.stamp > accepted &&
           (status.phase == PushStatus::DONE || status.phase == PushStatus::STOPPED))) {
    ros::WallDuration(0.005).sleep();
    ros::spinOnce();
  }
  ASSERT_TRUE(have_status) << "no push_status";
  // The box slides to rest (1 s of simulated time).
  const ros::Time settle = ros::Time::now() + ros::Duration(1.0);
  while (ros::ok() && ros::Time::now() < settle) ros::WallDuration(0.005).sleep(), ros::spinOnce();
  ASSERT_TRUE(have_truth) << "no ground truth";
  const double dx = truth.pose.position.x - gx, dy = truth.pose.position.y - gy;
  const double dtheta = std::remainder(yawOf(truth.pose.orientation) - gtheta, 2 * M_PI);
  std::printf("system push: %s (%s), true error (%.4f, %.4f, %.4f) after %.1f s\n",
              status.phase_name.c_str(), status.reason.c_str(), dx, dy, dtheta,
              (ros::Time::now() - accepted).toSec());
  EXPECT_EQ(status.phase, PushStatus::DONE) << status.reason;
  EXPECT_LE(std::hypot(dx, dy), 0.05);
  EXPECT_LE(std::abs(dtheta), 0.1);
}

}  // namespace system_test
}  // namespace point_push
