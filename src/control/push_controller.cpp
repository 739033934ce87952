#include "point_push/control/push_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/point_contact_model.h"

namespace point_push {

std::string BaseLimits::validate() const {
  if (!(max_linear > 0.0) || !std::isfinite(max_linear)) return "max_linear: must be > 0 [m/s]";
  if (!(max_angular > 0.0) || !std::isfinite(max_angular)) return "max_angular: must be > 0 [rad/s]";
  if (!(max_linear_accel > 0.0)) return "max_linear_accel: must be > 0 [m/s^2]";
  if (!(max_angular_accel > 0.0)) return "max_angular_accel: must be > 0 [rad/s^2]";
  return "";
}

std::string PushControllerParams::validate() const {
  if (!(speed > 0.0) || !std::isfinite(speed)) return "speed: must be > 0 [m/s]";
  if (!(max_angle > 0.0 && max_angle < M_PI / 2)) return "max_angle: must be in (0, pi/2) [rad]";
  if (!(goal_position_tolerance > 0.0)) return "goal_position_tolerance: must be > 0 [m]";
  if (!(goal_angle_tolerance > 0.0)) return "goal_angle_tolerance: must be > 0 [rad]";
  if (!bumper_point.allFinite() || std::abs(bumper_point.x()) < 1e-3)
    return "bumper_point: x must be finite and off the wheel axis (|x| >= 1 mm)";
  return limits.validate();
}

Eigen::Vector3d poseInGoalFrame(const Eigen::Vector3d& box, const Eigen::Vector3d& goal) {
  const double c = std::cos(goal(2)), s = std::sin(goal(2));
  const Eigen::Vector2d d = box.head<2>() - goal.head<2>();
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y(), std::remainder(box(2) - goal(2), 2 * M_PI)};
}

PushDecision decide(const FeedbackTable& table, const PushControllerParams& p, const Eigen::Vector3d& box,
                    const Eigen::Vector3d& goal, FeedbackTable::Cursor* cursor) {
  PushDecision d;
  const Eigen::Vector3d rel = poseInGoalFrame(box, goal);
  d.at_goal = rel.head<2>().norm() <= p.goal_position_tolerance && std::abs(rel(2)) <= p.goal_angle_tolerance;
  if (d.at_goal) return d;
  const FeedbackTable::Lookup l = table.lookup(rel, cursor);
  d.inside_table = l.inside;
  d.clamped = std::abs(l.phi) > p.max_angle;
  d.phi = std::clamp(l.phi, -p.max_angle, p.max_angle);
  return d;
}

Eigen::Vector2d contactVelocity(double speed, double theta, double phi) {
  return speed * Eigen::Vector2d(std::cos(theta + phi), std::sin(theta + phi));
}

BaseCommand baseCommand(const Eigen::Vector2d& point_velocity, double robot_heading, const PushControllerParams& p,
                        const BaseCommand& previous, double dt) {
  const double c = std::cos(robot_heading), s = std::sin(robot_heading);
  const Eigen::Vector2d V(c * point_velocity.x() + s * point_velocity.y(),
                          -s * point_velocity.x() + c * point_velocity.y());  // robot frame
  BaseCommand cmd;
  cmd.omega = V.y() / p.bumper_point.x();
  cmd.v = V.x() + cmd.omega * p.bumper_point.y();
  // Velocity limits: one common scale keeps the bumper point's direction.
  const double k = std::max({1.0, std::abs(cmd.v) / p.limits.max_linear, std::abs(cmd.omega) / p.limits.max_angular});
  // Acceleration limits from the previous command, with one common scale as well.
  const Eigen::Vector2d want(cmd.v / k, cmd.omega / k), prev(previous.v, previous.omega);
  const Eigen::Vector2d step = want - prev;
  double a = 1.0;
  if (dt > 0.0) {
    if (std::abs(step.x()) > p.limits.max_linear_accel * dt) a = std::min(a, p.limits.max_linear_accel * dt / std::abs(step.x()));
    if (std::abs(step.y()) > p.limits.max_angular_accel * dt)
      a = std::min(a, p.limits.max_angular_accel * dt / std::abs(step.y()));
  }
  const Eigen::Vector2d out = prev + a * step;
  cmd.v = out.x();
  cmd.omega = out.y();
  cmd.limited = k > 1.0 || a < 1.0;
  return cmd;
}

PushLaw tableLaw(const FeedbackTable& table, const PushControllerParams& p, const Eigen::Vector3d& goal) {
  auto cursor = std::make_shared<FeedbackTable::Cursor>();
  return [&table, p, goal, cursor](double, const Eigen::Vector3d& pose) { return decide(table, p, pose, goal, cursor.get()); };
}

