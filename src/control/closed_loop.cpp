#include "point_push/control/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "point_push/control/feedback_table.h"
#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/point_contact_model.h"

namespace point_push {

ClosedLoopRun runClosedLoop(const Body& body, const Eigen::Vector3d& start,
                            const Eigen::Vector3d& goal, const PushControllerParams& p,
                            const std::vector<FrictionDisturbance>& disturbances, PushLaw& law,
                            double max_time, double control_period, double pass_limit) {
  if (const std::string bad = p.validate(); !bad.empty()) throw ControlError("controller: " + bad);
  for (const FrictionDisturbance& d : disturbances)
    if (const std::string e = d.validate(body.supports().size()); !e.empty())
      throw ControlError("disturbance: " + e);
  // The model in force at time t: the body with every active disturbance's friction scaled. It only
  // changes when a disturbance starts or ends, so it is rebuilt (loads solved again) only then.
  std::vector<bool> active(disturbances.size(), false);
  std::optional<PointContactModel> model;
  auto modelAt = [&](double t) -> const PointContactModel& {
    std::vector<bool> now(disturbances.size());
    for (size_t i = 0; i < disturbances.size(); ++i) now[i] = disturbances[i].activeAt(t);
    if (!model || now != active) {
      model.emplace(body.withSupports(disturbedSupports(body.supportSpecs(), disturbances, t)));
      active = now;
    }
    return *model;
  };
  law.reset();
  ClosedLoopRun run;
  PushState s(start(0), start(1), start(2), 0.0);
  const double h = kClosedLoopStep;
  const int steps = std::max(1, static_cast<int>(std::lround(control_period / h)));
  double t = 0.0, best = 1e300;
  for (; t < max_time; t += control_period) {
    const Eigen::Vector3d pose = s.head<3>();
    const Eigen::Vector3d rel = poseInGoalFrame(pose, goal);
    const PushDecision d = law.decide(t, pose);
    run.trajectory.push_back((Eigen::Matrix<double, 5, 1>() << t, pose, d.phi).finished());
    const double measure = rel.head<2>().norm() + kDefaultThetaScale * std::abs(rel(2));
    if (measure < best) best = measure, run.final_error = rel;
    if (d.at_goal) {
      run.reached = true;
      run.final_error = rel;
      break;
    }
    if (rel(0) > pass_limit) break;  // passed the goal: the law cannot bring it back
    if (!d.inside_table) ++run.left_table;
    const PointContactModel& m = modelAt(t);
    auto f = [&](double, const PushState& y) { return m.derivative(y, p.task.speed, d.phi); };
    for (int k = 0; k < steps; ++k) {
      const Eigen::Vector2d before = s.head<2>();
      s = rk4Step(f, t + k * h, s, h);
      run.path_length += (s.head<2>() - before).norm();
    }
  }
  run.time = t;
  return run;
}

}  // namespace point_push
