// Nelder-Mead (nelder_mead.h), the planning baseline: fminsearch's algorithm, its stopping rule,
// the box projection, the evaluation budget and determinism.
#include "point_push/planning/nelder_mead.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

using namespace point_push;

namespace {

double rosenbrock(const Eigen::VectorXd& x) {
  const double a = x(1) - x(0) * x(0), b = 1.0 - x(0);
  return 100.0 * a * a + b * b;
}

Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(values.size());
  Eigen::Index i = 0;
  for (double x : values) v(i++) = x;
  return v;
}

// A 6-D convex quadratic 3 + (x - c)' A (x - c) with A tridiagonal (4 on the diagonal, 1 beside
// it): eigenvalues 4 + 2 cos(k pi / 7), k = 1..6, in [2.2, 5.8], so it is coupled but well
// conditioned.
const Eigen::VectorXd kQuadraticMinimum = vec({1.0, -2.0, 0.5, 3.0, -1.0, 0.0});
constexpr double kQuadraticMinimumValue = 3.0;

double quadratic6(const Eigen::VectorXd& x) {
  const Eigen::VectorXd d = x - kQuadraticMinimum;
  double q = 0.0;
  for (int i = 0; i < 6; ++i) {
    q += 4.0 * d(i) * d(i);
    if (i + 1 < 6) q += 2.0 * d(i) * d(i + 1);
  }
  return kQuadraticMinimumValue + q;
}

}  // namespace

// The brief's acceptance case: Rosenbrock from (-1.2, 1) with the default options reaches (1, 1)
// within 1e-4 with f < 1e-8. Near the minimum f ~ |x - x*|^2 along the valley, so the stopping rule
// (simplex within 1e-6, values within 1e-9) leaves far more margin than the bounds need.
TEST(NelderMead, RosenbrockFromTheClassicStart) {
  const NelderMeadResult r = nelderMead(rosenbrock, vec({-1.2, 1.0}));
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x(0), 1.0, 1e-4);
  EXPECT_NEAR(r.x(1), 1.0, 1e-4);
  EXPECT_LT(r.f, 1e-8);
  EXPECT_EQ(r.f, rosenbrock(r.x));
  EXPECT_LT(r.evaluations, NelderMeadOptions().max_evaluations);
}

// Fidelity to fminsearch: with its initial simplex and its default tolerances (TolX = TolFun =
// 1e-4) the run is fminsearch's own. MathWorks' fminsearch page shows the final value of this
// example as 8.17766e-10 (6 digits, hence the 5e-16 tolerance); the 159 evaluations and 85
// iterations (84 moves here, fminsearch also counts the initial simplex) are what its output
// structure reports for it. Matching to 6 digits after ~160 evaluations means the same trial points
// in the same order.
TEST(NelderMead, RetracesFminsearchOnRosenbrock) {
  const Eigen::VectorXd x0 = vec({-1.2, 1.0});
  NelderMeadOptions o;
  o.initial_steps = fminsearchInitialSteps(x0);
  o.x_tolerance = 1e-4;
  o.f_tolerance = 1e-4;
  o.max_evaluations = 400;  // fminsearch's 200 n
  const NelderMeadResult r = nelderMead(rosenbrock, x0, o);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.f, 8.17766e-10, 5e-16);
  EXPECT_EQ(r.evaluations, 159);
  EXPECT_EQ(r.iterations, 84);
}

TEST(NelderMead, FminsearchInitialSteps) {
  const Eigen::VectorXd s = fminsearchInitialSteps(vec({0.0, 2.0, -4.0}));
  EXPECT_EQ(s(0), 0.00025);
  EXPECT_EQ(s(1), 0.1);
  EXPECT_EQ(s(2), -0.2);  // 5 % of the coordinate, sign included: fminsearch uses 1.05 x0_j
}

