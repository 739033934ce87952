// The feedback law (thesis Sec. 4.2) and what a differential-drive base must do to follow it:
// phi = u(box pose relative to the goal) from the feedback table, clamped to the friction cone,
// then the base velocities that move a point of the robot's bumper with the contact's velocity.
// Pure functions of the state: unit-tested without ROS; the controller node wraps them.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "point_push/control/feedback_table.h"
#include "point_push/control/friction_estimator.h"
#include "point_push/mechanics/body.h"
#include "point_push/planning/push_planner.h"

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
  double speed = 0.1;      ///< [m/s] pushing speed v_c (the table's)
  double max_angle = 0.45; ///< [rad] |phi| clamp: the friction cone, atan(mu_c) (Eq. 3.9)
  double goal_position_tolerance = 0.02;  ///< [m] stop within this of the goal position ...
  double goal_angle_tolerance = 0.05;     ///< [rad] ... and this of its heading
  /// [m] the pushing point on the bumper in the robot frame (x forward, y left): it must lie off
  /// the wheel axis (x != 0) to be holonomic for a unicycle. A Turtlebot's bumper front: (0.165, 0).
  Eigen::Vector2d bumper_point{0.165, 0.0};
  BaseLimits limits;
  std::string validate() const;  ///< what is wrong, or empty
};

/// The box pose (x, y, theta) in the goal's frame, theta wrapped to (-pi, pi].
Eigen::Vector3d poseInGoalFrame(const Eigen::Vector3d& box, const Eigen::Vector3d& goal);

struct PushDecision {
  bool at_goal = false;       ///< within both goal tolerances: stop
  double phi = 0.0;           ///< [rad] pushing angle in the box frame, clamped
  bool inside_table = false;  ///< the table interpolated (false: its hull fallback was used)
  bool clamped = false;       ///< the table's angle exceeded max_angle
};

/// The feedback law: phi = u(pose of the box relative to the goal).
PushDecision decide(const FeedbackTable& table, const PushControllerParams& p, const Eigen::Vector3d& box,
                    const Eigen::Vector3d& goal, FeedbackTable::Cursor* cursor = nullptr);

struct BaseCommand {
  double v = 0.0;      ///< [m/s] forward
  double omega = 0.0;  ///< [rad/s] counter-clockwise
  bool limited = false;  ///< scaled down by a velocity or acceleration limit
};

/// The unicycle command (v, omega) that moves the bumper point b (robot frame) with the world
/// velocity `point_velocity`: in the robot frame b moves at (v - omega b_y, omega b_x), so
/// omega = V_y / b_x and v = V_x + omega b_y. The command is then scaled (direction kept) into
/// the velocity limits, and towards `previous` within the acceleration limits over dt [s].
BaseCommand baseCommand(const Eigen::Vector2d& point_velocity, double robot_heading, const PushControllerParams& p,
                        const BaseCommand& previous, double dt);

/// The contact's world velocity for pushing angle phi on a box at heading theta: v R(theta) n_phi.
Eigen::Vector2d contactVelocity(double speed, double theta, double phi);

/// A pushing law: the decision at time t [s] for the box at pose (world).
using PushLaw = std::function<PushDecision(double, const Eigen::Vector3d&)>;

/// The feedback table's law: decide() with its own cursor (the walk starts from the previous
/// query's cell). The law keeps a reference to `table`.
PushLaw tableLaw(const FeedbackTable& table, const PushControllerParams& p, const Eigen::Vector3d& goal);

/// The open-loop plan as a law: segment k's angle for t in [k t_f / N, (k + 1) t_f / N), the last
/// one after t_f, whatever the pose; it stops at the goal like the feedback law.
PushLaw openLoopLaw(const std::vector<double>& angles, double final_time, const PushControllerParams& p,
                    const Eigen::Vector3d& goal);

