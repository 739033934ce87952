#include "point_push/ros/planner_node.h"

#include <ros/console.h>
#include <ros/param.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <cmath>
#include <exception>
#include <set>
#include <sstream>

#include "point_push/mechanics/body.h"
#include "point_push/mechanics/pusher.h"
#include "point_push/ros/conversions.h"
#include "point_push/ros/parameters.h"

namespace point_push {

namespace {

/// [s] longest ~deadline: beyond it a caller is better told to ask for something smaller.
constexpr double kMaxDeadline = 600.0;
/// Most ~threads: each runs one solve at full speed only while there are cores for it.
constexpr int kMaxThreads = 64;

std::string got(double value) {
  std::ostringstream s;
  s << " (got " << value << ")";
  return s.str();
}

}  // namespace

std::string PlannerNodeParams::validate() const {
  if (body_file.empty()) return "body_file: required (the body YAML, e.g. config/box.yaml)";
  if (!(defaults.speed >= kMinPlanSpeed && defaults.speed <= kMaxPlanSpeed)) {
    std::ostringstream s;
    s << "speed: must be in [" << kMinPlanSpeed << ", " << kMaxPlanSpeed << "] [m/s]"
      << got(defaults.speed);
    return s.str();
  }
  if (defaults.segments < 1 || defaults.segments > kMaxPlanSegments)
    return "segments: must be in 1.." + std::to_string(kMaxPlanSegments) + got(defaults.segments);
  if (!isValidMaxAngle(defaults.max_angle)) {
    return "max_angle: must be in (0, pi/2) [rad]" + got(defaults.max_angle);
  }
  if (frame_id.empty()) return "frame_id: must not be empty";
  if (frame_id.front() == '/') return "frame_id: must not start with '/' (tf2 frame ids do not)";
  if (!(deadline > 0.0 && deadline <= kMaxDeadline)) {
    return "deadline: must be in (0, " + std::to_string(static_cast<int>(kMaxDeadline)) + "] [s]" +
           got(deadline);
  }
  if (threads < 1 || threads > kMaxThreads)
    return "threads: must be in 1.." + std::to_string(kMaxThreads) + got(threads);
  return "";
}

std::string readParameters(const ros::NodeHandle& private_nh, PlannerNodeParams* params) {
  const std::string error = readFields(
      privateParameters(private_nh),
      {field("body_file", &params->body_file), field("speed", &params->defaults.speed),
       field("segments", &params->defaults.segments),
       field("max_angle", &params->defaults.max_angle), field("frame_id", &params->frame_id),
       field("deadline", &params->deadline), field("threads", &params->threads)});
  if (!error.empty()) return error;
  return params->validate();
}

PlannerNode::PlannerNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh,
                         const std::atomic<bool>* cancel)
    : nh_(nh), private_nh_(private_nh), cancel_(cancel) {}

bool PlannerNode::initialize() {
  const std::string error = readParameters(private_nh_, &params_);
  if (!error.empty()) {
    ROS_FATAL_STREAM("bad parameter " << private_nh_.getNamespace() << "/" << error);
    return false;
  }
  const std::optional<Body> body = loadBodyParameter(private_nh_, params_.body_file);
  if (!body) return false;
  PlannerOptions options;
  options.time_limit = params_.deadline;
  planner_.emplace(*body, options);

  plan_pub_ = nh_.advertise<nav_msgs::Path>("plan", 1, /*latch=*/true);
  marker_pub_ =
      private_nh_.advertise<visualization_msgs::MarkerArray>("markers", 1, /*latch=*/true);
  plan_service_ = nh_.advertiseService("plan_push", &PlannerNode::planPush, this);
  ROS_INFO_STREAM("serving " << plan_service_.getService() << ": body " << params_.body_file
                             << ", defaults speed " << params_.defaults.speed << " m/s, segments "
                             << params_.defaults.segments << ", max_angle "
                             << params_.defaults.max_angle << " rad, frame " << params_.frame_id
                             << ", deadline " << params_.deadline << " s, " << params_.threads
                             << " threads");
  return true;
}

bool PlannerNode::planPush(PlanPush::Request& request, PlanPush::Response& response) {
  // A service request carries no stamp to keep (the output-keeps-the-input's-stamp rule has
  // nothing to apply to), so the plan is stamped with the time it is handled: the path starts
  // now, each pose at now + its time into the push.
  const ros::Time stamp = ros::Time::now();
  const PlanRequest query = toPlanRequest(request, params_.defaults);
  PlanResult result;
  try {
    result = planner_->plan(query, cancel_);
    toResponse(result, params_.frame_id, stamp, &response);
  } catch (const std::exception& e) {
    // PushPlanner reports refusals and failures in its result, and toResponse refuses times
    // ros::Time cannot hold; any exception (e.g. std::bad_alloc) is answered rather than left to
    // end the node: keep serving.
    result = PlanResult();
    result.message = std::string("planner error: ") + e.what();
    response = PlanPush::Response();
    toResponse(result, params_.frame_id, stamp, &response);
  }

  if (result.success) {
    plan_pub_.publish(response.path);
    marker_pub_.publish(
        toMarkers(planner_->body(), query.start, query.goal, result.path, params_.frame_id, stamp));
    ROS_INFO("plan_push: t_f = %.3f s over %zu segments (%d iterations, %.0f ms)",
             result.final_time, result.angles.size(), result.iterations, result.solve_ms);
  } else {
    ROS_WARN("plan_push: %s: %s", toString(result.status), response.message.c_str());
  }
  return true;  // the call succeeded; the plan's verdict is response.success
}

}  // namespace point_push
