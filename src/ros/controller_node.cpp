#include "point_push/ros/controller_node.h"

#include <geometry_msgs/Twist.h>
#include <ros/console.h>
#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/LinearMath/Transform.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "point_push/PushStatus.h"
#include "point_push/campaign/episode.h"
#include "point_push/control/adaptive_law.h"
#include "point_push/control/async_replanning_law.h"
#include "point_push/control/law_factory.h"
#include "point_push/ros/conversions.h"
#include "point_push/ros/parameters.h"

namespace point_push {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string got(double value) {
  std::ostringstream s;
  s << " (got " << value << ")";
  return s.str();
}

uint8_t phaseCode(PushPhase p) {
  switch (p) {
    case PushPhase::IDLE:
      return PushStatus::IDLE;
    case PushPhase::APPROACH:
      return PushStatus::APPROACH;
    case PushPhase::CONTACT:
      return PushStatus::CONTACT;
    case PushPhase::PUSH:
      return PushStatus::PUSH;
    case PushPhase::DONE:
      return PushStatus::DONE;
    case PushPhase::STOPPED:
      return PushStatus::STOPPED;
    case PushPhase::BACK_OFF:
      return PushStatus::BACK_OFF;
    case PushPhase::SEARCH:
      return PushStatus::SEARCH;
  }
  return PushStatus::STOPPED;
}

}  // namespace

std::string ControllerNodeParams::validate() const {
  if (table_file.empty())
    return "table_file: required (a feedback table, e.g. config/default.table)";
  if (body_file.empty()) return "body_file: required (the body YAML the table was built for)";
  if (!(rate >= 1.0 && rate <= 200.0)) return "rate: must be in [1, 200] Hz" + got(rate);
  if (!(tick_timeout >= 2.0 / rate && tick_timeout <= 5.0))
    return "tick_timeout: must be in [2 / rate, 5] s (two ticks at least)" + got(tick_timeout);
  if (!(transform_timeout >= 0.0 && transform_timeout <= 60.0))
    return "transform_timeout: must be in [0, 60] s" + got(transform_timeout);
  if (goal_topic.empty()) return "goal_topic: must not be empty";
  if (law != "table" && law != "replan" && law != "adaptive")
    return "law: must be table, replan or adaptive (got '" + law + "')";
  if (!(replan_period >= 0.025 && replan_period <= 60.0))
    return "replan_period: must be in [0.025, 60] s" + got(replan_period);
  if (!(replan_deadline > 0.0 && replan_deadline <= 10.0))
    return "replan_deadline: must be in (0, 10] s" + got(replan_deadline);
  if (!(loop_lead_in >= 0.0 && loop_lead_in <= 10.0))
    return "loop_lead_in: must be in [0, 10] m" + got(loop_lead_in);
  for (const auto& [name, f] : {std::pair<std::string, std::string>{"fixed_frame", fixed_frame},
                                {"base_frame", base_frame}}) {
    if (f.empty()) return name + ": must not be empty";
    if (f.front() == '/') return name + ": must not start with '/' (tf2 frame ids do not)";
  }
  return supervisor.validate();
}

