// The one-sided support friction estimate (friction_estimator.h's disturbance family c, thesis
// Sec. 4.3) from what the robot really has: the laser box tracker's poses
// (perception/box_tracker.h) — at the scan rate (10 Hz for the URG-04LX), noisy, with scans in
// which the box is not matched — and the pushing angles the controller commanded (at its own rate,
// 40 Hz). SideFrictionEstimator runs the model from the window's first pose and its first
// difference: fine on model poses, but one noisy heading difference over 0.1 s is a rate error of
// ~0.1 rad/s, larger than what +50 % on one side changes.
//
// The fixed-contact model's rotation depends on the pushing angle alone (point_contact_model.h:
// omega_dot depends on omega, not on the pose), and it settles to its steady state omega*(phi, c)
// within ~0.02 s, a fifth of a scan interval. So between scans the heading turns by the integral
// of omega*(phi(t), c) over the commanded angles, and the measured headings of a window are
//   theta_k = a + Theta_k(c) + e_k,     Theta_k(c) = integral from the window's first pose to t_k,
// one unknown offset a (the heading at the window's start, not taken from one noisy pose) and
// one unknown c. omega*(phi, c) is tabulated once (grid in phi and c, linear interpolation), so a
// fit is a scan of the c grid — for each c, a Huber M-estimate of a (outlier-robust: a mis-fitted
// scan does not drag it) and its Huber cost — refined by a parabola through the best three nodes.
//
// The confidence is the estimate's signal to noise ratio z = |c| / sigma_c, sigma_c the standard
// error of c from the residuals' robust scale (1.4826 MAD, never below heading_sigma) and the
// sensitivity dTheta_k/dc over the window, inflated by sqrt(correlation) because the tracker's
// Kalman-filtered headings are correlated from scan to scan (the window has fewer independent
// samples than poses). FrictionGate turns it into the decision: a disturbance is taken as seen
// only when |c| is outside the dead band and z above min_confidence in `confirmations` fits in a
// row; noise alone almost never does that (see doc/control.md for the measured rates).
//
// The second parameter (max_spread > 0): the support spread s (withSupportSpread: the supports'
// distance from the centre scaled by 1 + s), a symmetric change of how fast the body turns for a
// pushing angle, the same for either turn direction. With c alone, a body that turns less than the
// model for both signs of phi (the world's own mismatch, the hidden per-support mu) reads as c > 0
// while phi < 0 and c < 0 while phi > 0: c flips sign with the direction of a loop. Within one 2 s
// window phi hardly changes in a loop, so c and s cannot be told apart there (their sensitivities
// are nearly collinear): s is fitted jointly with c over a longer window (spread_window, every
// spread_period), where phi has varied, and its standard error comes from the 2 x 2 information of
// both; the s used is that fit shrunk towards 0 by a Gaussian prior (spread_prior), so an s the
// window cannot tell is ~0. Then c is fitted over the short window on the body with that s, as
// before.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include "point_push/mechanics/body.h"

namespace point_push {

struct LaserFrictionEstimatorParams {
  /// [s] of poses fitted. 2: ~20 scans at 10 Hz. The sigma of c falls as window^-1.5 (twice
  /// the poses, each with a turn's sensitivity to c that grows with the time since the window's
  /// start), and 2 s is still short against a 10-30 s push (detection in the world: ~1 s).
  double window = 2.0;
  int min_poses = 8;         ///< no fit with fewer poses in the window (dropouts thin it)
  double max_excess = 1.5;   ///< c is searched in [-max_excess, max_excess]
  double excess_step = 0.1;  ///< grid spacing of the rate table in c
  /// [rad] the table's angles span [-max_angle, max_angle] (commands beyond are clamped to it);
  /// above the controller's 0.45 rad clamp.
  double max_angle = 0.6;
  int angle_points = 49;  ///< grid points in phi
  /// [rad] the least heading noise sigma the fit assumes (a window of lucky scans must not make
  /// it over-confident; the tracker's, measured in the world: 2.6 mrad). The Huber threshold is
  /// 1.5 robust sigmas of the residuals, never less than 1.5 of this.
  double heading_sigma = 0.003;
  /// Variance inflation for correlated heading errors: the tracker's Kalman filter smooths the
  /// headings, so consecutive errors are not independent. 3: (1 + rho) / (1 - rho), the
  /// inflation of a slope's variance under AR(1) errors, for the lag-1 correlation rho = 0.48
  /// measured in the world (laser_friction_estimator_test, MeasuredTrackerNoise).
  double correlation = 3.0;
  /// s (withSupportSpread) is searched in [-max_spread, max_spread]; 0: c alone (the
  /// one-parameter estimator).
  double max_spread = 0.0;
  double spread_step = 0.1;     ///< grid spacing of the rate table in s
  double spread_window = 30.0;  ///< [s] of poses the joint (c, s) fit uses (>= window)
  double spread_period = 1.0;   ///< [s] between joint fits
  double spread_prior = 0.3;    ///< [-] sigma of the zero-mean prior the fitted s is shrunk by
  /// [m] > 0: the rates are tabulated also over the contact's offset along the face (the tip
  /// slides along it in the world), in [-max_offset, max_offset], and each command's turn is
  /// taken at the offset given with it (command()'s `offset`: measured, not fitted). 0: the
  /// contact where the body has it. Not with max_spread.
  double max_offset = 0.0;
  double offset_step = 0.005;    ///< [m] grid spacing of the rate table in the offset
  std::string validate() const;  ///< what is wrong ("<field>: ..."), or empty
};

/// One fit's outcome.
struct FrictionEstimate {
  bool valid = false;       ///< a fit was made (enough poses and commands)
  double excess = 0.0;      ///< c
  double sigma = 0.0;       ///< [-] standard error of c (infinite when the window cannot tell c)
  double confidence = 0.0;  ///< |c| / sigma (0 without a fit)
  double residual = 0.0;    ///< [rad] robust scale of the heading residuals at c
  /// The support spread s the short-window fit of c was made on (the joint fit's, shrunk by the
  /// prior; 0 with max_spread 0 or before the first joint fit).
  double spread = 0.0;
  double spread_fit = 0.0;  ///< the joint fit's s, before shrinking
  double spread_sigma = std::numeric_limits<double>::infinity();  ///< its standard error
  int poses = 0;                                                  ///< in the window
  double time = 0.0;                                              ///< [s] of the newest pose fitted
};

class LaserFrictionEstimator {
 public:
  /// `body` nominal, `speed` [m/s] the pushing speed. Throws ControlError for bad parameters
  /// (or a body whose rotation has no steady state at some tabulated angle).
  LaserFrictionEstimator(const Body& body, double speed,
                         const LaserFrictionEstimatorParams& params = {});

