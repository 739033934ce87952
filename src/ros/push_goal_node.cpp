#include "point_push/ros/push_goal_node.h"

#include <actionlib/client/simple_action_client.h>
#include <ros/console.h>
#include <ros/ros.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>

#include "point_push/PushBoxAction.h"
#include "point_push/control/push_supervisor.h"
#include "point_push/ros/conversions.h"
#include "point_push/ros/parameters.h"

namespace point_push {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}

}  // namespace

std::string PushGoalParams::validate() const {
  if (!goal.allFinite()) return "goal: must be finite [x, y, theta]";
  if (frame_id.empty() || base_frame.empty()) return "frame_id, base_frame: must not be empty";
  if (!(retry_period > 0.0 && retry_period < 60.0)) return "retry_period: must be in (0, 60) s";
  if (!(timeout > 0.0 && std::isfinite(timeout))) return "timeout: must be finite and > 0 s";
  return "";
}

std::string readParameters(const ros::NodeHandle& private_nh, PushGoalParams* p, bool* have_goal) {
  std::vector<double> goal;
  const std::string e =
      readFields(privateParameters(private_nh),
                 {field("goal", &goal, 3), field("frame_id", &p->frame_id),
                  field("base_frame", &p->base_frame), field("retry_period", &p->retry_period),
                  field("timeout", &p->timeout), field("out_dir", &p->out_dir)});
  if (!e.empty()) return e;
  *have_goal = !goal.empty();
  if (!*have_goal) return "goal: required [x, y, theta]";
  p->goal = {goal[0], goal[1], goal[2]};
  return p->validate();
}

PushGoalNode::PushGoalNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
    : nh_(nh), private_nh_(private_nh) {}