std::string readParameters(const ros::NodeHandle& private_nh, ControllerNodeParams* p) {
  SupervisorParams& s = p->supervisor;
  PushControllerParams& c = s.push;
  std::vector<double> pusher, margin;
  const std::string error =
      readFields(privateParameters(private_nh),
                 {field("table_file", &p->table_file),
                  field("body_file", &p->body_file),
                  field("map_file", &p->map_file),
                  field("rate", &p->rate),
                  field("tick_timeout", &p->tick_timeout),
                  field("transform_timeout", &p->transform_timeout),
                  field("goal_topic", &p->goal_topic),
                  field("law", &p->law),
                  field("replan_period", &p->replan_period),
                  field("replan_deadline", &p->replan_deadline),
                  field("allow_loops", &p->allow_loops),
                  field("loop_lead_in", &p->loop_lead_in),
                  field("contact_offset", &p->contact_offset),
                  field("fixed_frame", &p->fixed_frame),
                  field("base_frame", &p->base_frame),
                  field("goal_position_tolerance", &c.goal_position_tolerance),
                  field("goal_angle_tolerance", &c.goal_angle_tolerance),
                  field("final_position_tolerance", &s.final_position_tolerance),
                  field("final_angle_tolerance", &s.final_angle_tolerance),
                  field("loop_margin", &s.loop_margin),
                  field("pusher_point", &pusher, 2),
                  field("pusher_radius", &s.pusher_radius),
                  field("max_linear", &c.limits.max_linear),
                  field("max_angular", &c.limits.max_angular),
                  field("max_linear_accel", &c.limits.max_linear_accel),
                  field("max_angular_accel", &c.limits.max_angular_accel),
                  field("box_timeout", &s.box_timeout),
                  field("contact_loss_distance", &s.contact_loss_distance),
                  field("contact_loss_offset", &s.contact_loss_offset),
                  field("contact_loss_timeout", &s.contact_loss_timeout),
                  field("max_recontacts", &s.max_recontacts),
                  field("back_off_speed", &s.back_off_speed),
                  field("back_off_timeout", &s.back_off_timeout),
                  field("robot_radius", &s.robot_radius),
                  field("approach_margin", &s.approach_margin),
                  field("approach_corner_tolerance", &s.approach_corner_tolerance),
                  field("approach_blind_timeout", &s.approach_blind_timeout),
                  field("choose_face", &s.choose_face),
                  field("search_turn_rate", &s.search_turn_rate),
                  field("bumper_margin", &s.bumper_margin),
                  field("max_realignments", &s.max_realignments),
                  field("near_miss_loops", &s.near_miss_loops),
                  field("heading_guard_band", &s.heading_guard_band),
                  field("heading_guard_distance", &s.heading_guard_distance),
                  field("approach_standoff", &s.approach_standoff),
                  field("approach_speed", &s.approach_speed),
                  field("approach_angular_speed", &s.approach_angular_speed),
                  field("approach_position_tolerance", &s.approach_position_tolerance),
                  field("approach_heading_tolerance", &s.approach_heading_tolerance),
                  field("contact_speed", &s.contact_speed),
                  field("contact_distance", &s.contact_distance),
                  field("contact_gain", &s.contact_gain),
                  field("domain_margin", &margin, 3)});
  if (!error.empty()) return error;
  if (!pusher.empty()) c.pusher_point = {pusher[0], pusher[1]};
  if (!margin.empty()) s.domain_margin = {margin[0], margin[1], margin[2]};
  if (!p->map_file.empty()) {
    try {
      s.map = mapOf(WorldConfig::fromYamlFile(p->map_file).walls);
    } catch (const Error& e) {
      return std::string("map_file: ") + e.what();
    }
  }
  return p->validate();
}

ControllerNode::ControllerNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
    : nh_(nh), private_nh_(private_nh) {}

ControllerNode::~ControllerNode() {
  // The side threads first: their callbacks use the members below.
  if (watchdog_spinner_) watchdog_spinner_->stop();
  if (table_spinner_) table_spinner_->stop();
  if (action_spinner_) action_spinner_->stop();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (supervisor_) endActionGoal(GoalEnd::ABORTED, "the controller node is shutting down");
  }
  if (cmd_pub_) publishZero();  // leave the base standing
}

std::string ControllerNode::openTable(const std::string& path,
                                      std::unique_ptr<FeedbackTable>* table) const {
  try {
    auto t = std::make_unique<FeedbackTable>(FeedbackTable::load(path));
    t->checkBuiltFor(
        *body_);  // its task (speed, angle limit) is the push's: the supervisor runs it
    *table = std::move(t);
    return "";
  } catch (const TableError& e) {
    return e.what();
  }
}

