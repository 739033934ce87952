// point_push world-push: one push in the MuJoCo world, the controller's pieces without ROS
// (campaign/episode.h): the simulated Hokuyo, the laser tracker, the supervisor and a pushing law.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "point_push/campaign/campaign.h"
#include "point_push/campaign/episode.h"

namespace point_push {
namespace cli {
namespace {

const char* kWorldPushHelp =
    "usage: point_push world-push --body B.yaml --table T.table --world W.yaml --start DX,DY,DTH\n"
    "                             [--goal X,Y,THETA] [--law table|replan|adaptive]\n"
    "                             [--robot X,Y,THETA] [--support-friction-scale I:F[@T0-T1],...]\n"
    "                             [--seed S] [--max-time T] [--replan-period DT] [--loops yes|no]\n"
    "                             [--loop-lead-in L] [--near-miss-loops K] [--trace F.csv]\n"
    "                             [--world-body H.yaml] [--push-log DIR]\n"
    "                             [--support-spread S] [--spread-window W] [--spread-prior P]\n"
    "\n"
    "One push in the physics world (MuJoCo; config/world.yaml), with the box seen only through\n"
    "the simulated laser and the box tracker, and the supervisor driving the robot with the law\n"
    "the controller node would run (~law) — deterministic (seeded laser noise; each re-plan is\n"
    "solved inside its control tick) and faster than real time. Prints one JSON line:\n"
    "{\"reached\": .., \"final_error\": [dx, dy, dtheta], \"time\": .., \"push_time\": ..,\n"
    " \"path_length\": .., \"phase\": .., \"reason\": .., \"law\": .., \"max_tracking_error\": "
    "..,\n"
    " \"bumper_steps\": ..}\n"
    "final_error is the box's true pose 1 s after the end, in the goal frame; reached: within\n"
    "0.05 m and 0.1 rad (the system tests' tolerance), the heading modulo the footprint's\n"
    "symmetry (the campaign's judge: a square box may be pushed to its goal on any face).\n"
    "\n"
    "  --start DX,DY,DTH       the box's start relative to the goal, in the goal frame (the\n"
    "                          thesis's starts: -0.9,0.3,0 and -0.9,-0.7,0.5)\n"
    "  --goal X,Y,THETA        the goal in the world (default 1.2,0,0, the system tests')\n"
    "  --law L                 table (the thesis's), replan or adaptive (default)\n"
    "  --robot X,Y,THETA       robot start (default: 0.3 m behind the pre-contact pose)\n"
    "  --support-friction-scale I:F[@T0-T1],...  as push's; times from the push's start\n"
    "  --seed S                the laser noise's seed (default: the world file's)\n"
    "  --max-time T            [s] simulated time limit (default 180)\n"
    "  --replan-period DT      [s] between re-plans (default 0.25, the node's)\n"
    "  --loops yes|no          plan loops when no direct approach reaches the goal (default yes)\n"
    "  --loop-lead-in L        [m] a loop comes round to the pose L behind the goal, lined up,\n"
    "                          and the direct approach takes over (default 0, the node's\n"
    "                          ~loop_lead_in: loops onto the goal)\n"
    "  --near-miss-loops K     a crossing within the final tolerances (5 cm, 0.1 rad) but not the\n"
    "                          goal's (2 cm, 0.05 rad) is taken round again up to K times, by a\n"
    "                          law that loops (default 0, the node's ~near_miss_loops)\n"
    "  --support-spread S      the adaptive law also estimates the support friction spread s in\n"
    "                          [-S, S] (a symmetric turning change; 0, the default: c alone)\n"
    "  --spread-window W       [s] the poses s is fitted over (default 30)\n"
    "  --spread-prior P        sigma of the prior that shrinks s towards 0 (default 0.3)\n"
    "  --contact-offset yes|no the adaptive law plans on the contact where the tip is along the\n"
    "                          face, and estimates c there (default no)\n"
    "  --trace F.csv           every control tick: t, true and tracked box, robot, phase, phi,\n"
    "                          law, friction excess, touch, support spread, the tip's centre\n"
    "                          (tip_x, tip_y)\n"
    "  --world-body H.yaml     the box the world simulates, if not --body: one whose friction\n"
    "                          or centre of mass the controller does not know (the same footprint\n"
    "                          and contact about the footprint's centre). The poses and errors\n"
    "                          above are then of --body's frame placed on the box's footprint.\n"
    "  --push-log DIR          the push as identify reads it, every control tick: DIR/tip.csv\n"
    "                          (t,x,y: the tip's centre), DIR/poses.csv (t,x,y,theta: the true\n"
    "                          pose, as motion capture gives it) and DIR/tracked_poses.csv (the\n"
    "                          laser tracker's matched poses), in --body's frame\n";

}  // namespace

WorldRunInputs readWorldRunInputs(const Options& o) {
  Body body = Body::fromYamlFile(o.text("body"));
  FeedbackTable table = FeedbackTable::load(o.text("table"));
  table.checkBuiltFor(body);
  WorldConfig world = WorldConfig::fromYamlFile(o.text("world"));
  const std::optional<std::uint64_t> seed = optionalSeed(o);
  LawSettings law;
  law.law = o.optionalText("law").value_or(law.law);
  law.synchronous = true;
  law.deadline = 0.0;  // deterministic: no wall-clock limit on a solve
  law.loop_lead_in = o.optionalNumber("loop-lead-in").value_or(law.loop_lead_in);
  requireRange("loop-lead-in", law.loop_lead_in, 0.0, 10.0, "m");
  law.support_spread = o.optionalNumber("support-spread").value_or(law.support_spread);
  requireRange("support-spread", law.support_spread, 0.0, 0.8, "");
  law.spread_window = o.optionalNumber("spread-window").value_or(law.spread_window);
  requireRange("spread-window", law.spread_window, 2.0, 600.0, "s");
  law.spread_prior = o.optionalNumber("spread-prior").value_or(law.spread_prior);
  requireRange("spread-prior", law.spread_prior, 1e-3, 10.0, "");
  if (const auto v = o.optionalText("contact-offset")) {
    if (*v != "yes" && *v != "no") throw UsageError("--contact-offset: must be yes or no");
    law.contact_offset = *v == "yes";
  }
  if (const std::string bad = law.validate(); !bad.empty()) throw UsageError("--" + bad);
  PushPlanner planner(body, replannerOptions());
  return {std::move(body), std::move(table), std::move(world), seed, law, std::move(planner)};
}

std::optional<std::uint64_t> optionalSeed(const Options& o) {
  const auto s = o.optionalNumber("seed");
  if (!s) return std::nullopt;
  if (!(*s >= 0 && *s == std::floor(*s) && *s < 9e15))
    throw UsageError("--seed: must be a whole number >= 0");
  return static_cast<std::uint64_t>(*s);
}

SupervisorParams readSupervisorParams(const Options& o) {
  SupervisorParams s;
  const double k = o.optionalNumber("near-miss-loops").value_or(s.near_miss_loops);
  if (!(k >= 0 && k <= 100 && k == std::floor(k)))
    throw UsageError("--near-miss-loops: must be a whole number in [0, 100]");
  s.near_miss_loops = static_cast<int>(k);
  return s;
}

int runWorldPush(const std::vector<std::string>& args) {
  const Options o(args, {{"body", true},           {"table", true},
                         {"world", true},          {"start", true},
                         {"goal", true},           {"law", true},
                         {"robot", true},          {"support-friction-scale", true},
                         {"seed", true},           {"max-time", true},
                         {"replan-period", true},  {"loops", true},
                         {"loop-lead-in", true},   {"support-spread", true},
                         {"spread-window", true},  {"spread-prior", true},
                         {"contact-offset", true}, {"near-miss-loops", true},
                         {"trace", true},          {"world-body", true},
                         {"push-log", true},       {"help", false}});
  if (o.has("help")) {
    std::cout << kWorldPushHelp;
    return 0;
  }
  WorldRunInputs in = readWorldRunInputs(o);
  const Body& body = in.body;
  const FeedbackTable& table = in.table;
  WorldConfig& world = in.world;
  if (in.seed) world.seed = *in.seed;
  const auto start = o.optionalList("start", 3);
  if (!start) throw UsageError("missing required option --start (see --help)");
  requirePose("start", *start);
  EpisodeSpec spec;
  spec.goal = o.optionalList("goal", 3).value_or(Eigen::VectorXd(spec.goal));
  requirePose("goal", spec.goal);
  spec.box_start = composePose(spec.goal, *start);
  LawSettings& law = in.law;
  law.replan_period = o.optionalNumber("replan-period").value_or(law.replan_period);
  if (const auto loops = o.optionalText("loops")) {
    if (*loops != "yes" && *loops != "no") throw UsageError("--loops: must be yes or no");
    law.allow_loops = *loops == "yes";
  }
  if (const std::string bad = law.validate(); !bad.empty()) throw UsageError("--" + bad);
  spec.time_limit = o.optionalNumber("max-time").value_or(spec.time_limit);
  requireRange("max-time", spec.time_limit, 1.0, kMaxDuration, "s");
  spec.disturbances = parseDisturbances(o.optionalText("support-friction-scale").value_or(""));
  const SupervisorParams supervisor = readSupervisorParams(o);
  if (const auto robot = o.optionalList("robot", 3)) {
    requirePose("robot", *robot);
    spec.robot_start = *robot;
  } else {
    spec.robot_start = robotStartBehind(body, table, supervisor, spec.box_start);
  }
  const PushPlanner& planner = in.planner;
  if (const auto file = o.optionalText("world-body")) spec.world_body = Body::fromYamlFile(*file);
  // The world's box frame -> --body's frame on the same footprint.
  const Eigen::Vector3d frame_shift =
      spec.world_body ? composePose(Eigen::Vector3d(spec.world_body->footprintCentre().x(),
                                                    spec.world_body->footprintCentre().y(), 0.0),
                                    Eigen::Vector3d(-body.footprintCentre().x(),
                                                    -body.footprintCentre().y(), 0.0))
                      : Eigen::Vector3d::Zero();

  std::unique_ptr<AtomicFile> trace;
  if (const auto path = o.optionalText("trace")) {
    trace = std::make_unique<AtomicFile>(*path);
    trace->stream() << "t,x,y,theta,tracked_x,tracked_y,tracked_theta,robot_x,robot_y,robot_theta,"
                       "phase,phi,law,friction_excess,touch,support_spread,tip_x,tip_y\n";
  }
  std::unique_ptr<AtomicFile> tip_log, pose_log, tracked_log;
  if (const auto dir = o.optionalText("push-log")) {
    makeDirectory(*dir);
    tip_log = std::make_unique<AtomicFile>(*dir + "/tip.csv");
    pose_log = std::make_unique<AtomicFile>(*dir + "/poses.csv");
    tracked_log = std::make_unique<AtomicFile>(*dir + "/tracked_poses.csv");
    tip_log->stream() << "t,x,y\n";
    pose_log->stream() << "t,x,y,theta\n";
    tracked_log->stream() << "t,x,y,theta\n";
  }
  EpisodeOptions eo;
  double next_progress = 10.0;
  eo.on_tick = [&](const EpisodeSample& s) {
    const Eigen::Vector3d box = composePose(s.box, frame_shift);
    if (trace) {
      std::ostream& f = trace->stream();
      f << csvNumber(s.t);
      for (const Eigen::Vector3d* v : {&box, &s.tracked, &s.robot})
        for (int i = 0; i < 3; ++i) f << ',' << csvNumber((*v)(i));
      f << ',' << phaseName(s.phase) << ',' << csvNumber(s.phi) << ',' << s.law << ','
        << csvNumber(s.friction_excess) << ',' << s.pusher_touches << ','
        << csvNumber(s.support_spread) << ',' << csvNumber(s.tip.x()) << ',' << csvNumber(s.tip.y())
        << '\n';
    }
    if (tip_log) {
      tip_log->stream() << csvNumber(s.t) << ',' << csvNumber(s.tip.x()) << ','
                        << csvNumber(s.tip.y()) << '\n';
      pose_log->stream() << csvNumber(s.t) << ',' << csvNumber(box.x()) << ',' << csvNumber(box.y())
                         << ',' << csvNumber(box.z()) << '\n';
      // The tracker's matched poses only (as identify --bag takes them from box_state).
      if (s.tracked_matched)
        tracked_log->stream() << csvNumber(s.t) << ',' << csvNumber(s.tracked.x()) << ','
                              << csvNumber(s.tracked.y()) << ',' << csvNumber(s.tracked.z())
                              << '\n';
    }
    if (s.t >= next_progress) {
      std::fprintf(stderr, "world-push: t %.0f s, %s, %s\n", s.t, phaseName(s.phase),
                   s.law.c_str());
      next_progress += 10.0;
    }
  };
  EpisodeResult r = runEpisode(body, table, world, planner, law, supervisor, spec, eo);
  // The error of --body's frame on the box (the world's is the world body's, its centre of mass).
  r.error = composePose(r.error, frame_shift);
  if (trace) trace->commit();
  if (tip_log) {
    tip_log->commit();
    pose_log->commit();
    tracked_log->commit();
  }
  // The heading modulo the footprint's symmetry, as the campaign judges (campaign.h's judge()).
  const EpisodeDraw as_given{};
  const bool reached = judge(as_given, r, body).delivered;
  std::cout << "{\"reached\": " << (reached ? "true" : "false") << ", \"final_error\": ["
            << jsonNumber(r.error.x()) << ", " << jsonNumber(r.error.y()) << ", "
            << jsonNumber(r.error.z()) << "], \"time\": " << jsonNumber(r.time)
            << ", \"push_time\": " << jsonNumber(r.push_time)
            << ", \"path_length\": " << jsonNumber(r.path_length)
            << ", \"phase\": " << jsonString(phaseName(r.phase))
            << ", \"reason\": " << jsonString(r.reason) << ", \"law\": " << jsonString(r.final_law)
            << ", \"max_tracking_error\": " << jsonNumber(r.max_tracking_error)
            << ", \"bumper_steps\": " << r.bumper_steps << "}" << std::endl;
  return r.refused ? 1 : 0;
}

}  // namespace cli
}  // namespace point_push
