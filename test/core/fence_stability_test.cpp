// Quasi-static stability of pushing with a curved fence (thesis Sec. 2.3): the equilibria and
// stable regions of Figs. 2.6-2.14, the rolling kinematics behind Eq. 2.22 and 2.30 rebuilt from
// first principles, the corrected Eq. 2.26, and the search's guarantee that no equilibrium is
// missed.
#include "point_push/mechanics/fence_stability.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

using namespace point_push;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The thesis's numbers are read off its figures (two decimals): 0.02 [rad or m] covers that
// reading.
constexpr double kFigureTolerance = 0.02;

Eigen::Vector2d rotate(double angle, const Eigen::Vector2d& v) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

// Equilibria as seen by the tests: position and stability in one line each for SCOPED_TRACE.
std::string describe(const std::vector<FenceEquilibrium>& eq) {
  std::string s;
  for (const auto& e : eq)
    s += std::to_string(e.at) +
         (e.stable     ? " stable"
          : e.marginal ? " marginal"
                       : " unstable") +
         "\n";
  return s;
}

void expectEquilibria(const std::vector<FenceEquilibrium>& eq, const std::vector<double>& at,
                      const std::vector<bool>& stable, double tol) {
  SCOPED_TRACE(describe(eq));
  ASSERT_EQ(eq.size(), at.size());
  for (size_t i = 0; i < at.size(); ++i) {
    EXPECT_NEAR(eq[i].at, at[i], tol) << "equilibrium " << i;
    EXPECT_EQ(eq[i].stable, stable[i]) << "equilibrium " << i;
    EXPECT_FALSE(eq[i].marginal) << "equilibrium " << i;
  }
}

// Sign changes of d_y on a uniform grid of n intervals over [a, b], at the grid cell's midpoint.
std::vector<double> bruteForceCrossings(const FenceGeometry& g, double a, double b, long n) {
  std::vector<double> out;
  double prev = g.d(a).y();
  for (long k = 1; k <= n; ++k) {
    const double s = a + (b - a) * static_cast<double>(k) / static_cast<double>(n);
    const double f = g.d(s).y();
    if ((f < 0.0) != (prev < 0.0)) out.push_back(s - 0.5 * (b - a) / static_cast<double>(n));
    prev = f;
  }
  return out;
}

void expectThrowsNaming(const std::function<void()>& f, const std::string& name) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one naming " << name;
  } catch (const BodyError& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  }
}

}  // namespace

// Fig. 2.6 (r_pc 0.5, r_sc 0.2, r_fc 0.1, beta pi): zero crossings at -0.5, 0, 0.5, only 0 stable,
// its stable region -0.5 <= rho <= 0.5. Tolerance: the figure reading (0.02 rad); the region ends
// are the neighbouring equilibria themselves (1e-12: same numbers).
TEST(FenceStability, Fig2_6RoundObjectOnRoundPusher) {
  const auto g = FenceGeometry::roundObject(0.5, 0.2, 0.1, kPi);
  const auto eq = findFenceEquilibria(g, -1.0, 1.0);
  expectEquilibria(eq, {-0.5, 0.0, 0.5}, {false, true, false}, kFigureTolerance);
  ASSERT_EQ(eq.size(), 3u);
  ASSERT_TRUE(eq[1].region.has_value());
  EXPECT_NEAR(eq[1].region->lo, -0.5, kFigureTolerance);
  EXPECT_NEAR(eq[1].region->hi, 0.5, kFigureTolerance);
  EXPECT_NEAR(eq[1].region->lo, eq[0].at, 1e-12);
  EXPECT_NEAR(eq[1].region->hi, eq[2].at, 1e-12);
  EXPECT_NEAR(eq[1].region->tolerance, eq[2].at - eq[1].at, 1e-12);
  EXPECT_FALSE(eq[0].region.has_value());
  for (const auto& e : eq) EXPECT_TRUE(e.rolling);
  // The text: disturbed to rho = -0.4 the moment is positive (drives back to 0), and alpha has a
  // local maximum near -0.25. Sign only; the maximum from the slope's zero to the figure reading.
  EXPECT_GT(g.alpha(-0.4), 0.0);
  EXPECT_GT(g.dySlope(-0.3), 0.0);
  EXPECT_LT(g.dySlope(-0.2), 0.0);
}

