// The approach: a collision-free path for the round base from wherever it stands to the
// pre-contact pose behind the box's contact face (issue 16). The base is a disc of radius
// `clearance` (its bumper or its pushing tip, whichever reaches farther, plus a margin) and a
// differential drive turns in place, so its collision-free configurations are exactly the
// positions whose disc misses every obstacle, at any heading: the path is planned in the plane
// (OMPL's RRT-Connect, ompl.kavrakilab.org; Kuffner & LaValle, ICRA 2000) and followed by
// turning on the spot where it bends (push_supervisor.h). Obstacles are rectangles: the map's
// walls and the box's footprint at its tracked pose. Collision checks are exact (disc against
// rectangle, swept segment against rectangle), not sampled along the motion. ROS-free; no OMPL
// type in this header.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace point_push {

/// A rectangle on the floor: a wall, an obstacle of the map, or the box's footprint.
struct Obstacle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< [m]
  Eigen::Vector2d size{1.0, 0.1};                    ///< [m] along its own x and y, > 0
  double yaw = 0.0;                                  ///< [rad]
  std::string validate() const;                      ///< what is wrong, or empty
};

/// [m] distance from point p to the rectangle (0 inside it).
double distanceToObstacle(const Eigen::Vector2d& p, const Obstacle& o);
/// [m] distance from the segment a-b to the rectangle (0 when they meet).
double distanceToObstacle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Obstacle& o);

struct ApproachPlannerParams {
  double max_solve_time = 0.05;  ///< [s] one RRT-Connect query's budget (it runs in a control tick)
  /// [m] the sampled region: the bounding box of the start, the goal and the obstacles, grown by
  /// this (room to go round an obstacle at the edge of the map).
  double region_margin = 1.0;
  /// [m] RRT-Connect's step: the longest edge it adds (the tree grows this far towards a sample).
  double range = 0.3;
  unsigned seed = 1;  ///< the sampler's: one plan is reproducible from its inputs
  std::string validate() const;
};

struct ApproachPath {
  bool found = false;
  std::string message;  ///< why none was found (empty when found)
  /// The path's corners from the start to the goal (both included), shortcut: each corner sees
  /// the one after the next only through an obstacle.
  std::vector<Eigen::Vector2d> points;
  double length() const;  ///< [m]
};

class ApproachPlanner {
 public:
  /// `map`: the fixed obstacles (walls; may be empty). Throws PlanningError on invalid params or
  /// an invalid obstacle.
  explicit ApproachPlanner(std::vector<Obstacle> map, const ApproachPlannerParams& params = {});

  /// A path for a disc of radius `clearance` [m] from `start` to `goal` among the map and
  /// `moving` (the box); `box_clearance` [m], if smaller, is the clearance kept from `moving`
  /// (a pre-contact pose nearer the box than `clearance` is still reachable). Not found: the
  /// start or the goal is not clear (message says which obstacle), or no path within the budget.
  ApproachPath plan(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                    const std::vector<Obstacle>& moving, double clearance,
                    double box_clearance) const;

  /// Whether the straight motion a-b keeps the disc `clearance` off the map and `box_clearance`
  /// off `moving` (as plan()'s checks; box_clearance is capped at clearance).
  bool clear(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
             const std::vector<Obstacle>& moving, double clearance, double box_clearance) const;
  /// [m] the distance from p to the nearest map obstacle (infinity for an empty map).
  double mapDistance(const Eigen::Vector2d& p) const;
  const std::vector<Obstacle>& map() const { return map_; }

 private:
  std::vector<Obstacle> map_;
  ApproachPlannerParams params_;
};

}  // namespace point_push
