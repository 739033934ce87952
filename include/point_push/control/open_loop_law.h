// An open-loop plan as a law (thesis Sec. 4.3's comparison): segment k's angle for t in
// [k t_f / N, (k + 1) t_f / N), the last one after t_f, whatever the pose; it stops at the goal
// like the feedback law.
#pragma once

#include <vector>

#include "point_push/control/push_law.h"

namespace point_push {

class OpenLoopLaw : public PushLaw {
 public:
  /// Throws BodyError without angles or with a final time that is not > 0.
  OpenLoopLaw(const std::vector<double>& angles, double final_time, const PushControllerParams& p,
              const Eigen::Vector3d& goal);
  PushDecision decide(double t, const Eigen::Vector3d& box) override;
  void reset() override {}
  std::string name() const override { return "open-loop"; }

 private:
  std::vector<double> angles_;
  double final_time_;
  PushControllerParams p_;
  Eigen::Vector3d goal_;
};

}  // namespace point_push
