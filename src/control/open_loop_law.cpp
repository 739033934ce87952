#include "point_push/control/open_loop_law.h"

#include <algorithm>

namespace point_push {

OpenLoopLaw::OpenLoopLaw(const std::vector<double>& angles, double final_time,
                         const PushControllerParams& p, const Eigen::Vector3d& goal)
    : angles_(angles), final_time_(final_time), p_(p), goal_(goal) {
  if (angles.empty() || !(final_time > 0.0))
    throw ControlError("open-loop law: needs angles and a final time > 0");
}

PushDecision OpenLoopLaw::decide(double t, const Eigen::Vector3d& box) {
  PushDecision d;
  d.at_goal = atGoal(box, goal_, p_);
  d.inside_table = true;
  d.phi = angles_[std::min(angles_.size() - 1,
                           static_cast<size_t>(t / (final_time_ / angles_.size())))];
  return d;
}

}  // namespace point_push
