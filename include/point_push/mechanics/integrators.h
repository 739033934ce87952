// Integrators: fixed-step RK4 (what the optimizer uses: a smooth, fixed-cost map from controls to
// the final state) and an adaptive Dormand-Prince 5(4) with error control (simulation and tools).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace point_push {

/// One classical Runge-Kutta 4 step of y' = f(t, y) over h. State is an Eigen fixed-size vector.
template <class State, class F>
State rk4Step(const F& f, double t, const State& y, double h) {
  const State k1 = f(t, y);
  const State k2 = f(t + 0.5 * h, State(y + 0.5 * h * k1));
  const State k3 = f(t + 0.5 * h, State(y + 0.5 * h * k2));
  const State k4 = f(t + h, State(y + h * k3));
  return y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

/// Error-control settings of AdaptiveIntegrator. The error of a step is measured per component as
/// |e_i| / (abs_tol + rel_tol |y_i|) and the step accepted when the largest is <= 1.
struct AdaptiveOptions {
  double rel_tol = 1e-9;       ///< [-]
  double abs_tol = 1e-11;      ///< [state units]
  double initial_step = 1e-3;  ///< [s]
  double max_step = 1e-2;      ///< [s]
  double min_step = 1e-12;     ///< [s] below this the integration is declared to have failed
};

/// Dormand-Prince 5(4) with FSAL-free error estimation and the standard step-size controller
/// (safety 0.9, growth limited to [0.2, 5]). The step size carries over between calls.
class AdaptiveIntegrator {
 public:
  explicit AdaptiveIntegrator(const AdaptiveOptions& o = {}) : opt_(o), h_(o.initial_step) {}

  /// One accepted step from t, no further than t_limit; returns the new time and updates y.
  /// Throws std::runtime_error if the step size falls below min_step (a singular ODE).
  template <class State, class F>
  double step(const F& f, double t, State& y, double t_limit) {
    for (;;) {
      double h = std::min({h_, opt_.max_step, t_limit - t});
      if (h <= 0.0) return t;
      const State k1 = f(t, y);
      const State k2 = f(t + h / 5, State(y + h * (k1 / 5)));
      const State k3 = f(t + 3 * h / 10, State(y + h * (3.0 / 40 * k1 + 9.0 / 40 * k2)));
      const State k4 =
          f(t + 4 * h / 5, State(y + h * (44.0 / 45 * k1 - 56.0 / 15 * k2 + 32.0 / 9 * k3)));
      const State k5 = f(t + 8 * h / 9, State(y + h * (19372.0 / 6561 * k1 - 25360.0 / 2187 * k2 +
                                                       64448.0 / 6561 * k3 - 212.0 / 729 * k4)));
      const State k6 =
          f(t + h, State(y + h * (9017.0 / 3168 * k1 - 355.0 / 33 * k2 + 46732.0 / 5247 * k3 +
                                  49.0 / 176 * k4 - 5103.0 / 18656 * k5)));
      const State y5 = y + h * (35.0 / 384 * k1 + 500.0 / 1113 * k3 + 125.0 / 192 * k4 -
                                2187.0 / 6784 * k5 + 11.0 / 84 * k6);
      const State k7 = f(t + h, y5);
      const State e = h * (71.0 / 57600 * k1 - 71.0 / 16695 * k3 + 71.0 / 1920 * k4 -
                           17253.0 / 339200 * k5 + 22.0 / 525 * k6 - 1.0 / 40 * k7);
      double err = 0.0;
      for (int i = 0; i < y.size(); ++i)
        err = std::max(
            err, std::abs(e(i)) /
                     (opt_.abs_tol + opt_.rel_tol * std::max(std::abs(y(i)), std::abs(y5(i)))));
      if (!std::isfinite(err)) err = 1e10;
      const double factor = err == 0.0 ? 5.0 : std::clamp(0.9 * std::pow(err, -0.2), 0.2, 5.0);
      if (err <= 1.0) {
        y = y5;
        h_ = h * factor;
        ++accepted_;
        return t + h;
      }
      h_ = h * factor;
      ++rejected_;
      if (h_ < opt_.min_step) throw std::runtime_error("adaptive integrator: step size underflow");
    }
  }

  /// Integrates from t to t_end (exactly), updating y.
  template <class State, class F>
  void advance(const F& f, double t, State& y, double t_end) {
    while (t < t_end) t = step(f, t, y, t_end);
  }

  long acceptedSteps() const { return accepted_; }
  long rejectedSteps() const { return rejected_; }

 private:
  AdaptiveOptions opt_;
  double h_;
  long accepted_ = 0;
  long rejected_ = 0;
};

}  // namespace point_push
