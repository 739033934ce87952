// Quasi-static stability of pushing with a curved fence (thesis Sec. 2.3, Eq. 2.20-2.32,
// Figs. 2.6-2.14), derived again from plane geometry.
//
// The pusher translates in +x. On a purely translating slider the support friction's resultant F
// acts at the friction centre (fc) against the motion, so its moment about the contact is
//   M = d x F = |F| d_y,                                                            (Eq. 2.20)
// with d = (d_x, d_y) the vector contact -> fc in the pusher frame (x = pushing direction) and
// alpha = atan2(d_y, d_x) its angle to the pushing direction. The friction moment about the
// contact decreases strictly with the slider's rotation rate (friction resists rotation), so the
// quasi-static rolling rate has the sign of d_y: the configuration s (rho, or d_pc on a flat fence)
// grows where d_y > 0 and shrinks where d_y < 0. Hence
//   - equilibria are the zeros of d_y (alpha = 0: contact and fc aligned with the push),
//   - an equilibrium is stable when dd_y/ds < 0 (a positive disturbance gives a negative moment),
//     unstable when dd_y/ds > 0, marginal when the slope vanishes (|dd_y/ds| <= 1e-9 L, with L the
//     bound on |dd_y/ds| below),
//   - a stable equilibrium attracts every start up to its neighbouring unstable or marginal
//     equilibria (d_y keeps its sign in between), which is the stable region of Figs. 2.6-2.14.
//
// Every geometry is validated so that d_x > 0 at any zero of d_y: the fc lies inside the object
// (n . d > 0 for the contact normal n = (cos rho, sin rho)) and |rho| < pi/2 (beyond, the push is
// tangential to the contact and contact is lost), so d_y = 0 gives d_x = (n . d) / cos rho > 0.
// alpha is then in (-pi/2, pi/2) at every equilibrium, as the thesis's arctan (Eq. 2.25) assumes.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <vector>

#include "point_push/util/error.h"

namespace point_push {

/// The three contact geometries of Sec. 2.3.
enum class FenceKind {
  kRoundObject,  ///< round object rolling on a round pusher (Eq. 2.21-2.25, Figs. 2.6-2.8, 2.14)
  kFlatFence,    ///< round object rolling along a flat fence (Eq. 2.26-2.27 corrected, Fig. 2.9)
  kFlatFace,  ///< flat face of an object rolling on a round pusher (Eq. 2.28-2.32, Figs. 2.11-2.13)
};

/// One pushing geometry: d(s), alpha(s) and dd_y/ds in closed form, plus the derivative bounds
/// that let findFenceEquilibria() prove that it misses no equilibrium. The configuration s is rho
/// [rad] (angle of the contact on the pusher from the pushing direction) for the round pushers, and
/// d_pc [m] (contact position along the fence from the initial contact) for the flat fence.
/// Immutable; the factories validate and throw BodyError naming the parameter.
class FenceGeometry {
 public:
  /// Round object (radius object_radius = r_sc [m]) rolling without slip on a round pusher (radius
  /// pusher_radius = r_pc [m]). The fc is fc_radius = r_fc [m] from the object centre at fc_angle =
  /// beta [rad] in the object frame, measured from the direction contact -> centre at rho = 0
  /// (beta = pi: the fc lies between the centre and the initial contact). Rolling on the outside of
  /// the pusher turns the object by rho + eps, eps = (r_pc / r_sc) rho (Eq. 2.23), so
  ///   d = r_sc (cos rho, sin rho) + r_fc (cos(rho + eps + beta), sin(rho + eps + beta)).
  ///   (Eq. 2.22)
  /// contact_friction = mu_c >= 0 (+inf: perfectly rough) limits rolling to |rho| <= atan(mu_c).
  /// Requires 0 < r_fc < r_sc (the fc is strictly inside the object).
  static FenceGeometry roundObject(double pusher_radius, double object_radius, double fc_radius,
                                   double fc_angle, double contact_friction = kPerfectlyRough);

  /// Round object rolling along a flat fence (r_pc -> infinity with r_pc rho = d_pc): the object
  /// turns by eps = d_pc / r_sc (Eq. 2.27) and the contact normal stays along x, so
  ///   d = (r_sc + r_fc cos(eps + beta), r_fc sin(eps + beta)).
  /// The printed Eq. 2.26, -r_fc sin(eps + beta) / (r_sc - r_fc cos(eps + beta)), is this with
  /// beta -> beta + pi: it is not the limit of Eq. 2.22 and swaps stable and unstable points. The
  /// form here gives Fig. 2.9's equilibria (zeros at d_pc = k pi r_sc for beta = pi; 0 and
  /// +-2 pi r_sc = +-1.26 m stable). The normal never tilts, so there is no rolling limit.
  /// Requires 0 < r_fc < r_sc; r_fc = 0 would make d_y vanish everywhere (marginal everywhere).
  static FenceGeometry flatFence(double object_radius, double fc_radius, double fc_angle);

