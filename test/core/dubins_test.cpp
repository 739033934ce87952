// Dubins paths (dubins.h): every word reaches the goal, the shortest is the shortest (checked
// against a separate construction from circles and tangent lines, not the closed-form expressions),
// known lengths, mirror symmetry, and the curvature / pose functions agree with each other.
#include "point_push/planning/dubins.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

using namespace point_push;

namespace {

constexpr double kTwoPi = 2.0 * M_PI;

double angleError(double a, double b) { return std::abs(std::remainder(a - b, kTwoPi)); }

// Largest of the position errors [m] and the heading error on the circle [rad].
double poseError(const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
  return std::max({std::abs(p(0) - q(0)), std::abs(p(1) - q(1)), angleError(p(2), q(2))});
}

std::vector<Eigen::Vector3d> starts() {
  // The origin, a generic pose and one with an unwrapped heading (7 rad).
  return {{0.0, 0.0, 0.0}, {0.3, -0.2, 0.7}, {-1.0, 2.0, 7.0}};
}

// Deterministic goals around a start: a 13 x 13 grid of offsets 0.5 m apart (half of them behind
// the start), very close offsets down to 1e-6 m and the start position itself, each with 18
// headings (16 multiples of pi / 8 and two others).
std::vector<Eigen::Vector3d> goals(const Eigen::Vector3d& start) {
  std::vector<Eigen::Vector2d> offsets;
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j) offsets.emplace_back(0.5 * i, 0.5 * j);
  for (const Eigen::Vector2d& o :
       {Eigen::Vector2d(1e-6, 0.0), Eigen::Vector2d(-1e-6, 0.0), Eigen::Vector2d(0.0, 1e-3),
        Eigen::Vector2d(1e-3, -1e-3), Eigen::Vector2d(0.01, 0.02)})
    offsets.push_back(o);
  std::vector<double> headings = {0.123, -2.9};
  for (int h = -8; h < 8; ++h) headings.push_back(h * M_PI / 8.0);
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector2d& o : offsets)
    for (double h : headings) out.emplace_back(start(0) + o(0), start(1) + o(1), h);
  return out;
}

const double kRadii[] = {0.5, 1.0, 2.0};

// --- A separate construction of the candidates, from circles and tangents
// -------------------------- A turn of exactly zero can come out as 2 pi - 1e-16; within 1e-9 of 2
// pi counts as no turn.
double turn(double from, double to, int dir) {
  double a = std::fmod(dir * (to - from), kTwoPi);
  if (a < 0.0) a += kTwoPi;
  return a > kTwoPi - 1e-9 ? 0.0 : a;
}

// Centre of the turning circle on side dir (+1 left, -1 right) of a pose.
Eigen::Vector2d centre(const Eigen::Vector3d& pose, int dir, double r) {
  return pose.head<2>() + dir * r * Eigen::Vector2d(-std::sin(pose(2)), std::cos(pose(2)));
}

// Heading at point q of circle c travelled in direction dir: q - c = dir r (sin psi, -cos psi).
double headingOnCircle(const Eigen::Vector2d& q, const Eigen::Vector2d& c, int dir) {
  const Eigen::Vector2d m = dir * (q - c);
  return std::atan2(m.x(), -m.y());
}

