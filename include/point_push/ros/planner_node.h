// The planner node: serves point_push/PlanPush on `plan_push` over the core's PushPlanner
// (Ipopt, thesis ch. 3), and shows the last successful plan on the latched `plan`
// (nav_msgs/Path) and `~markers` (visualization_msgs/MarkerArray) for rviz. Requests are solved
// concurrently (~threads of them at once, each within ~deadline), so that one slow request
// cannot hold up the others. Parameters: config/planner.yaml is their reference.
#pragma once

#include <ros/node_handle.h>
#include <ros/publisher.h>
#include <ros/service_server.h>

#include <atomic>
#include <optional>
#include <string>

#include "point_push/PlanPush.h"
#include "point_push/planning/push_planner.h"

namespace point_push {

/// The node's private parameters. The planning defaults are PushTask's own (mechanics/push_task.h),
/// so that they are written in exactly one place in the code.
struct PlannerNodeParams {
  /// ~body_file: the body YAML (config/box.yaml's format); required.
  std::string body_file;
  /// ~speed [m/s], ~segments [-], ~max_angle [rad]: what a request that leaves the field 0 gets.
  PushTask defaults;
  /// ~frame_id: frame of the request's poses and of the output (REP 105).
  std::string frame_id = "odom";
  /// ~deadline [s]: wall-clock limit of one request's solve (PlannerOptions::time_limit).
  double deadline = 30.0;
  /// ~threads [-]: requests solved at once; one more waits for a free thread (at most deadline).
  int threads = 4;

  /// Empty when every parameter is valid, else "<name>: <what is wrong>" for the first bad one
  /// (name without the "~"). Does not open body_file (PlannerNode::initialize() does).
  std::string validate() const;
};

/// Reads the parameters under `private_nh` into `params` (fields not set keep their values), with
/// their types checked (an integer where a double is expected is accepted, nothing else is
/// converted) and unknown names refused (a typo would otherwise be silently ignored), then
/// validates them. Returns "" or "<name>: <what is wrong>".
std::string readParameters(const ros::NodeHandle& private_nh, PlannerNodeParams* params);

class PlannerNode {
 public:
  /// `nh` resolves the relative names (service plan_push, topic plan), `private_nh` the
  /// ~parameters and ~markers. When `*cancel` becomes true (main's SIGINT/SIGTERM handler),
  /// solves in progress stop after their current iteration and answer "cancelled".
  PlannerNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh,
              const std::atomic<bool>* cancel = nullptr);

  /// Reads and validates the parameters, loads the body, then advertises. On a bad parameter or
  /// body file: logs ROS_FATAL naming it, advertises nothing and returns false (main exits 1).
  bool initialize();

  /// ~threads, once initialize() has read it: the spinner threads main starts.
  int threads() const { return params_.threads; }

 private:
  /// convert -> PushPlanner::plan -> convert -> publish. A request the planner refuses, cannot
  /// meet or stops at the deadline is answered with success = false and its message (the call
  /// itself succeeds); only a successful plan is published. Called concurrently: touches only
  /// const state and the (thread-safe) publishers.
  bool planPush(PlanPush::Request& request, PlanPush::Response& response);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  PlannerNodeParams params_;
  const std::atomic<bool>* cancel_;
  std::optional<PushPlanner> planner_;  ///< set by initialize() (needs the body)
  ros::ServiceServer plan_service_;
  ros::Publisher plan_pub_;
  ros::Publisher marker_pub_;
};

}  // namespace point_push