PushLaw openLoopLaw(const std::vector<double>& angles, double final_time, const PushControllerParams& p,
                    const Eigen::Vector3d& goal) {
  if (angles.empty() || !(final_time > 0.0)) throw BodyError("open-loop law: needs angles and a final time > 0");
  return [angles, final_time, p, goal](double t, const Eigen::Vector3d& pose) {
    PushDecision d;
    const Eigen::Vector3d rel = poseInGoalFrame(pose, goal);
    d.at_goal = rel.head<2>().norm() <= p.goal_position_tolerance && std::abs(rel(2)) <= p.goal_angle_tolerance;
    d.inside_table = true;
    d.phi = angles[std::min(angles.size() - 1, static_cast<size_t>(t / (final_time / angles.size())))];
    return d;
  };
}

namespace {

// What the replanning laws share (std::function copies the law, so it lives behind a shared_ptr):
// the last solve's time, its first angle and the warm start for the next solve.
struct ReplanMemory {
  double solved_at = -std::numeric_limits<double>::infinity();
  std::vector<double> angles;  // the last solve's plan (or closest-approach plan), followed until the next
  double final_time = 0.0;
  std::vector<double> warm;
};

PushDecision replanStep(const Body& body, const PlannerOptions& options, const PushControllerParams& p,
                        const Eigen::Vector3d& goal, int segments, double replan_period, bool allow_loops,
                        const Body* optimistic, ReplanMemory& memory, double t, const Eigen::Vector3d& pose) {
  PushDecision d;
  const Eigen::Vector3d rel = poseInGoalFrame(pose, goal);
  d.at_goal = rel.head<2>().norm() <= p.goal_position_tolerance && std::abs(rel(2)) <= p.goal_angle_tolerance;
  d.inside_table = true;
  if (t - memory.solved_at >= replan_period - 1e-9) {
    PlanRequest r;
    r.start = pose;
    r.goal = goal;
    r.speed = p.speed;
    r.segments = segments;
    r.max_angle = p.max_angle;
    PlannerOptions o = options;
    o.warm_start = memory.warm;
    PlannerOptions loops = o;
    loops.max_final_time = 0.0;  // the planner's automatic limit, 20 (d + 1 m) / v: room for loops
    // Inside a loop (the plan followed is longer than the direct limit) the loop is re-planned
    // first, one solve instead of three; a faster direct approach that has appeared near it would
    // be its optimum too (a local solver: not guaranteed), and the direct solves follow if it fails.
    const bool in_loop = allow_loops && options.max_final_time > 0.0 && memory.warm.size() == size_t(segments) + 1 &&
                         memory.warm.back() > options.max_final_time;
    PlanResult plan = PushPlanner(body, in_loop ? loops : o).plan(r);
    // A loop around the goal only when no direct approach (the options' own t_f limit) comes
    // within the goal tolerances — on `body`, nor on the `optimistic` body if one is given (the
    // nominal one, for a disturbance that may end any moment): the loop is a commitment.
    auto nearMiss = [&](const PlanResult& q) {
      return q.terminal_error.head<2>().norm() <= p.goal_position_tolerance &&
             std::abs(q.terminal_error(2)) <= p.goal_angle_tolerance;
    };
    if (in_loop && !plan.success) plan = PushPlanner(body, o).plan(r);
    if (!plan.success && !nearMiss(plan) && allow_loops && o.max_final_time > 0.0) {
      bool direct = false;
      if (optimistic) {
        const PlanResult q = PushPlanner(*optimistic, o).plan(r);
        direct = q.success || nearMiss(q);
      }
      if (!direct) {
        PlanResult loop = PushPlanner(body, loops).plan(r);
        if (loop.success) plan = std::move(loop);
      }
    }
    memory.solved_at = t;
    memory.angles = plan.angles;
    memory.final_time = plan.final_time;
    // Warm start for the next solve: the same plan a period later (angles kept, final time shortened).
    memory.warm.clear();
    if (plan.success) {
      memory.warm = plan.angles;
      memory.warm.push_back(std::max(plan.final_time - replan_period, 0.5 * plan.final_time));
    }
  }
  // Between solves the plan itself is followed (its segments may be shorter than the period near
  // the goal); past its end, its last angle.
  double phi = 0.0;
  if (!memory.angles.empty() && memory.final_time > 0.0) {
    const double segment = memory.final_time / memory.angles.size();
    phi = memory.angles[std::min(memory.angles.size() - 1, static_cast<size_t>((t - memory.solved_at) / segment))];
  }
  d.phi = std::clamp(phi, -p.max_angle, p.max_angle);
  return d;
}

}  // namespace

