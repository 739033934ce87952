#include "point_push/mechanics/steady_state.h"

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/quasi_static_model.h"

namespace point_push {
namespace {

double largestLever(const Body& body) {
  double l = 0.0;
  for (const auto& s : body.supports()) l = std::max(l, (s.position - body.contact()).norm());
  return l;
}

using Omega = Eigen::Matrix<double, 1, 1>;

}  // namespace

double dynamicSteadyOmega(const PointContactModel& model, double v, double phi) {
  auto f = [&](double w) { return model.angularAcceleration(v, phi, w); };
  const double f0 = f(0.0);
  if (f0 == 0.0) return 0.0;
  const double dir = f0 > 0.0 ? 1.0 : -1.0;
  const double lever = largestLever(model.body());
  const double step = 0.01 * std::max(std::abs(v), 1e-6) / lever;
  // Beyond 1000 revolutions per metre pushed (or 1e4 rad/s) the object is spinning up, not
  // settling.
  const double limit = std::max(1e4, 2.0 * M_PI * 1000.0 * std::abs(v));
  double lo = 0.0;
  double hi = dir * step;
  while (f(hi) * dir > 0.0) {
    lo = hi;
    hi += dir * step;
    if (std::abs(hi) > limit)
      throw NoSteadyStateError("no steady state: omega grows past " + std::to_string(limit) +
                               " rad/s for v = " + std::to_string(v) +
                               " m/s, phi = " + std::to_string(phi) + " rad");
  }
  for (int i = 0; i < 200 && std::abs(hi - lo) > 1e-15 * std::max(1.0, std::abs(hi)); ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) * dir > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double settlingTime(const PointContactModel& model, double v, double phi, double omega_star) {
  if (omega_star == 0.0) return 0.0;
  auto f = [&](double, const Omega& w) { return Omega(model.angularAcceleration(v, phi, w(0))); };
  AdaptiveOptions o;
  o.max_step = 1e-3;
  AdaptiveIntegrator integ(o);
  Omega w(0.0);
  double t = 0.0;
  const double band = kSettlingBand * std::abs(omega_star);
  // 1e4 s is 3 hours of pushing: a transient longer than that is not one.
  while (t < 1e4) {
    const Omega before = w;
    const double t0 = t;
    t = integ.step(f, t, w, 1e4);
    if (std::abs(w(0) - omega_star) <= band) {
      // Linear interpolation inside the last step: its error is far below the 1 ms step.
      const double e0 = std::abs(before(0) - omega_star) - band;
      const double e1 = std::abs(w(0) - omega_star) - band;
      return t0 + (t - t0) * e0 / (e0 - e1);
    }
  }
  throw NoSteadyStateError("no steady state: the transient has not settled after 1e4 s");
}

std::vector<std::pair<double, double>> omegaTransient(const PointContactModel& model, double v,
                                                      double phi, double duration, double dt) {
  auto f = [&](double, const Omega& w) { return Omega(model.angularAcceleration(v, phi, w(0))); };
  AdaptiveIntegrator integ;
  Omega w(0.0);
  std::vector<std::pair<double, double>> out{{0.0, 0.0}};
  const long n = std::lround(duration / dt);
  for (long k = 1; k <= n; ++k) {
    integ.advance(f, (k - 1) * dt, w, k * dt);
    out.emplace_back(k * dt, w(0));
  }
  return out;
}

SteadyState steadyState(const Body& body, double v, double phi) {
  const PointContactModel model(body);
  SteadyState s;
  s.omega_dynamic = dynamicSteadyOmega(model, v, phi);
  s.omega_quasi_static = v * QuasiStaticModel(body).psi(phi);
  s.settling_time = settlingTime(model, v, phi, s.omega_dynamic);
  return s;
}

}  // namespace point_push