// Lengths of all feasible arc-line-arc and arc-arc-arc paths (both middle circles for CCC, which
// includes the never-optimal short middle arc).
std::vector<double> candidateLengths(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                     double r) {
  std::vector<double> out;
  for (int d1 : {1, -1})
    for (int d2 : {1, -1}) {
      const Eigen::Vector2d c1 = centre(start, d1, r), c2 = centre(goal, d2, r);
      const Eigen::Vector2d v = c2 - c1;
      const double dist = v.norm();
      double psi, straight;
      if (d1 == d2) {  // outer tangent: parallel to the centre line
        if (dist < 1e-12) {
          psi = start(2), straight = 0.0;
        } else {
          psi = std::atan2(v.y(), v.x()), straight = dist;
        }
      } else {  // inner tangent: crosses the centre line; needs disjoint circles
        if (dist < 2.0 * r - 1e-12) continue;
        const double ratio = std::clamp(r * (d1 - d2) / dist, -1.0, 1.0);
        psi = std::atan2(v.y(), v.x()) + std::asin(ratio);
        straight = std::sqrt(std::max(0.0, dist * dist - 4.0 * r * r));
      }
      out.push_back(r * turn(start(2), psi, d1) + straight + r * turn(psi, goal(2), d2));
    }
  for (int d : {1, -1}) {
    const Eigen::Vector2d c1 = centre(start, d, r), c3 = centre(goal, d, r);
    const Eigen::Vector2d v = c3 - c1;
    const double dist = v.norm();
    if (dist > 4.0 * r) continue;
    const Eigen::Vector2d perp =
        dist < 1e-12 ? Eigen::Vector2d(1.0, 0.0) : Eigen::Vector2d(-v.y(), v.x()) / dist;
    const double h = std::sqrt(std::max(0.0, 4.0 * r * r - 0.25 * dist * dist));
    for (int side : {1, -1}) {
      const Eigen::Vector2d c2 = 0.5 * (c1 + c3) + side * h * perp;
      const double psi12 = headingOnCircle(0.5 * (c1 + c2), c1, d);
      const double psi23 = headingOnCircle(0.5 * (c2 + c3), c3, d);
      out.push_back(r *
                    (turn(start(2), psi12, d) + turn(psi12, psi23, -d) + turn(psi23, goal(2), d)));
    }
  }
  return out;
}

std::string swapped(std::string word) {
  for (char& c : word) c = c == 'L' ? 'R' : c == 'R' ? 'L' : c;
  return word;
}

}  // namespace

// A goal straight ahead: one straight piece, "LSL" or "RSR" with zero arcs, length = distance.
// Tolerance 1e-12 m: the arcs are exactly zero up to the snapping of rounding noise (1e-12 radius),
// the length is a hypotenuse, accurate to a few ulp.
TEST(Dubins, StraightAheadIsOneStraightPiece) {
  for (double heading : {0.0, 0.3, -2.0, M_PI, 3.0, 7.0})
    for (double distance : {0.01, 1.0, 7.5}) {
      SCOPED_TRACE(std::to_string(heading) + " " + std::to_string(distance));
      const Eigen::Vector3d start(1.0, 2.0, heading);
      const Eigen::Vector3d goal(1.0 + distance * std::cos(heading),
                                 2.0 + distance * std::sin(heading), heading);
      const DubinsPath p = shortestDubinsPath(start, goal, 0.5);
      EXPECT_TRUE(p.word == "LSL" || p.word == "RSR") << p.word;
      EXPECT_NEAR(p.segment_lengths[0], 0.0, 1e-12);
      EXPECT_NEAR(p.segment_lengths[2], 0.0, 1e-12);
      EXPECT_NEAR(p.length(), distance, 1e-12);
      EXPECT_EQ(p.curvature(0.5 * distance), 0.0);
    }
}

// Very close goals straight ahead (1 um). Along +x the goal is exactly on the heading line: LSL,
// arcs exactly 0. Along other headings the rounded goal coordinates (ulp 2e-16 m at |x| ~ 1) put it
// off the line by up to ~2e-10 rad as seen from 1 um, so the true shortest path is an S-curve
// (LSR/RSL) with arcs of that order: the length still equals the distance to 1e-12 m, and each arc
// turns less than 1e-9 rad. (An LSL or RSR there would need a full turn.)
TEST(Dubins, VeryCloseGoalStraightAhead) {
  const double distance = 1e-6;
  const DubinsPath x = shortestDubinsPath({1.0, 2.0, 0.0}, {1.0 + distance, 2.0, 0.0}, 0.5);
  EXPECT_EQ(x.word, "LSL");
  EXPECT_EQ(x.segment_lengths[0], 0.0);
  EXPECT_EQ(x.segment_lengths[2], 0.0);
  EXPECT_NEAR(x.length(), distance, 1e-12);
  for (double heading : {0.3, -2.0, M_PI, 3.0, 7.0}) {
    SCOPED_TRACE(heading);
    const Eigen::Vector3d start(1.0, 2.0, heading);
    const Eigen::Vector3d goal(1.0 + distance * std::cos(heading),
                               2.0 + distance * std::sin(heading), heading);
    const DubinsPath p = shortestDubinsPath(start, goal, 0.5);
    EXPECT_NEAR(p.length(), (goal - start).head<2>().norm(), 1e-12);
    EXPECT_LT(p.segment_lengths[0] / p.radius, 1e-9);
    EXPECT_LT(p.segment_lengths[2] / p.radius, 1e-9);
  }
}

