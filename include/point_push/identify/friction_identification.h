// Identifying a body's support friction from a logged push — beyond the thesis, which takes the
// support points and their friction as known (Sec. 2.2, Table 2.1), although nobody knows the
// pressure distribution under a real box.
//
// What a quasi-static push can tell: the motion depends on how the friction force mu_i N_i is
// distributed over the supports and on the contact friction mu_c, not on the friction's overall
// scale, the mass or the inertia (inertia is negligible at pushing speeds; the scale cancels in
// the force balance of Eq. 2.17 when inertia does). So the family fitted keeps the body file's
// total friction sum_i mu_i N_i, mass, inertia and normal loads, and reshapes the distribution:
//
//   mu_i N_i  proportional to  (mu_i N_i)_nominal exp(a x_i + b y_i + c x_i y_i + d (x_i^2 +
//   y_i^2))
//
// with (x_i, y_i) the support's position about the footprint's centre over the footprint's half
// sides. a and b move the centre of friction, c loads one diagonal, d spreads the friction out
// (d > 0) or draws it in. A term that is constant over the supports (d for four corner supports)
// cannot change anything and is left out. The exponential keeps every mu_i positive. The fitted
// body carries the distribution as per-support mu_i = (mu_i N_i) / N_i over the body's own loads.
//
// The fit minimises the windowed prediction error: the log is cut into windows (1 s by
// default); each is replayed with the contact dynamics (contact_dynamics.h: the round tip along
// the logged path, sticking, sliding or separating) from the measured pose at its start, and the
// predicted poses are compared with the measured ones every sample_period. Ceres Solver's
// Levenberg-Marquardt minimises the sum of squares (heading weighted by a lever arm) under a
// Huber loss per window, so that a window spoiled by a bad stretch of a real log does not drag
// the fit; uncertainties come from the Gauss-Newton Hessian at the solution (ceres::Covariance).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "point_push/mechanics/body.h"
#include "point_push/mechanics/pusher_path.h"

namespace point_push {

/// A logged track of the object: times and poses (x, y, theta) of the body frame in the world.
class PoseLog {
 public:
  /// Times strictly increasing and finite, poses finite, at least 2 (PathError otherwise). The
  /// heading is unwrapped (a jump of more than pi between samples is a wrap).
  PoseLog(std::vector<double> t, std::vector<Eigen::Vector3d> pose);
  /// Reads a CSV with header `t,x,y,theta`, cleaned as readTimedLog does (*report).
  static PoseLog fromCsv(const std::string& path, PathLogReport* report = nullptr);

  double startTime() const { return t_.front(); }
  double endTime() const { return t_.back(); }
  /// Linear interpolation (clamped to the ends); the heading unwrapped.
  Eigen::Vector3d at(double t) const;

 private:
  std::vector<double> t_;
  std::vector<Eigen::Vector3d> pose_;
};

/// One logged push: the tip's path and the object's poses, on one clock.
struct PushRecording {
  PusherPath tip;
  PoseLog poses;
};

/// The distribution family above, over a nominal body's supports.
class FrictionFamily {
 public:
  /// Throws BodyError if the body's supports carry no friction.
  explicit FrictionFamily(const Body& nominal);
  /// The shape terms kept (of "a", "b", "c", "d"; see above).
  const std::vector<std::string>& names() const { return names_; }
  int size() const { return static_cast<int>(names_.size()); }
  /// The body with the shape coefficients applied (size() of them; all zero: the nominal).
  Body apply(const double* shape) const;
  /// Its centre of friction [m, body frame] (Body::frictionCentre of apply(shape)).
  Eigen::Vector2d frictionCentre(const double* shape) const;
  /// [m] the centre of the footprint in the body frame, and its half sides: the scale of x, y.
  const Body& nominal() const { return nominal_; }

 private:
  std::vector<double> weights(const double* shape) const;