// Fig. 2.7 (r_pc 2.0, r_sc 0.2, r_fc 0.15, beta pi): seven equilibria +-0.75, +-0.66, +-0.25, 0;
// 0 and +-0.66 stable, each stable region reaching the neighbouring unstable points. Tolerance 0.02
// rad: the figure reading.
TEST(FenceStability, Fig2_7SeveralStableEquilibria) {
  const auto g = FenceGeometry::roundObject(2.0, 0.2, 0.15, kPi);
  const auto eq = findFenceEquilibria(g, -1.0, 1.0);
  expectEquilibria(eq, {-0.75, -0.66, -0.25, 0.0, 0.25, 0.66, 0.75},
                   {false, true, false, true, false, true, false}, kFigureTolerance);
  ASSERT_EQ(eq.size(), 7u);
  for (size_t i : {1u, 3u, 5u}) {
    ASSERT_TRUE(eq[i].region.has_value());
    EXPECT_DOUBLE_EQ(eq[i].region->lo, eq[i - 1].at);
    EXPECT_DOUBLE_EQ(eq[i].region->hi, eq[i + 1].at);
  }
}

// Fig. 2.8: the Fig. 2.6 geometry with mu_c = 0.5 rolls only for |rho| <= atan 0.5 = 0.4636 rad;
// the unstable points at +-0.51 are beyond it (sliding) and the stable region of 0 stops at the
// rolling limit. Tolerance 1e-15: the clip is atan(0.5) itself.
TEST(FenceStability, Fig2_8ContactFrictionClipsTheStableRegion) {
  const auto g = FenceGeometry::roundObject(0.5, 0.2, 0.1, kPi, 0.5);
  EXPECT_NEAR(g.rollingLimit(), std::atan(0.5), 1e-15);
  const auto eq = findFenceEquilibria(g, -1.0, 1.0);
  ASSERT_EQ(eq.size(), 3u);
  EXPECT_FALSE(eq[0].rolling);
  EXPECT_TRUE(eq[1].rolling);
  EXPECT_FALSE(eq[2].rolling);
  ASSERT_TRUE(eq[1].region.has_value());
  EXPECT_NEAR(eq[1].region->lo, -std::atan(0.5), 1e-15);
  EXPECT_NEAR(eq[1].region->hi, std::atan(0.5), 1e-15);
  EXPECT_NEAR(eq[1].region->tolerance, std::atan(0.5), 1e-12);  // minus |at| <= 1e-12 (bisection)
  // A rougher contact (mu_c = 1: 0.785 rad) reaches the unstable points again.
  const auto rough =
      findFenceEquilibria(FenceGeometry::roundObject(0.5, 0.2, 0.1, kPi, 1.0), -1.0, 1.0);
  ASSERT_EQ(rough.size(), 3u);
  EXPECT_TRUE(rough[0].rolling && rough[2].rolling);
  EXPECT_NEAR(rough[1].region->lo, rough[0].at, 1e-12);
  // A stable equilibrium outside the rolling range is not reachable: no region.
  const auto slippery =
      findFenceEquilibria(FenceGeometry::roundObject(2.0, 0.2, 0.15, kPi, 0.5), -1.0, 1.0);
  ASSERT_EQ(slippery.size(), 7u);
  EXPECT_TRUE(slippery[5].stable);
  EXPECT_FALSE(slippery[5].rolling);
  EXPECT_FALSE(slippery[5].region.has_value());
}

