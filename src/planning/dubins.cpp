#include "point_push/planning/dubins.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace point_push {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;
// [-] Scaled by the radius. An angle this close below 2 pi is taken as 0: a Dubins piece is never a
// full turn, and rounding (e.g. of a heading that equals the bearing of the goal) would otherwise
// turn a zero arc into a full circle. Also the slack on the feasibility tests of the CSC/CCC words
// (for exactly tangent circles the discriminant comes out at -1e-16 as often as at +1e-16), and the
// length below which LSL/RSR are a single arc. Each moves the end by at most this times the radius.
constexpr double kSnap = 1e-12;

double mod2pi(double x) {
  double r = std::fmod(x, kTwoPi);
  if (r < 0.0) r += kTwoPi;
  return r >= kTwoPi - kSnap ? 0.0 : r;
}

// Signed curvature of a piece for a unit radius.
double unitCurvature(char c) {
  switch (c) {
    case 'L':
      return 1.0;
    case 'R':
      return -1.0;
    case 'S':
      return 0.0;
    default:
      throw PlanningError(std::string("DubinsPath: piece '") + c + "' is not L, R or S");
  }
}

void checkWord(const std::string& word) {
  if (word.size() != 3)
    throw PlanningError("DubinsPath: word '" + word + "' does not have 3 pieces");
  for (char c : word) unitCurvature(c);
}

// The goal seen from the start in the frame of the start-goal line, scaled by the radius
// (LaValle's / Shkel & Lumelsky's alpha, beta, d), with the sines and cosines of alpha and beta.
struct Scaled {
  double d, a, b, sa, ca, sb, cb;
};

// Solutions (t, p, q) [-]: the three pieces' lengths divided by the radius (angles for arcs).
struct Pieces {
  bool feasible = false;
  double t = 0.0, p = 0.0, q = 0.0;
};

Pieces solved(double t, double p, double q) { return {true, t, p, q}; }

// The straight piece of LSL/RSR joins the two circles' centres, (vx, vy) apart. Computed as a
// hypotenuse (not the square root of the textbook's expanded p^2) so that a near-zero p keeps full
// absolute accuracy and stays consistent with its direction.
Pieces lsl(const Scaled& s) {
  const double vx = s.d + s.sa - s.sb, vy = s.cb - s.ca;
  const double p = std::hypot(vx, vy);
  if (p < kSnap) return solved(mod2pi(s.b - s.a), 0.0, 0.0);  // same circle: one arc
  const double th = std::atan2(vy, vx);
  return solved(mod2pi(th - s.a), p, mod2pi(s.b - th));
}

Pieces rsr(const Scaled& s) {
  const double vx = s.d - s.sa + s.sb, vy = s.ca - s.cb;
  const double p = std::hypot(vx, vy);
  if (p < kSnap) return solved(mod2pi(s.a - s.b), 0.0, 0.0);
  const double th = std::atan2(vy, vx);
  return solved(mod2pi(s.a - th), p, mod2pi(th - s.b));
}

// LSR/RSL: the inner tangent, p^2 = |centre distance|^2 - 4; infeasible when the circles overlap.
Pieces lsr(const Scaled& s) {
  const double vx = s.d + s.sa + s.sb, vy = -s.ca - s.cb;
  const double p_sq = vx * vx + vy * vy - 4.0;
  if (p_sq < -kSnap) return {};
  const double p = std::sqrt(std::max(0.0, p_sq));
  const double th = std::atan2(vy, vx) - std::atan2(-2.0, p);
  return solved(mod2pi(th - s.a), p, mod2pi(th - s.b));
}

Pieces rsl(const Scaled& s) {
  const double vx = s.d - s.sa - s.sb, vy = s.ca + s.cb;
  const double p_sq = vx * vx + vy * vy - 4.0;
  if (p_sq < -kSnap) return {};
  const double p = std::sqrt(std::max(0.0, p_sq));
  const double th = std::atan2(vy, vx) - std::atan2(2.0, p);
  return solved(mod2pi(s.a - th), p, mod2pi(s.b - th));
}

// CCC: the middle circle touches both end circles, whose centres are |v| <= 4 apart; its arc is
// p = 2 pi - acos(1 - |v|^2 / 8), written as 2 pi - 2 asin(|v| / 4), which stays accurate when the
// end circles nearly coincide (acos(1 - tiny) loses half the digits). The other root, p < pi, is
// never optimal (Dubins) and not returned.
Pieces rlr(const Scaled& s) {
  const double vx = s.d - s.sa + s.sb, vy = s.ca - s.cb;
  const double half_sin = std::hypot(vx, vy) / 4.0;
  if (half_sin > 1.0 + kSnap) return {};
  const double p = mod2pi(kTwoPi - 2.0 * std::asin(std::min(1.0, half_sin)));
  const double t = mod2pi(s.a - std::atan2(vy, vx) + p / 2.0);
  return solved(t, p, mod2pi(s.a - s.b - t + p));
}

