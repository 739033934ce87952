// The whole system's rostests (system_push_*.test, one scenario each): sim.launch (MuJoCo world,
// simulated Hokuyo, box tracker, planner, controller with its default law) without its push_goal
// client; this test node calls push_to, follows push_status to DONE or STOPPED, and measures the
// box's true pose (ground_truth/box_pose, which nothing in the loop reads: the controller sees the
// box only through the laser tracker). The scenario's .test sets the starts and disturbances, and
// this node's private parameters:
//   ~goal [x, y, theta]       the goal in odom (default [1.2, 0, 0])
//   ~position_tolerance [m]   the true final error the push must end within (default 0.05) ...
//   ~angle_tolerance [rad]    ... and its heading's (default 0.1)
//   ~timeout [s]              wall time for the push to end (default 90)
// The tolerances are the for the scenario, stated in the .test beside it.
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <string>
#include <vector>

#include "point_push/PushStatus.h"
#include "point_push/PushTo.h"

namespace {

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
}

TEST(SystemPush, DeliversTheBox) {
  ros::NodeHandle nh, pnh("~");
  std::vector<double> goal{1.2, 0.0, 0.0};
  pnh.param("goal", goal, goal);
  ASSERT_EQ(goal.size(), 3u) << "~goal: [x, y, theta]";
  const double position_tolerance = pnh.param("position_tolerance", 0.05);
  const double angle_tolerance = pnh.param("angle_tolerance", 0.1);
  const double timeout = pnh.param("timeout", 90.0);
  point_push::PushStatus status;
  bool have_status = false;
  geometry_msgs::PoseStamped truth;
  bool have_truth = false;
  ros::Subscriber a = nh.subscribe<point_push::PushStatus>(
      "push_status", 10, [&](const point_push::PushStatus::ConstPtr& m) {
        status = *m;
        have_status = true;
      });
  ros::Subscriber b = nh.subscribe<geometry_msgs::PoseStamped>(
      "ground_truth/box_pose", 10, [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        truth = *m;
        have_truth = true;
      });
  ros::ServiceClient client = nh.serviceClient<point_push::PushTo>("push_to");
  ASSERT_TRUE(client.waitForExistence(ros::Duration(30.0))) << "no push_to service";
  point_push::PushTo srv;
  srv.request.goal.header.frame_id = "odom";
  srv.request.goal.pose.position.x = goal[0];
  srv.request.goal.pose.position.y = goal[1];
  srv.request.goal.pose.orientation.z = std::sin(goal[2] / 2);
  srv.request.goal.pose.orientation.w = std::cos(goal[2] / 2);
  // The tracker confirms the box after a few scans: retry until the controller accepts.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
  while (ros::ok() && ros::WallTime::now() < give_up) {
    if (client.call(srv) && srv.response.success) break;
    ros::WallDuration(0.2).sleep();
  }
  ASSERT_TRUE(srv.response.success) << "push_to: " << srv.response.message;
  const ros::Time accepted = ros::Time::now();
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  std::string last_law;
  while (ros::ok() && ros::WallTime::now() < deadline &&
         !(have_status && status.header.stamp > accepted &&
           (status.phase == point_push::PushStatus::DONE ||
            status.phase == point_push::PushStatus::STOPPED))) {
    ros::WallDuration(0.005).sleep();
    ros::spinOnce();
    if (have_status && status.law != last_law) {
      std::printf("system push: law in use %s at %.1f s\n", status.law.c_str(),
                  (ros::Time::now() - accepted).toSec());
      last_law = status.law;
    }
  }
  ASSERT_TRUE(have_status) << "no push_status";
  // The box slides to rest (1 s of simulated time).
  const ros::Time settle = ros::Time::now() + ros::Duration(1.0);
  while (ros::ok() && ros::Time::now() < settle) ros::WallDuration(0.005).sleep(), ros::spinOnce();
  ASSERT_TRUE(have_truth) << "no ground truth";
  const double c = std::cos(goal[2]), s = std::sin(goal[2]);
  const double ex = truth.pose.position.x - goal[0], ey = truth.pose.position.y - goal[1];
  const double dx = c * ex + s * ey, dy = -s * ex + c * ey;  // in the goal frame
  const double dtheta = std::remainder(yawOf(truth.pose.orientation) - goal[2], 2 * M_PI);
  std::printf("system push: %s (%s), law %s, true error (%.4f, %.4f, %.4f) after %.1f s\n",
              status.phase_name.c_str(), status.reason.c_str(), status.law.c_str(), dx, dy, dtheta,
              (ros::Time::now() - accepted).toSec());
  EXPECT_EQ(status.phase, point_push::PushStatus::DONE) << status.reason;
  EXPECT_LE(std::hypot(dx, dy), position_tolerance);
  EXPECT_LE(std::abs(dtheta), angle_tolerance);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "system_push_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
