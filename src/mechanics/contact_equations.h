// The contact model's equations of motion (contact_dynamics.h), generic in the scalar type: double
// for the simulator, an automatic-differentiation scalar (Eigen's AutoDiffScalar) for the
// rolling-contact planner's exact derivatives (planning/rolling_problem.cpp). Internal header.
#pragma once

#include <Eigen/Dense>
#include <cmath>

#include "point_push/mechanics/body.h"
#include "point_push/mechanics/contact_dynamics.h"

namespace point_push {
namespace contact_equations {

template <class T>
using Vec2 = Eigen::Matrix<T, 2, 1>;
template <class T>
using Mat2 = Eigen::Matrix<T, 2, 2>;

template <class T>
Vec2<T> perp(const Vec2<T>& p) {  // D p, Eq. 2.4
  return Vec2<T>(-p.y(), p.x());
}
template <class T>
T cross(const Vec2<T>& a, const Vec2<T>& b) {
  return a.x() * b.y() - a.y() * b.x();
}
template <class T>
Mat2<T> rotation(const T& th) {
  using std::cos;
  using std::sin;
  Mat2<T> r;
  r << cos(th), -sin(th), sin(th), cos(th);
  return r;
}

/// The face that carries the contact: outward normal, tangent D n and offset (n . p = d on it).
struct Face {
  Eigen::Vector2d n_b, t_b;
  double d;
};

template <class T>
struct Command {
  Vec2<T> velocity, acceleration;
  T angular_velocity, angular_acceleration;
};

template <class T>
struct Solution {
  Eigen::Matrix<T, 3, 1> acc;  // ax, ay, alpha
  T lambda_n, lambda_t;
  T support_power;  // sum of f_i . v_i
  T slip;           // sigma
};

/// Support friction (Eq. 2.11), regularised: -mu N v / sqrt(|v|^2 + eps^2).
template <class T>
Vec2<T> supportFriction(const Vec2<T>& v, double mu_n, double eps) {
  using std::sqrt;
  const T speed = sqrt(v.squaredNorm() + eps * eps);
  return Vec2<T>(-mu_n / speed * v);
}

/// Accelerations and contact forces for state `s` (ContactState's layout: x, y, theta, vx, vy,
/// omega, px, py, gamma, ...) under the pusher command, in `mode` (Separated: no contact force;
/// Stick: rolling without slip; Slide: the force on the cone's edge, slip_sign its direction).
/// Gap and slip drift decay at rate k (Baumgarte).
template <class T, class State>
Solution<T> solve(const Body& body, const Face& face, double r, double mu_c, double k, double eps,
                  const State& s, const Command<T>& cmd, ContactMode mode, double slip_sign) {
  namespace si = state_index;
  const Mat2<T> R = rotation<T>(s(si::kTheta));
  const Vec2<T> o(s(si::kX), s(si::kY)), vo(s(si::kVx), s(si::kVy)), P(s(si::kPx), s(si::kPy));
  const T omega = s(si::kOmega);
  const double m = body.mass(), I = body.inertia();
  const Vec2<T> n_b = face.n_b.cast<T>(), t_b = face.t_b.cast<T>();
  // Geometry: tip centre relative to the object in the body frame, the contact on the face.
  const Vec2<T> w = R.transpose() * (P - o);
  const T gap = n_b.dot(w) - face.d - r;
  const Vec2<T> contact = face.d * n_b + t_b.dot(w) * t_b;
  const Vec2<T> lever = R * contact;

  Vec2<T> F = Vec2<T>::Zero();
  T M = T(0.0);
  Solution<T> sol;
  sol.support_power = T(0.0);
  for (const auto& sp : body.supports()) {
    const Vec2<T> rho = R * sp.position.cast<T>();
    const Vec2<T> vi = vo + omega * perp<T>(rho);
    const Vec2<T> f = supportFriction<T>(vi, sp.mu * sp.normal_force, eps);
    F += f;
    M += cross<T>(rho, f);
    sol.support_power += f.dot(vi);
  }
  // w_dot = R^T (P_dot - v_o) - omega D w; w_ddot = R^T (P_ddot - a) - alpha D w - omega D R^T
  // (P_dot - v_o) - omega D w_dot.
  const Vec2<T> rel = R.transpose() * (cmd.velocity - vo);
  const Vec2<T> w_dot = rel - omega * perp<T>(w);
  // Slip of the pusher's surface over the face: sigma = s_dot + r (omega - omega_pusher).
  sol.slip = t_b.dot(w_dot) + r * (omega - cmd.angular_velocity);
  if (mode == ContactMode::Separated) {
    sol.acc << F / m, M / I;
    sol.lambda_n = sol.lambda_t = T(0.0);
    return sol;
  }
  const Vec2<T> known =
      R.transpose() * cmd.acceleration - omega * perp<T>(rel) - omega * perp<T>(w_dot);
  const T gap_dot = n_b.dot(w_dot);
  const Vec2<T> nw = R * n_b, tw = R * t_b;
  const Vec2<T> Dw = perp<T>(w);

  // Unknowns z = (ax, ay, alpha, lambda_n, lambda_t); contact force on the body -lambda_n nw +
  // lambda_t tw.
  Eigen::Matrix<T, 5, 5> A = Eigen::Matrix<T, 5, 5>::Zero();
  Eigen::Matrix<T, 5, 1> b;
  A(0, 0) = T(m), A(0, 3) = nw.x(), A(0, 4) = -tw.x(), b(0) = F.x();  // Newton
  A(1, 1) = T(m), A(1, 3) = nw.y(), A(1, 4) = -tw.y(), b(1) = F.y();
  A(2, 2) = T(I), A(2, 3) = cross<T>(lever, nw), A(2, 4) = -cross<T>(lever, tw), b(2) = M;  // Euler
  // Gap: g_ddot = n_b . w_ddot = -2 k g_dot - k^2 g (critically damped drift); n_b^T R^T a = nw .
  // a.
  A(3, 0) = -nw.x(), A(3, 1) = -nw.y(), A(3, 2) = -n_b.dot(Dw);
  b(3) = -2.0 * k * gap_dot - k * k * gap - n_b.dot(known);
  if (mode == ContactMode::Stick) {
    // Rolling without slip: sigma_dot = t_b . w_ddot + r (alpha - alpha_pusher) = -k sigma.
    A(4, 0) = -tw.x(), A(4, 1) = -tw.y(), A(4, 2) = -t_b.dot(Dw) + r;
    b(4) = -k * sol.slip - t_b.dot(known) + r * cmd.angular_acceleration;
  } else {
    // Sliding: the force on the cone's edge, friction dragging the body along the tip's slip.
    A(4, 4) = T(1.0), A(4, 3) = T(-mu_c * slip_sign), b(4) = T(0.0);
  }
  const Eigen::Matrix<T, 5, 1> z = A.partialPivLu().solve(b);
  sol.acc = z.template head<3>();
  sol.lambda_n = z(3);
  sol.lambda_t = z(4);
  return sol;
}

}  // namespace contact_equations
}  // namespace point_push
