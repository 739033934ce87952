// Pushing with a finite contact friction mu_c and a round pusher tip of radius r >= 0 (r = 0: a
// sharp point). The body has all three planar degrees of freedom; the pusher is kinematic (a robot
// with enough power to keep its commanded motion, Sec. 2.2). One face of the footprint carries the
// contact. The contact sticks while the pushing force lies inside the friction cone (Eq. 3.7-3.8),
// slides along the face with the force on the cone's edge when it would leave it, and separates
// when the normal force would become negative. A push ends when the contact runs off the face.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "point_push/mechanics/body.h"
#include "point_push/mechanics/pusher_path.h"
#include "point_push/mechanics/support_friction.h"

namespace point_push {

enum class ContactMode { Stick, Slide, Separated };
const char* toString(ContactMode m);

/// World state: object centre x, y [m], heading theta [rad], velocities vx, vy [m/s], omega
/// [rad/s]; the pusher's centre px, py [m] and heading gamma [rad]; and two energy accounts [J]:
/// the work the pusher has done on the body and the (negative) work of the support friction.
using ContactState = Eigen::Matrix<double, 11, 1>;
namespace state_index {
constexpr int kX = 0, kY = 1, kTheta = 2, kVx = 3, kVy = 4, kOmega = 5, kPx = 6, kPy = 7,
              kGamma = 8, kPusherWork = 9, kSupportWork = 10;
}

/// The pusher's commanded motion at time t, given the current state (a body-fixed pushing
/// direction depends on theta and omega): its centre's velocity [m/s] and acceleration [m/s^2],
/// and its angular velocity [rad/s] and acceleration [rad/s^2] (a robot turning while it pushes).
struct PusherCommand {
  Eigen::Vector2d velocity;
  Eigen::Vector2d acceleration;
  double angular_velocity = 0.0;
  double angular_acceleration = 0.0;
};
using PusherMotion = std::function<PusherCommand(double t, const ContactState& s)>;

/// Pusher moving at speed v [m/s] in the direction phi [rad] fixed in the body frame (the (v, phi)
/// input of Sec. 2.2): velocity v R(theta) n_phi, acceleration v omega R(theta) D n_phi.
PusherMotion bodyFixedPush(double v, double phi);
/// Pusher following a logged path (a non-rotating tip; its position integrates the path's velocity
/// from the path's first point).
PusherMotion pathPush(const PusherPath& path);

/// One piece of a robot's drive command: linear speed v [m/s] along its heading and angular
/// velocity omega [rad/s], held for `duration` [s].
struct DriveSegment {
  double duration;
  double v;
  double omega;
};
/// A round robot driven with piecewise-constant (v, omega) from t = 0 (Sec. 2.3, App. C): its
/// heading is state gamma. After the last segment it keeps the last one's command. The segment
/// ends are the motion's breakpoints (pass driveBreakpoints() to simulate()).
PusherMotion drivePush(const std::vector<DriveSegment>& segments);
std::vector<double> driveBreakpoints(const std::vector<DriveSegment>& segments);

struct ContactParams {
  double pusher_radius = 0.0;  ///< [m] r of the round pusher tip
  double contact_friction = std::numeric_limits<double>::infinity();  ///< [-] mu_c
  double friction_regularisation = kDefaultFrictionRegularisation;    ///< [m/s] support friction
  /// Constraint stabilisation (Baumgarte) [1/s]: drift of the gap and of the stick condition decays
  /// at this rate; far slower than the 1 ms output steps, far faster than a push (seconds).
  double stabilisation = 200.0;
  /// Longest integration step [s]; modes (stick/slide/separated) are re-chosen after each step.
  double max_step = 1e-3;
};

/// One sample of a simulated push.
struct ContactSample {
  double t;
  ContactState state;
  Eigen::Vector2d contact_body;  ///< [m] contact point on the face, body frame
  ContactMode mode;
  double normal_force;      ///< [N] lambda_n >= 0
  double tangential_force;  ///< [N] lambda_t along the face tangent
  double slip;              ///< [m/s] tip surface velocity relative to the body along the face
  double gap;               ///< [m] tip-to-face distance (0 in contact)
};

struct ContactResult {
  std::vector<ContactSample> samples;
  std::string end_reason;  ///< empty when the full duration was simulated
};

class ContactDynamics {
 public:
  /// The face holding the contact is the one of body.contact() (BodyError if it is a corner).
  ContactDynamics(const Body& body, const ContactParams& params);

