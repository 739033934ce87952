#include "point_push/mechanics/fence_stability.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace point_push {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// Search resolution, in units of FenceGeometry::scale() (see findFenceEquilibria()).
constexpr double kRootTolerance = 1e-12;     // bisection stops below this bracket width
constexpr double kSmallestInterval = 1e-10;  // below, an undecided interval holds a multiple zero
constexpr double kMergeDistance = 1e-9;      // closer zeros are one numerically multiple zero
constexpr double kMarginalSlope = 1e-9;      // |dd_y/ds| <= this * L: marginal
// Rounding of the closed forms: a few ulps of their largest term. The exclusion tests only
// exclude what still holds with this margin, so rounding can never hide a zero.
constexpr double kRoundingUlps = 32.0;

std::string str(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void requirePositive(const char* name, double v) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw BodyError(std::string(name) + ": must be a finite number > 0 (got " + str(v) + ")");
}

void requireFinite(const char* name, double v) {
  if (!std::isfinite(v))
    throw BodyError(std::string(name) + ": must be finite (got " + str(v) + ")");
}

// The fc must be strictly inside a round object: it is the friction-weighted centroid of the
// support area, and n . d = r_sc + r_fc cos(.) > 0 (hence d_x > 0 at every zero of d_y) needs it.
void requireInsideObject(double object_radius, double fc_radius) {
  if (!(fc_radius < object_radius))
    throw BodyError(
        "fc_radius: must be < object_radius, the friction centre lies inside the "
        "object (got " +
        str(fc_radius) + " >= " + str(object_radius) + ")");
}

double rollingLimitFor(double contact_friction) {
  if (!(contact_friction >= 0.0))
    throw BodyError("contact_friction: must be >= 0 or +inf (got " + str(contact_friction) + ")");
  return std::atan(
      contact_friction);  // atan(+inf) = pi/2: rolls wherever the push is not tangential
}

// sin x - x cos x without the cancellation near x = 0 (it is x^3 / 3 + O(x^5)): the flat face's
// d_y is (n_fc - r_pc) sin rho + r_pc (sin rho - rho cos rho) + t_fc cos rho, and at n_fc = r_pc
// (Fig. 2.12) the marginal zero must come out at rho = 0, not in a band of rounding noise.
// Series: sum_k>=1 (-1)^(k+1) 2k x^(2k+1) / (2k+1)!; 12 terms reach 1e-30 relative at |x| = 0.5.
double sinMinusXCos(double x) {
  if (std::abs(x) >= 0.5) return std::sin(x) - x * std::cos(x);
  const double x2 = x * x;
  double term = x * x2 / 3.0, sum = 0.0;
  for (int k = 1; k <= 12; ++k) {
    sum += term;
    term *= -x2 / (2.0 * k * (2.0 * k + 3.0));
  }
  return sum;
}

struct Sample {
  double s, f, df;  // s, d_y(s), dd_y/ds(s)
};

Sample sample(const FenceGeometry& g, double s) { return {s, g.d(s).y(), g.dySlope(s)}; }

// Bisection of a sign change of d_y in [u, w] (f(u) != 0) down to a bracket of `tol`, then one
// Newton step with the analytic slope if it stays in the bracket (the error then is ~tol^2).
double bisect(const FenceGeometry& g, double u, double fu, double w, double tol) {
  while (w - u > tol) {
    const double m = 0.5 * (u + w);
    if (m <= u || m >= w) break;
    const double fm = g.d(m).y();
    if (fm == 0.0) return m;
    if ((fm < 0.0) == (fu < 0.0)) {
      u = m;
      fu = fm;
    } else {
      w = m;
    }
  }
  const double m = 0.5 * (u + w), slope = g.dySlope(m);
  const double newton = slope != 0.0 ? m - g.d(m).y() / slope : m;
  return newton >= u && newton <= w ? newton : m;
}

struct Zero {
  double s;
  bool tangential;  // no sign change: a double zero
};

}  // namespace

