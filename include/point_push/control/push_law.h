// A pushing law: what decides the pushing angle phi from the box's pose, one control step at a
// time. The robot's law and the research laws share this interface, so the CLI, the tests, the
// model runner (closed_loop.h) and the controller use the same objects:
//   TableLaw      (table_law.h)      the thesis's feedback table (Sec. 4.2): what the robot runs
//   OpenLoopLaw   (open_loop_law.h)  an optimal plan followed blindly (Sec. 4.3's comparison)
//   ReplanningLaw (replanning_law.h) Ipopt re-planning from every measured pose (beyond the thesis)
//   AdaptiveLaw   (adaptive_law.h)   friction estimation, then re-planning (Sec. 4.4's future work)
#pragma once

#include <Eigen/Core>
#include <string>

#include "point_push/control/push_controller.h"

namespace point_push {

class PushLaw {
 public:
  virtual ~PushLaw() = default;
  /// The decision at time t [s] since the push began (increasing from call to call) for the box at
  /// `box` (x, y, theta in the goal's fixed frame).
  virtual PushDecision decide(double t, const Eigen::Vector3d& box) = 0;
  /// A pose the sensor measured at time t [s] on decide()'s clock, increasing (the laser
  /// tracker's matched poses, at their scan stamps), for a law that estimates from measurements
  /// rather than from the poses decide() is given (AdaptiveLaw with laser_poses). Others ignore it.
  virtual void observe(double t, const Eigen::Vector3d& box) { (void)t, (void)box; }
  /// The tip's measured offset [m] from the body's contact point along the contact's face (the
  /// face's direction: body y for the default contact on the -x face), given by the supervisor
  /// before each decide() while it pushes. A law that models where the contact really is uses it
  /// (AdaptiveLaw with contact_offset); others ignore it.
  virtual void observeContact(double offset) { (void)offset; }
  /// Forgets what the law learned or planned: the next decide() starts a new push.
  virtual void reset() = 0;
  /// The push goes on after a pause (the supervisor backed off and approached again: the box
  /// stood, and may have been knocked elsewhere), on the same clock. What the law planned is of
  /// the box before the pause; by default it is all forgotten (reset()). A law that learned about
  /// the body keeps that (AdaptiveLaw).
  virtual void resume() { reset(); }
  /// A short name for logs and tables ("table", "open-loop", "replan", "adaptive").
  virtual std::string name() const = 0;
};

}  // namespace point_push
