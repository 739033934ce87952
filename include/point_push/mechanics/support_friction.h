// Coulomb friction at the support points (thesis Eq. 2.11), regularised so that the equations of
// motion stay smooth where a support's velocity passes through zero.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace point_push {

/// Default regularisation speed [m/s] of the support friction: f = -mu N v / sqrt(|v|^2 + eps^2).
/// At 1e-4 m/s the friction force is within 0.5 % of Coulomb's once a support moves faster than
/// 1 mm/s, and the steady states of case study 1 change by less than 0.1 % against eps = 1e-7
/// (test/core/point_contact_test.cpp, RegularisationEffectIsBelowPointOnePercent). Smaller values
/// make the ODE stiff near a stuck support for the 1 ms RK4 steps of the optimizer.
constexpr double kDefaultFrictionRegularisation = 1e-4;

/// Regularised Coulomb friction force on a support moving at velocity `v` [m/s], with mu*N = `mu_n`
/// [N].
inline Eigen::Vector2d supportFriction(const Eigen::Vector2d& v, double mu_n, double eps) {
  const double speed = std::sqrt(v.squaredNorm() + eps * eps);
  return speed > 0.0 ? Eigen::Vector2d(-mu_n / speed * v) : Eigen::Vector2d::Zero();
}

}  // namespace point_push
