// The whole system's rostests (system_push_*.test, one scenario each): sim.launch (MuJoCo world,
// simulated Hokuyo, box tracker, planner, controller with its default law) without its push_goal
// client; this test node sends the goal to the push_box action, follows push_status and the
// action to the end, and measures the box's true pose (ground_truth/box_pose, which nothing in
// the loop reads: the controller sees the box only through the laser tracker) and the steps the
// robot's body touched the box (ground_truth/bumper_steps). The scenario's .test sets the
// starts, disturbances and knocks, and this node's private parameters:
//   ~goal [x, y, theta]       the goal in odom (default [1.2, 0, 0])
//   ~position_tolerance [m]   the true final error the push must end within (default 0.05) ...
//   ~angle_tolerance [rad]    ... and its heading's (default 0.1), modulo ~heading_period [rad]
//                             (default 2 pi; a square box with symmetric supports is the same
//                             box a quarter turn on, and the controller may push any face)
//   ~timeout [s]              wall time for the push to end (default 90)
//   ~max_bumper_steps         at most this many world steps with the body touching the box
//                             (default -1: not checked)
//   ~min_recontacts           the push re-approached at least this often (default 0)
//   ~expect_aborted           the goal must end aborted instead, with ~expect_message in its
//                             text and cmd_vel zero from then on (default false)
//   ~episode_seed, ~episode   a campaign episode (the sim node's, drawn alike from
//                             campaign/campaign.h with ~body_file): its goal replaces ~goal and
//                             the heading period is the footprint's symmetry (default -1: off)
// The tolerances are the for the scenario, stated in the .test beside it.
#include <actionlib/client/simple_action_client.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/UInt64.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "point_push/PushBoxAction.h"
#include "point_push/PushStatus.h"
#include "point_push/campaign/campaign.h"

namespace {

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
}

