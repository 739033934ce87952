// The shooting formulation of the time-optimal pushing problem (thesis Sec. 3.2): the object is
// simulated with fixed-step RK4 through N equal segments of constant pushing angle, and the final
// state's derivatives with respect to (phi_1..phi_N, t_f) come from forward sensitivities of the
// RK4 steps themselves — the exact derivative of the discrete map the solver sees, never finite
// differences.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "point_push/mechanics/point_contact_model.h"
#include "point_push/planning/nlp.h"
#include "point_push/planning/push_planner.h"
#include "point_push/util/error.h"

namespace point_push {

/// Weight of the heading error against the position errors [m/rad] in the closest-approach
/// measure: the contact's lever arm of the default box, so 1 rad counts like 0.15 m.
constexpr double kHeadingWeight = 0.15;

class PushShooting {
 public:
  /// z = (phi_1..phi_N, t_f). `steps_per_segment` RK4 steps of t_f / (N m) each. Headings are
  /// compared on the circle unless `heading_on_circle` is false.
  PushShooting(const PointContactModel& model, const PlanRequest& request, int steps_per_segment,
               bool heading_on_circle = true);

  int numVariables() const { return n_ + 1; }
  int steps() const { return m_; }

  /// Final state (x, y, theta, omega), and its 4 x (N+1) Jacobian when jac != nullptr. The last
  /// evaluation is cached (solvers ask for values and derivatives at the same point).
  const PushState& finalState(const Eigen::VectorXd& z,
                              const Eigen::MatrixXd** jac = nullptr) const;
  /// Terminal error (x - x_g, y - y_g, theta - theta_g, wrapped to (-pi, pi] on the circle) and
  /// its Jacobian. Derivatives are computed (and cached) even when jac is null, since a gradient
  /// solver asks for them at almost every point — unless `derivatives` is false (Nelder-Mead).
  Eigen::Vector3d terminalError(const Eigen::VectorXd& z, Eigen::MatrixXd* jac = nullptr,
                                bool derivatives = true) const;
  /// (t, x, y, theta) after every RK4 step, from the start.
  std::vector<Eigen::Vector4d> path(const Eigen::VectorXd& z) const;

  const PlanRequest& request() const { return req_; }

 private:
  void simulate(const Eigen::VectorXd& z, bool with_jac, std::vector<Eigen::Vector4d>* path) const;

  const PointContactModel& model_;
  PlanRequest req_;
  int n_, m_;
  bool on_circle_;
  mutable Eigen::VectorXd cached_z_;
  mutable bool cached_jac_ = false;
  mutable PushState state_;
  mutable Eigen::MatrixXd jac_;
};

/// min t_f s.t. terminal error = 0, |phi_i| <= phi_max, t_f in [t_lo, t_hi] (Eq. 3.4-3.9).
class TimeOptimalPushProblem : public NlpProblem {
 public:
  TimeOptimalPushProblem(const PushShooting& shooting, double t_lo, double t_hi);
  int numVariables() const override { return s_.numVariables(); }
  int numConstraints() const override { return 3; }
  void bounds(Eigen::VectorXd& x_lo, Eigen::VectorXd& x_hi, Eigen::VectorXd& g_lo,
              Eigen::VectorXd& g_hi) const override;
  double objective(const Eigen::VectorXd& x) const override { return x(x.size() - 1); }
  Eigen::VectorXd objectiveGradient(const Eigen::VectorXd& x) const override;
  /// With the sensitivities too (derivatives = true): Ipopt asks for the Jacobian at almost every
  /// point whose constraints it evaluated, and the cached simulation then answers it (4 % faster).
  Eigen::VectorXd constraints(const Eigen::VectorXd& x) const override {
    return s_.terminalError(x, nullptr, true);
  }
  Eigen::MatrixXd constraintJacobian(const Eigen::VectorXd& x) const override;

 private:
  const PushShooting& s_;
  double t_lo_, t_hi_;
};

/// min 1/2 |W e|^2 over the same bounds, W = diag(1, 1, kHeadingWeight): the pose closest to an
/// unreachable goal.
class ClosestApproachProblem : public NlpProblem {
 public:
  ClosestApproachProblem(const PushShooting& shooting, double t_lo, double t_hi);
  int numVariables() const override { return s_.numVariables(); }
  int numConstraints() const override { return 0; }
  void bounds(Eigen::VectorXd& x_lo, Eigen::VectorXd& x_hi, Eigen::VectorXd& g_lo,
              Eigen::VectorXd& g_hi) const override;
  double objective(const Eigen::VectorXd& x) const override;
  Eigen::VectorXd objectiveGradient(const Eigen::VectorXd& x) const override;
  Eigen::VectorXd constraints(const Eigen::VectorXd&) const override { return Eigen::VectorXd(0); }
  Eigen::MatrixXd constraintJacobian(const Eigen::VectorXd& x) const override {
    return Eigen::MatrixXd(0, x.size());
  }

 private:
  const PushShooting& s_;
  double t_lo_, t_hi_;
};

}  // namespace point_push
