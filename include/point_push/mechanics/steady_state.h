// The dynamic steady state omega*(v, phi) of the fixed-contact model and the transient to it
// (thesis Sec. 2.4.1, Figs. 2.19-2.26).
#pragma once

#include <stdexcept>
#include <utility>
#include <vector>

#include "point_push/mechanics/point_contact_model.h"
#include "point_push/util/error.h"

namespace point_push {

/// Band [-] around omega* within which the transient counts as settled (2 %, the usual control
/// engineering settling band).
constexpr double kSettlingBand = 0.02;

struct SteadyState {
  double omega_dynamic = 0.0;       ///< [rad/s] omega* reached from omega = 0
  double omega_quasi_static = 0.0;  ///< [rad/s] v psi(phi), Eq. 2.18
  double settling_time = 0.0;       ///< [s] from omega = 0 until |omega - omega*| <= 2 % |omega*|
};

/// omega_dot depends on omega alone for constant (v, phi), so the transient from omega = 0 is
/// monotone and ends at the first root of omega_dot in the direction it starts to move. Found by
/// scanning (steps of 1 % of v / (largest support distance from the contact)) then bisection.
double dynamicSteadyOmega(const PointContactModel& model, double v, double phi);

/// Settling time [s] of the transient from omega = 0 towards omega_star.
double settlingTime(const PointContactModel& model, double v, double phi, double omega_star);

/// omega(t) of the transient from omega = 0, sampled every dt [s] over duration [s].
std::vector<std::pair<double, double>> omegaTransient(const PointContactModel& model, double v,
                                                      double phi, double duration, double dt);

/// All three numbers for one (v, phi).
SteadyState steadyState(const Body& body, double v, double phi);

}  // namespace point_push