TEST(SystemPush, DeliversTheBox) {
  using Client = actionlib::SimpleActionClient<point_push::PushBoxAction>;
  using State = actionlib::SimpleClientGoalState;
  ros::NodeHandle nh, pnh("~");
  std::vector<double> goal{1.2, 0.0, 0.0};
  pnh.param("goal", goal, goal);
  ASSERT_EQ(goal.size(), 3u) << "~goal: [x, y, theta]";
  const double position_tolerance = pnh.param("position_tolerance", 0.05);
  const double angle_tolerance = pnh.param("angle_tolerance", 0.1);
  const double heading_period = pnh.param("heading_period", 2 * M_PI);
  const double timeout = pnh.param("timeout", 90.0);
  const int max_bumper_steps = pnh.param("max_bumper_steps", -1);
  const int min_recontacts = pnh.param("min_recontacts", 0);
  const bool expect_aborted = pnh.param("expect_aborted", false);
  const std::string expect_message = pnh.param("expect_message", std::string());
  double heading_period_used = heading_period;
  if (const int seed = pnh.param("episode_seed", -1); seed >= 0) {
    const point_push::Body body =
        point_push::Body::fromYamlFile(pnh.param("body_file", std::string()));
    point_push::CampaignParams campaign;
    campaign.seed = static_cast<std::uint64_t>(seed);
    const point_push::EpisodeDraw d =
        point_push::drawEpisode(campaign, pnh.param("episode", 0), body);
    goal = {d.spec.goal.x(), d.spec.goal.y(), d.spec.goal.z()};
    heading_period_used = point_push::symmetryPeriod(body);
    std::printf("system push: campaign episode %d of seed %d, goal (%.3f, %.3f, %.3f)\n", d.index,
                seed, goal[0], goal[1], goal[2]);
  }
  point_push::PushStatus status;
  bool have_status = false;
  geometry_msgs::PoseStamped truth;
  bool have_truth = false;
  std::uint64_t bumper_steps = 0;
  geometry_msgs::Twist command;
  ros::Time command_time;  // of the last cmd_vel
  int max_recontacts_seen = 0;
  ros::Subscriber a = nh.subscribe<point_push::PushStatus>(
      "push_status", 10, [&](const point_push::PushStatus::ConstPtr& m) {
        status = *m;
        have_status = true;
        max_recontacts_seen = std::max(max_recontacts_seen, static_cast<int>(m->recontacts));
      });
  ros::Subscriber b = nh.subscribe<geometry_msgs::PoseStamped>(
      "ground_truth/box_pose", 10, [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        truth = *m;
        have_truth = true;
      });
  ros::Subscriber c = nh.subscribe<std_msgs::UInt64>(
      "ground_truth/bumper_steps", 10,
      [&](const std_msgs::UInt64::ConstPtr& m) { bumper_steps = m->data; });
  ros::Subscriber d = nh.subscribe<geometry_msgs::Twist>(
      "cmd_vel", 10, [&](const geometry_msgs::Twist::ConstPtr& m) {
        command = *m;
        command_time = ros::Time::now();
      });
  Client client("push_box", true);
  ASSERT_TRUE(client.waitForServer(ros::Duration(30.0))) << "no push_box action server";
  point_push::PushBoxGoal g;
  g.target_pose.header.frame_id = "odom";
  g.target_pose.pose.position.x = goal[0];
  g.target_pose.pose.position.y = goal[1];
  g.target_pose.pose.orientation.z = std::sin(goal[2] / 2);
  g.target_pose.pose.orientation.w = std::cos(goal[2] / 2);
  // The tracker confirms the box after a few scans: send again while the goal is rejected.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
  State state = State::LOST;
  while (ros::ok() && ros::WallTime::now() < give_up) {
    client.sendGoal(g);
    const ros::WallTime wait = ros::WallTime::now() + ros::WallDuration(5.0);
    while (ros::ok() && client.getState() == State::PENDING && ros::WallTime::now() < wait)
      ros::WallDuration(0.01).sleep();
    state = client.getState();
    if (state != State::REJECTED) break;
    ros::WallDuration(0.2).sleep();
  }
  ASSERT_TRUE(state == State::ACTIVE || state.isDone()) << "push_box: " << state.getText();
  const ros::Time accepted = ros::Time::now();
  std::string last_law;
  int last_recontacts = 0;
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < deadline && !client.getState().isDone()) {
    ros::WallDuration(0.005).sleep();
    ros::spinOnce();
    if (have_status && status.law != last_law) {
      std::printf("system push: law in use %s at %.1f s\n", status.law.c_str(),
                  (ros::Time::now() - accepted).toSec());
      last_law = status.law;
    }
    if (have_status && static_cast<int>(status.recontacts) != last_recontacts) {
      last_recontacts = status.recontacts;
      std::printf("system push: re-approach %d at %.1f s\n", last_recontacts,
                  (ros::Time::now() - accepted).toSec());
    }
  }
  state = client.getState();
  ASSERT_TRUE(state.isDone()) << "the goal did not end within " << timeout << " s";
  const point_push::PushBoxResultConstPtr result = client.getResult();
  ASSERT_TRUE(result);
  // The box slides to rest (1 s of simulated time); cmd_vel stays zero after an abort.
  const ros::Time settle = ros::Time::now() + ros::Duration(1.0);
  while (ros::ok() && ros::Time::now() < settle) ros::WallDuration(0.005).sleep(), ros::spinOnce();
  ASSERT_TRUE(have_truth) << "no ground truth";
  const double co = std::cos(goal[2]), si = std::sin(goal[2]);
  const double ex = truth.pose.position.x - goal[0], ey = truth.pose.position.y - goal[1];
  const double dx = co * ex + si * ey, dy = -si * ex + co * ey;  // in the goal frame
  const double dtheta =
      std::remainder(yawOf(truth.pose.orientation) - goal[2], heading_period_used);
  std::printf(
      "system push: %s (%s), law %s, true error (%.4f, %.4f, %.4f) after %.1f s, %d "
      "re-approaches, %llu bumper steps\n",
      state.toString().c_str(), result->message.c_str(), status.law.c_str(), dx, dy, dtheta,
      (ros::Time::now() - accepted).toSec(), max_recontacts_seen,
      static_cast<unsigned long long>(bumper_steps));
  if (max_bumper_steps >= 0) EXPECT_LE(bumper_steps, static_cast<std::uint64_t>(max_bumper_steps));
  EXPECT_GE(max_recontacts_seen, min_recontacts);
  if (expect_aborted) {
    EXPECT_EQ(state, State::ABORTED) << result->message;
    EXPECT_NE(result->message.find(expect_message), std::string::npos) << result->message;
    EXPECT_FALSE(result->reached);
    // The last command the controller published (at the end or since) is zero.
    EXPECT_EQ(command.linear.x, 0.0);
    EXPECT_EQ(command.angular.z, 0.0);
    EXPECT_FALSE(command_time.isZero()) << "no cmd_vel seen";
    return;
  }
  EXPECT_EQ(state, State::SUCCEEDED) << result->message;
  EXPECT_TRUE(result->reached) << result->message;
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