// Fig. 2.9, flat fence (r_sc 0.2, r_fc 0.1, beta pi): equilibria at d_pc = 0, +-0.62, +-1.26 m,
// with 0 and +-1.26 stable; the outer stable regions run to the fence ends. Figure tolerance 0.02
// m; the exact zeros are k pi r_sc (1e-11 m: bisection to 1e-12 r_sc).
TEST(FenceStability, Fig2_9FlatFence) {
  const auto g = FenceGeometry::flatFence(0.2, 0.1, kPi);
  const auto eq = findFenceEquilibria(g, -1.5, 1.5);
  expectEquilibria(eq, {-1.26, -0.62, 0.0, 0.62, 1.26}, {true, false, true, false, true},
                   kFigureTolerance);
  ASSERT_EQ(eq.size(), 5u);
  for (int k = -2; k <= 2; ++k) EXPECT_NEAR(eq[k + 2].at, k * kPi * 0.2, 1e-11);
  EXPECT_DOUBLE_EQ(eq[0].region->lo, -1.5);
  EXPECT_DOUBLE_EQ(eq[4].region->hi, 1.5);
  EXPECT_TRUE(std::isinf(g.rollingLimit()));
}

// The printed Eq. 2.26 is Eq. 2.22's limit with beta -> beta + pi: it would put an unstable point
// at d_pc = 0 for Fig. 2.9, against the figure. Our form is the r_pc -> infinity limit of Eq. 2.22
// with r_pc rho = d_pc (1e-5 m at r_pc = 1e6 m: the limit's error is O(d_pc / r_pc)).
TEST(FenceStability, FlatFenceIsTheLimitOfEq2_22AndCorrectsEq2_26) {
  const double r_sc = 0.2, r_fc = 0.1, beta = kPi;
  const auto flat = FenceGeometry::flatFence(r_sc, r_fc, beta);
  const double r_pc = 1e6;
  const auto huge = FenceGeometry::roundObject(r_pc, r_sc, r_fc, beta);
  auto printed = [&](double s, double b) {  // Eq. 2.26 as printed
    const double e = s / r_sc;
    return std::atan(-r_fc * std::sin(e + b) / (r_sc - r_fc * std::cos(e + b)));
  };
  for (double s = -1.5; s <= 1.5; s += 0.05) {
    SCOPED_TRACE(s);
    EXPECT_NEAR((flat.d(s) - huge.d(s / r_pc)).norm(), 0.0, 1e-5);
    EXPECT_NEAR(flat.alpha(s), printed(s, beta + kPi), 1e-14);
  }
  // Printed form at beta = pi: zero at 0 with a positive slope, i.e. unstable.
  const double h = 1e-6;
  EXPECT_GT(printed(h, beta) - printed(-h, beta), 0.0);
  EXPECT_LT(flat.dySlope(0.0), 0.0);
}

