// point_push plan: a near time-optimal pushing plan (thesis ch. 3) as one JSON object.
#include <cmath>
#include <iostream>
#include <sstream>

#include "cli.h"
#include "commands.h"
#include "point_push/mechanics/pusher.h"
#include "point_push/planning/push_planner.h"
#include "point_push/planning/rolling_problem.h"

namespace point_push {
namespace cli {
namespace {

const char* kPlanHelp =
    "usage: point_push plan --body B.yaml --start X,Y,THETA --goal X,Y,THETA --speed V --segments "
    "N\n"
    "                       [--contact X,Y] [--max-angle A] [--method ipopt|nelder-mead]\n"
    "                       [--multi-start] [--max-time T] [--count-turns]\n"
    "       point_push plan --body B.yaml --start .. --goal .. --speed V --segments N\n"
    "                       --robot-radius R [--max-omega W] [--max-time T]\n"
    "\n"
    "Plans the pushing angles phi_1..phi_N (piecewise constant over N equal segments, body frame) "
    "and\n"
    "the final time that bring the object from the start pose to the goal pose fastest at "
    "constant\n"
    "pushing speed (thesis Eq. 3.4-3.9), over the fixed-contact dynamic model. Prints one JSON "
    "object:\n"
    "  {\"success\": .., \"status\": \"solved|unreachable\", \"message\": .., \"final_time\": .. "
    "[s],\n"
    "   \"angles\": [..] [rad], \"final_pose\": [x, y, theta], \"terminal_error\": [dx, dy, "
    "dtheta],\n"
    "   \"iterations\": .., \"solve_ms\": .., \"path\": [[t, x, y, theta], ...]}\n"
    "Reached means the terminal error is within 0.1 mm and 0.1 mrad; a start already there is "
    "reached\n"
    "with final_time 0. Exit code 0 when the goal is reached, 1 when it is unreachable (the JSON "
    "then\n"
    "holds the closest pose reached), 2 for bad input, including requests beyond the planner's "
    "limits\n"
    "(speed outside [0.01, 5] m/s, the goal more than 20 m away, |x|, |y| > 1e4 m, |theta| > 100 "
    "rad,\n"
    "or more integration work than the speed, distance and segments allow).\n"
    "\n"
    "  --body B.yaml            body description (config/box.yaml)\n"
    "  --contact X,Y            pushing contact in the body frame [m] (default: the body file's)\n"
    "  --start X,Y,THETA        start pose of the object centre [m, m, rad]\n"
    "  --goal X,Y,THETA         goal pose [m, m, rad]\n"
    "  --speed V                pushing speed [m/s] in [0.01, 5]\n"
    "  --segments N             number of pushing-angle segments, 1..200\n"
    "  --max-angle A            |phi| limit [rad] in (0, pi/2) (default 0.45; Eq. 3.9: atan mu_c)\n"
    "  --method M               ipopt (default) or nelder-mead (the thesis's method, a baseline)\n"
    "  --multi-start            try every deterministic initial guess and keep the fastest plan\n"
    "  --max-time T             longest plan accepted [s] (default: 20 (distance + 1 m) / speed)\n"
    "  --count-turns            the final heading must equal the goal's exactly, not modulo 2 pi\n"
    "\n"
    "With --robot-radius: the curved-fence variant (Sec. 3.3.2): a round robot of radius R [m] "
    "pushes\n"
    "with its bumper in rolling contact at forward speed V; the plan is the robot's angular "
    "velocity,\n"
    "piecewise constant over N segments (|omega| <= --max-omega, default 1 rad/s), and the final\n"
    "time; the contact may not roll off the face. Ipopt with exact derivatives (automatic\n"
    "differentiation through the integrator); the JSON has \"angular_velocities\" [rad/s] instead "
    "of\n"
    "\"angles\", and \"robot_path\" [[t, x, y, heading], ...].\n";

template <class V>
std::string array(const V& v, int n) {
  std::string out = "[";
  for (int i = 0; i < n; ++i) out += (i ? ", " : "") + jsonNumber(v[i]);
  return out + "]";
}

// The curved-fence variant (--robot-radius).
int runRollingPlan(const Options& o, const Body& body, const PlanRequest& r, double radius) {
  if (o.has("method") || o.has("max-angle") || o.has("multi-start") || o.has("count-turns"))
    throw UsageError(
        "--robot-radius plans angular velocities with Ipopt: --method, --max-angle, --multi-start "
        "and --count-turns do not apply");
  RollingPlanRequest q;
  q.start = r.start;
  q.goal = r.goal;
  q.speed = r.task.speed;
  q.segments = r.task.segments;
  q.robot_radius = radius;
  q.max_omega = o.optionalNumber("max-omega").value_or(q.max_omega);
  if (const auto t = o.optionalNumber("max-time")) q.max_final_time = *t;
  if (const std::string e = q.validate(); !e.empty()) throw UsageError(e);
  std::cerr << "planning the curved-fence push (radius " << radius << " m, " << q.segments
            << " segments; several starts, seconds to a minute)...\n";
  const RollingPlanResult p = planRolling(body, q);
  if (p.message.rfind("invalid", 0) == 0) throw UsageError(p.message);
  const Eigen::Vector3d final_pose = q.goal + p.terminal_error;
  std::ostringstream os;
  os << "{\"success\": " << (p.success ? "true" : "false")
     << ", \"status\": " << jsonString(p.success ? "solved" : "unreachable")
     << ", \"message\": " << jsonString(p.message)
     << ", \"method\": \"ipopt\", \"robot_radius\": " << jsonNumber(radius)
     << ", \"final_time\": " << jsonNumber(p.final_time)
     << ", \"angular_velocities\": " << array(p.omegas, p.omegas.size())
     << ", \"final_pose\": " << (p.success ? array(final_pose, 3) : "null")
     << ", \"terminal_error\": " << (p.success ? array(p.terminal_error, 3) : "null")
     << ", \"iterations\": " << p.iterations << ", \"solve_ms\": " << jsonNumber(p.solve_ms)
     << ", \"path\": [";
  for (size_t i = 0; i < p.path.size(); i += 10) os << (i ? ", " : "") << array(p.path[i], 4);
  os << "], \"robot_path\": [";
  for (size_t i = 0; i < p.robot_path.size(); i += 10)
    os << (i ? ", " : "") << array(p.robot_path[i], 4);
  os << "]}\n";
  std::cout << os.str();
  return p.success ? 0 : 1;
}

}  // namespace

int runPlan(const std::vector<std::string>& args) {
  const Options o(args, {{"body", true},
                         {"contact", true},
                         {"start", true},
                         {"goal", true},
                         {"speed", true},
                         {"segments", true},
                         {"max-angle", true},
                         {"method", true},
                         {"multi-start", false},
                         {"max-time", true},
                         {"count-turns", false},
                         {"robot-radius", true},
                         {"max-omega", true},
                         {"help", false}});
  if (o.has("help")) {
    std::cout << kPlanHelp;
    return 0;
  }
  Body body = Body::fromYamlFile(o.text("body"));
  if (const auto c = o.optionalList("contact", 2)) body = body.withContact({(*c)(0), (*c)(1)});
  PlanRequest r;
  const auto start = o.optionalList("start", 3), goal = o.optionalList("goal", 3);
  if (!start) throw UsageError("missing required option --start (see --help)");
  if (!goal) throw UsageError("missing required option --goal (see --help)");
  r.start = *start;
  r.goal = *goal;
  r.task.speed = o.number("speed");
  requirePositive("speed", r.task.speed);
  const double n = o.number("segments");
  if (n != std::floor(n) || n < 1 || n > 200)
    throw UsageError("--segments: must be a whole number 1..200");
  r.task.segments = static_cast<int>(n);
  r.task.max_angle = o.optionalNumber("max-angle").value_or(0.45);
  if (!isValidMaxAngle(r.task.max_angle)) throw UsageError("--max-angle: must be in (0, pi/2) rad");
  if (const auto radius = o.optionalNumber("robot-radius"))
    return runRollingPlan(o, body, r, *radius);
  PlannerOptions po;
  po.multi_start = o.has("multi-start");
  po.heading_on_circle = !o.has("count-turns");
  if (const auto t = o.optionalNumber("max-time")) {
    requirePositive("max-time", *t);
    po.max_final_time = *t;
  }
  const std::string method = o.optionalText("method").value_or("ipopt");
  if (method != "ipopt" && method != "nelder-mead")
    throw UsageError("--method: must be ipopt or nelder-mead");
  const PushPlanner planner(body, po);
  const PlanResult p = method == "ipopt" ? planner.plan(r) : planner.planNelderMead(r);
  if (p.status == PlanStatus::kInvalidRequest) throw UsageError(p.message);
  std::ostringstream os;
  os << "{\"success\": " << (p.success ? "true" : "false")
     << ", \"status\": " << jsonString(toString(p.status))
     << ", \"message\": " << jsonString(p.message) << ", \"method\": " << jsonString(method)
     << ", \"final_time\": " << jsonNumber(p.final_time)
     << ", \"angles\": " << array(p.angles, p.angles.size())
     << ", \"final_pose\": " << array(p.final_pose, 3)
     << ", \"terminal_error\": " << array(p.terminal_error, 3)
     << ", \"iterations\": " << p.iterations << ", \"solve_ms\": " << jsonNumber(p.solve_ms)
     << ", \"path\": [";
  for (size_t i = 0; i < p.path.size(); ++i) os << (i ? ", " : "") << array(p.path[i], 4);
  os << "]}\n";
  std::cout << os.str();
  return p.success ? 0 : 1;
}

}  // namespace cli
}  // namespace point_push
