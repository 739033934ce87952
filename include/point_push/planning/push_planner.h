// Near time-optimal pushing plans (thesis ch. 3): the pushing angle phi piecewise constant over N
// equal segments (Fig. 3.2) and the final time t_f; minimise t_f (Eq. 3.4) subject to reaching the
// goal pose (Eq. 3.6) with |phi_i| <= phi_max (Eq. 3.9), at constant pushing speed, over the
// fixed-contact dynamic model (point_contact_model.h). Solved by Ipopt with exact first
// derivatives (forward sensitivities through the RK4 steps) behind this interface; Ipopt types
// never appear here. The thesis's own method, Nelder-Mead on a penalty, is the baseline.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "point_push/mechanics/body.h"
#include "point_push/mechanics/push_task.h"
#include "point_push/planning/nlp.h"

namespace point_push {

/// Largest number of segments a request may ask for.
constexpr int kMaxPlanSegments = 200;

/// What a request may ask for, so that one plan's work stays bounded (a planner serving others
/// must not be tied up by one request). Beyond these the request is refused, naming the field.
/// [m/s] pushing speed range: the omega transient's decay rate grows as the speed falls, and the
/// RK4 step with it, so the steps over a push grow like 1 / v^2 (0.01 m/s: 45 000 steps for the
/// thesis's 1 m goal); 5 m/s is far beyond any pushing robot and the model's quasi-static checks.
constexpr double kMinPlanSpeed = 0.01;
constexpr double kMaxPlanSpeed = 5.0;
/// [m] largest start-to-goal distance: a push planned at constant speed is a local manoeuvre
/// (the thesis's goals are about 1 m away), and the solve time grows with the horizon.
constexpr double kMaxPlanDistance = 20.0;
/// [m] largest |x|, |y| of a start or goal: keeps the positions' rounding far below the
/// planner's 0.1 mm tolerance.
constexpr double kMaxPlanCoordinate = 1e4;
/// [rad] largest |theta| of a start or goal (about 16 turns). Headings are compared on the circle
/// (unless PlannerOptions::heading_on_circle is false), and then wrapped into [-pi, pi] first.
constexpr double kMaxPlanHeading = 100.0;
/// Largest RK4 steps x (N + 1) sensitivity columns of one shooting evaluation: bounds the cost of
/// one solver iteration (about 0.3 s at the limit on one core of the 2-core AMD EPYC VM it was
/// measured on) and so how far past a deadline a solve can
/// run. The thesis's case (N = 6, 0.1 m/s) needs about 3 700.
constexpr long kMaxPlanWork = 1000000;

/// One planning query. Poses are (x [m], y [m], theta [rad]) of the object centre in the world.
struct PlanRequest {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  /// Speed, angle limit and N, the last in 1..kMaxPlanSegments here (see validate()).
  PushTask task;
  /// Warm start (N angles then t_f), e.g. the previous plan of a re-planning law; used first when
  /// its size matches task.segments + 1. Per query, so one planner serves many callers.
  std::vector<double> warm_start;
};

/// Solver settings; defaults in exactly this one place.
struct PlannerOptions {
  /// [s] longest RK4 step. Steps per segment are fixed per plan (from the first guess) so the map
  /// stays smooth in t_f; the step is also kept below 1 / (the stiffest rate of the omega
  /// transient), so RK4 stays accurate at low speeds where friction makes the transient fast.
  /// At 0.1 m/s with the default box 20 ms steps change the planned angles by 1e-5 rad against 5
  /// ms.
  double rk4_step = 0.02;
  double position_tolerance = 1e-4;  ///< [m] terminal position error accepted as reached
  double angle_tolerance = 1e-4;     ///< [rad] terminal heading error accepted as reached
  int max_iterations = 300;          ///< per Ipopt solve
  /// Ipopt's KKT solver, "dense" or "mumps": IpoptSettings::linear_solver, whose default this is.
  std::string linear_solver = IpoptSettings().linear_solver;
  /// The deterministic starts are: the request's warm start (if any), a quasi-static Dubins guess
  /// at 80 % of the turning limit, a tighter and a gentler one, and pushing straight. By default
  /// the first is solved and the others only if it does not reach the goal; with multi_start all
  /// are tried (stopping once two agree on the final time within 0.1 %) and the fastest plan is
  /// kept.
  bool multi_start = false;
  /// [s] longest plan accepted; 0: automatic, 20 (d + 1 m) / v for a goal d away — room for loops.
  /// A tighter limit makes goals that need a detour unreachable rather than slow.
  double max_final_time = 0.0;
  /// Compare the final heading with the goal's on the circle (any number of extra turns allowed),
  /// or as plain numbers (the object must turn by exactly goal - start).
  bool heading_on_circle = true;
  /// [s] wall-clock limit of one plan() call (0: none): the solver is stopped after the iteration
  /// that passes it, and the plan is answered with status kDeadline and the closest pose so far.
  double time_limit = 0.0;
};

enum class PlanStatus {
  kSolved,          ///< goal reached within the tolerances
  kUnreachable,     ///< no start converged to the goal; closest_pose is the nearest reached
  kInvalidRequest,  ///< NaN, N < 1, speed <= 0, ...: message says which
  kDeadline,        ///< stopped at PlannerOptions::time_limit; closest_pose is the nearest so far
  kCancelled,       ///< stopped by the caller's cancel flag; closest_pose as for kDeadline
};
const char* toString(PlanStatus s);

struct PlanResult {
  PlanStatus status = PlanStatus::kInvalidRequest;
  bool success = false;        ///< status == kSolved
  std::string message;         ///< why not, when not
  double final_time = 0.0;     ///< [s] t_f
  std::vector<double> angles;  ///< [rad] phi_1..phi_N
  Eigen::Vector3d final_pose =
      Eigen::Vector3d::Zero();  ///< reached (closest pose when unreachable)
  Eigen::Vector3d terminal_error =
      Eigen::Vector3d::Zero();  ///< final - goal, heading on the circle
  int iterations = 0;           ///< solver iterations over all starts
  double solve_ms = 0.0;        ///< [ms] wall time of plan()
  /// Predicted object path (t [s], x [m], y [m], theta [rad]), one sample per RK4 step.
  std::vector<Eigen::Vector4d> path;
};

class PushPlanner {
 public:
  explicit PushPlanner(const Body& body, const PlannerOptions& options = {});