  /// Initial state for a body-fixed push: object at pose, already moving with the contact at
  /// speed v in direction phi, omega = 0; pusher tip touching the face at body.contact().
  ContactState initialBodyFixed(const Eigen::Vector3d& pose, double v, double phi) const;
  /// How far a logged path's tip started inside the body (initialForPath).
  struct Penetration {
    double depth = 0.0;                                    ///< [m] 0: the tip started outside
    double time = 0.0;                                     ///< [s] the path's start
    Eigen::Vector2d body_shift = Eigen::Vector2d::Zero();  ///< [m] world frame
  };
  /// Initial state for a logged path: object at rest at pose, the face chosen as the one the
  /// pusher tip is nearest to. A tip that starts up to `penetration_tolerance` [m] inside that face
  /// (motion capture puts a touching tip a fraction of a millimetre inside) is taken as touching:
  /// the body is moved out along the face's normal by the penetration, which *report gets. Throws
  /// PathError (naming the penetration and the time) if the tip starts deeper inside.
  ContactState initialForPath(const Eigen::Vector3d& pose, const PusherPath& path,
                              double penetration_tolerance = 0.0, Penetration* report = nullptr);
  /// Initial state for a round robot at the origin heading +x, touching the face at
  /// body.contact() after the body has been rolled without slip around the robot by
  /// `disturbance` [rad] (Sec. 2.6: the face turns by the disturbance and the contact moves
  /// r * disturbance along it); the body already moves with the robot at speed v, omega = 0.
  ContactState rolledStart(double disturbance, double v) const;
  /// The contact point on the face [m, body frame] after rolling by `disturbance` [rad], and
  /// whether it is still on the face (a large roll near a corner runs off it).
  Eigen::Vector2d rolledContact(double disturbance) const;
  bool onFace(const Eigen::Vector2d& contact_body) const;
  /// Heading [rad] of the body when its contact face faces the robot squarely (no disturbance).
  double squareHeading() const;

  /// Simulates from t0 for `duration` [s], sampled every dt [s]. A push with end_on_separation
  /// (body-fixed direction, robot pushes) ends on separation; otherwise the body slides freely and
  /// contact returns with an inelastic impulse when the tip reaches the face again. At each
  /// breakpoint (a jump in the pusher's velocity) the contact takes the jump as an impulse.
  ContactResult simulate(const PusherMotion& motion, ContactState s, double t0, double duration,
                         double dt, bool end_on_separation,
                         const std::vector<double>& breakpoints = {}) const;

  const Body& body() const { return body_; }

 private:
  struct Solution {
    Eigen::Vector3d acc;  // ax, ay, alpha
    double lambda_n, lambda_t;
    double pusher_power;   // [W] contact force . pusher surface velocity at the contact
    double support_power;  // [W] sum of f_i . v_i (never positive)
    double slip;           // [m/s] sigma
  };
  struct Geometry;
  Geometry geometry(const ContactState& s) const;
  Solution solve(const ContactState& s, const PusherCommand& cmd, ContactMode mode,
                 double slip_sign) const;
  ContactState derivative(const ContactState& s, const PusherCommand& cmd, ContactMode mode,
                          double slip_sign) const;
  /// Applies the impact impulse for a tip arriving at the face; returns the new mode.
  ContactMode impact(ContactState& s, const PusherCommand& cmd, double& slip_sign) const;
  void selectFace(const Eigen::Vector2d& outward_normal);

  Body body_;
  ContactParams p_;
  Eigen::Vector2d n_b_, t_b_;  // outward normal and tangent (D n) of the contact face, body frame
  double d_ = 0.0;             // face offset: n_b . p = d on the face
  double half_ = 0.0;          // half extent of the face along t_b
  double mid_ = 0.0;           // t_b . (centre of the face)
};

}  // namespace point_push