// Figs. 2.11-2.13, flat face on a round pusher (r_pc 0.5, t_fc 0): stable at rho = 0 exactly when
// n_fc < r_pc, marginal at n_fc = r_pc, no stable equilibrium above; the stable region shrinks as
// n_fc -> r_pc. A sweep on both sides down to 1e-6 relative (slope n_fc - r_pc = 5e-7, far above
// the marginal threshold 1e-9 L ~ 6e-10). The zero at 0 is exact (d_y(0) = t_fc = 0): 1e-12.
TEST(FenceStability, Figs2_11To2_13FlatFaceStableIffFcCloserThanPusherRadius) {
  const double r_pc = 0.5;
  const std::vector<double> ratios = {0.2,   0.5,      0.6,      0.8, 0.9,      0.99,
                                      0.999, 1 - 1e-4, 1 - 1e-6, 1.0, 1 + 1e-6, 1 + 1e-4,
                                      1.001, 1.01,     1.1,      1.4, 2.0,      3.0};
  double previous_tolerance = std::numeric_limits<double>::infinity();
  for (double ratio : ratios) {
    const double n_fc = ratio * r_pc;
    SCOPED_TRACE("n_fc / r_pc = " + std::to_string(ratio));
    const auto eq = findFenceEquilibria(FenceGeometry::flatFace(r_pc, n_fc, 0.0), -1.2, 1.2);
    SCOPED_TRACE(describe(eq));
    const FenceEquilibrium* at_zero = nullptr;
    int stable_count = 0;
    for (const auto& e : eq) {
      if (std::abs(e.at) < 1e-12) at_zero = &e;
      stable_count += e.stable;
    }
    ASSERT_NE(at_zero, nullptr);
    if (ratio < 1.0) {
      EXPECT_TRUE(at_zero->stable);
      EXPECT_FALSE(at_zero->marginal);
      EXPECT_EQ(stable_count, 1);
      ASSERT_TRUE(at_zero->region.has_value());
      EXPECT_LT(at_zero->region->tolerance, previous_tolerance);
      previous_tolerance = at_zero->region->tolerance;
    } else if (ratio == 1.0) {
      EXPECT_TRUE(at_zero->marginal);
      EXPECT_FALSE(at_zero->stable);
      EXPECT_EQ(eq.size(), 1u);
    } else {
      EXPECT_FALSE(at_zero->stable);
      EXPECT_FALSE(at_zero->marginal);
      EXPECT_EQ(eq.size(), 1u);
    }
  }
  // Fig. 2.11 (n_fc 0.3): unstable points at tan(rho) / rho = r_pc / n_fc, i.e. rho = +-1.0528 rad
  // (1e-4: the root of that equation bracketed by hand).
  const auto fig11 = findFenceEquilibria(FenceGeometry::flatFace(r_pc, 0.3, 0.0), -1.2, 1.2);
  expectEquilibria(fig11, {-1.0528, 0.0, 1.0528}, {false, true, false}, 1e-4);
}

// Fig. 2.14 (r_pc 0.5, r_sc 0.2, r_fc 0.085, beta 2.9): the offset fc moves the stable point to
// 0.25 rad and makes its region asymmetric, from -0.43 to 0.40 rad. Tolerance 0.02 rad: the figure
// reading (we get 0.2336, -0.4313 and 0.3999). Mirroring beta -> -beta mirrors everything (1e-12).
TEST(FenceStability, Fig2_14OffsetFrictionCentre) {
  const auto eq = findFenceEquilibria(FenceGeometry::roundObject(0.5, 0.2, 0.085, 2.9), -1.0, 1.0);
  SCOPED_TRACE(describe(eq));
  const FenceEquilibrium* stable = nullptr;
  for (const auto& e : eq)
    if (e.stable) {
      ASSERT_EQ(stable, nullptr) << "more than one stable equilibrium";
      stable = &e;
    }
  ASSERT_NE(stable, nullptr);
  EXPECT_NEAR(stable->at, 0.25, kFigureTolerance);
  ASSERT_TRUE(stable->region.has_value());
  EXPECT_NEAR(stable->region->lo, -0.43, kFigureTolerance);
  EXPECT_NEAR(stable->region->hi, 0.40, kFigureTolerance);
  EXPECT_GT(stable->at - stable->region->lo, 2.0 * (stable->region->hi - stable->at));
  EXPECT_DOUBLE_EQ(stable->region->tolerance, stable->region->hi - stable->at);

  const auto mirrored =
      findFenceEquilibria(FenceGeometry::roundObject(0.5, 0.2, 0.085, -2.9), -1.0, 1.0);
  ASSERT_EQ(mirrored.size(), eq.size());
  for (size_t i = 0; i < eq.size(); ++i) {
    const auto& m = mirrored[eq.size() - 1 - i];
    EXPECT_NEAR(m.at, -eq[i].at, 1e-12);
    EXPECT_EQ(m.stable, eq[i].stable);
  }
}