  /// What is wrong with a request, naming the field (a pose component not finite or beyond
  /// kMaxPlanCoordinate / kMaxPlanHeading, the goal beyond kMaxPlanDistance, speed outside
  /// [kMinPlanSpeed, kMaxPlanSpeed], N out of 1..kMaxPlanSegments, max_angle outside (0, pi/2)),
  /// or nullopt; plan() refuses such requests with this message, and also one whose shooting
  /// evaluation would exceed kMaxPlanWork.
  static std::optional<std::string> validate(const PlanRequest& request);

  /// Ipopt, deterministic multi-start (a quasi-static Dubins-like guess first), warm start. A
  /// start within the tolerances of the goal is answered at once as solved with t_f = 0.
  /// Reached means: the terminal error within PlannerOptions' position and angle tolerances,
  /// whichever solver run found it. Stops at options().time_limit (kDeadline) or when `cancel`
  /// becomes true (kCancelled; it may be set from another thread). Thread-safe: concurrent calls
  /// share nothing but the body and the options.
  PlanResult plan(const PlanRequest& request, const std::atomic<bool>* cancel = nullptr) const;
  /// The thesis's method (Sec. 3.2): Nelder-Mead on t_f + a penalty on the terminal error, same
  /// model and integrator.
  PlanResult planNelderMead(const PlanRequest& request) const;

  /// Simulates given angles and final time with the planner's integrator (for replays and tests).
  std::vector<Eigen::Vector4d> predict(const PlanRequest& request,
                                       const std::vector<double>& angles, double final_time) const;

  const Body& body() const { return body_; }
  const PlannerOptions& options() const { return options_; }

 private:
  Body body_;
  PlannerOptions options_;
};

}  // namespace point_push