/// Online re-optimisation as a law — a comparison beyond the thesis, not its method: every
/// `replan_period` [s] the time-optimal problem (Sec. 3.2) is solved again from the measured pose
/// to the goal (the planner's deterministic starts, the previous plan as warm start), and that
/// plan is followed until the next solve; when the goal has become unreachable, the
/// closest-approach plan. It answers what the table's interpolation costs: the optimizer's own
/// answer from every pose the disturbed box reaches. The object is assumed at rest in rotation
/// (omega = 0) at every replan, as in the table's pose-only law. The plans keep the planner's
/// options' t_f limit (the table's 30 s: no loops around the goal); with `allow_loops`, when that
/// direct approach would miss the goal tolerances, the solve is repeated with the planner's
/// automatic limit (20 (d + 1 m) / v), which has room for a loop, and while a loop is followed it
/// is re-planned first.
/// The law keeps a reference to `planner`.
PushLaw replanningLaw(const PushPlanner& planner, const PushControllerParams& p, const Eigen::Vector3d& goal,
                      int segments, double replan_period, bool allow_loops = false);

struct AdaptiveLawParams {
  double replan_period = 0.25;  ///< [s] between Ipopt solves once replanning
  bool allow_loops = true;      ///< as replanningLaw's
  /// Estimates |c| below this are taken as none (friction_estimator.h; c = 0.05 is 5 % more friction
  /// on one side): the table law stays in charge, and no body is rebuilt for noise.
  double dead_band = 0.05;
  SideFrictionEstimatorParams estimator;  ///< its speed is set from the law's
  std::string validate() const;  ///< what is wrong, or empty
};

/// The adaptive law — beyond the thesis, its Sec. 4.4's future work ("online estimation
/// techniques to enable the feedback control law to be updated"). Every control step the pose goes
/// to a SideFrictionEstimator (friction_estimator.h). While it sees no disturbance, the table law
/// decides (decide(), the thesis's Sec. 4.2; with `table` null, the optimizer from the start). From
/// the first estimate outside the dead band on, for the rest of the push, the time-optimal problem
/// is solved every replan_period from the measured pose on the body with the current estimate, as
/// if it would last (warm-started, the plan followed between solves, loops as in replanningLaw).
/// A loop is planned only when no direct approach comes within the goal tolerances on the
/// estimated body nor on the nominal one (the disturbance may end any moment). The law keeps
/// references to `planner` (nominal body, solver options) and `table`.
PushLaw adaptiveLaw(const PushPlanner& planner, const PushControllerParams& p, const Eigen::Vector3d& goal,
                    int segments, const AdaptiveLawParams& params = {}, const FeedbackTable* table = nullptr);

/// A support-friction disturbance: support `support` has its mu scaled by `scale` from t_start
/// to t_end [s] (t_end = infinity: sustained).
struct FrictionDisturbance {
  int support = 0;
  double scale = 1.0;
  double t_start = 0.0;
  double t_end = std::numeric_limits<double>::infinity();
};

struct ClosedLoopRun {
  bool reached = false;          ///< the box came within both goal tolerances
  Eigen::Vector3d final_error = Eigen::Vector3d::Zero();  ///< at the end (the closest approach if not reached)
  double time = 0.0;             ///< [s] when it stopped
  double path_length = 0.0;      ///< [m] travelled by the box centre
  int left_table = 0;            ///< control steps that used the table's hull fallback
  /// (t, x, y, theta, phi) every control step.
  std::vector<Eigen::Matrix<double, 5, 1>> trajectory;
};

/// Runs a pushing law on the fixed-contact model (point_contact_model.h) of `body`, with the
/// given disturbances, from `start` until it reaches `goal`, passes it by more than `pass_limit`
/// [m] (along the goal's heading: a law without loops cannot bring it back; infinity for one
/// with), or `max_time` [s]. `law(t, box pose) -> phi` is asked every control_period [s] and held
/// between.
ClosedLoopRun runClosedLoop(const Body& body, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                            const PushControllerParams& p, const std::vector<FrictionDisturbance>& disturbances,
                            const PushLaw& law, double max_time, double control_period = 0.05,
                            double pass_limit = 0.5);

}  // namespace point_push
