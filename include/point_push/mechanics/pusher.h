// The pushing implement of the robot this package drives (thesis Sec. 3.3.2: a small round tip
// ahead of the robot, so that the point-contact model's pushing angle can be realised; with the
// 0.165 m bumper itself the contact would roll along the face). One definition for the
// controller's pusher point and the simulated robot; config/controller.yaml and
// config/world.yaml state the same values for the nodes.
#pragma once

namespace point_push {

/// [m] the tip's centre ahead of the robot's centre: 5 cm past a Turtlebot 2's 0.165 m bumper.
constexpr double kDefaultPusherX = 0.215;
/// [m] the tip's radius.
constexpr double kDefaultPusherRadius = 0.01;

/// The pushing angle's limit |phi| <= max_angle is the contact's friction cone, atan(mu_c)
/// (Eq. 3.9): a valid one is in (0, pi/2) rad. The one check of it; callers name the field.
inline bool isValidMaxAngle(double max_angle) {
  return max_angle > 0.0 && max_angle < 1.57079632679489661923;
}

}  // namespace point_push
