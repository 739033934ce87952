#include "point_push/control/push_law.h"

#include <cmath>

namespace point_push {

bool atGoal(const Eigen::Vector3d& box, const Eigen::Vector3d& goal, const PushControllerParams& p) {
  const Eigen::Vector3d rel = poseInGoalFrame(box, goal);
  return rel.head<2>().norm() <= p.goal_position_tolerance && std::abs(rel(2)) <= p.goal_angle_tolerance;
}

}  // namespace point_push