int PushGoalNode::run() {
  bool have_goal = false;
  if (const std::string e = readParameters(private_nh_, &params_, &have_goal); !e.empty()) {
    ROS_FATAL_STREAM("bad parameter " << private_nh_.getNamespace() << "/" << e);
    return 1;
  }
  struct Sample {
    double t;
    Eigen::Vector3d robot, truth, tracked;
  };
  // Written by the callbacks (the spinner's one thread), read here after the push has ended.
  std::mutex mutex;
  std::vector<Sample> samples;
  bool have_truth = false;
  Eigen::Vector3d truth = Eigen::Vector3d::Constant(NAN), tracked = Eigen::Vector3d::Constant(NAN);
  ros::Subscriber b = nh_.subscribe<geometry_msgs::PoseStamped>(
      "ground_truth/box_pose", 10, [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        truth = {m->pose.position.x, m->pose.position.y, quaternionToYaw(m->pose.orientation)};
        have_truth = true;
      });
  ros::Subscriber c = nh_.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
      "box_pose", 10, [&](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        tracked = {m->pose.pose.position.x, m->pose.pose.position.y,
                   quaternionToYaw(m->pose.pose.orientation)};
      });
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  ros::AsyncSpinner spinner(1);  // the subscriptions and the sampling timer
  spinner.start();
  // The client spins its own queue: sendGoal's callbacks and waitForResult need no loop here.
  actionlib::SimpleActionClient<PushBoxAction> client(nh_, "push_box", true);
  ROS_INFO_STREAM("push_goal: waiting for push_box");
  while (ros::ok() && !client.waitForServer(ros::Duration(1.0))) {
  }
  ros::Time::waitForValid();  // under use_sim_time, the first /clock
  const ros::Time begin = ros::Time::now();
  PushBoxGoal goal;
  goal.target_pose.header.frame_id = params_.frame_id;
  goal.target_pose.pose.position.x = params_.goal.x();
  goal.target_pose.pose.position.y = params_.goal.y();
  goal.target_pose.pose.orientation = yawToQuaternion(params_.goal.z());
  // A sample every 0.1 s of (simulated) time while the goal is active.
  ros::Time start;
  ros::Timer sampler = nh_.createTimer(
      ros::Duration(0.1),
      [&](const ros::TimerEvent&) {
        Eigen::Vector3d robot = Eigen::Vector3d::Constant(NAN);
        try {
          const auto t = buffer.lookupTransform(params_.frame_id, params_.base_frame, ros::Time(0));
          robot = {t.transform.translation.x, t.transform.translation.y,
                   quaternionToYaw(t.transform.rotation)};
        } catch (const tf2::TransformException&) {
        }
        std::lock_guard<std::mutex> lock(mutex);
        if (start.isZero()) return;
        samples.push_back({(ros::Time::now() - start).toSec(), robot, truth, tracked});
      },
      false, false);
  std::string last;
  bool accepted = false;
  actionlib::SimpleClientGoalState state(actionlib::SimpleClientGoalState::LOST);
  // The tracker needs a few scans before the controller can accept a goal: a rejected goal is
  // sent again every ~retry_period until ~timeout.
  while (ros::ok()) {
    client.sendGoal(goal, actionlib::SimpleActionClient<PushBoxAction>::SimpleDoneCallback(),
                    [&]() {
                      std::lock_guard<std::mutex> lock(mutex);
                      start = ros::Time::now();
                      sampler.start();
                    });
    const ros::Duration left = ros::Duration(params_.timeout) - (ros::Time::now() - begin);
    if (!client.waitForResult(left > ros::Duration(0) ? left : ros::Duration(1e-3))) {
      client.cancelGoal();
      client.waitForResult(ros::Duration(2.0));
      last = "timeout";
      std::lock_guard<std::mutex> lock(mutex);
      accepted = !start.isZero();
      break;
    }
    state = client.getState();
    if (state != actionlib::SimpleClientGoalState::REJECTED) {
      accepted = true;
      last = client.getResult() ? client.getResult()->message : state.getText();
      break;
    }
    last = state.getText();
    ROS_INFO_STREAM_THROTTLE(2.0, "push_goal: not yet accepted: " << last);
    if ((ros::Time::now() - begin).toSec() > params_.timeout) break;
    ros::Duration(params_.retry_period).sleep();
  }
  sampler.stop();
  ROS_INFO_STREAM("push_goal: " << (accepted
                                        ? "ended " + std::string(state.toString()) + ": " + last
                                        : "refused: " + last));
  // Let the box come to rest, then measure.
  ros::Duration(1.0).sleep();
  std::lock_guard<std::mutex> lock(mutex);
  if (start.isZero()) start = ros::Time::now();
  const Eigen::Vector3d final_pose = have_truth ? truth : tracked;
  Eigen::Vector3d error = final_pose - params_.goal;
  error.z() = std::remainder(error.z(), 2 * kPi);
  double path = 0.0;
  for (size_t i = 1; i < samples.size(); ++i) {
    const Eigen::Vector3d& p = have_truth ? samples[i].truth : samples[i].tracked;
    const Eigen::Vector3d& q = have_truth ? samples[i - 1].truth : samples[i - 1].tracked;
    if (p.allFinite() && q.allFinite()) path += (p - q).head<2>().norm();
  }
  const PushBoxResultConstPtr result = client.getResult();
  const bool reached =
      accepted && state == actionlib::SimpleClientGoalState::SUCCEEDED && result && result->reached;
  // outcome.json keeps the phase names of push_status (phaseName): done (succeeded), stopped
  // (aborted or preempted), none (never accepted).
  const std::string phase = !accepted ? "none"
                            : state == actionlib::SimpleClientGoalState::SUCCEEDED
                                ? phaseName(PushPhase::DONE)
                                : phaseName(PushPhase::STOPPED);
  std::ostringstream json;
  json << "{\"reached\": " << (reached ? "true" : "false") << ", \"final_error\": ["
       << number(error.x()) << ", " << number(error.y()) << ", " << number(error.z())
       << "], \"time\": " << number((ros::Time::now() - start).toSec())
       << ", \"path_length\": " << number(path) << ", \"phase\": " << quoted(phase)
       << ", \"reason\": " << quoted(!accepted ? "push_box rejected: " + last : last)
       << ", \"measured_from\": " << quoted(have_truth ? "ground_truth/box_pose" : "box_pose")
       << "}";
  if (!params_.out_dir.empty()) {
    std::ofstream csv(params_.out_dir + "/paths.csv");
    csv << "t,robot_x,robot_y,robot_theta,box_x,box_y,box_theta,tracked_x,tracked_y,tracked_"
           "theta\n";
    for (const Sample& s : samples) {
      csv << s.t;
      for (const Eigen::Vector3d* v : {&s.robot, &s.truth, &s.tracked})
        for (int k = 0; k < 3; ++k) csv << ',' << (std::isfinite((*v)(k)) ? number((*v)(k)) : "");
      csv << '\n';
    }
    std::ofstream(params_.out_dir + "/outcome.json") << json.str() << '\n';
    std::ofstream(params_.out_dir + "/goal.csv")
        << "x,y,theta\n"
        << params_.goal.x() << ',' << params_.goal.y() << ',' << params_.goal.z() << '\n';
  }
  std::cout << json.str() << std::endl;
  return reached ? 0 : 3;
}

}  // namespace point_push
