// Nelder-Mead simplex minimisation, the thesis's planning baseline (Sec. 3.2 used Matlab's
// fminsearch). The algorithm is fminsearch's, i.e. Lagarias, Reeds, Wright & Wright, "Convergence
// properties of the Nelder-Mead simplex method in low dimensions", SIAM J. Optim. 9(1), 1998:
// reflection 1, expansion 2, contraction 0.5, shrink 0.5, the same trial-point formulas, the same
// acceptance rules and the same stopping rule, so that with fminsearchInitialSteps() and the same
// tolerances it retraces fminsearch step for step. Deterministic: no randomness, no restarts.
#pragma once

#include <Eigen/Core>
#include <functional>

#include "point_push/util/error.h"

namespace point_push {

/// Settings of nelderMead(). The initial simplex is x0 and x0 + step_j e_j, j = 1..n, with step_j
/// from initial_steps if it is non-empty, otherwise initial_step for every coordinate. This is not
/// fminsearch's default (5 % of each nonzero coordinate, 0.00025 for zeros): that scale depends on
/// the magnitude of the start, so a start of zero angles would begin with a 0.00025 rad simplex.
/// Pass initial_steps = fminsearchInitialSteps(x0) to get fminsearch's simplex.
struct NelderMeadOptions {
  double initial_step = 0.1;      ///< [x units] simplex edge along every coordinate, != 0
  Eigen::VectorXd initial_steps;  ///< [x units] per-coordinate edges (size n, all != 0); the sign
                                  ///< sets the direction. Overrides initial_step when non-empty.
  double x_tolerance = 1e-6;      ///< [x units] fminsearch's TolX (see nelderMead())
  double f_tolerance = 1e-9;      ///< [f units] fminsearch's TolFun
  int max_evaluations = 20000;    ///< hard cap on calls of f, >= 1
};

struct NelderMeadResult {
  Eigen::VectorXd x;       ///< best point evaluated
  double f = 0.0;          ///< f(x) (+inf if every value was NaN or +inf)
  int evaluations = 0;     ///< calls of f, <= max_evaluations
  int iterations = 0;      ///< simplex moves (reflect, expand, contract or shrink); fminsearch's
                           ///< output.iterations is one more, as it also counts the initial simplex
  bool converged = false;  ///< the stopping rule held; false when the evaluation budget ran out
};

/// fminsearch's initial simplex edges: 0.05 x0_j for nonzero x0_j, 0.00025 for zeros.
Eigen::VectorXd fminsearchInitialSteps(const Eigen::VectorXd& x0);

/// Minimises f from x0 by the Nelder-Mead simplex method.
///
/// Stops, converged, when both (fminsearch's rule) max_i ||x_i - x_best||_inf <= x_tolerance and
/// max_i |f_i - f_best| <= f_tolerance over the simplex vertices x_i; each tolerance is raised to
/// 10 ulp of |x_best| (largest coordinate) and of f_best as fminsearch does, so zero tolerances
/// still terminate. Stops, not converged, before a step whose evaluations would exceed
/// max_evaluations (a shrink needs n of them): unlike fminsearch, which checks its budget once per
/// iteration, f is never called more than max_evaluations times.
///
/// Box bounds (optional, either or both, size n, lower <= upper, infinities allowed): every trial
/// point is projected onto the box (clamped per coordinate) before it is evaluated, so f is only
/// ever called inside the box; x0 is projected too. An initial vertex x0_j + step_j outside the box
/// is mirrored to x0_j - step_j (or clamped to the farther bound if that is outside too), so the
/// first simplex is not flattened against a face. Projection can flatten the simplex later, which
/// is what lets it settle on a face when the minimum lies outside; it is a heuristic, without the
/// convergence guarantees of a constrained method.
///
/// A NaN value of f is treated as +inf (the point is worse than any finite one), so f may signal
/// an infeasible point by returning NaN or +inf.
///
/// Throws PlanningError for an empty or non-finite x0, a zero or non-finite step, steps or
/// bounds of the wrong size, NaN bounds or lower > upper, negative or NaN tolerances, or
/// max_evaluations < 1.
NelderMeadResult nelderMead(const std::function<double(const Eigen::VectorXd&)>& f,
                            const Eigen::VectorXd& x0, const NelderMeadOptions& o = {},
                            const Eigen::VectorXd* lower = nullptr,
                            const Eigen::VectorXd* upper = nullptr);

}  // namespace point_push
