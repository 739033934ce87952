#include "point_push/mechanics/point_contact_model.h"

#include <cmath>

namespace point_push {
namespace {
// D p for D = [0 -1; 1 0] (Eq. 2.4): rotation by +90 degrees.
inline Eigen::Vector2d perp(const Eigen::Vector2d& p) { return {-p.y(), p.x()}; }
inline double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}
}  // namespace

PointContactModel::PointContactModel(const Body& body, double friction_regularisation)
    : body_(body), eps_(friction_regularisation), pc_(body.contact()), mass_(body.mass()) {
  if (!(friction_regularisation > 0.0) || !std::isfinite(friction_regularisation))
    throw BodyError("friction regularisation: must be > 0");
  inertia_contact_ = body.inertia() + mass_ * pc_.squaredNorm();
  for (const auto& s : body.supports()) {
    r_.push_back(s.position - pc_);
    mu_n_.push_back(s.mu * s.normal_force);
  }
}

double PointContactModel::frictionMoment(double v, double phi, double omega) const {
  const Eigen::Vector2d vc(v * std::cos(phi), v * std::sin(phi));
  double m = 0.0;
  for (size_t i = 0; i < r_.size(); ++i) {
    const Eigen::Vector2d vi = vc + omega * perp(r_[i]);  // Eq. 2.12, body frame
    m += cross(r_[i], supportFriction(vi, mu_n_[i], eps_));
  }
  return m;
}

double PointContactModel::angularAcceleration(double v, double phi, double omega) const {
  const double c = std::cos(phi), s = std::sin(phi);
  const double pc_dot_n = pc_.x() * c + pc_.y() * s;
  double m = mass_ * v * omega * pc_dot_n;
  const double vx = v * c, vy = v * s, eps2 = eps_ * eps_;
  // Inlined frictionMoment(): this is the planner's inner loop.
  for (size_t i = 0; i < r_.size(); ++i) {
    const double rx = r_[i].x(), ry = r_[i].y();
    const double vix = vx - omega * ry, viy = vy + omega * rx;
    const double k = mu_n_[i] / std::sqrt(vix * vix + viy * viy + eps2);
    m -= k * (rx * viy - ry * vix);
  }
  return m / inertia_contact_;
}

PushState PointContactModel::derivative(const PushState& s, double v, double phi) const {
  const double th = s(2), w = s(3);
  const double ct = std::cos(th), st = std::sin(th);
  const double ca = std::cos(th + phi), sa = std::sin(th + phi);
  PushState d;
  d(0) = v * ca + w * (pc_.x() * st + pc_.y() * ct);  // Eq. 2.8 / 2.17
  d(1) = v * sa - w * (pc_.x() * ct - pc_.y() * st);
  d(2) = w;
  d(3) = angularAcceleration(v, phi, w);
  return d;
}

PushState PointContactModel::derivative(const PushState& s, double v, double phi,
                                        Eigen::Matrix4d& A, Eigen::Vector4d& b) const {
  const double th = s(2), w = s(3);
  const double ct = std::cos(th), st = std::sin(th);
  const double ca = std::cos(th + phi), sa = std::sin(th + phi);
  const double cp = std::cos(phi), sp = std::sin(phi);
  const double xc = pc_.x(), yc = pc_.y();
  const double ex = xc * st + yc * ct, ey = xc * ct - yc * st;  // the lever terms of Eq. 2.17
  PushState d;
  d(0) = v * ca + w * ex;
  d(1) = v * sa - w * ey;
  d(2) = w;
  // omega_dot and its derivatives: m v omega (p_c . n) plus the friction moments
  // m_i = -mu_i N_i c_i / s_i with c_i = r_i x v_i, s_i = sqrt(|v_i|^2 + eps^2). With
  // v_i = v n + omega D r_i: dc_i/domega = |r_i|^2, v_i . dv_i/domega = c_i,
  // dc_i/dphi = v (r_i . n), v_i . dv_i/dphi = v omega (r_i . n).
  const double pcn = xc * cp + yc * sp;
  double moment = mass_ * v * w * pcn;
  double dm_dw = mass_ * v * pcn;
  double dm_dphi = mass_ * v * w * (-xc * sp + yc * cp);
  const double vx = v * cp, vy = v * sp, eps2 = eps_ * eps_;
  for (size_t i = 0; i < r_.size(); ++i) {
    const double rx = r_[i].x(), ry = r_[i].y();
    const double vix = vx - w * ry, viy = vy + w * rx;
    const double si = std::sqrt(vix * vix + viy * viy + eps2);
    const double ci = rx * viy - ry * vix;
    const double rn = rx * cp + ry * sp;
    const double k = mu_n_[i] / si;
    moment -= k * ci;
    dm_dw -= k * ((rx * rx + ry * ry) - ci * ci / (si * si));
    dm_dphi -= k * v * rn * (1.0 - ci * w / (si * si));
  }
  d(3) = moment / inertia_contact_;
  A.setZero();
  A(0, 2) = -v * sa + w * ey;
  A(0, 3) = ex;
  A(1, 2) = v * ca + w * ex;
  A(1, 3) = -ey;
  A(2, 3) = 1.0;
  A(3, 3) = dm_dw / inertia_contact_;
  b << -v * sa, v * ca, 0.0, dm_dphi / inertia_contact_;
  return d;
}

double PointContactModel::frictionPower(double v, double phi, double omega) const {
  const Eigen::Vector2d vc(v * std::cos(phi), v * std::sin(phi));
  double p = 0.0;
  for (size_t i = 0; i < r_.size(); ++i) {
    const Eigen::Vector2d vi = vc + omega * perp(r_[i]);
    p += supportFriction(vi, mu_n_[i], eps_).dot(vi);
  }
  return p;
}

Eigen::Vector2d PointContactModel::contactForce(double v, double phi, double omega) const {
  const Eigen::Vector2d n(std::cos(phi), std::sin(phi));
  const double wdot = angularAcceleration(v, phi, omega);
  // Body-frame acceleration of the centre of mass (Eq. 2.9 rotated into the body frame):
  // R^T p_o_ddot = v omega D n_phi - omega_dot D p_c + omega^2 p_c.
  const Eigen::Vector2d acc = v * omega * perp(n) - wdot * perp(pc_) + omega * omega * pc_;
  Eigen::Vector2d friction = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < r_.size(); ++i)
    friction += supportFriction(v * n + omega * perp(r_[i]), mu_n_[i], eps_);
  return mass_ * acc - friction;  // Eq. 2.15
}

double PointContactModel::kineticEnergy(const PushState& s, double v, double phi) const {
  // Centre-of-mass velocity in the body frame: v n_phi - omega D p_c (Eq. 2.8).
  const Eigen::Vector2d vo = v * Eigen::Vector2d(std::cos(phi), std::sin(phi)) - s(3) * perp(pc_);
  return 0.5 * mass_ * vo.squaredNorm() + 0.5 * body_.inertia() * s(3) * s(3);
}

Eigen::Vector2d PointContactModel::contactInWorld(const PushState& s) const {
  const double ct = std::cos(s(2)), st = std::sin(s(2));
  return {s(0) + ct * pc_.x() - st * pc_.y(), s(1) + st * pc_.x() + ct * pc_.y()};
}

}  // namespace point_push
