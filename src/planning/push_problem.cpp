#include "point_push/planning/push_problem.h"

#include <cmath>
#include <stdexcept>

namespace point_push {

PushShooting::PushShooting(const PointContactModel& model, const PlanRequest& request,
                           int steps_per_segment, bool heading_on_circle)
    : model_(model),
      req_(request),
      n_(request.task.segments),
      m_(steps_per_segment),
      on_circle_(heading_on_circle) {
  if (n_ < 1 || m_ < 1) throw PlanningError("PushShooting: segments and steps must be >= 1");
}

namespace {

// The sensitivities carried through a segment's RK4 steps: d(state) / d(theta, omega at the
// segment's start, phi_k, t_f through this segment's steps). The state Jacobian A of
// PointContactModel::derivative (Eq. 2.17) has no x or y column (nothing depends on the
// position), so d(state) / d(x, y at the segment's start) stays (e_x, e_y) and is not carried.
using Sens = Eigen::Matrix4d;

// A M for that A: x_dot and y_dot depend on theta and omega only, theta_dot = omega, omega_dot on
// omega only, so A's nonzeros are A(0..1, 2..3), A(2, 3) = 1 and A(3, 3): 6 rows of M scaled and
// added instead of a dense 4 x 4 product. The Jacobian test against finite differences checks
// the structure too.
Sens timesStateJacobian(const Eigen::Matrix4d& A, const Sens& M) {
  Sens r;
  r.row(0) = A(0, 2) * M.row(2) + A(0, 3) * M.row(3);
  r.row(1) = A(1, 2) * M.row(2) + A(1, 3) * M.row(3);
  r.row(2) = A(2, 3) * M.row(3);
  r.row(3) = A(3, 3) * M.row(3);
  return r;
}

}  // namespace

void PushShooting::simulate(const Eigen::VectorXd& z, bool with_jac,
                            std::vector<Eigen::Vector4d>* path) const {
  const double v = req_.task.speed, tf = z(n_);
  const double h = tf / (n_ * m_), dh = 1.0 / (n_ * m_);  // dh = d h / d t_f
  PushState s(req_.start(0), req_.start(1), req_.start(2), 0.0);
  // Sensitivities per segment (Sens above), chained at the end: a fixed 4 x 4, whatever N is.
  std::vector<Eigen::Matrix4d> transition(with_jac ? n_ : 0);
  std::vector<Eigen::Vector4d> by_phi(with_jac ? n_ : 0), by_time(with_jac ? n_ : 0);
  Eigen::Matrix4d A;
  Eigen::Vector4d b;
  double t = 0.0;
  if (path) path->push_back(Eigen::Vector4d(0.0, s(0), s(1), s(2)));
  for (int k = 0; k < n_; ++k) {
    const double phi = z(k);
    Sens M = Sens::Zero();
    M(2, 0) = M(3, 1) = 1.0;
    for (int j = 0; j < m_; ++j) {
      if (!with_jac) {
        const PushState k1 = model_.derivative(s, v, phi);
        const PushState k2 = model_.derivative(PushState(s + 0.5 * h * k1), v, phi);
        const PushState k3 = model_.derivative(PushState(s + 0.5 * h * k2), v, phi);
        const PushState k4 = model_.derivative(PushState(s + h * k3), v, phi);
        s += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      } else {
        // Forward sensitivity of one RK4 step: every stage differentiated; phi enters through b
        // (column 2), t_f through h (column 3).
        const PushState k1 = model_.derivative(s, v, phi, A, b);
        Sens d1 = timesStateJacobian(A, M);
        d1.col(2) += b;
        Sens Mi = M + 0.5 * h * d1;
        Mi.col(3) += 0.5 * dh * k1;
        const PushState k2 = model_.derivative(PushState(s + 0.5 * h * k1), v, phi, A, b);
        Sens d2 = timesStateJacobian(A, Mi);
        d2.col(2) += b;
        Mi = M + 0.5 * h * d2;
        Mi.col(3) += 0.5 * dh * k2;
        const PushState k3 = model_.derivative(PushState(s + 0.5 * h * k2), v, phi, A, b);
        Sens d3 = timesStateJacobian(A, Mi);
        d3.col(2) += b;
        Mi = M + h * d3;
        Mi.col(3) += dh * k3;
        const PushState k4 = model_.derivative(PushState(s + h * k3), v, phi, A, b);
        Sens d4 = timesStateJacobian(A, Mi);
        d4.col(2) += b;
        const PushState incr = k1 + 2.0 * k2 + 2.0 * k3 + k4;
        M += (h / 6.0) * (d1 + 2.0 * d2 + 2.0 * d3 + d4);
        M.col(3) += (dh / 6.0) * incr;
        s += (h / 6.0) * incr;
      }
      t += h;
      if (path) path->push_back(Eigen::Vector4d(t, s(0), s(1), s(2)));
    }
    if (with_jac) {
      transition[k].setIdentity();
      transition[k].rightCols<2>() = M.leftCols<2>();
      by_phi[k] = M.col(2);
      by_time[k] = M.col(3);
    }
  }
  state_ = s;
  if (!with_jac) return;
  // Chain rule backwards: d(final)/d(phi_k) = Phi_{N-1} ... Phi_{k+1} by_phi_k, and t_f sums the
  // same over every segment's steps.
  jac_.setZero(4, n_ + 1);
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
  for (int k = n_ - 1; k >= 0; --k) {
    jac_.col(k) = P * by_phi[k];
    jac_.col(n_) += P * by_time[k];
    P = P * transition[k];
  }
}

const PushState& PushShooting::finalState(const Eigen::VectorXd& z,
                                          const Eigen::MatrixXd** jac) const {
  const bool same = cached_z_.size() == z.size() && cached_z_ == z;
  if (!same || (jac && !cached_jac_)) {
    simulate(z, jac != nullptr, nullptr);
    cached_z_ = z;
    cached_jac_ = jac != nullptr;
  }
  if (jac) *jac = &jac_;
  return state_;
}

Eigen::Vector3d PushShooting::terminalError(const Eigen::VectorXd& z, Eigen::MatrixXd* jac,
                                            bool derivatives) const {
  const Eigen::MatrixXd* J = nullptr;
  const PushState& s = finalState(z, (jac || derivatives) ? &J : nullptr);
  if (jac) *jac = J->topRows<3>();
  // Headings compared on the circle (d wrap / d theta = 1 away from the cut at pi).
  const double dtheta = s(2) - req_.goal(2);
  return {s(0) - req_.goal(0), s(1) - req_.goal(1),
          on_circle_ ? std::remainder(dtheta, 2.0 * M_PI) : dtheta};
}

std::vector<Eigen::Vector4d> PushShooting::path(const Eigen::VectorXd& z) const {
  std::vector<Eigen::Vector4d> out;
  simulate(z, false, &out);
  cached_z_.resize(0);  // simulate() overwrote the cached state
  return out;
}

namespace {
void planBounds(const PlanRequest& r, double t_lo, double t_hi, Eigen::VectorXd& x_lo,
                Eigen::VectorXd& x_hi) {
  const int n = r.task.segments;
  x_lo.resize(n + 1);
  x_hi.resize(n + 1);
  x_lo.head(n).setConstant(-r.task.max_angle);
  x_hi.head(n).setConstant(r.task.max_angle);
  x_lo(n) = t_lo;
  x_hi(n) = t_hi;
}
}  // namespace

TimeOptimalPushProblem::TimeOptimalPushProblem(const PushShooting& shooting, double t_lo,
                                               double t_hi)
    : s_(shooting), t_lo_(t_lo), t_hi_(t_hi) {}

void TimeOptimalPushProblem::bounds(Eigen::VectorXd& x_lo, Eigen::VectorXd& x_hi,
                                    Eigen::VectorXd& g_lo, Eigen::VectorXd& g_hi) const {
  planBounds(s_.request(), t_lo_, t_hi_, x_lo, x_hi);
  g_lo = g_hi = Eigen::Vector3d::Zero();
}

Eigen::VectorXd TimeOptimalPushProblem::objectiveGradient(const Eigen::VectorXd& x) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  g(x.size() - 1) = 1.0;
  return g;
}

