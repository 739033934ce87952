// How much the laser's sweep skews the tracked box while the robot turns, and how much of it the
// tracker's de-skew and ego-motion (Scan::sensor_velocity, sensor_motion) take out: the robot
// turns in place (on and on, or back and forth) in the MuJoCo world near a box at rest, with the
// simulated Hokuyo's beams taken one after the other (LaserSpec::sweep); every tracked pose is
// placed in odom through the laser's pose at the scan's stamp and scored against the world's
// ground truth.
#pragma once

#include <string>

#include "point_push/mechanics/body.h"
#include "point_push/sim/world.h"

namespace point_push {

struct SweepStudyParams {
  double turn_rate = 1.0;  ///< [rad/s] the base's commanded turn
  /// [rad] the turn reverses when the laser's heading is this far either side of the box; 0: it
  /// never does (the box is in view for part of each turn)
  double swing = 0.0;
  double distance = 1.0;         ///< [m] box centre ahead of the laser at the start
  bool deskew = true;            ///< the tracker gets the laser's motion over the sweep (else zero)
  double duration = 20.0;        ///< [s] simulated
  double settle = 1.0;           ///< [s] scans before this are not scored (the track's start)
  std::string validate() const;  ///< what is wrong ("<name>: ..."), or empty
};

/// Median, p95 and largest of a set of errors.
struct ErrorSpread {
  double median = 0.0, p95 = 0.0, max = 0.0;
};

struct SweepStudyResult {
  int scans = 0;     ///< scored scans
  int tracked = 0;   ///< ... with a pose from the tracker
  int measured = 0;  ///< ... with the box found in the scan alone (findBoxes)
  /// The tracker's pose at the stamp (what the node publishes) [m], [rad] modulo the symmetry.
  ErrorSpread centre, heading;
  /// The box found in the scan alone, before the filter: the sweep's skew itself.
  ErrorSpread measured_centre, measured_heading;
};

/// Runs one study (the world's laser with its sweep switched on whatever the config says).
/// Throws SimError for invalid parameters or a world config that refuses the body.
SweepStudyResult runSweepStudy(const Body& body, const WorldConfig& config,
                               const SweepStudyParams& params);

}  // namespace point_push