  Body nominal_;
  std::vector<std::string> names_;
  std::vector<Eigen::VectorXd> basis_;  ///< per kept term: its value at each support
  std::vector<double> load_;            ///< nominal mu_i N_i
};

struct IdentifyParams {
  double window = 1.0;         ///< [s] replay window
  double sample_period = 0.1;  ///< [s] predicted and measured poses compared this often
  double pusher_radius = 0.0;  ///< [m] of the round tip
  /// mu_c: the value used, or the fit's start with fit_contact_friction (+inf: perfectly rough).
  double contact_friction = std::numeric_limits<double>::infinity();
  bool fit_contact_friction = false;
  /// [m] a tip starting up to this far inside the body is taken as touching (simulate's
  /// --penetration-tolerance); a window starting deeper is left out and reported.
  double penetration_tolerance = 1e-3;
  /// [m] a window is replayed only if the tip stays within this of the body's faces throughout it
  /// (at every sample_period) ...
  double contact_gap = 3e-3;
  /// [m] ... and the measured object moves at least this far (or turns this far times the lever)
  /// over it: windows without a push carry no information about the friction.
  double min_motion = 5e-3;
  /// Fraction of each recording's windows, the last ones in time, left out of the fit and scored
  /// apart.
  double holdout = 0.0;
  /// [m] heading residuals are weighted by this lever (0: half the footprint's longer side, the
  /// default box's contact lever).
  double heading_lever = 0.0;
  /// [m] per window, the RMS residual beyond which the Huber loss weighs it linearly.
  double robust_scale = 0.01;
  int max_iterations = 30;
  /// Recordings of a box with a symmetric footprint: fit every combination of their frames' turns
  /// by the symmetry and keep the best (a laser tracker may name another face x in each push).
  /// False: the poses are of one frame throughout (motion capture), fit once. Only where the
  /// frames may differ: the lowest cost can also pick a wrong turn of frames that agreed
  /// (doc/mechanics.md).
  bool search_turns = false;
  std::string validate() const;  ///< what is wrong, or empty
};

/// One replayed window: its poses and its error at its end.
struct WindowError {
  int recording = 0;      ///< which of the recordings
  double start = 0.0;     ///< [s]
  double position = 0.0;  ///< [m] predicted vs measured centre at the window's end
  double heading = 0.0;   ///< [rad] |predicted - measured| heading at the end
  bool held_out = false;
  /// The measured pose at the start and the measured and predicted ones every sample_period
  /// after it, in the frame the window was fitted in (a recording's turn applied: headings may
  /// differ from its log's by it); for figures.
  Eigen::Vector3d start_pose = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> measured, predicted;
};

struct IdentifyResult {
  explicit IdentifyResult(Body identified) : body(std::move(identified)) {}
  Body body;                               ///< the identified body
  std::vector<std::string> names;          ///< the shape terms ...
  std::vector<double> shape, shape_sigma;  ///< ... their values and standard deviations
  std::optional<double> contact_friction, contact_friction_sigma;  ///< if fitted
  Eigen::Vector2d friction_centre = Eigen::Vector2d::Zero();       ///< [m] body frame, identified
  Eigen::Vector2d friction_centre_sigma = Eigen::Vector2d::Zero();
  Eigen::Vector2d nominal_friction_centre = Eigen::Vector2d::Zero();
  std::vector<WindowError> before, after;  ///< every window used, nominal and identified body
  /// [rad] per recording, the turn of its box frame (a multiple of the footprint's symmetry) under
  /// which it was fitted: a laser tracker's frame of a square box is one of four
  std::vector<double> recording_turns;
  int windows_skipped = 0;    ///< windows without contact or motion
  int windows_refused = 0;    ///< windows whose tip starts deeper than the tolerance
  std::string first_refusal;  ///< the first of those, why
  int iterations = 0;
  std::string solver_report;  ///< Ceres's one-line summary
};

/// Median end-of-window errors [m, rad] of the windows with held_out == `held_out`.
Eigen::Vector2d medianWindowError(const std::vector<WindowError>& windows, bool held_out);

/// Fits the family to the recordings (pushes on different faces tell the centre of friction in
/// both directions; one face's pushes tell mostly its offset across the push). Throws PathError
/// when a recording's logs do not overlap by a window or no window has contact and motion,
/// IdentifyError for bad parameters or a fit without a usable solution. `progress` (may be empty)
/// gets one line per solver iteration.
IdentifyResult identifyFriction(const Body& nominal, const std::vector<PushRecording>& recordings,
                                const IdentifyParams& params,
                                const std::function<void(const std::string&)>& progress = {});

}  // namespace point_push
