// The full dynamic point-contact model (thesis Sec. 2.2, Eq. 2.1-2.17, derived again): the contact
// point C is fixed on the body and moves at speed v in the direction phi fixed in the body frame
// (perfectly rough contact, mu_c = infinity).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "point_push/mechanics/body.h"
#include "point_push/mechanics/support_friction.h"

namespace point_push {

/// State of the fixed-contact model: object centre (x, y) [m] and heading theta [rad] in the world,
/// angular velocity omega [rad/s].
using PushState = Eigen::Vector4d;

/// Eq. 2.17, with the angular acceleration from a moment balance about the contact point done
/// right (the printed Eq. 2.10 mislabels I_c; doc/design.md, "Physics notes"):
///   (I_o + m |p_c|^2) omega_dot = m v omega (p_c . n_phi) + sum_i (p_i - p_c) x f_i,
///   f_i = -mu_i N_i v_i / |v_i|,   v_i = v n_phi + omega D (p_i - p_c)       (Eq. 2.11, 2.12)
/// all in the body frame. omega_dot depends on omega only (not on the pose): that is what makes a
/// steady state exist for constant phi.
class PointContactModel {
 public:
  explicit PointContactModel(const Body& body,
                             double friction_regularisation = kDefaultFrictionRegularisation);

  /// omega_dot [rad/s^2] for pushing speed v [m/s], pushing angle phi [rad] (body frame).
  double angularAcceleration(double v, double phi, double omega) const;
  /// d/dt of (x, y, theta, omega), Eq. 2.17.
  PushState derivative(const PushState& s, double v, double phi) const;
  /// The same, with its exact Jacobians A = d(derivative)/d(state) and b = d(derivative)/d(phi)
  /// (for the planner's forward sensitivities; tested against finite differences).
  PushState derivative(const PushState& s, double v, double phi, Eigen::Matrix4d& A,
                       Eigen::Vector4d& b) const;

  /// Moment of the support friction about the contact point [N m], body frame.
  double frictionMoment(double v, double phi, double omega) const;
  /// Total power of the support friction forces [W] (never positive).
  double frictionPower(double v, double phi, double omega) const;
  /// Pushing force f_c on the body [N] in the body frame (Eq. 2.15 with the corrected omega_dot).
  Eigen::Vector2d contactForce(double v, double phi, double omega) const;
  /// Kinetic energy [J] of the body in state s.
  double kineticEnergy(const PushState& s, double v, double phi) const;

  /// Contact point in the world [m] for state s.
  Eigen::Vector2d contactInWorld(const PushState& s) const;

  const Body& body() const { return body_; }
  double frictionRegularisation() const { return eps_; }

 private:
  Body body_;
  double eps_;
  Eigen::Vector2d pc_;
  double mass_;
  double inertia_contact_;          // I_o + m |p_c|^2
  std::vector<Eigen::Vector2d> r_;  // p_i - p_c
  std::vector<double> mu_n_;        // mu_i N_i
};

}  // namespace point_push