PushLawFactory ControllerNode::lawFactory(const FeedbackTable& table) const {
  LawSettings settings;
  settings.law = params_.law;
  settings.replan_period = params_.replan_period;
  settings.deadline = params_.replan_deadline;
  settings.allow_loops = params_.allow_loops;
  settings.loop_lead_in = params_.loop_lead_in;
  settings.contact_offset = params_.contact_offset;
  return makeLawFactory(settings, *replanner_, table, params_.supervisor.push);
}

bool ControllerNode::initialize() {
  const std::string ns = private_nh_.getNamespace();
  if (const std::string e = readParameters(private_nh_, &params_); !e.empty()) {
    ROS_FATAL_STREAM("bad parameter " << ns << "/" << e);
    return false;
  }
  std::optional<Body> body = loadBodyParameter(private_nh_, params_.body_file);
  if (!body) return false;
  body_ = std::make_unique<Body>(std::move(*body));
  if (const std::string e = openTable(params_.table_file, &table_); !e.empty()) {
    ROS_FATAL_STREAM("bad parameter " << ns << "/table_file: " << e);
    return false;
  }
  replanner_ = std::make_unique<PushPlanner>(*body_, replannerOptions());
  try {
    supervisor_ =
        std::make_unique<PushSupervisor>(*body_, *table_, params_.supervisor, lawFactory(*table_));
  } catch (const ControlError& e) {
    ROS_FATAL_STREAM("bad parameter " << ns << ": " << e.what());
    return false;
  }
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_);
  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 10);
  status_pub_ = nh_.advertise<PushStatus>("push_status", 10);
  marker_pub_ = private_nh_.advertise<visualization_msgs::MarkerArray>("markers", 1);
  box_pose_sub_ = nh_.subscribe("box_pose", 10, &ControllerNode::boxPoseCallback, this);
  box_state_sub_ = nh_.subscribe("box_state", 10, &ControllerNode::boxStateCallback, this);
  push_service_ = nh_.advertiseService("push_to", &ControllerNode::pushTo, this);
  cancel_service_ = nh_.advertiseService("cancel", &ControllerNode::cancel, this);
  {
    ros::NodeHandle table_nh(nh_);
    table_nh.setCallbackQueue(&table_queue_);
    table_service_ = table_nh.advertiseService("load_table", &ControllerNode::loadTable, this);
    table_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &table_queue_);
    table_spinner_->start();
  }
  {
    ros::NodeHandle action_nh(nh_);
    action_nh.setCallbackQueue(&action_queue_);
    action_server_ = std::make_unique<PushBoxServer>(action_nh, "push_box", false);
    action_server_->registerGoalCallback([this](PushBoxServer::GoalHandle g) { actionGoal(g); });
    action_server_->registerCancelCallback(
        [this](PushBoxServer::GoalHandle g) { actionCancel(g); });
    action_server_->start();
    // rviz's 2D Nav Goal: through an action client of our own, as move_base does.
    simple_goal_client_ = std::make_unique<actionlib::SimpleActionClient<PushBoxAction>>(
        action_nh, "push_box", false);
    simple_goal_sub_ =
        action_nh.subscribe(params_.goal_topic, 1, &ControllerNode::simpleGoal, this);
    action_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &action_queue_);
    action_spinner_->start();
  }
  last_tick_ = ros::WallTime::now();
  timer_ = nh_.createTimer(ros::Duration(1.0 / params_.rate), &ControllerNode::tick, this);
  {
    ros::NodeHandle watchdog_nh(nh_);
    watchdog_nh.setCallbackQueue(&watchdog_queue_);
    watchdog_timer_ = watchdog_nh.createWallTimer(ros::WallDuration(0.5 / params_.rate),
                                                  &ControllerNode::watchdog, this);
    watchdog_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &watchdog_queue_);
    watchdog_spinner_->start();
  }
  ROS_INFO_STREAM("controller: table "
                  << params_.table_file << " (" << table_->info().plans_solved << " plans, speed "
                  << table_->info().task.speed << " m/s), body " << params_.body_file << ", "
                  << params_.rate << " Hz, frames " << params_.fixed_frame << " -> "
                  << params_.base_frame << ", law " << params_.law);
  return true;
}

