// Stable pushing regions around a box pushed by a round robot (thesis Sec. 2.5, Figs. 2.28-2.29;
// Sec. 2.6, Fig. 2.32): push straight with the rolling-contact dynamic model from points around
// the perimeter and see which ones settle, and how large an initial disturbance they survive.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "point_push/mechanics/body.h"
#include "point_push/mechanics/contact_dynamics.h"

namespace point_push {

struct PushTrialParams {
  double pusher_radius = 0.165;  ///< [m] robot radius r_pc (a Turtlebot: 0.165)
  double speed = 0.1;            ///< [m/s] straight-line robot speed
  double distance = 4.0;  ///< [m] pushed per trial (Sec. 2.6 pushes 2 m; slow settlers need more)
  double contact_friction = std::numeric_limits<double>::infinity();  ///< [-] mu_c robot-box
  /// A trial has settled when it pushed the whole distance in contact and the rolling angle
  /// changed by less than this [rad] over the last 10 % of it, or by less than half its change
  /// over the first 10 % (converging, if slowly).
  double settle_tolerance = 0.005;
  double sample_interval = 0.05;  ///< [s] of the recorded rolling-angle history
  /// [s] longest integration step: 10 ms resolves these slow pushes (the trials' final rolling
  /// angles agree with 1 ms steps to 1e-6 rad, rolling_contact_test.cpp), ten times faster.
  double max_step = 0.01;
};

/// One straight push from a rolled start.
struct PushTrial {
  bool settled = false;
  std::string end_reason;  ///< why the push ended early (corner, separation), or empty
  /// (distance pushed [m], rolling angle rho [rad]) samples; rho is the body heading relative to
  /// facing the robot squarely, which is the rolling angle while the contact rolls (Eq. 2.29).
  std::vector<Eigen::Vector2d> rho;
};

/// Pushes body (contact at body.contact(), which must be on a face) straight ahead with a round
/// robot, after rolling the body by `disturbance` [rad] around the robot.
PushTrial straightPushTrial(const Body& body, const PushTrialParams& params, double disturbance);

struct StableMapParams {
  PushTrialParams trial;
  int points_per_side = 13;  ///< pushing points per face, at cell centres (odd: the middle is one)
  /// Disturbances tried in increasing order, each with both signs [rad]; a point's tolerance is the
  /// largest one before the first that loses the object.
  std::vector<double> disturbances = {0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4};
};

struct PerimeterPoint {
  int face = 0;               ///< 0: +x, 1: +y, 2: -x, 3: -y (counter-clockwise)
  Eigen::Vector2d contact;    ///< [m] body frame
  double perimeter_position;  ///< [m] arc length around the perimeter from the +x face's -y end
  bool stable = false;        ///< settles undisturbed and from +-(the smallest disturbance)
  double tolerance = 0.0;     ///< [rad] largest disturbance (both signs) that still settles
};

/// The map over the whole perimeter; `progress(done, total)` is called after each point.
std::vector<PerimeterPoint> stableRegionMap(const Body& body, const StableMapParams& params,
                                            const std::function<void(int, int)>& progress = {});

}  // namespace point_push