// Eq. 2.22-2.23 rebuilt from the rolling itself: pusher centre P, contact C = P + r_pc n(rho),
// object centre O = C + r_sc n(rho), object turned by theta; no slip means the object's material
// point at the contact is momentarily at rest, which must hold for theta = rho + (r_pc / r_sc) rho
// and fixes d = fc - C. Tolerances: d to 1e-12 m (same formula, other route); the material point's
// velocity by central differences (h = 1e-5, error O(h^2) ~ 1e-10 m/rad) to 1e-8 m/rad, while a
// wrong rolling ratio (theta = rho + eps / 2) gives ~0.1 m/rad.
TEST(FenceStability, RollingKinematicsOfRoundObject) {
  const double r_pc = 0.5, r_sc = 0.2, r_fc = 0.085, beta = 2.9;
  const auto g = FenceGeometry::roundObject(r_pc, r_sc, r_fc, beta);
  const Eigen::Vector2d P(-r_pc, 0.0);
  auto n = [](double rho) { return Eigen::Vector2d(std::cos(rho), std::sin(rho)); };
  auto theta = [&](double rho, double ratio) { return rho + ratio * rho; };
  auto centre = [&](double rho) -> Eigen::Vector2d { return P + (r_pc + r_sc) * n(rho); };
  for (double rho0 : {-0.9, -0.3, 0.0, 0.4, 1.1}) {
    SCOPED_TRACE(rho0);
    const Eigen::Vector2d C = P + r_pc * n(rho0);
    const Eigen::Vector2d fc = centre(rho0) + rotate(theta(rho0, r_pc / r_sc), r_fc * n(beta));
    EXPECT_NEAR((g.d(rho0) - (fc - C)).norm(), 0.0, 1e-12);
    for (double ratio : {r_pc / r_sc, 0.5 * r_pc / r_sc}) {
      // Body coordinates of the material point at the contact, then its motion.
      const Eigen::Vector2d body = rotate(-theta(rho0, ratio), C - centre(rho0));
      auto X = [&](double rho) -> Eigen::Vector2d {
        return centre(rho) + rotate(theta(rho, ratio), body);
      };
      const double h = 1e-5;
      const double speed = ((X(rho0 + h) - X(rho0 - h)) / (2 * h)).norm();
      if (ratio == r_pc / r_sc)
        EXPECT_LT(speed, 1e-8);
      else
        EXPECT_GT(speed, 0.05);
    }
  }
}

// Eq. 2.30 rebuilt the same way for the flat face: the face turns by rho and touches the circle at
// C = P + r_pc n(rho); the object frame (origin = initial contact point, x = face normal) sits at
// C - r_pc rho t(rho). The material point at the contact must be at rest (no slip), and d = fc - C.
// Same tolerances as above.
TEST(FenceStability, RollingKinematicsOfFlatFace) {
  const double r_pc = 0.5, n_fc = 0.3, t_fc = 0.07;
  const auto g = FenceGeometry::flatFace(r_pc, n_fc, t_fc);
  const Eigen::Vector2d P(-r_pc, 0.0);
  auto C = [&](double rho) -> Eigen::Vector2d {
    return P + r_pc * Eigen::Vector2d(std::cos(rho), std::sin(rho));
  };
  auto origin = [&](double rho) -> Eigen::Vector2d {
    return C(rho) - r_pc * rho * Eigen::Vector2d(-std::sin(rho), std::cos(rho));
  };
  for (double rho0 : {-1.0, -0.2, 0.0, 0.5, 1.2}) {
    SCOPED_TRACE(rho0);
    const Eigen::Vector2d fc = origin(rho0) + rotate(rho0, Eigen::Vector2d(n_fc, t_fc));
    EXPECT_NEAR((g.d(rho0) - (fc - C(rho0))).norm(), 0.0, 1e-12);
    const Eigen::Vector2d body = rotate(-rho0, C(rho0) - origin(rho0));  // = (0, r_pc rho0)
    auto X = [&](double rho) -> Eigen::Vector2d { return origin(rho) + rotate(rho, body); };
    const double h = 1e-5;
    EXPECT_LT(((X(rho0 + h) - X(rho0 - h)) / (2 * h)).norm(), 1e-8);
  }
}

