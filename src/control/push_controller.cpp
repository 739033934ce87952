#include "point_push/control/push_controller.h"

#include <algorithm>
#include <cmath>

namespace point_push {

std::string BaseLimits::validate() const {
  if (!(max_linear > 0.0) || !std::isfinite(max_linear)) return "max_linear: must be > 0 [m/s]";
  if (!(max_angular > 0.0) || !std::isfinite(max_angular))
    return "max_angular: must be > 0 [rad/s]";
  if (!(max_linear_accel > 0.0)) return "max_linear_accel: must be > 0 [m/s^2]";
  if (!(max_angular_accel > 0.0)) return "max_angular_accel: must be > 0 [rad/s^2]";
  return "";
}

std::string PushControllerParams::validate() const {
  if (const std::string bad = task.validate(); !bad.empty()) return bad;
  if (!(goal_position_tolerance > 0.0)) return "goal_position_tolerance: must be > 0 [m]";
  if (!(goal_angle_tolerance > 0.0)) return "goal_angle_tolerance: must be > 0 [rad]";
  if (!pusher_point.allFinite() || std::abs(pusher_point.x()) < 1e-3)
    return "pusher_point: x must be finite and off the wheel axis (|x| >= 1 mm)";
  return limits.validate();
}

Eigen::Vector3d poseInGoalFrame(const Eigen::Vector3d& box, const Eigen::Vector3d& goal) {
  const double c = std::cos(goal(2)), s = std::sin(goal(2));
  const Eigen::Vector2d d = box.head<2>() - goal.head<2>();
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y(),
          std::remainder(box(2) - goal(2), 2 * M_PI)};
}

Eigen::Vector3d composePose(const Eigen::Vector3d& frame, const Eigen::Vector3d& local) {
  const double c = std::cos(frame(2)), s = std::sin(frame(2));
  return {frame.x() + c * local.x() - s * local.y(), frame.y() + s * local.x() + c * local.y(),
          frame.z() + local.z()};
}

bool withinGoalTolerances(const Eigen::Vector3d& rel, const PushControllerParams& p) {
  return rel.head<2>().norm() <= p.goal_position_tolerance &&
         std::abs(rel(2)) <= p.goal_angle_tolerance;
}

bool atGoal(const Eigen::Vector3d& box, const Eigen::Vector3d& goal,
            const PushControllerParams& p) {
  return withinGoalTolerances(poseInGoalFrame(box, goal), p);
}

PushDecision decide(const FeedbackTable& table, const PushControllerParams& p,
                    const Eigen::Vector3d& box, const Eigen::Vector3d& goal,
                    FeedbackTable::Cursor* cursor) {
  PushDecision d;
  const Eigen::Vector3d rel = poseInGoalFrame(box, goal);
  d.at_goal = withinGoalTolerances(rel, p);
  if (d.at_goal) return d;
  const FeedbackTable::Lookup l = table.lookup(rel, cursor);
  d.inside_table = l.inside;
  d.clamped = std::abs(l.phi) > p.task.max_angle;
  d.phi = std::clamp(l.phi, -p.task.max_angle, p.task.max_angle);
  return d;
}

Eigen::Vector2d contactVelocity(double speed, double theta, double phi) {
  return speed * Eigen::Vector2d(std::cos(theta + phi), std::sin(theta + phi));
}

BaseCommand baseCommand(const Eigen::Vector2d& point_velocity, double robot_heading,
                        const PushControllerParams& p, const BaseCommand& previous, double dt) {
  const double c = std::cos(robot_heading), s = std::sin(robot_heading);
  const Eigen::Vector2d V(c * point_velocity.x() + s * point_velocity.y(),
                          -s * point_velocity.x() + c * point_velocity.y());  // robot frame
  BaseCommand cmd;
  cmd.omega = V.y() / p.pusher_point.x();
  cmd.v = V.x() + cmd.omega * p.pusher_point.y();
  // Velocity limits: one common scale keeps the pusher point's direction.
  const double k = std::max(
      {1.0, std::abs(cmd.v) / p.limits.max_linear, std::abs(cmd.omega) / p.limits.max_angular});
  // Acceleration limits from the previous command, with one common scale as well.
  const Eigen::Vector2d want(cmd.v / k, cmd.omega / k), prev(previous.v, previous.omega);
  const Eigen::Vector2d step = want - prev;
  double a = 1.0;
  if (dt > 0.0) {
    if (std::abs(step.x()) > p.limits.max_linear_accel * dt)
      a = std::min(a, p.limits.max_linear_accel * dt / std::abs(step.x()));
    if (std::abs(step.y()) > p.limits.max_angular_accel * dt)
      a = std::min(a, p.limits.max_angular_accel * dt / std::abs(step.y()));
  }
  const Eigen::Vector2d out = prev + a * step;
  cmd.v = out.x();
  cmd.omega = out.y();
  cmd.limited = k > 1.0 || a < 1.0;
  return cmd;
}

}  // namespace point_push