  /// The controller commands angle phi [rad] (box frame) from time t [s] on. Times must not
  /// decrease; ControlError otherwise or for a non-finite value.
  void command(double t, double phi, double offset = 0.0);
  /// A pose measured at time t [s] (increasing; only poses the tracker matched in a scan, not
  /// predictions). Refits; returns whether a fit was made. ControlError for a non-finite value
  /// or a time that does not increase. Poses before the first command are not used. The heading
  /// is taken modulo pi/2, on the branch nearest the previous pose's (a new track of a symmetric
  /// box may start on another).
  bool measure(double t, const Eigen::Vector3d& pose);

  const FrictionEstimate& estimate() const { return estimate_; }
  /// Forgets every pose and command (a new push).
  void reset();
  const LaserFrictionEstimatorParams& params() const { return params_; }

 private:
  struct Pose {
    double t;
    double theta;
    /// integral of omega*(phi, c_j, s_k) from the previous pose, per node j * spread nodes + k
    std::vector<double> turn;
  };
  double rate(double phi, size_t node) const;  ///< omega*(phi, c_j, s_k) from the table
  void fitSpread();
  void fit(size_t first);

  double spread_step_ = 0.0;  ///< spacing of spread_nodes_ (0 with one node)
  std::vector<double> spread_nodes_;
  double spread_ = 0.0, spread_fit_ = 0.0, spread_sigma_ = std::numeric_limits<double>::infinity();
  double last_spread_fit_ = -std::numeric_limits<double>::infinity();

  LaserFrictionEstimatorParams params_;
  double step_ = 0.0;  ///< spacing of excess_nodes_ (at most excess_step)
  std::vector<double> excess_nodes_;
  /// omega*[i * nodes + j * spread nodes + k] for angle node i, excess node j, spread node k
  std::vector<double> table_;
  struct Command {
    double t, phi, offset;
  };
  std::deque<Command> commands_;  ///< the first one in force at the newest pose
  bool offset_mode_ = false;      ///< max_offset > 0: spread_nodes_ are contact offsets [m]
  std::deque<Pose> poses_;
  FrictionEstimate estimate_;
};

struct FrictionGateParams {
  /// |c| below this is taken as no disturbance, whatever the confidence (c = 0.25: a quarter more
  /// friction on one side). The MuJoCo world's own mismatch with the model reads as |c| up to
  /// ~0.1 undisturbed (doc/control.md); the thesis's sustained case is 0.5.
  double dead_band = 0.25;
  double min_confidence = 4.0;   ///< z = |c| / sigma_c needed
  int confirmations = 3;         ///< fits in a row that pass, with the same sign of c
  std::string validate() const;  ///< what is wrong, or empty
};

/// The decision "a disturbance is seen": latched once made (until reset).
class FrictionGate {
 public:
  explicit FrictionGate(const FrictionGateParams& params = {});
  /// Feeds one fit; returns whether the gate is open (now or before).
  bool update(const FrictionEstimate& e);
  bool open() const { return open_; }
  double openedAt() const {
    return opened_at_;
  }                                   ///< [s] the fit's time that opened it (NaN: closed)
  int side() const { return side_; }  ///< +1 (+y side stickier), -1, 0 while closed
  void reset();

 private:
  FrictionGateParams params_;
  int streak_ = 0;
  int streak_sign_ = 0;
  bool open_ = false;
  int side_ = 0;
  double opened_at_;
};

}  // namespace point_push
