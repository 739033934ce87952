// Evaluation on the model: a pushing law (push_law.h) run in closed loop on the fixed-contact
// model (point_contact_model.h), with support-friction disturbances (Sec. 4.3). What the thesis's
// ch. 4 figures and the CLI's `push` compute; the robot itself runs the law in the controller.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "point_push/control/push_law.h"
#include "point_push/mechanics/body.h"
#include "point_push/mechanics/friction_disturbance.h"

namespace point_push {

/// [s] The model runner's RK4 step: a tenth of the default control period, well below the
/// rotation transient's 0.02 s. A control period must be a whole number of steps (the law's
/// angle is held over whole steps), which the CLI checks.
constexpr double kClosedLoopStep = 0.005;

struct ClosedLoopRun {
  bool reached = false;  ///< the box came within both goal tolerances
  Eigen::Vector3d final_error =
      Eigen::Vector3d::Zero();  ///< at the end (the closest approach if not reached)
  double time = 0.0;            ///< [s] when it stopped
  double path_length = 0.0;     ///< [m] travelled by the box centre
  int left_table = 0;           ///< control steps that used the table's hull fallback
  /// (t, x, y, theta, phi) every control step.
  std::vector<Eigen::Matrix<double, 5, 1>> trajectory;
};

/// Runs `law` (reset first) on the fixed-contact model of `body`, with the given disturbances,
/// from `start` until it reaches `goal`, passes it by more than `pass_limit` [m] (along the goal's
/// heading: a law without loops cannot bring it back; infinity for one with), or `max_time` [s].
/// The law is asked every control_period [s] and its angle held between.
ClosedLoopRun runClosedLoop(const Body& body, const Eigen::Vector3d& start,
                            const Eigen::Vector3d& goal, const PushControllerParams& p,
                            const std::vector<FrictionDisturbance>& disturbances, PushLaw& law,
                            double max_time, double control_period = 0.05, double pass_limit = 0.5);
/// The same for a law made for this run alone.
inline ClosedLoopRun runClosedLoop(const Body& body, const Eigen::Vector3d& start,
                                   const Eigen::Vector3d& goal, const PushControllerParams& p,
                                   const std::vector<FrictionDisturbance>& disturbances,
                                   PushLaw&& law, double max_time, double control_period = 0.05,
                                   double pass_limit = 0.5) {
  return runClosedLoop(body, start, goal, p, disturbances, law, max_time, control_period,
                       pass_limit);
}

}  // namespace point_push