// The analytic dd_y/ds against central differences (h = 1e-6 scale: truncation ~h^2 |d_y'''| ~
// 1e-11, rounding ~1e-16 / 1e-6 = 1e-10; tolerance 1e-8 L), and the bounds that the search relies
// on checked on a fine grid (|d_y| <= value, |d_y'| <= slope, |d_y''| <= curvature, d_y'' by
// differences of d_y', with 1e-6 relative slack for the difference's error).
TEST(FenceStability, SlopeMatchesFiniteDifferencesAndBoundsHold) {
  struct Case {
    FenceGeometry g;
    double a, b;
  };
  const std::vector<Case> cases = {
      {FenceGeometry::roundObject(0.5, 0.2, 0.1, kPi), -1.5, 1.5},
      {FenceGeometry::roundObject(2.0, 0.2, 0.15, 1.0), -1.5, 1.5},
      {FenceGeometry::roundObject(0.5, 0.2, 0.085, 2.9), -1.0, 1.0},
      {FenceGeometry::flatFence(0.2, 0.1, 0.7), -1.5, 1.5},
      {FenceGeometry::flatFace(0.5, 0.3, 0.0), -1.5, 1.5},
      {FenceGeometry::flatFace(0.5, 0.7, -0.12), -1.2, 0.9},
  };
  for (size_t c = 0; c < cases.size(); ++c) {
    SCOPED_TRACE("case " + std::to_string(c));
    const auto& [g, a, b] = cases[c];
    const FenceGeometry::Bounds bd = g.bounds(a, b);
    const double h = 1e-6 * g.scale();
    for (int k = 0; k <= 400; ++k) {
      const double s = a + (b - a) * k / 400.0;
      const double fd = (g.d(s + h).y() - g.d(s - h).y()) / (2 * h);
      EXPECT_NEAR(g.dySlope(s), fd, 1e-8 * bd.slope) << "s = " << s;
      const double curvature = (g.dySlope(s + h) - g.dySlope(s - h)) / (2 * h);
      EXPECT_LE(std::abs(g.d(s).y()), bd.value);
      EXPECT_LE(std::abs(g.dySlope(s)), bd.slope * (1 + 1e-12));
      EXPECT_LE(std::abs(curvature), bd.curvature * (1 + 1e-6));
      EXPECT_NEAR(g.alpha(s), std::atan2(g.d(s).y(), g.d(s).x()), 0.0);
    }
  }
}

// The guarantee: no equilibrium is missed between samples. Geometries with many closely spaced
// zeros (r_pc / r_sc = 100: a zero every ~0.03 rad, neighbours down to 0.004 rad apart) against a
// brute-force scan of 3e6 cells (1e-6 wide, far below every gap here): same count, each found zero
// within one cell of a brute-force crossing, stability = direction of the crossing. Every
// equilibrium is a zero of d_y to its bisection (|d_y| <= L 1e-12 scale, plus rounding) with
// d_x > 0, i.e. alpha = 0 and not pi.
TEST(FenceStability, NoEquilibriumMissedAgainstBruteForce) {
  struct Case {
    FenceGeometry g;
    double a, b;
    size_t at_least;  // so that the comparison is not a trivial one
  };
  const std::vector<Case> cases = {
      {FenceGeometry::roundObject(20.0, 0.2, 0.19, kPi), -1.5, 1.5, 75},
      {FenceGeometry::roundObject(5.0, 0.1, 0.09, 2.0), -1.5, 1.5, 35},
      {FenceGeometry::flatFence(0.05, 0.04, 1.0), -1.5, 1.5, 19},
      {FenceGeometry::flatFace(0.5, 0.2, 0.03), -1.5, 1.5, 3},
  };
  for (size_t c = 0; c < cases.size(); ++c) {
    SCOPED_TRACE("case " + std::to_string(c));
    const auto& [g, a, b, at_least] = cases[c];
    const double slope = g.bounds(a, b).slope;
    const long cells = 3000000;
    const double cell = (b - a) / cells;
    const auto brute = bruteForceCrossings(g, a, b, cells);
    const auto eq = findFenceEquilibria(g, a, b);
    ASSERT_EQ(eq.size(), brute.size()) << describe(eq);
    EXPECT_GE(eq.size(), at_least);
    for (size_t i = 0; i < eq.size(); ++i) {
      EXPECT_NEAR(eq[i].at, brute[i], cell);
      EXPECT_FALSE(eq[i].marginal);
      EXPECT_EQ(eq[i].stable, g.d(brute[i] + cell).y() < 0.0);
      EXPECT_LE(std::abs(g.d(eq[i].at).y()), slope * 1e-12 * g.scale() + 1e-15);
      EXPECT_GT(g.d(eq[i].at).x(), 0.0);
    }
  }
}