FenceGeometry FenceGeometry::roundObject(double pusher_radius, double object_radius,
                                         double fc_radius, double fc_angle,
                                         double contact_friction) {
  requirePositive("pusher_radius", pusher_radius);
  requirePositive("object_radius", object_radius);
  requirePositive("fc_radius", fc_radius);
  requireInsideObject(object_radius, fc_radius);
  requireFinite("fc_angle", fc_angle);
  FenceGeometry g(FenceKind::kRoundObject);
  g.r_pc_ = pusher_radius;
  g.r_sc_ = object_radius;
  g.r_fc_ = fc_radius;
  g.beta_ = fc_angle;
  g.rolling_limit_ = rollingLimitFor(contact_friction);
  return g;
}

FenceGeometry FenceGeometry::flatFence(double object_radius, double fc_radius, double fc_angle) {
  requirePositive("object_radius", object_radius);
  requirePositive("fc_radius", fc_radius);
  requireInsideObject(object_radius, fc_radius);
  requireFinite("fc_angle", fc_angle);
  FenceGeometry g(FenceKind::kFlatFence);
  g.r_sc_ = object_radius;
  g.r_fc_ = fc_radius;
  g.beta_ = fc_angle;
  return g;
}

FenceGeometry FenceGeometry::flatFace(double pusher_radius, double fc_normal, double fc_tangent,
                                      double contact_friction) {
  requirePositive("pusher_radius", pusher_radius);
  // n_fc > 0: the fc is inside the object, on its side of the face (n . d = n_fc > 0).
  requirePositive("fc_normal", fc_normal);
  requireFinite("fc_tangent", fc_tangent);
  FenceGeometry g(FenceKind::kFlatFace);
  g.r_pc_ = pusher_radius;
  g.n_fc_ = fc_normal;
  g.t_fc_ = fc_tangent;
  g.rolling_limit_ = rollingLimitFor(contact_friction);
  return g;
}

Eigen::Vector2d FenceGeometry::d(double s) const {
  switch (kind_) {
    case FenceKind::kRoundObject: {
      // Eq. 2.22 with eps = (r_pc / r_sc) rho (Eq. 2.23).
      const double phi = s * (1.0 + r_pc_ / r_sc_) + beta_;
      return {r_sc_ * std::cos(s) + r_fc_ * std::cos(phi),
              r_sc_ * std::sin(s) + r_fc_ * std::sin(phi)};
    }
    case FenceKind::kFlatFence: {
      // Eq. 2.26 corrected (see the header), eps = d_pc / r_sc (Eq. 2.27).
      const double phi = s / r_sc_ + beta_;
      return {r_sc_ + r_fc_ * std::cos(phi), r_fc_ * std::sin(phi)};
    }
    case FenceKind::kFlatFace: {
      // Eq. 2.30; d_y regrouped so that the n_fc = r_pc case is exact (sinMinusXCos).
      const double c = std::cos(s), sn = std::sin(s);
      return {n_fc_ * c - (t_fc_ - r_pc_ * s) * sn,
              (n_fc_ - r_pc_) * sn + r_pc_ * sinMinusXCos(s) + t_fc_ * c};
    }
  }
  return Eigen::Vector2d::Zero();  // unreachable: every kind is handled above
}

double FenceGeometry::alpha(double s) const {
  const Eigen::Vector2d v = d(s);
  return std::atan2(v.y(), v.x());
}

double FenceGeometry::dySlope(double s) const {
  switch (kind_) {
    case FenceKind::kRoundObject: {
      const double k1 = 1.0 + r_pc_ / r_sc_;
      return r_sc_ * std::cos(s) + r_fc_ * k1 * std::cos(s * k1 + beta_);
    }
    case FenceKind::kFlatFence:
      return r_fc_ / r_sc_ * std::cos(s / r_sc_ + beta_);
    case FenceKind::kFlatFace:
      return (n_fc_ - r_pc_) * std::cos(s) - (t_fc_ - r_pc_ * s) * std::sin(s);
  }
  return 0.0;  // unreachable
}