Pieces lrl(const Scaled& s) {
  const double vx = s.d + s.sa - s.sb, vy = s.ca - s.cb;
  const double half_sin = std::hypot(vx, vy) / 4.0;
  if (half_sin > 1.0 + kSnap) return {};
  const double p = mod2pi(kTwoPi - 2.0 * std::asin(std::min(1.0, half_sin)));
  const double t = mod2pi(-s.a - std::atan2(vy, vx) + p / 2.0);
  return solved(t, p, mod2pi(s.b - s.a - t + p));
}

void checkInputs(const Eigen::Vector3d& start, const Eigen::Vector3d& goal, double min_radius) {
  if (!(std::isfinite(min_radius) && min_radius > 0.0))
    throw PlanningError("Dubins: the minimum radius must be positive and finite, got " +
                        std::to_string(min_radius));
  if (!start.allFinite() || !goal.allFinite())
    throw PlanningError("Dubins: start or goal pose is not finite");
}

}  // namespace

double DubinsPath::length() const {
  return segment_lengths[0] + segment_lengths[1] + segment_lengths[2];
}

double DubinsPath::curvature(double s) const {
  checkWord(word);
  s = std::clamp(s, 0.0, length());
  double end = 0.0;
  for (int i = 0; i < 3; ++i) {
    end += segment_lengths[i];
    if (s < end) return unitCurvature(word[i]) / radius;
  }
  for (int i = 2; i >= 0; --i)
    if (segment_lengths[i] > 0.0) return unitCurvature(word[i]) / radius;
  return 0.0;
}

Eigen::Vector3d DubinsPath::poseAt(double s) const {
  checkWord(word);
  s = std::clamp(s, 0.0, length());
  Eigen::Vector3d pose = start;
  for (int i = 0; i < 3 && s > 0.0; ++i) {
    const double l = std::min(s, segment_lengths[i]);
    const double k = unitCurvature(word[i]) / radius;
    // The chord of an arc of turn k l: length 2 sin(|k| l / 2) / |k| along the mean heading. Exact,
    // and free of the cancellation in r (sin(theta + k l) - sin(theta)) for short arcs.
    const double chord = k == 0.0 ? l : 2.0 * std::sin(0.5 * std::abs(k) * l) / std::abs(k);
    const double mean_heading = pose(2) + 0.5 * k * l;
    pose(0) += chord * std::cos(mean_heading);
    pose(1) += chord * std::sin(mean_heading);
    pose(2) += k * l;
    s -= l;
  }
  return pose;
}

std::vector<DubinsPath> allDubinsPaths(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                       double min_radius) {
  checkInputs(start, goal, min_radius);
  const double dx = goal(0) - start(0), dy = goal(1) - start(1);
  const double bearing = std::atan2(dy, dx);  // 0 for coincident positions: any direction will do
  Scaled s;
  s.d = std::hypot(dx, dy) / min_radius;
  // Not reduced to [0, 2 pi): only their sines and cosines and the reduced results are used, and
  // unreduced they are exactly negated by mirroring the goal (mod2pi(-a) != 2 pi - mod2pi(a) in
  // floating point), so mirror-image queries give bit-identical pieces with L and R swapped.
  s.a = start(2) - bearing;
  s.b = goal(2) - bearing;
  s.sa = std::sin(s.a), s.ca = std::cos(s.a), s.sb = std::sin(s.b), s.cb = std::cos(s.b);

  struct Word {
    const char* name;
    Pieces (*solve)(const Scaled&);
  };
  static const Word kWords[] = {{"LSL", lsl}, {"RSR", rsr}, {"LSR", lsr},
                                {"RSL", rsl}, {"RLR", rlr}, {"LRL", lrl}};
  std::vector<DubinsPath> paths;
  for (const Word& w : kWords) {
    const Pieces pieces = w.solve(s);
    if (!pieces.feasible) continue;
    DubinsPath path;
    path.start = start;
    path.word = w.name;
    path.segment_lengths[0] = pieces.t * min_radius;
    path.segment_lengths[1] = pieces.p * min_radius;
    path.segment_lengths[2] = pieces.q * min_radius;
    path.radius = min_radius;
    paths.push_back(path);
  }
  return paths;
}

DubinsPath shortestDubinsPath(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                              double min_radius) {
  const std::vector<DubinsPath> paths = allDubinsPaths(start, goal, min_radius);
  // LSL and RSR always exist (two circles always have outer tangents), so paths is never empty.
  const DubinsPath* best = &paths.front();
  for (const DubinsPath& p : paths)
    if (p.length() < best->length() - kSnap * min_radius) best = &p;
  return *best;
}

}  // namespace point_push
