// Online estimation of a one-sided support friction disturbance — beyond the thesis, the remedy its
// Sec. 4.4 leaves to future work ("online estimation techniques to enable the feedback control law
// to be updated ... subsequent to a sustained variation in the system parameters").
//
// The disturbance family is the thesis's own (Sec. 4.3, Figs. 4.8 and 4.12): the supports on one
// side of the box get a larger friction coefficient. One number c describes it: c > 0 scales the
// friction of every support left of the centre of mass (body y > 0) by 1 + c, c < 0 those right of
// it (y < 0) by 1 - c; c = 0 is the nominal body. In the fixed-contact model the contact point
// moves as commanded, so the only free coordinate is the rotation about it: a support friction
// change is seen in the heading alone, and one number is what the poses can tell apart.
//
// The estimate is a least-squares fit over a sliding window of the measured poses: the model is run
// from the window's first pose (its rate from the heading change over the step before, whose angle
// was constant; the rotation settles to a new angle within about 0.02 s) with the
// pushing angles that were applied, for candidate values of c, and the c whose predicted poses
// match the measured ones best is kept (a grid over [-c_max, c_max], refined by golden section).
#pragma once

#include <Eigen/Core>
#include <deque>

#include "point_push/mechanics/body.h"
#include "point_push/mechanics/push_task.h"

namespace point_push {

/// `body` with the one-sided friction disturbance c applied (see above).
Body withSideFriction(const Body& body, double c);

/// `body` with its support friction spread s applied: a symmetric change of how readily the body
/// turns about the contact, the same for either turn direction (LaserFrictionEstimator's second
/// parameter). Every support's position is scaled by 1 + s about the centre of mass (its mu and
/// normal load kept): the friction's moment about the centre grows with s against its force, so
/// the body turns less for a pushing angle (default box, phi = 0.45 rad at 0.1 m/s: omega 0.138
/// rad/s at s = 0, 0.113 at s = 0.2, 0.169 at s = -0.2, on both sides alike). Not a mu pattern:
/// the default box's four supports are all at one distance from the centre, a uniform scale of
/// every mu changes nothing in the quasi-static motion, and a front/back mu ratio changes omega by
/// 1-2 % for +-50 %. Throws ControlError for a non-finite s or s <= -0.9.
Body withSupportSpread(const Body& body, double s);

/// `body` with its contact moved `offset` [m] along its face, in the direction the supervisor
/// measures the tip's offset (PushLaw::observeContact: the face's inward normal turned a quarter
/// anticlockwise, body y for a contact on the -x face). Throws ControlError for a contact at a
/// corner or a non-finite offset.
Body withContactOffset(const Body& body, double offset);

struct SideFrictionEstimatorParams {
  double window = 0.5;  ///< [s] of measured poses fitted (the estimate lags a change by about this)
  double max_excess = 1.5;       ///< c is searched in [-max_excess, max_excess]
  std::string validate() const;  ///< what is wrong, or empty
};

class SideFrictionEstimator {
 public:
  /// The poses come from pushing `body` at task.speed (the contact's). Throws BodyError for bad
  /// parameters or a task speed that is not > 0.
  SideFrictionEstimator(const Body& body, const PushTask& task,
                        const SideFrictionEstimatorParams& params = {});
  /// Forgets the poses and the estimate (as constructed).
  void reset();

  /// A measured pose at time t [s] (increasing) and the pushing angle that was applied since the
  /// previous one (unused for the first). Refits the estimate once the window is full; returns
  /// whether it did. Throws BodyError for a non-finite value or a time that does not increase.
  bool add(double t, const Eigen::Vector3d& pose, double phi);

  /// The current estimate c (0 until the first fit).
  double estimate() const { return estimate_; }
  /// The fit's root-mean-square pose residual [m] (heading weighted by the 0.15 m lever of the
  /// contact), at the estimate.
  double residual() const { return residual_; }

 private:
  struct Sample {
    double t;
    Eigen::Vector3d pose;
    double phi;  // applied over the interval that ends at t
  };
  double cost(double c) const;

  Body body_;
  double speed_;  ///< [m/s] of the contact
  SideFrictionEstimatorParams params_;
  std::deque<Sample> samples_;
  double estimate_ = 0.0;
  double residual_ = 0.0;
};

}  // namespace point_push