bool FenceGeometry::isRolling(double s) const { return std::abs(s) <= rolling_limit_; }

FenceGeometry::Bounds FenceGeometry::bounds(double u, double w) const {
  Bounds b;
  switch (kind_) {
    case FenceKind::kRoundObject: {
      // d_y' = r_sc cos rho + r_fc k1 cos(.),  d_y'' = -r_sc sin rho - r_fc k1^2 sin(.)
      const double k1 = 1.0 + r_pc_ / r_sc_;
      b.value = r_sc_ + r_fc_;
      b.slope = r_sc_ + r_fc_ * k1;
      b.curvature = r_sc_ + r_fc_ * k1 * k1;
      break;
    }
    case FenceKind::kFlatFence:
      b.value = r_fc_;
      b.slope = r_fc_ / r_sc_;
      b.curvature = r_fc_ / (r_sc_ * r_sc_);
      break;
    case FenceKind::kFlatFace: {
      // d_y'  = (n - r) cos rho - (t - r rho) sin rho,
      // d_y'' = (2r - n) sin rho - (t - r rho) cos rho, with |t - r rho| <= |t| + r max|rho|.
      const double lever = std::abs(t_fc_) + r_pc_ * std::max(std::abs(u), std::abs(w));
      b.value = n_fc_ + lever;
      b.slope = std::hypot(n_fc_ - r_pc_, lever);
      b.curvature = std::hypot(2.0 * r_pc_ - n_fc_, lever);
      break;
    }
  }
  return b;
}

double FenceGeometry::scale() const { return kind_ == FenceKind::kFlatFence ? r_sc_ : 1.0; }

void FenceGeometry::checkRange(double a, double b) const {
  if (!std::isfinite(a) || !std::isfinite(b))
    throw BodyError("range: must be finite (got [" + str(a) + ", " + str(b) + "])");
  if (a > b) throw BodyError("range: needs a <= b (got [" + str(a) + ", " + str(b) + "])");
  if (kind_ != FenceKind::kFlatFence && !(a > -kPi / 2 && b < kPi / 2))
    throw BodyError(
        "range: must lie inside (-pi/2, pi/2) rad, beyond the push is tangential to the contact "
        "(got [" +
        str(a) + ", " + str(b) + "])");
}

