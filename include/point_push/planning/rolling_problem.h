// The curved-fence planning variant (thesis Sec. 3.3.2): a round robot of radius r pushes the box
// with its bumper at constant forward speed, the contact rolling along the face without slip; the
// control is the robot's angular velocity, piecewise constant over N equal time segments, and the
// final time. Minimise t_f subject to the box's pose at t_f being the goal, |omega_i| <= bound.
//
// The model is the contact model's (contact_dynamics.h) in its sticking mode, driven by the
// robot's (v, omega): the same equations (contact_equations.h), integrated by RK4 in the scalar
// type of Eigen's forward-mode automatic differentiation, so the constraint Jacobian is exact (no
// finite differences). Differences to ContactDynamics::simulate, which checks a plan: the contact
// is assumed to stick throughout (the thesis's "constrained to roll without sliding"), and a jump
// of omega at a segment boundary is absorbed by the no-slip constraint's stabilisation (rate
// `stabilisation`) instead of an impulse.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "point_push/mechanics/body.h"
#include "point_push/planning/nlp.h"

namespace point_push {

struct RollingPlanRequest {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< box pose (body frame), world
  Eigen::Vector3d goal{1.0, 0.3, 0.0};
  double speed = 0.1;            ///< [m/s] the robot's constant forward speed
  int segments = 6;              ///< N
  double robot_radius = 0.05;    ///< [m] the round pusher (the thesis's Fig. 3.9: 50 mm)
  double max_omega = 1.0;        ///< [rad/s] |omega_i| bound
  double max_final_time = 60.0;  ///< [s]
  std::string validate() const;  ///< what is wrong, or empty
};

struct RollingPlannerOptions {
  double rk4_step = 0.02;  ///< [s] longest RK4 step (steps per segment fixed from the start guess)
  double stabilisation =
      20.0;  ///< [1/s] drift decay of the contact constraints (RK4-stable at the step)
  double face_margin = 0.01;  ///< [m] the contact keeps this far from the face's corners
  IpoptSettings ipopt;
  /// The deterministic starts: constant omega = turn * max_omega over all segments, t_f = 1.2 x
  /// distance / speed. The fastest that reaches the goal is kept (the thesis "started from
  /// multiple initial guesses to confirm the result to be a true minimum").
  std::vector<double> start_turns{0.0, 0.3, -0.3, 0.6, -0.6};
};

struct RollingPlanResult {
  bool success = false;
  std::string message;
  double final_time = 0.0;
  std::vector<double> omegas;                                ///< [rad/s] per segment
  Eigen::Vector3d terminal_error = Eigen::Vector3d::Zero();  ///< predicted pose at t_f minus goal
  int iterations = 0;
  double solve_ms = 0.0;
  std::vector<Eigen::Vector4d> path;        ///< (t, x, y, theta) of the box
  std::vector<Eigen::Vector4d> robot_path;  ///< (t, x, y, gamma) of the robot's centre
};

/// The NLP: x = (omega_1..omega_N, t_f); g(x) = (box pose at t_f - goal = 0, the contact's place
/// along the face within it at 2N samples).
class RollingPushProblem : public NlpProblem {
 public:
  RollingPushProblem(const Body& body, const RollingPlanRequest& request,
                     const RollingPlannerOptions& options, int steps_per_segment);
  int numVariables() const override;
  int numConstraints() const override { return 3 + 2 * req_.segments; }
  void bounds(Eigen::VectorXd& x_lo, Eigen::VectorXd& x_hi, Eigen::VectorXd& g_lo,
              Eigen::VectorXd& g_hi) const override;
  double objective(const Eigen::VectorXd& x) const override;
  Eigen::VectorXd objectiveGradient(const Eigen::VectorXd& x) const override;
  Eigen::VectorXd constraints(const Eigen::VectorXd& x) const override;
  Eigen::MatrixXd constraintJacobian(const Eigen::VectorXd& x) const override;

  /// g(x) (terminal pose minus goal, then the contact's place along the face at the middle and
  /// end of each segment, relative to the face's middle) and optionally its Jacobian and the
  /// sampled paths: one simulation with forward-mode automatic differentiation.
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* g, Eigen::MatrixXd* jacobian,
                std::vector<Eigen::Vector4d>* path = nullptr,
                std::vector<Eigen::Vector4d>* robot_path = nullptr) const;
  /// The box's pose at t_f (and the sampled paths).
  void simulate(const Eigen::VectorXd& x, Eigen::Vector3d* pose,
                std::vector<Eigen::Vector4d>* path = nullptr,
                std::vector<Eigen::Vector4d>* robot_path = nullptr) const;
  /// The contact stays on the face (less face_margin) at every sample.
  bool contactWithinFace(const Eigen::VectorXd& x) const;
  /// The initial state (ContactState's first 9 entries): box at the request's start, the robot
  /// behind the contact point heading along the face's inward normal, all moving at `speed`.
  Eigen::Matrix<double, 9, 1> initialState() const;

 private:
  const Body& body_;
  RollingPlanRequest req_;
  RollingPlannerOptions opt_;
  int steps_;
};

/// Solves from options.start_turns and keeps the fastest plan that reaches the goal within 1 mm
/// and 1 mrad. Throws nothing: a refused request or no solution is success = false with a message.
RollingPlanResult planRolling(const Body& body, const RollingPlanRequest& request,
                              const RollingPlannerOptions& options = {});

}  // namespace point_push
