// One push in the physics world without ROS: the MuJoCo world (physics that shares nothing with
// the planner's model), the simulated Hokuyo, the laser box tracker (the only source of the box
// pose), and the supervisor with a pushing law (law_factory.h) — the pieces the controller node
// runs, stepped deterministically (seeded laser noise, re-plans solved inside the control step)
// and faster than real time. The measured outcome comes from the world's ground truth, which
// nothing in the loop reads.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "point_push/control/feedback_table.h"
#include "point_push/control/law_factory.h"
#include "point_push/control/push_supervisor.h"
#include "point_push/mechanics/body.h"
#include "point_push/mechanics/friction_disturbance.h"
#include "point_push/perception/box_tracker.h"
#include "point_push/planning/push_planner.h"
#include "point_push/sim/world.h"

namespace point_push {

struct EpisodeSpec {
  Eigen::Vector3d goal{1.2, 0.0, 0.0};  ///< box pose to reach (odom)
  Eigen::Vector3d box_start{0.3, 0.3, 0.0};
  Eigen::Vector3d robot_start = Eigen::Vector3d::Zero();
  /// Support-friction disturbances, times [s] from the push's start (the first PUSH tick), as
  /// the thesis's Sec. 4.3 states them.
  std::vector<FrictionDisturbance> disturbances;
  std::vector<BoxKnock> knocks;  ///< scripted knocks of the box (sim/world.h)
  /// The body the world simulates, if not the controller's: a box whose mass and friction the
  /// controller does not know (the campaign's hidden bodies). Same footprint and contact about
  /// the footprint's centre; its centre of mass may be elsewhere (the poses of EpisodeSample::box
  /// and EpisodeResult::error are then of its own frame).
  std::optional<Body> world_body;
  /// [rad/s] the supervisor's search_turn_rate: the goal is given at once, and while the box is
  /// not tracked the robot turns in place at this rate, one turn at most (0: the goal is given
  /// once the tracker has the box; the thesis's starts face it).
  double search_turn_rate = 0.0;
  double time_limit = 180.0;  ///< [s] simulated, from the start; then the episode ends undelivered
  double control_period = 0.025;  ///< [s] the controller node's 40 Hz tick
  std::string validate() const;   ///< what is wrong, or empty
};

/// One control tick, for traces and figures.
struct EpisodeSample {
  double t = 0.0;
  Eigen::Vector3d box = Eigen::Vector3d::Zero();      ///< true
  Eigen::Vector3d tracked = Eigen::Vector3d::Zero();  ///< the tracker's latest (odom)
  /// `tracked` is a matched pose (from the scan's points), not one the tracker predicted through
  /// a gap
  bool tracked_matched = false;
  Eigen::Vector3d robot = Eigen::Vector3d::Zero();
  PushPhase phase = PushPhase::IDLE;
  double phi = 0.0;
  std::string law;  ///< the law in use ("table", "replan", "adaptive: table", ...)
  double friction_excess = 0.0;
  double support_spread = 0.0;  ///< the adaptive law's estimated support spread s (0: not fitted)
  bool pusher_touches = false;
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();  ///< [m] the pushing tip's centre (true)
};

struct EpisodeResult {
  PushPhase phase = PushPhase::IDLE;  ///< DONE, STOPPED, or PUSH/APPROACH/... at the time limit
  std::string reason;                 ///< the supervisor's, or "time limit", or why refused
  bool refused = false;               ///< start() refused the goal (reason says why)
  /// True final box pose minus the goal, in the goal frame [dx, dy, dtheta], after 1 s at rest.
  Eigen::Vector3d error = Eigen::Vector3d::Zero();
  double time = 0.0;                ///< [s] from the goal's acceptance to the end
  double push_time = 0.0;           ///< [s] from the first PUSH tick to the end
  double path_length = 0.0;         ///< [m] the robot's
  double max_tracking_error = 0.0;  ///< [m] tracked vs true box centre
  int bumper_steps = 0;             ///< world steps with the robot's body touching the box
  int approach_bumper_steps = 0;    ///< ... of them outside the push (approach, back-off, contact)
  int recontacts = 0;               ///< re-approaches after a lost contact
  int realignments = 0;             ///< re-approaches to line the base up again (the bumper)
  /// [s] the longest stretch of the push phase with the tip off the box (driving toward the goal
  /// without pushing it)
  double max_push_without_contact = 0.0;
  std::string final_law;               ///< the law in use at the end
  std::vector<EpisodeSample> samples;  ///< every control tick, with EpisodeOptions::keep_samples
  /// Within `position` [m] and `angle` [rad] of the goal (true pose).
  bool delivered(double position = 0.05, double angle = 0.1) const;
};

struct EpisodeOptions {
  bool keep_samples = false;
  /// Called every control tick (e.g. a trace); may be empty.
  std::function<void(const EpisodeSample&)> on_tick;
};

/// Runs one episode: `world` configures the room, the robot and the laser (its box_start and
/// robot_start are replaced by the spec's); the supervisor's map is the world's walls and its
/// robot_radius the world's robot's. Throws SimError / ControlError for invalid input.
EpisodeResult runEpisode(const Body& body, const FeedbackTable& table, const WorldConfig& world,
                         const PushPlanner& planner, const LawSettings& law,
                         const SupervisorParams& supervisor, const EpisodeSpec& spec,
                         const EpisodeOptions& options = {});

/// A robot start `distance` [m] straight behind the supervisor's pre-contact pose for `box`,
/// facing the box (the thesis's starts: the robot behind the contact face).
Eigen::Vector3d robotStartBehind(const Body& body, const FeedbackTable& table,
                                 const SupervisorParams& supervisor, const Eigen::Vector3d& box,
                                 double distance = 0.3);

/// Walls (a world file's) as the approach's map (SupervisorParams::map).
std::vector<Obstacle> mapOf(const std::vector<Wall>& walls);

/// The law's name for logs ("adaptive: table" while the adaptive law follows the table).
std::string lawInUse(const PushLaw* law, const std::string& fallback);

}  // namespace point_push