Eigen::MatrixXd TimeOptimalPushProblem::constraintJacobian(const Eigen::VectorXd& x) const {
  Eigen::MatrixXd J;
  s_.terminalError(x, &J);
  return J;
}

ClosestApproachProblem::ClosestApproachProblem(const PushShooting& shooting, double t_lo,
                                               double t_hi)
    : s_(shooting), t_lo_(t_lo), t_hi_(t_hi) {}

void ClosestApproachProblem::bounds(Eigen::VectorXd& x_lo, Eigen::VectorXd& x_hi,
                                    Eigen::VectorXd& g_lo, Eigen::VectorXd& g_hi) const {
  planBounds(s_.request(), t_lo_, t_hi_, x_lo, x_hi);
  g_lo.resize(0);
  g_hi.resize(0);
}

double ClosestApproachProblem::objective(const Eigen::VectorXd& x) const {
  Eigen::Vector3d e = s_.terminalError(x);
  e(2) *= kHeadingWeight;
  return 0.5 * e.squaredNorm();
}

Eigen::VectorXd ClosestApproachProblem::objectiveGradient(const Eigen::VectorXd& x) const {
  Eigen::MatrixXd J;
  Eigen::Vector3d e = s_.terminalError(x, &J);
  const Eigen::Vector3d w(1.0, 1.0, kHeadingWeight * kHeadingWeight);
  return J.transpose() * w.cwiseProduct(e);
}

}  // namespace point_push