void ControllerNode::boxPoseCallback(const geometry_msgs::PoseWithCovarianceStamped& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (msg.header.frame_id != params_.fixed_frame) {
    ROS_WARN_STREAM_THROTTLE(1.0, "box_pose in frame '" << msg.header.frame_id
                                                        << "', not ~fixed_frame '"
                                                        << params_.fixed_frame << "': ignored");
    return;
  }
  const Eigen::Vector3d pose(msg.pose.pose.position.x, msg.pose.pose.position.y,
                             quaternionToYaw(msg.pose.pose.orientation));
  if (!pose.allFinite()) {
    ROS_WARN_THROTTLE(1.0, "box_pose: not finite, ignored");
    return;
  }
  box_ = pose;
  box_stamp_ = msg.header.stamp;
  have_box_ = true;
}

void ControllerNode::boxStateCallback(const BoxState& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  box_lost_ = msg.status == BoxState::LOST;
  // The laws that estimate (adaptive) take the poses the tracker matched in a scan, at the scan's
  // stamp: not the ones it coasted through an occlusion with.
  if (msg.status == BoxState::TRACKING && msg.matched && msg.header.frame_id == params_.fixed_frame)
    supervisor_->observe(msg.header.stamp.toSec(),
                         Eigen::Vector3d(msg.pose.x, msg.pose.y, msg.pose.theta));
}

bool ControllerNode::inputs(SupervisorInput* in, std::string* error) {
  in->time = ros::Time::now().toSec();
  in->have_box = have_box_;
  in->box = box_;
  in->box_stamp = box_stamp_.toSec();
  in->box_lost = box_lost_;
  try {
    const auto t =
        tf_buffer_.lookupTransform(params_.fixed_frame, params_.base_frame, ros::Time(0));
    in->robot = {t.transform.translation.x, t.transform.translation.y,
                 quaternionToYaw(t.transform.rotation)};
    // A robot pose older than the box timeout is as bad as a stale box pose.
    if (in->time - t.header.stamp.toSec() > params_.supervisor.box_timeout) {
      *error = "robot pose (tf " + params_.fixed_frame + " -> " + params_.base_frame + ") is stale";
      return false;
    }
  } catch (const tf2::TransformException& e) {
    *error = std::string("no robot pose: ") + e.what();
    return false;
  }
  return true;
}

void ControllerNode::publishZero() { cmd_pub_.publish(geometry_msgs::Twist()); }

void ControllerNode::watchdog(const ros::WallTimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  const double silent = (ros::WallTime::now() - last_tick_).toSec();
  if (silent <= params_.tick_timeout || last_command_zero_) return;
  // The tick has not run: under use_sim_time /clock has stopped (the simulator or the bag player
  // is gone), or the main queue is stuck. The base would go on with the last command.
  std::ostringstream reason;
  reason << "no control tick for " << silent << " s (wall clock): is /clock advancing?";
  ROS_ERROR_STREAM("stopping: " << reason.str());
  supervisor_->cancel(reason.str());
  publishZero();
  last_command_zero_ = true;
  logged_phase_ =
      supervisor_->phase();  // logged here: the tick's phase log would name another cause
  endActionGoal(GoalEnd::ABORTED, reason.str());
}

