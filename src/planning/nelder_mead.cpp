#include "point_push/planning/nelder_mead.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace point_push {
namespace {

// Lagarias et al.'s (and fminsearch's) coefficients.
constexpr double kReflect = 1.0;   // rho
constexpr double kExpand = 2.0;    // chi
constexpr double kContract = 0.5;  // psi
constexpr double kShrink = 0.5;    // sigma

// Matlab's eps(x): the spacing of doubles at |x| (NaN for infinities, which std::max then ignores).
double ulp(double x) {
  const double a = std::abs(x);
  return std::nextafter(a, std::numeric_limits<double>::infinity()) - a;
}

void require(bool condition, const std::string& what) {
  if (!condition) throw PlanningError("nelderMead: " + what);
}

}  // namespace

Eigen::VectorXd fminsearchInitialSteps(const Eigen::VectorXd& x0) {
  Eigen::VectorXd steps(x0.size());
  for (Eigen::Index j = 0; j < x0.size(); ++j) steps(j) = x0(j) != 0.0 ? 0.05 * x0(j) : 0.00025;
  return steps;
}

NelderMeadResult nelderMead(const std::function<double(const Eigen::VectorXd&)>& f,
                            const Eigen::VectorXd& x0, const NelderMeadOptions& o,
                            const Eigen::VectorXd* lower, const Eigen::VectorXd* upper) {
  const Eigen::Index n = x0.size();
  require(n > 0, "x0 is empty");
  require(x0.allFinite(), "x0 is not finite");
  require(o.initial_steps.size() == 0 || o.initial_steps.size() == n,
          "initial_steps has the wrong size");
  const Eigen::VectorXd steps =
      o.initial_steps.size() == n ? o.initial_steps : Eigen::VectorXd::Constant(n, o.initial_step);
  require(steps.allFinite() && (steps.array() != 0.0).all(),
          "initial steps must be finite and nonzero");
  require(o.x_tolerance >= 0.0 && o.f_tolerance >= 0.0, "tolerances must be >= 0");
  require(o.max_evaluations >= 1, "max_evaluations must be >= 1");
  // Infinite bounds are allowed (an unbounded side); NaN is not: it would silently disable
  // clamping.
  Eigen::VectorXd lo = Eigen::VectorXd::Constant(n, -std::numeric_limits<double>::infinity());
  Eigen::VectorXd hi = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  if (lower) {
    require(lower->size() == n, "lower bound has the wrong size");
    require(!lower->hasNaN(), "lower bound is NaN");
    lo = *lower;
  }
  if (upper) {
    require(upper->size() == n, "upper bound has the wrong size");
    require(!upper->hasNaN(), "upper bound is NaN");
    hi = *upper;
  }
  require((lo.array() <= hi.array()).all(), "lower bound exceeds upper bound");
  auto project = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return x.cwiseMax(lo).cwiseMin(hi);
  };

  NelderMeadResult result;
  result.f = std::numeric_limits<double>::infinity();
  // Every call goes through here: it counts, maps NaN to +inf and keeps the best point seen, which
  // is the simplex's best vertex except when the budget ends a step half way (e.g. an accepted
  // reflection whose expansion could not be afforded).
  auto evaluate = [&](const Eigen::VectorXd& x) {
    double v = f(x);
    ++result.evaluations;
    if (std::isnan(v)) v = std::numeric_limits<double>::infinity();
    if (result.evaluations == 1 || v < result.f) {
      result.x = x;
      result.f = v;
    }
    return v;
  };
  auto canAfford = [&](Eigen::Index k) { return result.evaluations + k <= o.max_evaluations; };

  // Initial simplex. Vertices in v, values in fv, kept sorted best first.
  std::vector<Eigen::VectorXd> v(n + 1);
  std::vector<double> fv(n + 1);
  v[0] = project(x0);
  fv[0] = evaluate(v[0]);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (!canAfford(1)) return result;
    Eigen::VectorXd y = v[0];
    y(j) += steps(j);
    if (y(j) < lo(j) || y(j) > hi(j)) {
      y(j) = v[0](j) - steps(j);
      if (y(j) < lo(j) || y(j) > hi(j)) y(j) = hi(j) - v[0](j) >= v[0](j) - lo(j) ? hi(j) : lo(j);
    }
    v[j + 1] = y;
    fv[j + 1] = evaluate(y);
  }

  // Stable sort, as Matlab's sort: among equal values the older vertex stays ahead, so a new vertex
  // (always stored last) that ties goes behind (Lagarias et al.'s tie-breaking rule).
  std::vector<size_t> order(n + 1);
  auto sortSimplex = [&]() {
    std::iota(order.begin(), order.end(), size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return fv[a] < fv[b]; });
    std::vector<Eigen::VectorXd> v2(n + 1);
    std::vector<double> fv2(n + 1);
    for (size_t i = 0; i <= static_cast<size_t>(n); ++i) {
      v2[i] = std::move(v[order[i]]);
      fv2[i] = fv[order[i]];
    }
    v.swap(v2);
    fv.swap(fv2);
  };
  sortSimplex();

  auto hasConverged = [&]() {
    double f_spread = 0.0, x_spread = 0.0;
    for (Eigen::Index i = 1; i <= n; ++i) {
      f_spread = std::max(f_spread, std::abs(fv[i] - fv[0]));
      x_spread = std::max(x_spread, (v[i] - v[0]).cwiseAbs().maxCoeff());
    }
    // The comparisons are false for NaN spreads (inf - inf), so an all-infeasible simplex goes on.
    return f_spread <= std::max(o.f_tolerance, 10.0 * ulp(fv[0])) &&
           x_spread <= std::max(o.x_tolerance, 10.0 * ulp(v[0].maxCoeff()));
  };

  Eigen::VectorXd xbar(n);
  for (;;) {
    if (hasConverged()) {
      result.converged = true;
      break;
    }
    if (!canAfford(1)) break;
    // Centroid of the n best vertices, summed in fminsearch's order; the trial points use its
    // formulas literally, (1 + rho) xbar - rho x_worst etc., so the arithmetic matches bit for bit.
    xbar = v[0];
    for (Eigen::Index i = 1; i < n; ++i) xbar += v[i];
    xbar /= static_cast<double>(n);
    const Eigen::VectorXd& worst = v[n];
    const Eigen::VectorXd xr = project((1.0 + kReflect) * xbar - kReflect * worst);
    const double fr = evaluate(xr);
    Eigen::VectorXd accepted;
    double f_accepted = 0.0;
    bool shrink = false;
    if (fr < fv[0]) {
      accepted = xr, f_accepted = fr;
      if (canAfford(1)) {
        const Eigen::VectorXd xe =
            project((1.0 + kReflect * kExpand) * xbar - kReflect * kExpand * worst);
        const double fe = evaluate(xe);
        if (fe < fr) accepted = xe, f_accepted = fe;
      }
    } else if (fr < fv[n - 1]) {
      accepted = xr, f_accepted = fr;
    } else {
      if (!canAfford(1)) break;
      if (fr < fv[n]) {
        // Outside contraction, from the unprojected reflection (a convex combination of xbar and
        // that point is not necessarily inside the box, hence the projection).
        const Eigen::VectorXd xc =
            project((1.0 + kContract * kReflect) * xbar - kContract * kReflect * worst);
        const double fc = evaluate(xc);
        if (fc <= fr)
          accepted = xc, f_accepted = fc;
        else
          shrink = true;
      } else {
        // Inside contraction: between xbar and the worst vertex, so inside the box already.
        const Eigen::VectorXd xcc = (1.0 - kContract) * xbar + kContract * worst;
        const double fcc = evaluate(xcc);
        if (fcc < fv[n])
          accepted = xcc, f_accepted = fcc;
        else
          shrink = true;
      }
    }
    if (shrink) {
      if (!canAfford(n)) break;
      // Towards the best vertex: convex combinations of box points stay in the box.
      for (Eigen::Index i = 1; i <= n; ++i) {
        v[i] = v[0] + kShrink * (v[i] - v[0]);
        fv[i] = evaluate(v[i]);
      }
    } else {
      v[n] = accepted;
      fv[n] = f_accepted;
    }
    ++result.iterations;
    sortSimplex();
  }
  return result;
}

}  // namespace point_push
