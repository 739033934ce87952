// point_push build-table / table-info / push: the feedback law of thesis ch. 4 from the command
// line.
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "cli.h"
#include "commands.h"
#include "point_push/control/adaptive_law.h"
#include "point_push/control/closed_loop.h"
#include "point_push/control/open_loop_law.h"
#include "point_push/control/push_controller.h"
#include "point_push/control/replanning_law.h"
#include "point_push/control/table_builder.h"
#include "point_push/control/table_law.h"
#include "point_push/planning/push_planner.h"

namespace point_push {
namespace cli {
namespace {

const char* kBuildHelp =
    "usage: point_push build-table --body B.yaml --out T.table [--speed V] [--segments N]\n"
    "                              [--max-angle A] [--max-time T] [--workers W] [--grid-x "
    "X[,X2,..]]\n"
    "                              [--positions P] [--spacing S] [--orientations O]\n"
    "                              [--max-orientation THETA] [--no-mirror] [--sample-interval DT]\n"
    "\n"
    "Plans from a grid of start poses to the goal at the origin (thesis Sec. 4.2) and stores the\n"
    "(pose -> pushing angle) samples along every solved plan as a feedback table: a versioned,\n"
    "checksummed file for `push` and the controller node. Plans that do not reach the goal are\n"
    "listed on stderr and left out. Progress on stderr.\n"
    "\n"
    "  --body B.yaml           body description (config/box.yaml)\n"
    "  --speed V               pushing speed [m/s] (default 0.1)\n"
    "  --segments N            pushing-angle segments per plan (default 6)\n"
    "  --max-angle A           |phi| limit [rad] (default 0.45)\n"
    "  --max-time T            longest plan accepted [s] (default 30: no loops around the goal)\n"
    "  --workers W             worker processes (default: one per core)\n"
    "  --grid-x X[,X2,..]      the line of starts [m] (default -1); more lines (e.g. "
    "-1,-0.7,-0.4)\n"
    "                          add plans from nearer the goal, the same positions and headings\n"
    "  --positions P           starts along it (default 20), --spacing S [m] apart (default 0.1)\n"
    "  --orientations O        start headings from 0 to THETA (default 15), --max-orientation "
    "THETA\n"
    "                          [rad] (default pi/2), mirrored to negative headings unless "
    "--no-mirror\n"
    "  --sample-interval DT    [s] between samples along a plan (default 0.25)\n"
    "  --out T.table           output file\n";

const char* kInfoHelp =
    "usage: point_push table-info T.table\n"
    "\n"
    "Checks a feedback table file (version, checksum, content) and prints what it was built for "
    "as\n"
    "one JSON object. A corrupted, truncated or malformed file is refused (exit code 2).\n";

const char* kPushHelp =
    "usage: point_push push --table T.table --body B.yaml --start X,Y,THETA --out traj.csv\n"
    "                       [--goal X,Y,THETA] [--speed V] [--max-time T] [--open-loop]\n"
    "                       [--support-friction-scale I:F[@T0-T1],...] [--control-period DT]\n"
    "                       [--replan DT | --adaptive DT] [--loops yes|no]\n"
    "\n"
    "Pushes the box on the model with the feedback law phi = u(pose relative to the goal) read "
    "from\n"
    "the table (thesis Sec. 4.2), or with --open-loop the optimal plan from the start, and prints\n"
    "{\"reached\": .., \"final_error\": [dx, dy, dtheta], \"time\": .., \"path_length\": .., "
    "\"left_table\": ..}\n"
    "(goal frame; reached: within 0.02 m and 0.05 rad). traj.csv: t,x,y,theta,phi.\n"
    "\n"
    "  --support-friction-scale I:F[@T0-T1],...  scale support I's friction by F (during T0..T1 "
    "s,\n"
    "                          or throughout): e.g. 0:2@2-5 doubles support 0's friction from 2 to "
    "5 s\n"
    "  --goal X,Y,THETA        default 0,0,0\n"
    "  --speed V               default: the table's\n"
    "  --max-time T            give up after T s (default 120)\n"
    "  --control-period DT     [s] between decisions of the law (default 0.05)\n"
    "  --replan DT             instead of the table, solve the time-optimal problem again from "
    "the\n"
    "                          box's pose every DT s with Ipopt and follow that plan until the\n"
    "                          next solve (a comparison beyond the thesis: the optimizer's own\n"
    "                          feedback)\n"
    "  --adaptive DT           the table's law until one side's extra support friction, estimated\n"
    "                          online from the last 0.5 s of poses, exceeds 5 %; from then on as\n"
    "                          --replan DT on the body with that estimate (beyond the thesis: its\n"
    "                          Sec. 4.4's future work)\n"
    "  --loops yes|no          with --replan or --adaptive: when the direct approach (plans of at\n"
    "                          most 30 s, as the table's) would miss the goal, plan a loop around\n"
    "                          it (default: yes with --adaptive, no with --replan). Without loops "
    "a\n"
    "                          run ends once the box is 0.5 m past the goal.\n"
    "\n"
    "Limits: --start and --goal within +-1000 m and +-100 rad, --speed 0.001..10 m/s, --max-time\n"
    "at most 3600 s, --control-period 0.005..1 s in whole 0.005 s steps (the model's RK4 step),\n"
    "--replan/--adaptive 0.005..60 s, friction scales at most up to mu = 100.\n";

}  // namespace

std::vector<FrictionDisturbance> parseDisturbances(const std::string& text) {
  std::vector<FrictionDisturbance> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    FrictionDisturbance d;
    const size_t colon = item.find(':'), at = item.find('@');
    if (colon == std::string::npos)
      throw UsageError("--support-friction-scale: '" + item + "' is not I:F[@T0-T1]");
    const double i = parseNumber("support-friction-scale", item.substr(0, colon));
    if (i != std::floor(i) || i < 0)
      throw UsageError("--support-friction-scale: support index must be a whole number >= 0");
    d.support = static_cast<int>(i);
    d.scale = parseNumber(
        "support-friction-scale",
        item.substr(colon + 1, at == std::string::npos ? std::string::npos : at - colon - 1));
    if (d.scale < 0) throw UsageError("--support-friction-scale: the scale must be >= 0");
    if (at != std::string::npos) {
      const std::string span = item.substr(at + 1);
      const size_t dash = span.find('-');
      if (dash == std::string::npos)
        throw UsageError("--support-friction-scale: '" + span + "' is not T0-T1");
      d.t_start = parseNumber("support-friction-scale", span.substr(0, dash));
      d.t_end = parseNumber("support-friction-scale", span.substr(dash + 1));
      if (!(d.t_end > d.t_start)) throw UsageError("--support-friction-scale: T1 must be after T0");
    }
    out.push_back(d);
  }
  return out;
}

int runBuildTable(const std::vector<std::string>& args) {
  const Options o(args, {{"body", true},
                         {"speed", true},
                         {"segments", true},
                         {"max-angle", true},
                         {"max-time", true},
                         {"workers", true},
                         {"grid-x", true},
                         {"positions", true},
                         {"spacing", true},
                         {"orientations", true},
                         {"max-orientation", true},
                         {"no-mirror", false},
                         {"sample-interval", true},
                         {"out", true},
                         {"help", false}});
  if (o.has("help")) {
    std::cout << kBuildHelp;
    return 0;
  }
  const Body body = Body::fromYamlFile(o.text("body"));
  const std::string out_path = o.text("out");
  PushTask task;
  task.speed = o.optionalNumber("speed").value_or(0.1);
  requirePositive("speed", task.speed);
  requireRange("speed", task.speed, kMinTableSpeed, kMaxTableSpeed, "m/s");
  const double n = o.optionalNumber("segments").value_or(6);
  if (n != std::floor(n) || n < 1 || n > kMaxPlanSegments)
    throw UsageError("--segments: must be a whole number 1..200");
  task.segments = static_cast<int>(n);
  task.max_angle = o.optionalNumber("max-angle").value_or(0.45);
  if (!isValidMaxAngle(task.max_angle)) throw UsageError("--max-angle: must be in (0, pi/2) rad");
  PlannerOptions po;
  po.max_final_time = o.optionalNumber("max-time").value_or(30.0);
  requirePositive("max-time", po.max_final_time);
  requireRange("max-time", po.max_final_time, 0.0, kMaxDuration, "s");
  TableGrid g;
  if (const auto lines = o.optionalNumbers("grid-x")) {
    g.x = lines->front();
    g.more_x.assign(lines->begin() + 1, lines->end());
  }
  g.positions = static_cast<int>(o.optionalNumber("positions").value_or(g.positions));
  g.spacing = o.optionalNumber("spacing").value_or(g.spacing);
  g.orientations = static_cast<int>(o.optionalNumber("orientations").value_or(g.orientations));
  g.max_orientation = o.optionalNumber("max-orientation").value_or(g.max_orientation);
  g.mirror = !o.has("no-mirror");
  g.sample_interval = o.optionalNumber("sample-interval").value_or(g.sample_interval);
  if (const std::string bad = g.validate(); !bad.empty()) throw UsageError(bad);
  const double workers = o.optionalNumber("workers").value_or(0);
  if (workers != std::floor(workers) || workers < 0 || workers > 256)
    throw UsageError("--workers: must be 0..256");
  const TableBuild b =
      buildTable(body, task, g, po, static_cast<int>(workers), [](int done, int total) {
        const int width = 40, filled = width * done / std::max(1, total);
        std::cerr << "\r[" << std::string(filled, '#') << std::string(width - filled, ' ') << "] "
                  << done << "/" << total << " plans" << std::flush;
      });
  std::cerr << "\n";
  for (const auto& f : b.failed)
    std::cerr << "not reached, left out: start (" << f(0) << ", " << f(1) << ", " << f(2) << ")\n";
  std::cerr << b.solved << " plans solved, " << b.failed.size() << " not, " << b.samples.size()
            << " samples, " << b.wall_seconds << " s\n";
  const TableInfo info = tableInfo(body, task, g, b);
  if (b.samples.empty()) throw UsageError("no plan reached the goal: no table written");
  FeedbackTable(b.samples, info).save(out_path);
  std::cerr << "table: " << out_path << "\n";
  return 0;
}

int runTableInfo(const std::vector<std::string>& args) {
  const Options o(args, {{"help", false}});
  if (o.has("help")) {
    std::cout << kInfoHelp;
    return 0;
  }
  if (o.positional().size() != 1) throw UsageError("expected one table file (see --help)");
  const FeedbackTable t = FeedbackTable::load(o.positional()[0]);
  const TableInfo& i = t.info();
  std::cout << "{\"file\": " << jsonString(o.positional()[0])
            << ", \"samples\": " << t.samples().size() << ", \"vertices\": " << t.vertexCount()
            << ", \"speed\": " << jsonNumber(i.task.speed)
            << ", \"max_angle\": " << jsonNumber(i.task.max_angle)
            << ", \"segments\": " << i.task.segments << ", \"plans_solved\": " << i.plans_solved
            << ", \"plans_failed\": " << i.plans_failed
            << ", \"theta_scale\": " << jsonNumber(t.thetaScale())
            << ", \"grid\": " << jsonString(i.grid_description)
            << ", \"body\": " << jsonString(i.body_description) << "}\n";
  return 0;
}

int runPush(const std::vector<std::string>& args) {
  const Options o(args, {{"table", true},
                         {"body", true},
                         {"start", true},
                         {"goal", true},
                         {"speed", true},
                         {"max-time", true},
                         {"open-loop", false},
                         {"support-friction-scale", true},
                         {"control-period", true},
                         {"replan", true},
                         {"adaptive", true},
                         {"loops", true},
                         {"out", true},
                         {"help", false}});
  if (o.has("help")) {
    std::cout << kPushHelp;
    return 0;
  }
  const Body body = Body::fromYamlFile(o.text("body"));
  const FeedbackTable table = FeedbackTable::load(o.text("table"));
  table.checkBuiltFor(body);
  const auto start = o.optionalList("start", 3);
  if (!start) throw UsageError("missing required option --start (see --help)");
  requirePose("start", *start);
  const Eigen::Vector3d goal =
      o.optionalList("goal", 3).value_or(Eigen::VectorXd(Eigen::Vector3d::Zero()));
  requirePose("goal", goal);
  PushControllerParams p;
  p.task =
      table.info().task;  // --speed may push the table's law faster or slower than it was built for
  p.task.speed = o.optionalNumber("speed").value_or(p.task.speed);
  requirePositive("speed", p.task.speed);
  requireRange("speed", p.task.speed, kMinSpeed, kMaxSpeed, "m/s");
  const double max_time = o.optionalNumber("max-time").value_or(120.0);
  requirePositive("max-time", max_time);
  requireRange("max-time", max_time, 0.0, kMaxDuration, "s");
  const double period = o.optionalNumber("control-period").value_or(0.05);
  requirePositive("control-period", period);
  requireRange("control-period", period, kClosedLoopStep, 1.0, "s");
  // runClosedLoop advances the model in whole RK4 steps per period: another period would let the
  // clock and the model drift apart (1e-300 s periods "reached" the goal in 2e-297 s).
  if (std::abs(period / kClosedLoopStep - std::round(period / kClosedLoopStep)) > 1e-6)
    throw UsageError(
        "--control-period: must be a whole multiple of the model's 0.005 s step (got " +
        csvNumber(period) + " s)");
  const auto disturbances =
      parseDisturbances(o.optionalText("support-friction-scale").value_or(""));
  for (const auto& d : disturbances) {
    if (d.support >= static_cast<int>(body.supports().size()))
      throw UsageError("--support-friction-scale: support " + std::to_string(d.support) +
                       " does not exist (the body has " + std::to_string(body.supports().size()) +
                       ")");
    if (body.supports()[d.support].mu * d.scale > kMaxFriction)
      throw UsageError("--support-friction-scale: support " + std::to_string(d.support) + "'s mu " +
                       csvNumber(body.supports()[d.support].mu) + " times " + csvNumber(d.scale) +
                       " is above the limit mu <= " + csvNumber(kMaxFriction));
  }
  const std::string out = o.text("out");
  std::unique_ptr<PushLaw> law;
  PlanResult plan;
  PlannerOptions replan_options;
  replan_options.max_final_time = 30.0;  // as the table's plans: no loops around the goal
  const PushPlanner replanner(body, replan_options);
  if (o.has("open-loop") + o.has("replan") + o.has("adaptive") > 1)
    throw UsageError("--open-loop, --replan and --adaptive exclude each other");
  const std::optional<std::string> loops_text = o.optionalText("loops");
  if (loops_text && *loops_text != "yes" && *loops_text != "no")
    throw UsageError("--loops: must be yes or no");
  if (loops_text && !o.has("replan") && !o.has("adaptive"))
    throw UsageError("--loops: only with --replan or --adaptive");
  const bool loops = loops_text ? *loops_text == "yes" : o.has("adaptive");
  if (o.has("adaptive")) {
    const double every = *o.optionalNumber("adaptive");
    requirePositive("adaptive", every);
    requireRange("adaptive", every, kClosedLoopStep, 60.0, "s");
    AdaptiveLawParams a;
    a.replan_period = every;
    a.allow_loops = loops;
    law = std::make_unique<AdaptiveLaw>(replanner, p, goal, p.task.segments, a, &table);
  } else if (o.has("replan")) {
    const double every = *o.optionalNumber("replan");
    requirePositive("replan", every);
    requireRange("replan", every, kClosedLoopStep, 60.0, "s");
    law = std::make_unique<ReplanningLaw>(replanner, p, goal, p.task.segments, every, loops);
  } else if (o.has("open-loop")) {
    PlanRequest r;
    r.start = *start;
    r.goal = goal;
    r.task = p.task;
    plan = PushPlanner(body).plan(r);
    if (!plan.success) throw UsageError("no open-loop plan from this start: " + plan.message);
    law = std::make_unique<OpenLoopLaw>(plan.angles, plan.final_time, p, goal);
  } else {
    law = std::make_unique<TableLaw>(table, p, goal);
  }
  const ClosedLoopRun run =
      runClosedLoop(body, *start, goal, p, disturbances, *law, max_time, period,
                    loops ? std::numeric_limits<double>::infinity() : 0.5);
  AtomicFile f(out);
  f.stream() << "t,x,y,theta,phi\n";
  for (const auto& q : run.trajectory)
    f.stream() << q(0) << ',' << q(1) << ',' << q(2) << ',' << q(3) << ',' << q(4) << '\n';
  f.commit();
  std::cout << "{\"reached\": " << (run.reached ? "true" : "false") << ", \"final_error\": ["
            << jsonNumber(run.final_error(0)) << ", " << jsonNumber(run.final_error(1)) << ", "
            << jsonNumber(run.final_error(2)) << "], \"time\": " << jsonNumber(run.time)
            << ", \"path_length\": " << jsonNumber(run.path_length)
            << ", \"left_table\": " << run.left_table << ", \"mode\": "
            << jsonString(o.has("open-loop")  ? "open-loop"
                          : o.has("replan")   ? "replanned"
                          : o.has("adaptive") ? "adaptive"
                                              : "feedback")
            << "}\n";
  return 0;
}

}  // namespace cli
}  // namespace point_push