void ControllerNode::logTickPeriods() {
  if (tick_periods_.size() < 10) return tick_periods_.clear();
  std::vector<double> p = tick_periods_;
  std::sort(p.begin(), p.end());
  const auto at = [&p](double q) {
    return 1e3 * p[std::min(p.size() - 1, static_cast<size_t>(q * p.size()))];
  };
  ROS_INFO(
      "control tick period over the push: p50 %.1f ms, p99 %.1f ms, max %.1f ms (%zu ticks, law "
      "%s)",
      at(0.5), at(0.99), 1e3 * p.back(), p.size(), params_.law.c_str());
  tick_periods_.clear();
}

void ControllerNode::tick(const ros::TimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  const ros::WallTime now = ros::WallTime::now();
  const PushPhase before = supervisor_->phase();
  if (isMoving(before)) tick_periods_.push_back((now - last_tick_).toSec());
  last_tick_ = now;
  SupervisorInput in;
  std::string tf_error;
  const bool have_robot = inputs(&in, &tf_error);
  if (!have_robot) {
    if (isMoving(supervisor_->phase())) {
      ROS_WARN_STREAM("stopping: " << tf_error);
    }
    in.robot = Eigen::Vector3d::Constant(
        std::numeric_limits<double>::quiet_NaN());  // the supervisor stops
  }
  const SupervisorOutput out = supervisor_->update(in);
  geometry_msgs::Twist cmd;
  cmd.linear.x = out.command.v;
  cmd.angular.z = out.command.omega;
  cmd_pub_.publish(cmd);
  last_command_zero_ = cmd.linear.x == 0.0 && cmd.angular.z == 0.0;

  PushStatus s;
  s.header.stamp = ros::Time::now();
  s.header.frame_id = params_.fixed_frame;
  s.phase = phaseCode(out.phase);
  s.phase_name = phaseName(out.phase);
  s.goal = toPose2D(supervisor_->goal());
  s.distance_to_goal = out.distance_to_goal;
  s.angle_to_goal = out.angle_to_goal;
  s.phi = out.phi;
  s.table_status = out.phase != PushPhase::PUSH ? PushStatus::TABLE_UNUSED
                   : out.inside_table           ? PushStatus::TABLE_INTERPOLATED
                                                : PushStatus::TABLE_FALLBACK;
  s.contact_gap = out.contact_gap;
  s.reason = (!have_robot && out.phase == PushPhase::STOPPED) ? tf_error : out.reason;
  s.command = cmd;
  s.law = params_.law;
  s.recontacts = out.recontacts;
  if (const auto* adaptive = dynamic_cast<const AdaptiveLaw*>(supervisor_->law())) {
    const AdaptiveLawStatus st = adaptive->status();
    s.law = "adaptive: " + st.phase;
    s.friction_excess = st.estimate;
    s.friction_confidence = st.confidence;
  }
  status_pub_.publish(s);
  serveActionGoal(out, s);
  if ((out.phase == PushPhase::DONE || out.phase == PushPhase::STOPPED) && !tick_periods_.empty())
    logTickPeriods();
  if (out.phase != logged_phase_) {
    ROS_INFO_STREAM("phase " << phaseName(out.phase) << (s.reason.empty() ? "" : ": " + s.reason));
    logged_phase_ = out.phase;
  }

  // rviz: the goal footprint, the contact point and the pre-contact pose.
  if (supervisor_->phase() != PushPhase::IDLE && have_box_) {
    visualization_msgs::MarkerArray markers;
    visualization_msgs::Marker m;
    m.header = s.header;
    m.ns = "goal";
    m.type = visualization_msgs::Marker::LINE_STRIP;
    m.pose.orientation.w = 1.0;
    m.scale.x = 0.01;
    m.color.r = 1.0, m.color.g = 0.5, m.color.a = 1.0;
    m.points = footprintOutline(*body_, supervisor_->goal());
    markers.markers.push_back(m);
    m.points.clear();
    m.ns = "contact";
    m.type = visualization_msgs::Marker::SPHERE;
    const Eigen::Vector2d c = supervisor_->contactPoint(box_);
    m.pose.position.x = c.x(), m.pose.position.y = c.y();
    m.scale.x = m.scale.y = m.scale.z = 0.03;
    m.color.r = 1.0, m.color.g = 0.0, m.color.b = 0.0;
    markers.markers.push_back(m);
    // The law in use and the friction estimate, above the box.
    m.ns = "law";
    m.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    m.pose.position.x = box_.x(), m.pose.position.y = box_.y() + 0.35, m.pose.position.z = 0.2;
    m.scale.x = m.scale.y = 0.0, m.scale.z = 0.08;
    m.color.r = m.color.g = m.color.b = 1.0;
    std::ostringstream text;
    text << s.law;
    if (s.friction_confidence > 0.0)
      text << std::fixed << std::setprecision(2) << "  c " << s.friction_excess << " ("
           << std::setprecision(1) << s.friction_confidence << " sigma)";
    m.text = text.str();
    markers.markers.push_back(m);
    marker_pub_.publish(markers);
  }
}