// A near-tangency built in closed form: the flat face has a double zero of d_y at rho0 when
// n_fc = r_pc cos^2 rho0 and t_fc = r_pc (rho0 - sin rho0 cos rho0) (d_y = d_y' = 0 there, linear
// in n_fc, t_fc). Lowering t_fc by delta = 1e-9 m splits it into a stable and an unstable zero 2
// sqrt(2 delta cos rho0 / d_y'') = 1.28e-4 rad apart (d_y'' = 2 r_pc sin rho0), which a 1e-3 rad
// scan misses; raising it removes them; delta = 0 is one marginal (tangential) zero, located to
// ~sqrt(rounding / d_y'') ~ 1e-8 (tolerance 1e-6). Pair separation to 1e-6 (Taylor error ~1e-8).
TEST(FenceStability, CloseZerosAndTangentialZero) {
  const double r_pc = 0.5, rho0 = 0.45678;  // off the scan's grid points below
  const double n_fc = r_pc * std::cos(rho0) * std::cos(rho0);
  const double t_touch = r_pc * (rho0 - std::sin(rho0) * std::cos(rho0));
  const double delta = 1e-9;
  auto near = [&](const std::vector<FenceEquilibrium>& eq) {
    std::vector<FenceEquilibrium> out;
    for (const auto& e : eq)
      if (std::abs(e.at - rho0) < 1e-3) out.push_back(e);
    return out;
  };

  const auto split = FenceGeometry::flatFace(r_pc, n_fc, t_touch - delta);
  const auto pair = near(findFenceEquilibria(split, -1.2, 1.2));
  ASSERT_EQ(pair.size(), 2u);
  EXPECT_TRUE(pair[0].stable);
  EXPECT_FALSE(pair[1].stable || pair[1].marginal);
  const double expected_gap =
      2.0 * std::sqrt(2.0 * delta * std::cos(rho0) / (2.0 * r_pc * std::sin(rho0)));
  EXPECT_NEAR(pair[1].at - pair[0].at, expected_gap, 1e-6);
  ASSERT_TRUE(pair[0].region.has_value());
  EXPECT_DOUBLE_EQ(pair[0].region->hi, pair[1].at);
  // The pair is invisible to a uniform scan of 1e-3 rad cells: the test is not a trivial one.
  for (double s : bruteForceCrossings(split, -1.2, 1.2, 2400)) EXPECT_GT(std::abs(s - rho0), 1e-2);

  const auto apart = FenceGeometry::flatFace(r_pc, n_fc, t_touch + delta);
  EXPECT_TRUE(near(findFenceEquilibria(apart, -1.2, 1.2)).empty());

  const auto touch =
      near(findFenceEquilibria(FenceGeometry::flatFace(r_pc, n_fc, t_touch), -1.2, 1.2));
  ASSERT_EQ(touch.size(), 1u);
  EXPECT_TRUE(touch[0].marginal);
  EXPECT_FALSE(touch[0].stable);
  EXPECT_NEAR(touch[0].at, rho0, 1e-6);
}