std::vector<FenceEquilibrium> findFenceEquilibria(const FenceGeometry& g, double a, double b) {
  g.checkRange(a, b);
  const double unit = g.scale();
  const double slope_scale = g.bounds(a, b).slope;

  std::vector<Zero> zeros;
  auto visit = [&](const Sample& p) {
    if (p.f == 0.0) zeros.push_back({p.s, false});
  };
  const Sample sa = sample(g, a);
  visit(sa);
  if (b > a) {
    const Sample sb = sample(g, b);
    visit(sb);
    std::vector<std::pair<Sample, Sample>> todo{{sa, sb}};
    while (!todo.empty()) {
      const auto [l, h] = todo.back();
      todo.pop_back();
      const double width = h.s - l.s;
      const FenceGeometry::Bounds bd = g.bounds(l.s, h.s);
      // |d_y(x)| >= |d_y(u)| - L (x - u) and >= |d_y(w)| - L (w - x): if the two cones cannot
      // meet at zero, d_y has no zero inside.
      if (std::abs(l.f) + std::abs(h.f) > bd.slope * width + kRoundingUlps * kEps * bd.value)
        continue;
      const bool sign_change = (l.f < 0.0) != (h.f < 0.0) && l.f != 0.0 && h.f != 0.0;
      // d_y' cannot vanish inside: d_y is strictly monotone, so its only possible zero is a sign
      // change (a zero at an end was recorded when that end was sampled).
      if (std::abs(l.df) + std::abs(h.df) >
          bd.curvature * width + kRoundingUlps * kEps * bd.slope) {
        if (sign_change) zeros.push_back({bisect(g, l.s, l.f, h.s, kRootTolerance * unit), false});
        continue;
      }
      // Both d_y and d_y' may vanish: a multiple zero once the interval is this small. Without a
      // sign change it is a tangential zero if d_y is inside its rounding band at an end; outside
      // it, d_y cannot vanish in between (it changes by at most ~2 M2 width^2 ~ 1e-20 here).
      if (width < kSmallestInterval * unit) {
        const double least = std::min(std::abs(l.f), std::abs(h.f));
        if (sign_change)
          zeros.push_back({bisect(g, l.s, l.f, h.s, kRootTolerance * unit), false});
        else if (least > 0.0 &&
                 least <= kRoundingUlps * kEps * bd.value + 2.0 * bd.curvature * width * width)
          zeros.push_back({std::abs(l.f) <= std::abs(h.f) ? l.s : h.s, true});
        continue;
      }
      const Sample m = sample(g, 0.5 * (l.s + h.s));
      visit(m);
      todo.push_back({m, h});  // the left half is popped first: zeros come out in order
      todo.push_back({l, m});
    }
  }
  std::sort(zeros.begin(), zeros.end(), [](const Zero& x, const Zero& y) { return x.s < y.s; });

  // Neighbouring zeros are one numerically multiple zero, reported once (at the member where |d_y|
  // is least) and as marginal, when they are closer than kMergeDistance (the chains of tiny
  // intervals around a multiple zero), or when d_y stays inside its rounding band between them: a
  // double zero perturbed by rounding by ~1e-16 splits into two roots ~1e-8 apart whose slopes,
  // ~1e-8 L, would otherwise pass for a stable and an unstable equilibrium.
  const double noise = kRoundingUlps * kEps * g.bounds(a, b).value;
  auto sameZero = [&](double u, double w) {
    if (w - u <= kMergeDistance * unit) return true;
    for (double t : {0.25, 0.5, 0.75})
      if (std::abs(g.d(u + t * (w - u)).y()) > noise) return false;
    return true;
  };
  std::vector<FenceEquilibrium> out;
  for (size_t i = 0; i < zeros.size();) {
    size_t j = i + 1;
    while (j < zeros.size() && sameZero(zeros[j - 1].s, zeros[j].s)) ++j;
    double best = zeros[i].s, best_f = std::abs(g.d(best).y());
    bool tangential = zeros[i].tangential;
    for (size_t k = i + 1; k < j; ++k) {
      tangential = tangential || zeros[k].tangential;
      const double fk = std::abs(g.d(zeros[k].s).y());
      if (fk < best_f) best = zeros[k].s, best_f = fk;
    }
    FenceEquilibrium e;
    e.at = best;
    const double slope = g.dySlope(best);
    e.marginal = tangential || j - i > 1 || std::abs(slope) <= kMarginalSlope * slope_scale;
    e.stable = !e.marginal && slope < 0.0;
    e.rolling = g.isRolling(best);
    out.push_back(e);
    i = j;
  }

  // Stable regions: d_y keeps its sign between neighbouring equilibria, so a stable equilibrium
  // attracts everything up to the nearest unstable or marginal one (or the range end), and no
  // further than the contact rolls (Fig. 2.8).
  const double lim = g.rollingLimit();
  for (size_t i = 0; i < out.size(); ++i) {
    if (!out[i].stable || !out[i].rolling) continue;
    StableRegion r{a, b, 0.0};
    for (size_t k = i; k-- > 0;)
      if (!out[k].stable) {
        r.lo = out[k].at;
        break;
      }
    for (size_t k = i + 1; k < out.size(); ++k)
      if (!out[k].stable) {
        r.hi = out[k].at;
        break;
      }
    r.lo = std::max(r.lo, -lim);
    r.hi = std::min(r.hi, lim);
    r.tolerance = std::min(out[i].at - r.lo, r.hi - out[i].at);
    out[i].region = r;
  }
  return out;
}

}  // namespace point_push