bool ControllerNode::goalInFixedFrame(const geometry_msgs::PoseStamped& g, ros::Duration wait,
                                      Eigen::Vector3d* fixed, double* frame_yaw,
                                      std::string* error) {
  if (const std::string e = quaternionProblem(g.pose.orientation); !e.empty()) {
    *error = "goal: " + e;
    return false;
  }
  const Eigen::Vector3d raw(g.pose.position.x, g.pose.position.y,
                            quaternionToYaw(g.pose.orientation));
  if (!raw.allFinite()) {
    *error = "goal: position not finite";
    return false;
  }
  *fixed = raw;
  *frame_yaw = 0.0;
  const std::string frame = g.header.frame_id.empty() ? params_.fixed_frame : g.header.frame_id;
  if (frame == params_.fixed_frame) return true;
  try {
    std::string why;
    if (wait > ros::Duration(0) &&
        !tf_buffer_.canTransform(params_.fixed_frame, frame, g.header.stamp, wait, &why))
      throw tf2::TransformException(why.empty() ? "no transform within ~transform_timeout" : why);
    const auto t = tf_buffer_.lookupTransform(params_.fixed_frame, frame, g.header.stamp);
    const double yaw = quaternionToYaw(t.transform.rotation), c = std::cos(yaw), s = std::sin(yaw);
    *fixed = {t.transform.translation.x + c * raw.x() - s * raw.y(),
              t.transform.translation.y + s * raw.x() + c * raw.y(), raw.z() + yaw};
    *frame_yaw = yaw;
    return true;
  } catch (const tf2::TransformException& e) {
    *error =
        "goal: cannot transform from '" + frame + "' to '" + params_.fixed_frame + "': " + e.what();
    return false;
  }
}

std::string ControllerNode::startPush(const Eigen::Vector3d& goal) {
  SupervisorInput in;
  std::string tf_error;
  if (!inputs(&in, &tf_error)) return tf_error;
  return supervisor_->start(goal, in);
}