// Zero-width and one-sided ranges: an equilibrium exactly at a range end (the flat face's d_y(0) =
// t_fc = 0 exactly) is found once, and the stable region of an equilibrium at the end is [at, ...]
// with tolerance 0.
TEST(FenceStability, RangeEnds) {
  const auto g = FenceGeometry::flatFace(0.5, 0.3, 0.0);
  EXPECT_EQ(findFenceEquilibria(g, 0.0, 0.0).size(), 1u);
  EXPECT_TRUE(findFenceEquilibria(g, 0.1, 0.1).empty());
  const auto eq = findFenceEquilibria(g, 0.0, 0.5);
  ASSERT_EQ(eq.size(), 1u);
  EXPECT_TRUE(eq[0].stable);
  EXPECT_DOUBLE_EQ(eq[0].region->tolerance, 0.0);
}

// Invalid parameters are refused with the parameter named.
TEST(FenceStability, BadParametersThrow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  expectThrowsNaming([&] { FenceGeometry::roundObject(-0.5, 0.2, 0.1, kPi); }, "pusher_radius");
  expectThrowsNaming([&] { FenceGeometry::roundObject(0.0, 0.2, 0.1, kPi); }, "pusher_radius");
  expectThrowsNaming([&] { FenceGeometry::roundObject(inf, 0.2, 0.1, kPi); }, "pusher_radius");
  expectThrowsNaming([&] { FenceGeometry::roundObject(0.5, nan, 0.1, kPi); }, "object_radius");
  expectThrowsNaming([&] { FenceGeometry::roundObject(0.5, 0.2, 0.0, kPi); }, "fc_radius");
  expectThrowsNaming([&] { FenceGeometry::roundObject(0.5, 0.2, 0.2, kPi); }, "fc_radius");
  expectThrowsNaming([&] { FenceGeometry::roundObject(0.5, 0.2, 0.1, nan); }, "fc_angle");
  expectThrowsNaming([&] { FenceGeometry::roundObject(0.5, 0.2, 0.1, kPi, -0.1); },
                     "contact_friction");
  expectThrowsNaming([&] { FenceGeometry::roundObject(0.5, 0.2, 0.1, kPi, nan); },
                     "contact_friction");
  expectThrowsNaming([&] { FenceGeometry::flatFence(-0.2, 0.1, kPi); }, "object_radius");
  expectThrowsNaming([&] { FenceGeometry::flatFence(0.2, -0.1, kPi); }, "fc_radius");
  expectThrowsNaming([&] { FenceGeometry::flatFence(0.2, 0.3, kPi); }, "fc_radius");
  expectThrowsNaming([&] { FenceGeometry::flatFence(0.2, 0.1, inf); }, "fc_angle");
  expectThrowsNaming([&] { FenceGeometry::flatFace(0.0, 0.3, 0.0); }, "pusher_radius");
  expectThrowsNaming([&] { FenceGeometry::flatFace(0.5, 0.0, 0.0); }, "fc_normal");
  expectThrowsNaming([&] { FenceGeometry::flatFace(0.5, 0.3, nan); }, "fc_tangent");
  expectThrowsNaming([&] { FenceGeometry::flatFace(0.5, 0.3, 0.0, -1.0); }, "contact_friction");
  const auto g = FenceGeometry::roundObject(0.5, 0.2, 0.1, kPi);
  expectThrowsNaming([&] { findFenceEquilibria(g, 0.5, -0.5); }, "range");
  expectThrowsNaming([&] { findFenceEquilibria(g, nan, 0.5); }, "range");
  expectThrowsNaming([&] { findFenceEquilibria(g, -1.0, 1.6); }, "range");
  const auto face = FenceGeometry::flatFace(0.5, 0.3, 0.0);
  expectThrowsNaming([&] { findFenceEquilibria(face, -1.6, 1.0); }, "range");
  EXPECT_NO_THROW(findFenceEquilibria(FenceGeometry::flatFence(0.2, 0.1, kPi), -3.0, 3.0));
  EXPECT_NO_THROW(FenceGeometry::roundObject(0.5, 0.2, 0.1, kPi, 0.0));
  EXPECT_NO_THROW(FenceGeometry::roundObject(0.5, 0.2, 0.1, kPi, inf));
}