// Every feasible word, and so the shortest, ends at the goal: 1e-9 m / rad over the grid (the
// closed-form pieces and the exact chord formula lose only rounding, observed 1.4e-14; the
// snapping of near-zero quantities moves the end by at most 1e-12 radius). Also the basic sanity
// of the pieces: non-negative, arcs less than a full turn, never shorter than the straight
// distance.
TEST(Dubins, EveryWordReachesTheGoal) {
  int checked = 0;
  for (const Eigen::Vector3d& start : starts())
    for (const Eigen::Vector3d& goal : goals(start))
      for (double r : kRadii) {
        const std::vector<DubinsPath> all = allDubinsPaths(start, goal, r);
        ASSERT_GE(all.size(), 2u);  // LSL and RSR always exist
        for (const DubinsPath& p : all) {
          ASSERT_LT(poseError(p.poseAt(p.length()), goal), 1e-9)
              << p.word << " start " << start.transpose() << " goal " << goal.transpose() << " r "
              << r;
          EXPECT_EQ(p.start, start);
          EXPECT_EQ(p.radius, r);
          for (int i = 0; i < 3; ++i) {
            EXPECT_GE(p.segment_lengths[i], 0.0);
            if (p.word[i] != 'S') {
              EXPECT_LT(p.segment_lengths[i], kTwoPi * r);
            }
          }
          EXPECT_GE(p.length(), (goal - start).head<2>().norm() - 1e-12);
          ++checked;
        }
        const DubinsPath best = shortestDubinsPath(start, goal, r);
        ASSERT_LT(poseError(best.poseAt(best.length()), goal), 1e-9);
        EXPECT_EQ(poseError(best.poseAt(0.0), start), 0.0);
      }
  EXPECT_GT(checked, 30000);
}

// The result is never longer than any other feasible word, nor than any arc-line-arc or
// arc-arc-arc path built here from tangent circles (so a wrong closed-form expression cannot hide
// by being wrong for all words alike), and equals the shortest of those. 1e-9 m: lengths of a few
// metres from trigonometry, rounding ~1e-14.
TEST(Dubins, ShortestIsTheShortestOfAllCandidates) {
  for (const Eigen::Vector3d& start : starts())
    for (const Eigen::Vector3d& goal : goals(start))
      for (double r : kRadii) {
        const DubinsPath best = shortestDubinsPath(start, goal, r);
        for (const DubinsPath& p : allDubinsPaths(start, goal, r))
          ASSERT_LE(best.length(), p.length() + 1e-12 * r);
        const std::vector<double> c = candidateLengths(start, goal, r);
        ASSERT_NEAR(best.length(), *std::min_element(c.begin(), c.end()), 1e-9)
            << best.word << " start " << start.transpose() << " goal " << goal.transpose() << " r "
            << r;
      }
}

