// The feedback law (thesis Sec. 4.2) and what a differential-drive base must do to follow it:
// phi = u(box pose relative to the goal) from the feedback table, clamped to the friction cone,
// then the base velocities that move the robot's pushing tip with the contact's velocity.
// Pure functions of the state: unit-tested without ROS; the controller node wraps them. The laws
// that decide phi are objects behind push_law.h; the model runner is closed_loop.h.
#pragma once

#include <Eigen/Core>
#include <string>

#include "point_push/control/feedback_table.h"
#include "point_push/mechanics/body.h"
#include "point_push/mechanics/push_task.h"
#include "point_push/mechanics/pusher.h"

namespace point_push {

/// Velocity and acceleration limits of the base. Defaults: a Turtlebot 2 (Kobuki): 0.7 m/s and
/// 3.14 rad/s (its rated maxima), 0.3 m/s^2 and 3.5 rad/s^2 (the Kobuki velocity smoother's).
struct BaseLimits {
  double max_linear = 0.7;         ///< [m/s]
  double max_angular = 3.14;       ///< [rad/s]
  double max_linear_accel = 0.3;   ///< [m/s^2]
  double max_angular_accel = 3.5;  ///< [rad/s^2]
  std::string validate() const;    ///< what is wrong, or empty
};

struct PushControllerParams {
  /// The push the laws run: task.speed is the contact's speed v_c, task.max_angle the |phi| clamp
  /// (the friction cone, atan(mu_c), Eq. 3.9). With a table, its own (table.info().task).
  PushTask task;
  double goal_position_tolerance = 0.02;  ///< [m] stop within this of the goal position ...
  double goal_angle_tolerance = 0.05;     ///< [rad] ... and this of its heading
  /// [m] the centre of the robot's round pushing tip in the robot frame (x forward, y left;
  /// mechanics/pusher.h): it must lie off the wheel axis (x != 0) to be holonomic for a unicycle.
  Eigen::Vector2d pusher_point{kDefaultPusherX, 0.0};
  BaseLimits limits;
  std::string validate() const;  ///< what is wrong, or empty
};

/// The box pose (x, y, theta) in the goal's frame, theta wrapped to (-pi, pi].
Eigen::Vector3d poseInGoalFrame(const Eigen::Vector3d& box, const Eigen::Vector3d& goal);

/// A pose given in `frame`'s coordinates (x, y, theta), in the frame `frame` is given in: the
/// inverse of poseInGoalFrame, theta not wrapped.
Eigen::Vector3d composePose(const Eigen::Vector3d& frame, const Eigen::Vector3d& local);

/// A pose error (relative pose, or a plan's terminal error) within both of p's goal tolerances.
bool withinGoalTolerances(const Eigen::Vector3d& rel, const PushControllerParams& p);

/// Within both of p's goal tolerances: the laws' and the supervisor's common stop (Sec. 4.2).
bool atGoal(const Eigen::Vector3d& box, const Eigen::Vector3d& goal, const PushControllerParams& p);

struct PushDecision {
  bool at_goal = false;       ///< within both goal tolerances: stop
  double phi = 0.0;           ///< [rad] pushing angle in the box frame, clamped
  bool inside_table = false;  ///< the table interpolated (false: its hull fallback was used)
  bool clamped = false;       ///< the table's angle exceeded max_angle
  /// The law may bring back a box that crosses the goal line off the goal (a re-planning law with
  /// allow_loops; the adaptive law with loops, which then re-plans), so the supervisor does not
  /// stop it there.
  bool may_recross = false;
  /// The angle comes from a plan the law makes again from where the box is (a re-planning law):
  /// the supervisor's heading guard may trim it (push_supervisor.h); a table's angle it leaves.
  bool replanned = false;
};

/// The feedback law: phi = u(pose of the box relative to the goal).
PushDecision decide(const FeedbackTable& table, const PushControllerParams& p,
                    const Eigen::Vector3d& box, const Eigen::Vector3d& goal,
                    FeedbackTable::Cursor* cursor = nullptr);

struct BaseCommand {
  double v = 0.0;        ///< [m/s] forward
  double omega = 0.0;    ///< [rad/s] counter-clockwise
  bool limited = false;  ///< scaled down by a velocity or acceleration limit
};

/// The unicycle command (v, omega) that moves the pusher point b (robot frame) with the world
/// velocity `point_velocity`: in the robot frame b moves at (v - omega b_y, omega b_x), so
/// omega = V_y / b_x and v = V_x + omega b_y. The command is then scaled (direction kept) into
/// the velocity limits, and towards `previous` within the acceleration limits over dt [s].
BaseCommand baseCommand(const Eigen::Vector2d& point_velocity, double robot_heading,
                        const PushControllerParams& p, const BaseCommand& previous, double dt);

/// The contact's world velocity for pushing angle phi on a box at heading theta: v R(theta) n_phi.
Eigen::Vector2d contactVelocity(double speed, double theta, double phi);

}  // namespace point_push