  /// Flat face rolling on a round pusher (radius r_pc [m]). The fc lies fc_normal = n_fc [m] from
  /// the face (inside the object) and fc_tangent = t_fc [m] along the face from the initial
  /// contact. The face turns by rho and, rolling without slip, the initial contact point is now
  /// r_pc rho behind the contact along the face tangent t = (-sin rho, cos rho):
  ///   d = n_fc (cos rho, sin rho) + (t_fc - r_pc rho) (-sin rho, cos rho).       (Eq. 2.30)
  /// For t_fc = 0, dd_y/drho(0) = n_fc - r_pc: stable iff n_fc < r_pc (Figs. 2.11-2.13).
  static FenceGeometry flatFace(double pusher_radius, double fc_normal, double fc_tangent,
                                double contact_friction = kPerfectlyRough);

  /// The default contact friction: a perfectly rough contact that always rolls.
  static constexpr double kPerfectlyRough = std::numeric_limits<double>::infinity();

  FenceKind kind() const { return kind_; }

  /// d(s): contact -> friction centre in the pusher frame [m].
  Eigen::Vector2d d(double s) const;
  /// alpha(s) = atan2(d_y, d_x) [rad] (Eq. 2.25, 2.32).
  double alpha(double s) const;
  /// dd_y/ds, analytic [m/rad] (round pushers) or [-] (flat fence).
  double dySlope(double s) const;

  /// Largest |contact angle| [rad] at which the contact rolls: atan(mu_c) for the round pushers
  /// (the contact force is along +x and the contact normal at angle rho, Fig. 2.8); +infinity for
  /// the flat fence, whose normal is always x.
  double rollingLimit() const { return rolling_limit_; }
  bool isRolling(double s) const;

  /// Bounds on |d_y| (value), |dd_y/ds| (slope) and |d^2 d_y/ds^2| (curvature) over [u, w], from
  /// the closed forms (|A cos + B sin| <= hypot(A, B)). They make the equilibrium search
  /// exhaustive.
  struct Bounds {
    double value = 0.0;
    double slope = 0.0;
    double curvature = 0.0;
  };
  Bounds bounds(double u, double w) const;

  /// Natural unit of s: 1 rad for the round pushers, r_sc for the flat fence (where eps = s / r_sc
  /// is the angle). Search tolerances are relative to it.
  double scale() const;

  /// Throws BodyError ("range: ...") unless a <= b are finite and, for the round
  /// pushers, inside (-pi/2, pi/2).
  void checkRange(double a, double b) const;

 private:
  explicit FenceGeometry(FenceKind kind) : kind_(kind) {}

  FenceKind kind_;
  double r_pc_ = 0.0;  // [m] pusher radius (round pushers)
  double r_sc_ = 0.0;  // [m] object radius (round objects)
  double r_fc_ = 0.0;  // [m] object centre -> fc (round objects)
  double beta_ = 0.0;  // [rad] direction of the fc in the object frame (round objects)
  double n_fc_ = 0.0;  // [m] face -> fc, normal (flat face)
  double t_fc_ = 0.0;  // [m] initial contact -> fc, along the face (flat face)
  double rolling_limit_ = std::numeric_limits<double>::infinity();  // [rad] atan(mu_c)
};

/// The stable region of a stable equilibrium: where a disturbance returns to it.
struct StableRegion {
  double lo = 0.0;  ///< neighbouring unstable/marginal equilibrium, range end or rolling limit
  double hi = 0.0;
  double tolerance = 0.0;  ///< min(at - lo, hi - at): the smallest disturbance that can escape
};

struct FenceEquilibrium {
  double at = 0.0;        ///< s at the equilibrium [rad] or [m]
  bool stable = false;    ///< dd_y/ds < 0 (and not marginal)
  bool marginal = false;  ///< |dd_y/ds| <= 1e-9 L, or a tangential (double) zero
  bool rolling = true;    ///< inside the rolling range (always true for a perfectly rough contact)
  /// Set exactly for stable equilibria that are rolling; clipped to the rolling range (Fig. 2.8:
  /// a sliding contact cannot reach beyond it) and to [a, b].
  std::optional<StableRegion> region;
};

/// All equilibria (zeros of d_y) in [a, b], in increasing order, none missed. Recursive subdivision
/// with two exclusion tests on [u, w] (L, M2 from FenceGeometry::bounds):
///   |d_y(u)| + |d_y(w)| > L (w - u)    -> no zero (d_y cannot reach 0 from both ends),
///   |d_y'(u)| + |d_y'(w)| > M2 (w - u) -> d_y' has no zero, d_y is strictly monotone: one zero
///                                         iff d_y changes sign, refined by bisection to 1e-12.
/// An interval narrower than 1e-10 (times scale()) that passes neither test holds a zero where d_y'
/// also vanishes: with a sign change it is a root (bisected), without one a tangential (double)
/// zero, reported as marginal, if d_y there is within its rounding band (else d_y provably does not
/// vanish in so narrow an interval). Neighbouring zeros closer than 1e-9 (times scale()), or
/// between which d_y stays within its rounding band, are one numerically multiple zero, reported
/// once, as marginal. Throws BodyError for a bad range.
std::vector<FenceEquilibrium> findFenceEquilibria(const FenceGeometry& geometry, double a,
                                                  double b);

}  // namespace point_push