// The U-turn onto the parallel lane 2r to the left: half of the left circle, length pi r exactly
// (1e-12: one arc, rounding only), all of it turning left at 1/r, through (r, r, pi/2) half way.
TEST(Dubins, UTurnHasLengthPiR) {
  for (double r : kRadii) {
    SCOPED_TRACE(r);
    const DubinsPath p = shortestDubinsPath({0.0, 0.0, 0.0}, {0.0, 2.0 * r, M_PI}, r);
    EXPECT_NEAR(p.length(), M_PI * r, 1e-12);
    for (int i = 0; i < 3; ++i)
      if (p.segment_lengths[i] > 1e-12) {
        EXPECT_EQ(p.word[i], 'L') << p.word;
      }
    for (double f : {0.0, 0.1, 0.5, 0.9, 1.0})
      EXPECT_DOUBLE_EQ(p.curvature(f * p.length()), 1.0 / r);
    EXPECT_LT(poseError(p.poseAt(0.5 * M_PI * r), Eigen::Vector3d(r, r, 0.5 * M_PI)), 1e-12);
  }
}

// Two more lengths known from geometry (1e-12 as above): a quarter turn to (r, r, pi/2) is a
// quarter of the left circle, pi r / 2; the U-turn onto the lane 2r to the right is half the right
// circle.
TEST(Dubins, QuarterAndRightUTurns) {
  for (double r : kRadii) {
    const DubinsPath q = shortestDubinsPath({0.0, 0.0, 0.0}, {r, r, 0.5 * M_PI}, r);
    EXPECT_NEAR(q.length(), 0.5 * M_PI * r, 1e-12);
    const DubinsPath u = shortestDubinsPath({0.0, 0.0, 0.0}, {0.0, -2.0 * r, M_PI}, r);
    EXPECT_NEAR(u.length(), M_PI * r, 1e-12);
    EXPECT_DOUBLE_EQ(u.curvature(0.5 * u.length()), -1.0 / r);
  }
}

// Goal equal to the start: a path of zero length.
TEST(Dubins, GoalAtTheStart) {
  for (const Eigen::Vector3d& start : starts()) {
    const DubinsPath p = shortestDubinsPath(start, start, 1.0);
    EXPECT_EQ(p.length(), 0.0);
    EXPECT_EQ(p.word, "LSL");
    EXPECT_EQ(p.poseAt(0.0), start);
    EXPECT_EQ(p.curvature(0.0), 0.0);
  }
}

// Mirroring the goal across the x axis (start at the origin facing +x) swaps L and R: every word
// feasible on one side is feasible on the other with L and R swapped and the same pieces, so the
// shortest has the same length and, unless another word ties with it (the tie-break is by word
// order, which is not mirror-symmetric), the swapped word. 1e-12 m: the scaled angles are exactly
// negated (dubins.cpp keeps them unreduced for that), so the pieces agree to the last bit with
// glibc's odd sin and atan2; the margin only allows for a libm without that symmetry.
TEST(Dubins, MirrorSymmetrySwapsLeftAndRight) {
  const Eigen::Vector3d start = Eigen::Vector3d::Zero();
  int swapped_count = 0;
  for (const Eigen::Vector3d& goal : goals(start))
    for (double r : kRadii) {
      const Eigen::Vector3d mirror(goal(0), -goal(1), -goal(2));
      const DubinsPath a = shortestDubinsPath(start, goal, r),
                       b = shortestDubinsPath(start, mirror, r);
      ASSERT_NEAR(a.length(), b.length(), 1e-12) << goal.transpose() << " r " << r;
      const std::vector<DubinsPath> all_a = allDubinsPaths(start, goal, r),
                                    all_b = allDubinsPaths(start, mirror, r);
      ASSERT_EQ(all_a.size(), all_b.size());
      for (const DubinsPath& p : all_a) {
        const auto q = std::find_if(all_b.begin(), all_b.end(),
                                    [&](const DubinsPath& c) { return c.word == swapped(p.word); });
        ASSERT_NE(q, all_b.end()) << p.word << " " << goal.transpose() << " r " << r;
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.segment_lengths[i], q->segment_lengths[i], 1e-12);
      }
      int ties = 0;
      for (const DubinsPath& p : all_a) ties += std::abs(p.length() - a.length()) < 1e-9;
      if (ties == 1) {
        EXPECT_EQ(b.word, swapped(a.word)) << goal.transpose() << " r " << r;
        ++swapped_count;
      }
    }
  EXPECT_GT(swapped_count, 5000);  // most goals have a unique shortest word
}