// A 6-D convex quadratic with a known minimum. The stop requires the simplex within x_tolerance =
// 1e-6 and its values within 1e-9; the simplex need not contain x*, so 1e-5 on x (10 x_tolerance)
// and f_tolerance itself on f - f* (observed: 5e-7 on x, 3e-12 on f).
TEST(NelderMead, SixDimensionalQuadratic) {
  const NelderMeadResult r = nelderMead(quadratic6, Eigen::VectorXd::Zero(6));
  EXPECT_TRUE(r.converged);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r.x(i), kQuadraticMinimum(i), 1e-5) << i;
  EXPECT_LT(r.f - kQuadraticMinimumValue, 1e-9);
  EXPECT_GE(r.f, kQuadraticMinimumValue);
}

// Box bounds by projection: f is never called outside the box, and a minimum outside the box ends
// on the face (x = 1, y free: the constrained minimum (1, 0.3)) or in the corner ((1, -1)).
// Tolerance 1e-5: a clamped coordinate is exact, a free one is settled by the stopping rule
// (simplex within x_tolerance = 1e-6), 1e-5 leaves a factor 10.
TEST(NelderMead, BoundsAreRespectedAndTheMinimumEndsOnTheFace) {
  const Eigen::VectorXd lo = vec({-1.0, -1.0}), hi = vec({1.0, 1.0});
  struct Case {
    Eigen::VectorXd target, expected, x0;
  };
  const std::vector<Case> cases = {{vec({2.0, 0.3}), vec({1.0, 0.3}), vec({0.0, 0.0})},
                                   {vec({2.0, -3.0}), vec({1.0, -1.0}), vec({0.0, 0.0})},
                                   // start outside the box: projected to (1, 1) first
                                   {vec({-0.5, 4.0}), vec({-0.5, 1.0}), vec({5.0, 5.0})}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.target.transpose());
    int outside = 0;
    std::vector<Eigen::VectorXd> points;
    auto f = [&](const Eigen::VectorXd& x) {
      points.push_back(x);
      if ((x.array() < lo.array()).any() || (x.array() > hi.array()).any()) ++outside;
      return (x - c.target).squaredNorm();
    };
    const NelderMeadResult r = nelderMead(f, c.x0, {}, &lo, &hi);
    EXPECT_EQ(outside, 0);
    EXPECT_TRUE(r.converged);
    EXPECT_NEAR(r.x(0), c.expected(0), 1e-5);
    EXPECT_NEAR(r.x(1), c.expected(1), 1e-5);
    EXPECT_EQ(points.front(), c.x0.cwiseMax(lo).cwiseMin(hi));
  }
}

// One-sided bounds (infinite on the other side) and a bound the minimum does not touch: the result
// is the unconstrained one (same tolerance reasoning as the quadratic test).
TEST(NelderMead, InfiniteAndInactiveBounds) {
  const double inf = std::numeric_limits<double>::infinity();
  const Eigen::VectorXd lo = vec({-inf, 0.0}), hi = vec({inf, inf});
  auto f = [](const Eigen::VectorXd& x) {
    return (x(0) - 3.0) * (x(0) - 3.0) + (x(1) - 2.0) * (x(1) - 2.0);
  };
  const NelderMeadResult r = nelderMead(f, vec({0.0, 0.0}), {}, &lo, &hi);
  EXPECT_NEAR(r.x(0), 3.0, 1e-5);
  EXPECT_NEAR(r.x(1), 2.0, 1e-5);
  EXPECT_GE(r.x(1), 0.0);
}

// The budget is a hard cap: for every budget f is called at most that many times, the result says
// how many, and an unfinished Rosenbrock run (it needs ~200) is not converged. The result is the
// best point seen.
TEST(NelderMead, MaxEvaluationsIsHonoured) {
  for (int budget : {1, 2, 3, 4, 5, 10, 37, 50, 100}) {
    SCOPED_TRACE(budget);
    int calls = 0;
    double best = std::numeric_limits<double>::infinity();
    auto f = [&](const Eigen::VectorXd& x) {
      ++calls;
      const double v = rosenbrock(x);
      best = std::min(best, v);
      return v;
    };
    NelderMeadOptions o;
    o.max_evaluations = budget;
    const NelderMeadResult r = nelderMead(f, vec({-1.2, 1.0}), o);
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.evaluations, calls);
    EXPECT_LE(calls, budget);
    EXPECT_GE(calls, budget - 2);  // stops early only when a shrink (n = 2 calls) does not fit
    EXPECT_EQ(r.f, best);
    EXPECT_EQ(r.f, rosenbrock(r.x));
  }
}

