// point_push campaign: randomized episodes in the physics world (campaign/campaign.h), one JSON
// line each and a summary line last.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "cli.h"
#include "commands.h"
#include "point_push/campaign/campaign.h"

namespace point_push {
namespace cli {
namespace {

const char* kCampaignHelp =
    "usage: point_push campaign --body B.yaml --table T.table --world W.yaml [--episodes N]\n"
    "                           [--seed S] [--law table|replan|adaptive] [--out DIR]\n"
    "                           [--time-limit T] [--only I,J,..] [--loop-lead-in L]\n"
    "                           [--near-miss-loops K] [--support-spread S] [--spread-window W]\n"
    "                           [--spread-prior P]\n"
    "\n"
    "Randomized pushes in the physics world (MuJoCo, the simulated laser, the box tracker, the\n"
    "supervisor and the law; as world-push, deterministic and faster than real time). Each\n"
    "episode draws, from the seed and its index: the box's start and goal (0.8-2.5 m apart, "
    "within\n"
    "+-2 m of the room's centre, any headings), the robot's start (anywhere in the room at least\n"
    "0.5 m from the box, any heading), the box's hidden mass (x U(0.7, 1.3)) and each support's\n"
    "friction (x U(0.7, 1.3)) — the controller knows only the nominal body — and with\n"
    "probability 1/2 one side's friction raised by U(25, 100) %, temporarily (2-6 s into the "
    "push)\n"
    "or throughout. The room: walls at +-6 m (the world file's walls are replaced).\n"
    "\n"
    "Prints one JSON line per episode and a summary line last:\n"
    "{\"episodes\": N, \"delivered\": k, \"rate\": .., \"median_error\": [m], \"p95_error\": [m],\n"
    " \"median_time\": [s], \"median_path_length\": [m], \"contact_losses\": ..,\n"
    " \"drive_without_contact\": .., \"robot_box_collisions\": ..}\n"
    "Delivered: the true final error within 0.05 m and 0.1 rad, the heading modulo the "
    "footprint's\n"
    "symmetry (pi/2 for a square box: the laser cannot tell its faces apart; heading_error in the\n"
    "episode lines, final_error the raw one). drive_without_contact: episodes\n"
    "that pushed for more than 0.3 s with the tip off the box; robot_box_collisions: episodes in\n"
    "which the robot's body (not the tip) touched the box; contact_losses: episodes with a lost\n"
    "contact (the supervisor re-approached: recontacts, in the episode lines with bumper_steps "
    "and\n"
    "realignments). The medians and the p95 are over every episode. Progress on stderr. The\n"
    "robot finds the box by the supervisor's search turn (0.2 rad/s); the approach goes round the\n"
    "box and the room's walls.\n"
    "\n"
    "  --episodes N       default 100\n"
    "  --seed S           default 1; episode i is the same in every campaign of seed S\n"
    "  --law L            default adaptive (the controller's)\n"
    "  --out DIR          per-episode paths (episode_NNN.csv every 0.1 s: t, box and robot poses,\n"
    "                     phase, the law's pushing angle phi, the law in use, its friction\n"
    "                     estimate), summary.json and campaign.png (paths coloured by outcome)\n"
    "  --time-limit T     [s] simulated, per episode (default 240)\n"
    "  --only I,J,..      run only these episodes (the JSON's 0-based \"episode\" numbers, each\n"
    "                     below --episodes): a missed episode rerun alone, as in the campaign\n"
    "  --loop-lead-in L   [m] as world-push's (default 0, the node's)\n"
    "  --near-miss-loops K  as world-push's (default 0, the node's)\n"
    "  --support-spread S, --spread-window W, --spread-prior P, --contact-offset yes|no  as\n"
    "                     world-push's\n";

std::string vec(const Eigen::Vector3d& v) {
  return "[" + jsonNumber(v.x()) + ", " + jsonNumber(v.y()) + ", " + jsonNumber(v.z()) + "]";
}

std::string episodeJson(const EpisodeOutcome& o) {
  const EpisodeDraw& d = o.draw;
  const EpisodeResult& r = o.result;
  std::ostringstream s;
  s << "{\"episode\": " << d.index << ", \"box_start\": " << vec(d.spec.box_start)
    << ", \"goal\": " << vec(d.spec.goal) << ", \"robot_start\": " << vec(d.spec.robot_start)
    << ", \"mass_scale\": " << jsonNumber(d.mass_scale) << ", \"mu_scales\": [";
  for (size_t i = 0; i < d.mu_scales.size(); ++i)
    s << (i ? ", " : "") << jsonNumber(d.mu_scales[i]);
  s << "], \"disturbance\": ";
  if (d.disturbed_side == 0)
    s << "null";
  else
    s << "{\"side\": " << (d.disturbed_side > 0 ? "\"+y\"" : "\"-y\"")
      << ", \"level\": " << jsonNumber(d.disturbance_level)
      << ", \"temporary\": " << (d.temporary ? "true" : "false") << "}";
  s << ", \"delivered\": " << (o.delivered ? "true" : "false")
    << ", \"final_error\": " << vec(r.error)
    << ", \"heading_error\": " << jsonNumber(o.heading_error)
    << ", \"time\": " << jsonNumber(r.time) << ", \"path_length\": " << jsonNumber(r.path_length)
    << ", \"phase\": " << jsonString(phaseName(r.phase)) << ", \"reason\": " << jsonString(r.reason)
    << ", \"law\": " << jsonString(r.final_law)
    << ", \"contact_lost\": " << (o.contact_lost ? "true" : "false")
    << ", \"drove_without_contact\": " << (o.drove_without_contact ? "true" : "false")
    << ", \"robot_box_collision\": " << (o.robot_box_collision ? "true" : "false")
    << ", \"bumper_steps\": " << o.result.bumper_steps
    << ", \"approach_bumper_steps\": " << o.result.approach_bumper_steps
    << ", \"recontacts\": " << o.result.recontacts
    << ", \"realignments\": " << o.result.realignments << "}";
  return s.str();
}

std::string summaryJson(const CampaignSummary& s) {
  std::ostringstream o;
  o << "{\"episodes\": " << s.episodes << ", \"delivered\": " << s.delivered
    << ", \"rate\": " << jsonNumber(s.rate) << ", \"median_error\": " << jsonNumber(s.median_error)
    << ", \"p95_error\": " << jsonNumber(s.p95_error)
    << ", \"median_time\": " << jsonNumber(s.median_time)
    << ", \"median_path_length\": " << jsonNumber(s.median_path_length)
    << ", \"contact_losses\": " << s.contact_losses
    << ", \"drive_without_contact\": " << s.drive_without_contact
    << ", \"robot_box_collisions\": " << s.robot_box_collisions << "}";
  return o.str();
}

}  // namespace

int runCampaign(const std::vector<std::string>& args) {
  const Options o(args, {{"body", true},
                         {"table", true},
                         {"world", true},
                         {"episodes", true},
                         {"seed", true},
                         {"law", true},
                         {"out", true},
                         {"time-limit", true},
                         {"only", true},
                         {"loop-lead-in", true},
                         {"support-spread", true},
                         {"spread-window", true},
                         {"spread-prior", true},
                         {"contact-offset", true},
                         {"near-miss-loops", true},
                         {"help", false}});
  if (o.has("help")) {
    std::cout << kCampaignHelp;
    return 0;
  }
  WorldRunInputs in = readWorldRunInputs(o);
  const Body& body = in.body;
  const FeedbackTable& table = in.table;
  WorldConfig& world = in.world;
  const LawSettings& law = in.law;
  const PushPlanner& planner = in.planner;
  CampaignParams params;
  const double episodes = o.optionalNumber("episodes").value_or(params.episodes);
  if (!(episodes >= 1 && episodes <= 100000 && episodes == std::floor(episodes)))
    throw UsageError("--episodes: must be a whole number in [1, 100000]");
  params.episodes = static_cast<int>(episodes);
  params.seed = in.seed.value_or(1);
  params.time_limit = o.optionalNumber("time-limit").value_or(params.time_limit);
  requireRange("time-limit", params.time_limit, 1.0, kMaxDuration, "s");
  // --only: episode i draws from the seed and i alone, so a subset is the campaign's episodes.
  std::vector<int> indices;
  if (const auto only = o.optionalNumbers("only")) {
    for (const double x : *only) {
      if (!(x >= 0 && x < params.episodes && x == std::floor(x)))
        throw UsageError("--only: episode numbers must be whole numbers in [0, --episodes)");
      if (std::find(indices.begin(), indices.end(), static_cast<int>(x)) != indices.end())
        throw UsageError("--only: episode " + std::to_string(static_cast<int>(x)) + " given twice");
      indices.push_back(static_cast<int>(x));
    }
  } else {
    for (int i = 0; i < params.episodes; ++i) indices.push_back(i);
  }
  const std::optional<std::string> out = o.optionalText("out");
  if (out) makeDirectory(*out);
  world.walls = campaignRoom(params);
  const SupervisorParams supervisor = readSupervisorParams(o);

  std::vector<EpisodeOutcome> outcomes;
  const auto began = std::chrono::steady_clock::now();
  const int n = static_cast<int>(indices.size());
  for (int done = 0; done < n; ++done) {
    const int i = indices[done];
    const EpisodeDraw draw = drawEpisode(params, i, body);
    WorldConfig w = world;
    w.seed = draw.seed;
    EpisodeOptions eo;
    std::unique_ptr<AtomicFile> path;
    if (out) {
      char name[32];
      std::snprintf(name, sizeof name, "/episode_%03d.csv", i);
      path = std::make_unique<AtomicFile>(*out + name);
      path->stream() << "t,x,y,theta,robot_x,robot_y,robot_theta,phase,phi,law,friction_excess,"
                        "support_spread\n";
      eo.on_tick = [&, next = 0.0](const EpisodeSample& s) mutable {
        if (s.t < next) return;
        next = s.t + 0.1;
        std::ostream& f = path->stream();
        f << csvNumber(s.t);
        for (const Eigen::Vector3d* v : {&s.box, &s.robot})
          for (int k = 0; k < 3; ++k) f << ',' << csvNumber((*v)(k));
        f << ',' << phaseName(s.phase) << ',' << csvNumber(s.phi) << ',' << s.law << ','
          << csvNumber(s.friction_excess) << ',' << csvNumber(s.support_spread) << '\n';
      };
    }
    const EpisodeResult r = runEpisode(body, table, w, planner, law, supervisor, draw.spec, eo);
    if (path) path->commit();
    outcomes.push_back(judge(draw, r, body));
    std::cout << episodeJson(outcomes.back()) << std::endl;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
    // 1-based progress; the JSON's "episode" (0-based) names it for --only.
    std::fprintf(stderr,
                 "campaign: episode %d/%d (\"episode\": %d) %s (%s), %.0f s elapsed, about %.0f s "
                 "left\n",
                 done + 1, n, i, outcomes.back().delivered ? "delivered" : "missed",
                 r.reason.c_str(), elapsed, elapsed / (done + 1) * (n - done - 1));
  }
  const CampaignSummary summary = summarize(outcomes);
  std::cout << summaryJson(summary) << std::endl;
  if (out) {
    AtomicFile f(*out + "/summary.json");
    f.stream() << summaryJson(summary) << "\n";
    f.commit();
    AtomicFile e(*out + "/episodes.jsonl");
    for (const EpisodeOutcome& x : outcomes) e.stream() << episodeJson(x) << "\n";
    e.commit();
    runPlotScript("plot_campaign.py", *out);
  }
  return 0;
}

}  // namespace cli
}  // namespace point_push