// poseAt (closed form) against an RK4 integration of x' = cos theta, y' = sin theta,
// theta' = curvature(s), piece by piece with 1 mm steps so no step straddles a junction: RK4's
// global error here is ~h^4 / r^4 ~ 1e-12, so 1e-9 m / rad along the whole path.
TEST(Dubins, PoseAtAgreesWithIntegratedCurvature) {
  const Eigen::Vector3d start(0.3, -0.2, 0.7);
  for (const Eigen::Vector3d& goal :
       {Eigen::Vector3d(-2.0, 1.0, 2.0), Eigen::Vector3d(0.5, 0.1, -2.5),
        Eigen::Vector3d(3.0, -3.0, 0.0), Eigen::Vector3d(0.3, 0.3, M_PI)})
    for (const DubinsPath& p : allDubinsPaths(start, goal, 0.5)) {
      SCOPED_TRACE(p.word);
      Eigen::Vector3d y = start;
      double s0 = 0.0;
      for (int i = 0; i < 3; ++i) {
        const double len = p.segment_lengths[i];
        const int n = std::max(1, static_cast<int>(std::ceil(len / 1e-3)));
        const double h = len / n;
        const double k = p.curvature(s0 + 0.5 * len);  // the piece's own curvature
        auto f = [k](const Eigen::Vector3d& q) {
          return Eigen::Vector3d(std::cos(q(2)), std::sin(q(2)), k);
        };
        for (int j = 0; j < n; ++j) {
          const Eigen::Vector3d k1 = f(y), k2 = f(y + 0.5 * h * k1), k3 = f(y + 0.5 * h * k2),
                                k4 = f(y + h * k3);
          y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        s0 += len;
        EXPECT_LT((p.poseAt(s0) - y).cwiseAbs().maxCoeff(), 1e-9) << "after piece " << i;
      }
      // The heading is unwrapped: start heading plus the signed turns.
      const double turns = (p.word[0] == 'S'   ? 0.0
                            : p.word[0] == 'L' ? 1.0
                                               : -1.0) *
                               p.segment_lengths[0] +
                           (p.word[1] == 'S'   ? 0.0
                            : p.word[1] == 'L' ? 1.0
                                               : -1.0) *
                               p.segment_lengths[1] +
                           (p.word[2] == 'S'   ? 0.0
                            : p.word[2] == 'L' ? 1.0
                                               : -1.0) *
                               p.segment_lengths[2];
      EXPECT_NEAR(p.poseAt(p.length())(2), start(2) + turns / p.radius, 1e-12);
      // Clamping outside [0, length()].
      EXPECT_EQ(p.poseAt(-1.0), start);
      EXPECT_EQ(p.poseAt(p.length() + 1.0), p.poseAt(p.length()));
    }
}

TEST(Dubins, InvalidArgumentsThrow) {
  const Eigen::Vector3d a(0.0, 0.0, 0.0), b(1.0, 1.0, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN(),
               inf = std::numeric_limits<double>::infinity();
  for (double r : {0.0, -1.0, nan, inf})
    EXPECT_THROW(shortestDubinsPath(a, b, r), PlanningError) << r;
  EXPECT_THROW(shortestDubinsPath(Eigen::Vector3d(nan, 0.0, 0.0), b, 1.0), PlanningError);
  EXPECT_THROW(shortestDubinsPath(a, Eigen::Vector3d(1.0, 1.0, nan), 1.0), PlanningError);
  EXPECT_THROW(shortestDubinsPath(a, Eigen::Vector3d(inf, 1.0, 0.0), 1.0), PlanningError);
  EXPECT_THROW(allDubinsPaths(a, b, 0.0), PlanningError);
  DubinsPath bad;
  bad.word = "LXL";
  EXPECT_THROW(bad.poseAt(0.0), PlanningError);
  bad.word = "LS";
  EXPECT_THROW(bad.curvature(0.0), PlanningError);
}
