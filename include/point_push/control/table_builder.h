// The offline half of the feedback law (thesis Sec. 4.2): near time-optimal plans to a goal at the
// origin from a grid of start poses, sampled into (pose -> pushing angle) pairs that the feedback
// table interpolates. Plans run on all cores.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "point_push/control/feedback_table.h"
#include "point_push/mechanics/body.h"
#include "point_push/planning/push_planner.h"

namespace point_push {

/// The start poses (relative to the goal at the origin, heading 0). The thesis's grid: 15
/// orientations from 0 to pi/2, 20 starts 0.1 m apart on the line x = -1 m, mirrored for negative
/// orientations. The mirror of a theta = 0 start is another theta = 0 start of the same line, so
/// that row is not doubled: 20 x 29 = 580 distinct plans (the thesis counts 600).
struct TableGrid {
  double x = -1.0;  ///< [m] the line of starts
  /// [m] further lines of starts with the same positions and orientations (beyond the thesis: plans
  /// from nearer the goal fill in poses that a disturbed box passes, README "the feedback law").
  std::vector<double> more_x;
  int positions = 20;                 ///< starts along the line
  double spacing = 0.1;               ///< [m] between starts, centred on y = 0
  int orientations = 15;              ///< from 0 to max_orientation inclusive
  double max_orientation = M_PI / 2;  ///< [rad]
  bool mirror = true;                 ///< add (x, -y, -theta) for every theta > 0
  double sample_interval = 0.25;      ///< [s] along each solved plan

  std::vector<Eigen::Vector3d> starts() const;
  /// One line for the table file ("x -1 m, 20 x 0.1 m, 15 orientations to 1.5708 rad, mirrored,
  /// 0.25 s").
  std::string describe() const;
  /// What is wrong with the grid, or empty.
  std::string validate() const;
};

struct TableBuild {
  std::vector<TableSample> samples;
  std::vector<Eigen::Vector3d> failed;  ///< starts whose plan did not reach the goal (left out)
  int solved = 0;
  double wall_seconds = 0.0;
};

/// Plans from every grid start to the origin for `task`, in `threads` worker processes (0: one per
/// core; processes because the sequential MUMPS under Ipopt is not thread-safe). Each solved plan
/// is sampled every grid.sample_interval seconds: the pose on the predicted path and the angle of
/// the segment in force (the rest of an optimal plan is near-optimal from where it has got to).
/// progress(done, total) is called as plans come back. Throws BodyError for a bad grid or a
/// worker that dies.
TableBuild buildTable(const Body& body, const PushTask& task, const TableGrid& grid,
                      const PlannerOptions& options = {}, int threads = 0,
                      const std::function<void(int, int)>& progress = {});

/// What a table built this way was built for, for its file (FeedbackTable's TableInfo).
TableInfo tableInfo(const Body& body, const PushTask& task, const TableGrid& grid,
                    const TableBuild& build);

}  // namespace point_push
