// The sliding body: mass, inertia, rectangular footprint, pushing contact and the discrete
// support points it slides on (thesis Sec. 2.2, Table 2.1; defaults in Table 2.2).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "point_push/util/error.h"

namespace point_push {

/// Standard gravity [m/s^2]; normal loads are m * g shared among the supports.
constexpr double kGravity = 9.81;

/// The ranges a body's parameters must lie in (the constructor refuses others, naming the field):
/// far wider than anything a mobile robot pushes, narrow enough that the dynamics stay well
/// scaled in double precision (a mass of 1e308 kg rounds every acceleration to zero, omega = 0
/// silently; mu = 1e300 makes the integration fail).
constexpr double kMinBodyMass = 1e-3;      ///< [kg]
constexpr double kMaxBodyMass = 1e4;       ///< [kg]
constexpr double kMinBodyInertia = 1e-12;  ///< [kg m^2] (a 1 g box of 1 mm: 1.7e-10)
constexpr double kMaxBodyInertia = 1e5;    ///< [kg m^2]
constexpr double kMinBodySize = 1e-3;      ///< [m] each footprint side
constexpr double kMaxBodySize = 100.0;     ///< [m] each footprint side, and |every coordinate|
constexpr double kMaxFriction = 100.0;     ///< [-] every support's mu
// And inertia <= mass * (length^2 + width^2): the radius of gyration at most the footprint's
// diagonal, 4 times the most that mass within the footprint can have (all of it at the corners).
// Beyond, the transient is so slow that `steady` integrated 1e4 s (8 s of wall time) in vain.

/// One support point p_i (body frame) with its floor friction coefficient mu_i and its normal load
/// N_i.
struct SupportPoint {
  Eigen::Vector2d position{0.0, 0.0};  ///< [m] body frame, relative to the centre of mass
  double mu = 0.0;                     ///< [-] Coulomb friction coefficient with the floor
  double normal_force = 0.0;           ///< [N] N_i, filled by Body (statically consistent)
};

/// User description of a support before normal loads are assigned.
struct SupportSpec {
  Eigen::Vector2d position{0.0, 0.0};  ///< [m] body frame
  double mu = 0.0;                     ///< [-]
  std::optional<double> weight;        ///< [-] share of the normal load; all or none given
};

/// A rigid box sliding on point supports. Immutable once built; every constructor validates.
class Body {
 public:
  /// Builds and validates a body. Normal loads: given weights (normalised to sum 1) must carry the
  /// body with no net moment about the centre of mass; without weights, the statically consistent
  /// loads nearest (least squares) to equal shares are used — equal shares for a layout symmetric
  /// about the centre of mass. Throws BodyError naming the field that is wrong, also for a value
  /// outside the ranges above (kMinBodyMass ...).
  /// `footprint_centre` is the rectangle's centre in the body frame [m]: non-zero when the mass
  /// (and so the centre of mass, the body frame's origin) is not in the middle of the box
  /// (Fig. 2.29 moves the friction centre by moving weights).
  Body(double mass, double inertia, const Eigen::Vector2d& footprint,
       const Eigen::Vector2d& contact, const std::vector<SupportSpec>& supports,
       const Eigen::Vector2d& footprint_centre = Eigen::Vector2d::Zero());

  /// Reads the YAML format documented in config/box.yaml. Throws BodyError ("<file>: <field>:
  /// ...").
  static Body fromYamlFile(const std::string& path);
  /// Same, from YAML text (used by tests); `origin` names the source in error messages.
  static Body fromYamlString(const std::string& text, const std::string& origin = "<string>");

  /// Fills the footprint with an nx-by-ny grid of supports at cell centres (uniform pressure, as
  /// for a flat-bottomed object), all with friction coefficient mu.
  static std::vector<SupportSpec> gridSupports(
      const Eigen::Vector2d& footprint, int nx, int ny, double mu,
      const Eigen::Vector2d& centre = Eigen::Vector2d::Zero());

  /// The thesis's default box (Table 2.2: 2 kg, 0.03 kg m^2, 0.3 m x 0.3 m, four corner supports
  /// with mu 0.3, contact in the middle of the -x face), with its centre of mass — and so its
  /// friction centre — moved to `centre_of_mass` in the box's geometric frame by moving weights
  /// (Sec. 2.5, Fig. 2.30). The body frame is at the centre of mass, as always.
  static Body thesisBox(const Eigen::Vector2d& centre_of_mass = Eigen::Vector2d::Zero());

  /// Copy with the pushing contact moved (validated like the constructor).
  Body withContact(const Eigen::Vector2d& contact) const;
  /// Copy with mass and inertia multiplied by `k` (density scaled, cf. Table 3.4).
  Body withDensityScaled(double k) const;
  /// Copy with another moment of inertia.
  Body withInertia(double inertia) const;
  /// Copy with other supports (positions, friction, weights; normal loads solved again, validated
  /// like the constructor).
  Body withSupports(const std::vector<SupportSpec>& supports) const;
  /// Copy mirrored about the body x axis (y -> -y for contact and supports).
  Body mirroredY() const;

  double mass() const { return mass_; }        ///< [kg]
  double inertia() const { return inertia_; }  ///< [kg m^2] about the centre of mass
  const Eigen::Vector2d& footprint() const { return footprint_; }  ///< [m] length (x), width (y)
  /// [m] centre of the footprint rectangle in the body frame (zero unless the mass is off-centre)
  const Eigen::Vector2d& footprintCentre() const { return footprint_centre_; }
  const Eigen::Vector2d& contact() const { return contact_; }  ///< [m] body frame
  const std::vector<SupportPoint>& supports() const { return supports_; }
  /// The original specs (for copies and for printing).
  const std::vector<SupportSpec>& supportSpecs() const { return specs_; }

  /// Every parameter in one line of text, numbers to 17 digits: equal for equal bodies, so a
  /// feedback table can record and check which body it was built for.
  std::string canonicalDescription() const;

  /// Friction centre: the N_i mu_i weighted mean of the support positions [m], body frame.
  Eigen::Vector2d frictionCentre() const;

  /// [rad] The smallest turn about the centre of mass (pi/2, pi, or 2 pi: none) that maps the
  /// footprint and the supports (positions and mu) onto themselves. Turned by it, the body is the
  /// same body pushed on another face: a square box with symmetric supports may be pushed from
  /// any of its four faces with one feedback table.
  double rotationalSymmetry() const;

  /// The same box as `other` but for where its mass (and so its body frame) is: the same footprint,
  /// and the same contact about the footprint's centre (a box whose load the controller does not
  /// know: EpisodeSpec::world_body, the sim node's ~world_body_file).
  bool sameShapeAs(const Body& other) const;

  /// Inward unit normal of the footprint face that holds the contact point, or nullopt at a corner.
  std::optional<Eigen::Vector2d> contactFaceNormal() const;

 private:
  double mass_;
  double inertia_;
  Eigen::Vector2d footprint_;
  Eigen::Vector2d footprint_centre_;
  Eigen::Vector2d contact_;
  std::vector<SupportSpec> specs_;
  std::vector<SupportPoint> supports_;
};

/// The body as a body YAML (config/box.yaml's schema: the supports listed with their mu, and
/// their weights if the body was given weights), numbers to 12 digits; `comment` (may be empty)
/// heads the file as "#" lines.
std::string bodyYaml(const Body& body, const std::string& comment = "");

}  // namespace point_push
