// push_box_action.test: the controller's actionlib server, as a user drives it (actionlib
// clients, the real sim world, tracker, planner and controller of sim.launch).
//   1. A NaN goal and a goal in a frame tf does not know are rejected with a message naming the
//      problem; the node lives (it serves the steps below).
//   2. A goal; a second goal while it pushes preempts it (PREEMPTED); the second is delivered:
//      feedback at >= 5 Hz (ROS time), then SUCCEEDED with reached and a final error that agrees
//      with the world's ground truth. Tolerances: the controller's final tolerances (5 cm /
//      0.1 rad, config/controller.yaml) against the goal; 1 cm / 0.03 rad between the result's
//      error (the tracked box at rest) and the true one (the tracker's error on a still box is a
//      few mm).
//   3. Cancelling a goal while the robot moves for it: every cmd_vel from 0.3 s after the cancel
//      on is zero (the bound), the goal ends PREEMPTED.
// One test case: the steps share the world (the box stays where step 2 left it).
#include <actionlib/client/simple_action_client.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <vector>

#include "point_push/PushBoxAction.h"
#include "wait_for.h"

namespace {

using Client = actionlib::SimpleActionClient<point_push::PushBoxAction>;
using State = actionlib::SimpleClientGoalState;
using point_push_test::waitFor;

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
}

point_push::PushBoxGoal goalAt(double x, double y, double theta,
                               const std::string& frame = "odom") {
  point_push::PushBoxGoal g;
  g.target_pose.header.frame_id = frame;
  g.target_pose.pose.position.x = x;
  g.target_pose.pose.position.y = y;
  g.target_pose.pose.orientation.z = std::sin(theta / 2);
  g.target_pose.pose.orientation.w = std::cos(theta / 2);
  return g;
}

struct Observed {
  std::mutex mutex;
  std::vector<ros::Time> feedback;  // receive times (ROS time)
  std::string last_phase;
  struct Command {
    ros::Time t;
    double v, omega;
  };
  std::vector<Command> commands;
  geometry_msgs::PoseStamped truth;
  bool have_truth = false;
};

// Sends `goal` until the controller accepts it (the tracker needs a few scans first).
bool sendUntilActive(Client& client, const point_push::PushBoxGoal& goal, Observed& seen,
                     double wall_seconds) {
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(wall_seconds);
  while (ros::ok() && ros::WallTime::now() < give_up) {
    client.sendGoal(goal, Client::SimpleDoneCallback(), Client::SimpleActiveCallback(),
                    [&seen](const point_push::PushBoxFeedbackConstPtr& f) {
                      std::lock_guard<std::mutex> lock(seen.mutex);
                      seen.feedback.push_back(ros::Time::now());
                      seen.last_phase = f->phase_name;
                    });
    waitFor([&] { return client.getState() != State::PENDING; }, 5.0);
    if (client.getState() == State::ACTIVE) return true;
    if (client.getState() == State::SUCCEEDED) return true;
    ros::WallDuration(0.3).sleep();
  }
  return false;
}