bool ControllerNode::pushTo(PushTo::Request& request, PushTo::Response& response) {
  // The goal's transform is looked up without waiting: the service runs on the tick's queue, so
  // a service that waited for tf would delay the control tick's safety stops (push_box waits).
  Eigen::Vector3d goal;
  double frame_yaw = 0.0;
  std::string problem;
  if (!goalInFixedFrame(request.goal, ros::Duration(0), &goal, &frame_yaw, &problem)) {
    response.success = false;
    response.message = problem;
    ROS_WARN_STREAM("push_to refused: " << response.message);
    return true;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string refused = startPush(goal);
  response.success = refused.empty();
  response.message = refused.empty() ? "pushing to (" + std::to_string(goal.x()) + ", " +
                                           std::to_string(goal.y()) + ", " +
                                           std::to_string(goal.z()) + ") in " + params_.fixed_frame
                                     : refused;
  if (refused.empty()) {
    endActionGoal(GoalEnd::PREEMPTED, "preempted by a push_to goal");
    ROS_INFO_STREAM("push_to: " << response.message);
  } else {
    ROS_WARN_STREAM("push_to refused: " << response.message);
  }
  return true;
}

void ControllerNode::actionGoal(PushBoxServer::GoalHandle handle) {
  // On the action queue's thread: waiting for the goal's transform delays no tick.
  const PushBoxGoalConstPtr goal_msg = handle.getGoal();
  Eigen::Vector3d goal;
  double frame_yaw = 0.0;
  std::string problem;
  PushBoxResult rejected;
  if (!goalInFixedFrame(goal_msg->target_pose, ros::Duration(params_.transform_timeout), &goal,
                        &frame_yaw, &problem)) {
    rejected.message = problem;
    handle.setRejected(rejected, problem);
    ROS_WARN_STREAM("push_box goal rejected: " << problem);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (const std::string refused = startPush(goal); !refused.empty()) {
    rejected.message = refused;
    handle.setRejected(rejected, refused);
    ROS_WARN_STREAM("push_box goal rejected: " << refused);
    return;
  }
  // The supervisor now pushes to the new goal (from the command on the wire): the old one ends.
  endActionGoal(GoalEnd::PREEMPTED, "preempted by a new goal");
  std::ostringstream accepted;
  accepted << "pushing to (" << goal.x() << ", " << goal.y() << ", " << goal.z() << ") in "
           << params_.fixed_frame;
  handle.setAccepted(accepted.str());
  ActionGoal a;
  a.handle = handle;
  a.goal = goal;
  a.frame_yaw = frame_yaw;
  a.start = ros::Time::now();
  action_goal_ = a;
  ROS_INFO_STREAM("push_box: " << accepted.str());
}

void ControllerNode::actionCancel(PushBoxServer::GoalHandle handle) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!action_goal_ || !(action_goal_->handle == handle)) return;  // not ours (ended already)
  // Cancel and preempt stop at once (a zero command now), as the cancel service does.
  supervisor_->cancel("preempted");
  publishZero();
  last_command_zero_ = true;
  logged_phase_ = supervisor_->phase();
  endActionGoal(GoalEnd::PREEMPTED, "cancelled: the robot is stopped");
  ROS_INFO("push_box: goal cancelled, robot stopped");
}

void ControllerNode::simpleGoal(const geometry_msgs::PoseStamped& msg) {
  PushBoxGoal goal;
  goal.target_pose = msg;
  simple_goal_client_->sendGoal(goal);
}

PushBoxResult ControllerNode::actionResult(bool reached, const std::string& message) const {
  PushBoxResult r;
  r.reached = reached;
  // The error of the tracked box in the goal's frame (the frame the user gave the goal in).
  const Eigen::Vector3d& g = action_goal_->goal;
  const double c = std::cos(action_goal_->frame_yaw), s = std::sin(action_goal_->frame_yaw);
  const double dx = box_.x() - g.x(), dy = box_.y() - g.y();
  r.final_error = {c * dx + s * dy, -s * dx + c * dy, std::remainder(box_.z() - g.z(), 2.0 * kPi)};
  r.time = (ros::Time::now() - action_goal_->start).toSec();
  r.path_length = action_goal_->path_length;
  r.message = message;
  return r;
}

void ControllerNode::endActionGoal(GoalEnd how, const std::string& message) {
  if (!action_goal_) return;
  const PushBoxResult r = actionResult(how == GoalEnd::SUCCEEDED, message);
  switch (how) {
    case GoalEnd::SUCCEEDED:
      action_goal_->handle.setSucceeded(r, message);
      break;
    case GoalEnd::ABORTED:
      action_goal_->handle.setAborted(r, message);
      break;
    // actionlib: cancelling an active goal ends it PREEMPTED.
    case GoalEnd::PREEMPTED:
      action_goal_->handle.setCanceled(r, message);
      break;
  }
  action_goal_.reset();
}

