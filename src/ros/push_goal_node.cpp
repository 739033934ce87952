#include "point_push/ros/push_goal_node.h"

#include <ros/console.h>
#include <ros/ros.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "point_push/PushTo.h"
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
  const std::string e = readFields(privateParameters(private_nh),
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
  std::vector<Sample> samples;
  PushStatus status;
  bool have_status = false, have_truth = false, have_tracked = false;
  Eigen::Vector3d truth = Eigen::Vector3d::Constant(NAN), tracked = Eigen::Vector3d::Constant(NAN);
  ros::Subscriber a = nh_.subscribe<PushStatus>("push_status", 10, [&](const PushStatus::ConstPtr& m) {
    status = *m;
    have_status = true;
  });
  ros::Subscriber b = nh_.subscribe<geometry_msgs::PoseStamped>(
      "ground_truth/box_pose", 10, [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        truth = {m->pose.position.x, m->pose.position.y, quaternionToYaw(m->pose.orientation)};
        have_truth = true;
      });
  ros::Subscriber c = nh_.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
      "box_pose", 10, [&](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
        tracked = {m->pose.pose.position.x, m->pose.pose.position.y, quaternionToYaw(m->pose.pose.orientation)};
        have_tracked = true;
      });
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  ros::ServiceClient client = nh_.serviceClient<PushTo>("push_to");
  ROS_INFO_STREAM("push_goal: waiting for push_to");
  while (ros::ok() && !client.waitForExistence(ros::Duration(1.0))) {
  }
  while (ros::ok() && ros::Time::now().isZero()) ros::WallDuration(0.01).sleep(), ros::spinOnce();
  const ros::Time begin = ros::Time::now();
  PushTo srv;
  srv.request.goal.header.frame_id = params_.frame_id;
  srv.request.goal.pose.position.x = params_.goal.x();
  srv.request.goal.pose.position.y = params_.goal.y();
  srv.request.goal.pose.orientation = yawToQuaternion(params_.goal.z());
  std::string last;
  while (ros::ok()) {
    if (!client.call(srv)) {
      last = "the push_to call failed";
    } else if (srv.response.success) {
      break;
    } else {
      last = srv.response.message;
    }
    ROS_INFO_STREAM_THROTTLE(2.0, "push_goal: not yet accepted: " << last);
    if ((ros::Time::now() - begin).toSec() > params_.timeout) break;
    const ros::Time next = ros::Time::now() + ros::Duration(params_.retry_period);
    while (ros::ok() && ros::Time::now() < next) ros::WallDuration(0.005).sleep(), ros::spinOnce();
  }
  const bool accepted = srv.response.success;
  const ros::Time start = ros::Time::now();
  ROS_INFO_STREAM("push_goal: " << (accepted ? srv.response.message : "refused: " + last));
  // Follow the push: a sample every 0.1 s of (simulated) time.
  ros::Time next_sample = start;
  while (accepted && ros::ok()) {
    ros::WallDuration(0.002).sleep();
    ros::spinOnce();
    const ros::Time now = ros::Time::now();
    if (now >= next_sample) {
      next_sample = now + ros::Duration(0.1);
      Eigen::Vector3d robot = Eigen::Vector3d::Constant(NAN);
      try {
        const auto t = buffer.lookupTransform(params_.frame_id, params_.base_frame, ros::Time(0));
        robot = {t.transform.translation.x, t.transform.translation.y, quaternionToYaw(t.transform.rotation)};
      } catch (const tf2::TransformException&) {
      }
      samples.push_back({(now - start).toSec(), robot, truth, tracked});
    }
    if (have_status && status.header.stamp > start &&
        (status.phase == PushStatus::DONE || status.phase == PushStatus::STOPPED))
      break;
    if ((now - start).toSec() > params_.timeout) {
      last = "timeout";
      break;
    }
  }
  // Let the box come to rest, then measure.
  const ros::Time settle = ros::Time::now() + ros::Duration(1.0);
  while (ros::ok() && ros::Time::now() < settle) ros::WallDuration(0.005).sleep(), ros::spinOnce();
  const Eigen::Vector3d final_pose = have_truth ? truth : tracked;
  Eigen::Vector3d error = final_pose - params_.goal;
  error.z() = std::remainder(error.z(), 2 * kPi);
  double path = 0.0;
  for (size_t i = 1; i < samples.size(); ++i) {
    const Eigen::Vector3d& p = have_truth ? samples[i].truth : samples[i].tracked;
    const Eigen::Vector3d& q = have_truth ? samples[i - 1].truth : samples[i - 1].tracked;
    if (p.allFinite() && q.allFinite()) path += (p - q).head<2>().norm();
  }
  const bool reached = accepted && have_status && status.phase == PushStatus::DONE;
  std::ostringstream json;
  json << "{\"reached\": " << (reached ? "true" : "false") << ", \"final_error\": [" << number(error.x()) << ", "
       << number(error.y()) << ", " << number(error.z()) << "], \"time\": " << number((ros::Time::now() - start).toSec())
       << ", \"path_length\": " << number(path) << ", \"phase\": "
       << quoted(have_status ? status.phase_name : "none") << ", \"reason\": "
       << quoted(!accepted ? "push_to refused: " + last : have_status ? status.reason : last)
       << ", \"measured_from\": " << quoted(have_truth ? "ground_truth/box_pose" : "box_pose") << "}";
  if (!params_.out_dir.empty()) {
    std::ofstream csv(params_.out_dir + "/paths.csv");
    csv << "t,robot_x,robot_y,robot_theta,box_x,box_y,box_theta,tracked_x,tracked_y,tracked_theta\n";
    for (const Sample& s : samples) {
      csv << s.t;
      for (const Eigen::Vector3d* v : {&s.robot, &s.truth, &s.tracked})
        for (int k = 0; k < 3; ++k) csv << ',' << (std::isfinite((*v)(k)) ? number((*v)(k)) : "");
      csv << '\n';
    }
    std::ofstream(params_.out_dir + "/outcome.json") << json.str() << '\n';
    std::ofstream(params_.out_dir + "/goal.csv") << "x,y,theta\n"
                                                 << params_.goal.x() << ',' << params_.goal.y() << ','
                                                 << params_.goal.z() << '\n';
  }
  std::cout << json.str() << std::endl;
  return reached ? 0 : 3;
}

}  // namespace point_push
