// The push problem apart from its start and goal (thesis ch. 3 and 4): at what constant speed the
// contact moves, the pushing angle's limit and how many piecewise-constant angles a plan has. One
// value for every layer that needs it: the planner's requests (planning/push_planner.h), the
// feedback table's file header (control/feedback_table.h: a table is built for one task), and the
// laws and controller that run a table (control/push_controller.h), which read it from the table.
// The body is not part of it: the planner and the controller each own theirs, and a table file
// holds only the body's description (FeedbackTable::checkBuiltFor compares it).
#pragma once

#include <string>

namespace point_push {

struct PushTask {
  double speed = 0.1;       ///< [m/s] constant pushing speed v_c > 0
  double max_angle = 0.45;  ///< [rad] phi_max in (0, pi/2): Eq. 3.9's atan(mu_c)
  int segments = 6;         ///< N >= 1 piecewise-constant pushing angles per plan

  /// What is wrong ("<field>: ..."), or empty: speed not > 0 or not finite, max_angle outside
  /// (0, pi/2), segments < 1. The planner and the table file accept narrower ranges and say so
  /// themselves (PushPlanner::validate, FeedbackTable::load).
  std::string validate() const;
};

}  // namespace point_push