TEST(PushBoxAction, DeliversPreemptsCancelsAndRejects) {
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(1);
  spinner.start();
  Observed seen;
  ros::Subscriber cmd = nh.subscribe<geometry_msgs::Twist>(
      "cmd_vel", 100, [&](const geometry_msgs::Twist::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(seen.mutex);
        seen.commands.push_back({ros::Time::now(), m->linear.x, m->angular.z});
      });
  ros::Subscriber truth = nh.subscribe<geometry_msgs::PoseStamped>(
      "ground_truth/box_pose", 10, [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(seen.mutex);
        seen.truth = *m;
        seen.have_truth = true;
      });
  Client client(nh, "push_box", true);
  ASSERT_TRUE(client.waitForServer(ros::Duration(30.0))) << "no push_box action server";

  // 1. Bad goals are rejected with a message; the node lives (step 2 is served).
  Client bad(nh, "push_box", true);
  ASSERT_TRUE(bad.waitForServer(ros::Duration(5.0)));
  bad.sendGoal(goalAt(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0));
  ASSERT_TRUE(waitFor([&] { return bad.getState().isDone(); }, 5.0));
  EXPECT_EQ(bad.getState(), State::REJECTED);
  EXPECT_NE(bad.getState().getText().find("not finite"), std::string::npos)
      << bad.getState().getText();
  const ros::WallTime asked = ros::WallTime::now();
  bad.sendGoal(goalAt(1.2, 0.0, 0.0, "no_such_frame"));
  ASSERT_TRUE(waitFor([&] { return bad.getState().isDone(); }, 10.0));
  EXPECT_EQ(bad.getState(), State::REJECTED);
  EXPECT_NE(bad.getState().getText().find("cannot transform from 'no_such_frame'"),
            std::string::npos)
      << bad.getState().getText();
  // The server waited for the transform (~transform_timeout, 1 s of ROS time) before rejecting.
  EXPECT_GE((ros::WallTime::now() - asked).toSec(), 0.5);

  // 2. A goal; a second goal during its push preempts it; the second is delivered: feedback at
  // >= 5 Hz, a result whose error agrees with the ground truth.
  Client first(nh, "push_box", true);
  ASSERT_TRUE(first.waitForServer(ros::Duration(5.0)));
  ASSERT_TRUE(sendUntilActive(first, goalAt(1.2, 0.0, 0.0), seen, 30.0))
      << first.getState().getText();
  ASSERT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> lock(seen.mutex);
        return seen.last_phase == "push";
      },
      60.0))
      << "the first goal never reached push; last phase " << seen.last_phase;
  {
    std::lock_guard<std::mutex> lock(seen.mutex);
    seen.feedback.clear();
  }
  ASSERT_TRUE(sendUntilActive(client, goalAt(1.2, 0.02, 0.0), seen, 5.0))
      << client.getState().getText();
  const ros::Time active = ros::Time::now();
  ASSERT_TRUE(waitFor([&] { return first.getState().isDone(); }, 5.0));
  EXPECT_EQ(first.getState(), State::PREEMPTED) << first.getState().getText();
  ASSERT_TRUE(client.waitForResult(ros::Duration(90.0))) << "no result within 90 s";
  const ros::Time ended = ros::Time::now();
  ASSERT_EQ(client.getState(), State::SUCCEEDED) << client.getState().getText();
  const point_push::PushBoxResultConstPtr result = client.getResult();
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->reached) << result->message;
  ASSERT_EQ(result->final_error.size(), 3u);
  EXPECT_GT(result->time, 1.0);
  EXPECT_GT(result->path_length, 0.3);  // the box travels ~0.9 m, part of it under this goal
  {
    std::lock_guard<std::mutex> lock(seen.mutex);
    const double seconds = (ended - active).toSec();
    const double rate = seen.feedback.size() / seconds;
    std::printf("push_box: %s, error (%.4f, %.4f, %.4f), %.1f s, path %.3f m, feedback %.1f Hz\n",
                result->message.c_str(), result->final_error[0], result->final_error[1],
                result->final_error[2], result->time, result->path_length, rate);
    EXPECT_GE(rate, 5.0) << seen.feedback.size() << " feedback messages in " << seconds << " s";
    ASSERT_TRUE(seen.have_truth);
    const double dx = seen.truth.pose.position.x - 1.2, dy = seen.truth.pose.position.y - 0.02;
    const double dtheta = std::remainder(yawOf(seen.truth.pose.orientation), 2 * M_PI);
    std::printf("true error (%.4f, %.4f, %.4f)\n", dx, dy, dtheta);
    // reached: within the controller's final tolerances (config/controller.yaml)
    EXPECT_LE(std::hypot(dx, dy), 0.05);
    EXPECT_LE(std::abs(dtheta), 0.1);
    EXPECT_NEAR(result->final_error[0], dx, 0.01);
    EXPECT_NEAR(result->final_error[1], dy, 0.01);
    EXPECT_NEAR(result->final_error[2], dtheta, 0.03);
  }

  // 3. Cancelling a goal in progress stops the robot.
  ASSERT_TRUE(sendUntilActive(client, goalAt(2.1, 0.0, 0.0), seen, 10.0))
      << client.getState().getText();
  ASSERT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> lock(seen.mutex);
        return !seen.commands.empty() &&
               (seen.commands.back().v != 0.0 || seen.commands.back().omega != 0.0);
      },
      10.0))
      << "the robot does not move for the goal";
  ros::Duration(0.5).sleep();  // well into the manoeuvre
  ASSERT_EQ(client.getState(), State::ACTIVE) << client.getState().getText();
  const ros::Time cancelled = ros::Time::now();
  client.cancelGoal();
  ASSERT_TRUE(waitFor([&] { return client.getState().isDone(); }, 5.0));
  EXPECT_EQ(client.getState(), State::PREEMPTED) << client.getState().getText();
  ros::Duration(1.5).sleep();
  {
    std::lock_guard<std::mutex> lock(seen.mutex);
    int moving_before = 0, after = 0, moving_late = 0;
    double first_zero = std::numeric_limits<double>::infinity();
    for (const auto& c : seen.commands) {
      const double dt = (c.t - cancelled).toSec();
      const bool zero = c.v == 0.0 && c.omega == 0.0;
      if (dt < 0.0 && dt > -0.5 && !zero) ++moving_before;
      if (dt >= 0.0) {
        ++after;
        if (zero && dt < first_zero) first_zero = dt;
        if (dt > 0.3 && !zero) ++moving_late;
      }
    }
    EXPECT_GT(moving_before, 0)
        << "the robot was not moving when the goal was cancelled: the check proves nothing";
    EXPECT_GT(after, 20) << "too few cmd_vel messages after the cancel";
    EXPECT_LE(first_zero, 0.3);
    EXPECT_EQ(moving_late, 0) << "non-zero cmd_vel more than 0.3 s after the cancel";
  }
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "push_box_action_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