PushLaw replanningLaw(const PushPlanner& planner, const PushControllerParams& p, const Eigen::Vector3d& goal,
                      int segments, double replan_period, bool allow_loops) {
  if (segments < 1 || !(replan_period > 0.0)) throw BodyError("replanning law: needs segments >= 1 and a period > 0");
  auto memory = std::make_shared<ReplanMemory>();
  return [&planner, p, goal, segments, replan_period, allow_loops, memory](double t, const Eigen::Vector3d& pose) {
    return replanStep(planner.body(), planner.options(), p, goal, segments, replan_period, allow_loops, nullptr,
                      *memory, t, pose);
  };
}

std::string AdaptiveLawParams::validate() const {
  if (!(replan_period > 0.0) || !std::isfinite(replan_period)) return "replan_period: must be > 0 [s]";
  if (!(dead_band >= 0.0) || !std::isfinite(dead_band)) return "dead_band: must be >= 0";
  return estimator.validate();
}

PushLaw adaptiveLaw(const PushPlanner& planner, const PushControllerParams& p, const Eigen::Vector3d& goal,
                    int segments, const AdaptiveLawParams& a, const FeedbackTable* table) {
  if (segments < 1) throw BodyError("adaptive law: needs segments >= 1");
  AdaptiveLawParams ap = a;
  ap.estimator.speed = p.speed;
  if (const std::string bad = ap.validate(); !bad.empty()) throw BodyError("adaptive law: " + bad);
  struct Memory {
    ReplanMemory replan;
    SideFrictionEstimator estimator;
    PushLaw table_law;         // empty without a table
    bool replanning = false;   // a disturbance has been seen: the optimizer decides from then on
    double last_phi = 0.0;
    double excess = 0.0;       // the excess the cached body was built with
    Body body;
  };
  auto memory = std::make_shared<Memory>(
      Memory{{}, SideFrictionEstimator(planner.body(), ap.estimator), table ? tableLaw(*table, p, goal) : PushLaw(),
             table == nullptr, 0.0, 0.0, planner.body()});
  return [&planner, p, goal, segments, ap, memory](double t, const Eigen::Vector3d& pose) {
    Memory& m = *memory;
    m.estimator.add(t, pose, m.last_phi);
    const double c = std::abs(m.estimator.estimate()) < ap.dead_band ? 0.0 : m.estimator.estimate();
    if (c != 0.0) m.replanning = true;
    PushDecision d;
    if (!m.replanning) {
      d = m.table_law(t, pose);
    } else {
      if (c != m.excess) {
        m.excess = c;
        m.body = withSideFriction(planner.body(), c);
      }
      d = replanStep(m.body, planner.options(), p, goal, segments, ap.replan_period, ap.allow_loops,
                     c != 0.0 ? &planner.body() : nullptr, m.replan, t, pose);
    }
    m.last_phi = d.phi;
    return d;
  };
}

ClosedLoopRun runClosedLoop(const Body& body, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                            const PushControllerParams& p, const std::vector<FrictionDisturbance>& disturbances,
                            const PushLaw& law, double max_time, double control_period, double pass_limit) {
  if (const std::string bad = p.validate(); !bad.empty()) throw BodyError("controller: " + bad);
  for (const auto& d : disturbances)
    if (d.support < 0 || d.support >= static_cast<int>(body.supports().size()) || !(d.scale >= 0.0))
      throw BodyError("disturbance: support " + std::to_string(d.support) + " does not exist or the scale is < 0");
  // The model in force at time t: the body with every active disturbance's friction scaled. It only
  // changes when a disturbance starts or ends, so it is rebuilt (loads solved again) only then.
  std::vector<bool> active(disturbances.size(), false);
  std::optional<PointContactModel> model;
  auto modelAt = [&](double t) -> const PointContactModel& {
    std::vector<bool> now(disturbances.size());
    for (size_t i = 0; i < disturbances.size(); ++i)
      now[i] = t >= disturbances[i].t_start && t < disturbances[i].t_end;
    if (!model || now != active) {
      std::vector<SupportSpec> s = body.supportSpecs();
      for (size_t i = 0; i < disturbances.size(); ++i)
        if (now[i]) s[disturbances[i].support].mu *= disturbances[i].scale;
      model.emplace(body.withSupports(s));
      active = now;
    }
    return *model;
  };
  ClosedLoopRun run;
  PushState s(start(0), start(1), start(2), 0.0);
  const double h = 0.005;  // [s] RK4 step: a tenth of the control period, well below the omega transient's 0.02 s
  const int steps = std::max(1, static_cast<int>(std::lround(control_period / h)));
  double t = 0.0, best = 1e300;
  for (; t < max_time; t += control_period) {
    const Eigen::Vector3d pose = s.head<3>();
    const Eigen::Vector3d rel = poseInGoalFrame(pose, goal);
    const PushDecision d = law(t, pose);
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
    auto f = [&](double, const PushState& y) { return m.derivative(y, p.speed, d.phi); };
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
