// A randomized campaign in the physics world (issue 16, item 3): episodes drawn from a seed — the
// box's start and goal, the robot's start, the box's hidden mass and floor friction, a one-side
// friction disturbance — each run by runEpisode (episode.h), and what they add up to. The
// controller knows only the nominal body; the world simulates the drawn one.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "point_push/campaign/episode.h"

namespace point_push {

struct CampaignParams {
  int episodes = 100;
  std::uint64_t seed = 1;
  /// [m] the room: square walls at +-half_room around the origin (the loops need room: a loop at
  /// |phi| <= 0.45 turns the box on a circle of about 1.3 m radius in the world).
  double half_room = 6.0;
  /// [m] box starts and goals are drawn within +-area of the origin.
  double area = 2.0;
  double min_goal_distance = 0.8, max_goal_distance = 2.5;  ///< [m] box start to goal
  double min_robot_distance = 0.5;  ///< [m] robot centre to the box's footprint, at least ...
  /// [m] ... and at most: the tracker searches for a box up to 3 m ahead of the laser
  /// (BoxTrackerParams::search_x_max; a robot farther off would need a map to find the box)
  double max_robot_distance = 2.5;
  /// [rad/s] the robot turns in place until the tracker has the box (at most one turn)
  double search_turn_rate = 0.2;
  double mass_spread = 0.3;            ///< the box's mass x U(1 - s, 1 + s)
  double mu_low = 0.7, mu_high = 1.3;  ///< each support's mu x U(low, high)
  double disturbance_probability = 0.5;
  double disturbance_low = 0.25, disturbance_high = 1.0;  ///< one side's extra friction U(..)
  double time_limit = 240.0;                              ///< [s] simulated, per episode
  std::string validate() const;
};

/// What one episode was drawn to be.
struct EpisodeDraw {
  int index = 0;
  std::uint64_t seed = 0;  ///< the episode's own stream (and its laser noise)
  EpisodeSpec spec;
  double mass_scale = 1.0;
  std::vector<double> mu_scales;  ///< per support
  /// The disturbed side (+1: the supports at body y > 0, -1: y < 0; 0: none), its extra friction
  /// and whether it is temporary (2-6 s into the push, thesis Fig. 4.8) or lasts.
  int disturbed_side = 0;
  double disturbance_level = 0.0;
  bool temporary = false;
};

/// Draws episode `index` of the campaign: reproducible from (params.seed, index) alone. The world
/// body (spec.world_body) is `body` with the drawn mass and friction; the box and the robot start
/// clear of each other and of the walls.
EpisodeDraw drawEpisode(const CampaignParams& params, int index, const Body& body);

/// The room of params.half_room (replaces the world's walls).
std::vector<Wall> campaignRoom(const CampaignParams& params);

struct EpisodeOutcome {
  EpisodeDraw draw;
  EpisodeResult result;
  /// [rad] the true final heading error modulo the footprint's symmetry (symmetryPeriod)
  double heading_error = 0.0;
  bool delivered = false;              ///< within 5 cm and 0.1 rad (true pose; heading_error)
  bool contact_lost = false;           ///< the push ended on a contact loss
  bool drove_without_contact = false;  ///< pushed > 0.3 s with the tip off the box
  bool robot_box_collision = false;    ///< the robot's body touched the box
};

/// The heading period under which the footprint looks the same to the laser: pi/2 for a square,
/// pi for any other rectangle.
double symmetryPeriod(const Body& body);
/// The nearest-rank q-quantile (q in [0, 1]) of `values` (std::invalid_argument if empty).
double nearestRankPercentile(std::vector<double> values, double q);

EpisodeOutcome judge(const EpisodeDraw& draw, const EpisodeResult& result, const Body& body);

struct CampaignSummary {
  int episodes = 0, delivered = 0;
  double rate = 0.0;
  double median_error = 0.0, p95_error = 0.0;  ///< [m] true final distance to the goal
  double median_time = 0.0;                    ///< [s]
  double median_path_length = 0.0;             ///< [m]
  int contact_losses = 0, drive_without_contact = 0, robot_box_collisions = 0;
};

CampaignSummary summarize(const std::vector<EpisodeOutcome>& outcomes);

}  // namespace point_push