// Deterministic: two runs give bit-identical results and evaluate the same points in the same
// order.
TEST(NelderMead, Deterministic) {
  std::vector<Eigen::VectorXd> a, b;
  auto fa = [&](const Eigen::VectorXd& x) {
    a.push_back(x);
    return quadratic6(x);
  };
  auto fb = [&](const Eigen::VectorXd& x) {
    b.push_back(x);
    return quadratic6(x);
  };
  const NelderMeadResult ra = nelderMead(fa, Eigen::VectorXd::Zero(6));
  const NelderMeadResult rb = nelderMead(fb, Eigen::VectorXd::Zero(6));
  EXPECT_EQ(ra.x, rb.x);
  EXPECT_EQ(ra.f, rb.f);
  EXPECT_EQ(ra.evaluations, rb.evaluations);
  EXPECT_EQ(ra.iterations, rb.iterations);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << i;
}

// NaN marks an infeasible point and counts as +inf: the first vertex (2.1) is NaN, the run still
// finds the minimum at 1 (1e-5: 10 x_tolerance, as above).
TEST(NelderMead, NanIsTreatedAsInfeasible) {
  auto f = [](const Eigen::VectorXd& x) {
    return x(0) > 2.0 ? std::numeric_limits<double>::quiet_NaN() : (x(0) - 1.0) * (x(0) - 1.0);
  };
  NelderMeadOptions o;
  o.initial_step = 0.2;
  const NelderMeadResult r = nelderMead(f, vec({1.9}), o);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x(0), 1.0, 1e-5);
}

// Zero tolerances still terminate (fminsearch's 10-ulp floor): the simplex collapses to within 10
// ulp
// (~1e-15) and lands on the representable minimiser; 1e-10 does not depend on the last few ulps.
TEST(NelderMead, ZeroTolerancesTerminate) {
  NelderMeadOptions o;
  o.x_tolerance = 0.0;
  o.f_tolerance = 0.0;
  auto f = [](const Eigen::VectorXd& x) {
    return (x(0) - 0.5) * (x(0) - 0.5) + (x(1) + 0.25) * (x(1) + 0.25);
  };
  const NelderMeadResult r = nelderMead(f, vec({0.0, 0.0}), o);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x(0), 0.5, 1e-10);
  EXPECT_NEAR(r.x(1), -0.25, 1e-10);
}

TEST(NelderMead, InvalidArgumentsThrow) {
  const Eigen::VectorXd x0 = vec({0.0, 0.0});
  const Eigen::VectorXd good = vec({1.0, 1.0}), short_bound = vec({1.0});
  const Eigen::VectorXd inverted = vec({-2.0, 0.0}), nan_bound = vec({std::nan(""), 0.0});
  NelderMeadOptions zero_step, wrong_steps, negative_tol, no_budget;
  zero_step.initial_step = 0.0;
  wrong_steps.initial_steps = vec({0.1});
  negative_tol.x_tolerance = -1.0;
  no_budget.max_evaluations = 0;
  EXPECT_THROW(nelderMead(rosenbrock, Eigen::VectorXd()), PlanningError);
  EXPECT_THROW(nelderMead(rosenbrock, vec({std::nan(""), 0.0})), PlanningError);
  EXPECT_THROW(nelderMead(rosenbrock, x0, zero_step), PlanningError);
  EXPECT_THROW(nelderMead(rosenbrock, x0, wrong_steps), PlanningError);
  EXPECT_THROW(nelderMead(rosenbrock, x0, negative_tol), PlanningError);
  EXPECT_THROW(nelderMead(rosenbrock, x0, no_budget), PlanningError);
  EXPECT_THROW(nelderMead(rosenbrock, x0, {}, &short_bound, nullptr), PlanningError);
  EXPECT_THROW(nelderMead(rosenbrock, x0, {}, &good, &inverted), PlanningError);
  EXPECT_THROW(nelderMead(rosenbrock, x0, {}, &nan_bound, nullptr), PlanningError);
}