void ControllerNode::serveActionGoal(const SupervisorOutput& out, const PushStatus& status) {
  if (!action_goal_) return;
  ActionGoal& a = *action_goal_;
  if (have_box_) {
    if (a.last_box.allFinite()) a.path_length += (box_ - a.last_box).head<2>().norm();
    a.last_box = box_;
  }
  if (out.phase == PushPhase::DONE) {
    // At the goal the base brakes over a few ticks and the box slides on with it: the result
    // reports the box at rest, from the first pose measured after the base has stopped.
    if (!last_command_zero_) return;
    if (a.stopped_at.isZero()) a.stopped_at = ros::Time::now();
    if (box_stamp_ <= a.stopped_at &&
        (ros::Time::now() - a.stopped_at).toSec() < params_.supervisor.box_timeout)
      return;
    return endActionGoal(GoalEnd::SUCCEEDED, out.reason);
  }
  if (out.phase == PushPhase::STOPPED || out.phase == PushPhase::IDLE)
    return endActionGoal(GoalEnd::ABORTED, out.reason.empty() ? "stopped" : out.reason);
  const ros::Time now = ros::Time::now();
  if (!a.last_feedback.isZero() && (now - a.last_feedback).toSec() < 0.099) return;  // ~10 Hz
  a.last_feedback = now;
  PushBoxFeedback f;
  f.phase_name = phaseName(out.phase);
  f.box_pose = toPose2D(box_);
  f.distance_to_goal = out.distance_to_goal;
  f.angle_to_goal = out.angle_to_goal;
  f.law = status.law;
  f.friction_excess = status.friction_excess;
  f.friction_confidence = status.friction_confidence;
  f.recontacts = out.recontacts;
  a.handle.publishFeedback(f);
}

bool ControllerNode::cancel(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
  std::lock_guard<std::mutex> lock(mutex_);
  supervisor_->cancel();
  publishZero();
  last_command_zero_ = true;
  endActionGoal(GoalEnd::PREEMPTED, "cancelled by the cancel service");
  response.success = true;
  response.message = std::string("cancelled; phase ") + phaseName(supervisor_->phase());
  return true;
}

bool ControllerNode::loadTable(LoadTable::Request& request, LoadTable::Response& response) {
  // On the table queue's own thread: the file is read, checked and triangulated without the
  // mutex, so the tick goes on meanwhile; only the swap takes it.
  std::lock_guard<std::mutex> one_load(load_mutex_);
  const auto running = [this] {
    const PushPhase p = supervisor_->phase();
    return isMoving(p);
  };
  const auto refuse = [&response](const std::string& why) {
    response.success = false;
    response.message = why;
    ROS_WARN_STREAM("load_table refused: " << why);
    return true;
  };
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (running()) return refuse("a push is running: cancel it first");
  }
  std::unique_ptr<FeedbackTable> table;
  if (const std::string e = openTable(request.path, &table); !e.empty()) return refuse(e);
  std::unique_ptr<PushSupervisor> supervisor;
  try {
    // params_ is only written by initialize(), before the services exist: no lock needed.
    supervisor =
        std::make_unique<PushSupervisor>(*body_, *table, params_.supervisor, lawFactory(*table));
  } catch (const ControlError& e) {
    return refuse(e.what());
  }
  std::lock_guard<std::mutex> lock(mutex_);
  // A push_to may have started one while the file was read.
  if (running()) return refuse("a push started while the table was read: cancel it first");
  supervisor_ = std::move(supervisor);  // before the table it refers to is replaced
  table_ = std::move(table);
  response.success = true;
  response.message =
      "loaded " + request.path + " (" + std::to_string(table_->info().plans_solved) + " plans)";
  ROS_INFO_STREAM("load_table: " << response.message);
  return true;
}

}  // namespace point_push
