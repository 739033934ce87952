// point_push identify: a body's support friction from a logged push (identify/), from CSV logs or
// from bags the system recorded (rosbag's C++ API, no master).
#include <geometry_msgs/PoseStamped.h>
#include <point_push/BoxState.h>
#include <ros/exception.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

#include "bag_tf.h"
#include "cli.h"
#include "commands.h"
#include "point_push/identify/friction_identification.h"
#include "point_push/mechanics/pusher.h"
#include "point_push/ros/conversions.h"
#include "point_push/util/files.h"

namespace point_push {
namespace cli {
namespace {

const char* kIdentifyHelp =
    "usage: point_push identify --body B.yaml --pusher-path P.csv --poses Q.csv --out OUT.yaml\n"
    "       point_push identify --body B.yaml --bag B.bag [--box-topic T] [--frame F]\n"
    "                           [--base-frame F] [--tip X,Y] --out OUT.yaml\n"
    "                           [--pusher-radius R] [--window T] [--sample-period DT]\n"
    "                           [--contact-friction MU] [--fit-contact-friction]\n"
    "                           [--holdout F] [--penetration-tolerance D] [--max-iterations N]\n"
    "                           [--plot DIR]\n"
    "\n"
    "Fits the support friction of the body file B.yaml (the nominal: mass, inertia, footprint,\n"
    "supports and their normal loads are kept) to a logged push: P.csv the pusher tip's centre\n"
    "(header t,x,y), Q.csv the object's pose (header t,x,y,theta: the body file's body frame,\n"
    "its centre of mass, in the world frame), on the same clock; several pushes as "
    "comma-separated\n"
    "lists of equal length (pushes on two faces tell the centre of friction in both directions,\n"
    "one face's mostly across its push). Each log is cut into windows of\n"
    "T s; each window in which the tip starts within 3 mm of the body and the object moves is\n"
    "replayed from the measured pose at its start (simulate --pusher-path's contact dynamics)\n"
    "and compared with the measured poses every DT. Ceres minimises that error over the friction\n"
    "distribution mu_i N_i ~ (mu_i N_i)_nominal exp(a x + b y + c x y + d (x^2 + y^2)) (x, y\n"
    "over the footprint's half sides; a term constant over the supports is left out) and, with\n"
    "--fit-contact-friction, the tip's friction mu_c. A quasi-static push does not tell the\n"
    "mass, the inertia or the friction's overall scale: they stay the body file's.\n"
    "Writes OUT.yaml (the body with per-support mu) and prints one JSON line:\n"
    "{\"parameters\": {name: {\"value\": .., \"sigma\": ..}}, \"contact_friction\": {..} (if "
    "fitted),\n"
    " \"friction_centre\": [x, y], \"friction_centre_sigma\": [..], \"nominal_friction_centre\":\n"
    " [..], \"windows\": n, \"held_out\": k, \"recording_turns\": [rad], \"windows_skipped\": ..,\n"
    " \"windows_refused\": .., \"fit_error_before\": [m, rad], \"fit_error_after\": [..],\n"
    " \"holdout_error_before\": [..], \"holdout_error_after\": [..], \"iterations\": ..,\n"
    " \"pusher_logs\": [{..}], \"pose_logs\": [{..}]}\n"
    "recording_turns: each push's box frame turned by a multiple of the footprint's symmetry (a\n"
    "laser tracker's frame of a square box is one of four), as the first push's fit predicts it\n"
    "best. The errors are the medians over the windows of the position and heading error at a\n"
    "window's end; sigma the standard deviations from the Gauss-Newton Hessian. Progress on\n"
    "stderr. Bad\n"
    "input (unsorted times, NaN, logs that do not overlap, a body without friction): exit 2,\n"
    "nothing written.\n"
    "\n"
    "  --body B.yaml             the nominal body (required)\n"
    "  --pusher-path P.csv       the tip's log (required)\n"
    "  --poses Q.csv             the object's log (required)\n"
    "  --out OUT.yaml            the identified body (required)\n"
    "  --pusher-radius R         [m] of the round tip (default 0)\n"
    "  --window T                [s] replay window (default 1)\n"
    "  --sample-period DT        [s] poses compared this often (default 0.1)\n"
    "  --contact-friction MU     the tip's mu_c, or the fit's start (default inf: it sticks;\n"
    "                            0.5 as the start of --fit-contact-friction)\n"
    "  --fit-contact-friction    fit mu_c too (a push that never slides cannot tell it: a huge\n"
    "                            sigma says so)\n"
    "  --holdout F               the last fraction F of each push's windows is not fitted, and\n"
    "                            scored\n"
    "                            apart (default 0)\n"
    "  --penetration-tolerance D [m] a tip starting up to D inside is taken as touching\n"
    "                            (default 0.001); a window starting deeper is left out, counted\n"
    "  --max-iterations N        Levenberg-Marquardt iterations (default 30)\n"
    "  --turn-search             several pushes of a box with a symmetric footprint: fit each\n"
    "                            combination of their frames' turns by the symmetry, keep the\n"
    "                            best (a tracker may call another face x in each push; the\n"
    "                            default with --bag)\n"
    "  --same-frame              no turn search with --bag: the poses are of one frame\n"
    "  --plot DIR                windows.csv (measured, nominal and identified poses of every\n"
    "                            window) and identify.png there\n"
    "\n"
    "From the robot's own recordings (launch/record_push_bag.launch; several bags "
    "comma-separated):\n"
    "  --bag B.bag               the object's poses from --box-topic, the tip from the bag's tf\n"
    "  --box-topic T             point_push/BoxState (the tracker's: TRACKING and matched poses\n"
    "                            only) or geometry_msgs/PoseStamped (e.g. /ground_truth/box_pose)\n"
    "                            (default /box_state)\n"
    "  --frame F                 the fixed frame the poses are in (default odom); others refused\n"
    "  --base-frame F            the robot's frame in tf (default base_link)\n"
    "  --tip X,Y                 the tip's centre in --base-frame [m] (default 0.215,0: the\n"
    "                            simulated robot's)\n"
    "  --tip-frame F             the tip's centre is the origin of tf frame F instead (the sim\n"
    "                            node's pusher_tip: where the spring mount holds it)\n";

// [bytes] a log file: 64 MiB is hours of a 250 Hz motion-capture log.
constexpr std::size_t kMaxLogFileBytes = std::size_t{64} << 20;

// [bytes] a bag: 4 GiB, hours of scans and tf.
constexpr std::size_t kMaxBagBytes = std::size_t{4} << 30;

void checkLog(const std::string& option, const std::string& path) {
  try {
    checkInputFile(path, option == "bag" ? kMaxBagBytes : kMaxLogFileBytes);
  } catch (const FileError& e) {
    throw UsageError("--" + option + ": " + e.what());
  }
}

// One push from a bag: the poses on box_topic in `frame`, the tip at each pose's stamp from tf.
// Writes the logs' reports (no cleaning needed: a bag has no repeated lines; a pose without a
// transform at its stamp is left out, counted in `repeats`).
PushRecording readBag(const std::string& path, const std::string& box_topic,
                      const std::string& frame, const std::string& base_frame,
                      const Eigen::Vector2d& tip_offset, PathLogReport& tip_log,
                      PathLogReport& pose_log) {
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw UsageError(path + ": cannot be read as a bag (" + e.what() + ")");
  }
  std::vector<double> t;
  std::vector<Eigen::Vector3d> poses;
  std::vector<Eigen::Vector2d> tips;
  try {
    rosbag::View view(bag, rosbag::TopicQuery(box_topic));
    if (view.size() == 0) throw UsageError(path + ": no messages on topic " + box_topic);
    const std::unique_ptr<tf2::BufferCore> tf_history =
        bagTransforms(bag, view, path, "the tip (--tip-frame, --base-frame)");
    tf2::BufferCore& tf = *tf_history;
    int other_frames = 0, no_transform = 0;
    for (const rosbag::MessageInstance& m : view) {
      std_msgs::Header header;
      Eigen::Vector3d pose;
      if (const auto s = m.instantiate<point_push::BoxState>()) {
        if (s->status != point_push::BoxState::TRACKING || !s->matched) continue;
        header = s->header;
        pose = {s->pose.x, s->pose.y, s->pose.theta};
      } else if (const auto p = m.instantiate<geometry_msgs::PoseStamped>()) {
        header = p->header;
        pose = {p->pose.position.x, p->pose.position.y, quaternionToYaw(p->pose.orientation)};
      } else {
        throw UsageError(path + ": " + box_topic + " holds " + m.getDataType() +
                         ", not point_push/BoxState or geometry_msgs/PoseStamped");
      }
      if (header.frame_id != frame) {
        ++other_frames;
        continue;
      }
      Eigen::Vector2d tip;
      try {
        const auto b = tf.lookupTransform(frame, base_frame, header.stamp).transform;
        const double yaw = quaternionToYaw(b.rotation), c = std::cos(yaw), sn = std::sin(yaw);
        tip = {b.translation.x + c * tip_offset.x() - sn * tip_offset.y(),
               b.translation.y + sn * tip_offset.x() + c * tip_offset.y()};
      } catch (const tf2::TransformException&) {
        ++no_transform;
        continue;
      }
      const double stamp = header.stamp.toSec();
      if (!t.empty() && !(stamp > t.back())) continue;  // a repeated stamp: the first is kept
      t.push_back(stamp);
      poses.push_back(pose);
      tips.push_back(tip);
    }
    std::ostringstream left_out;
    left_out << other_frames << " poses not in frame " << frame << " and " << no_transform
             << " without a transform " << frame << " -> " << base_frame << " at their stamp";
    if (t.size() < 2)
      throw UsageError(path + ": fewer than 2 poses on " + box_topic + " in frame " + frame +
                       " with the tip in tf (" + left_out.str() + ")");
    if (other_frames > 0 || no_transform > 0)
      std::cerr << "point_push identify: " << path << ": " << left_out.str() << ", left out\n";
  } catch (const ros::Exception& e) {
    throw UsageError(path + ": corrupted bag (" + e.what() + ")");
  }
  tip_log.samples = pose_log.samples = static_cast<int>(t.size());
  for (size_t i = 1; i < t.size(); ++i)
    if (t[i] - t[i - 1] > pose_log.largest_gap)
      pose_log.largest_gap = tip_log.largest_gap = t[i] - t[i - 1],
      pose_log.largest_gap_time = tip_log.largest_gap_time = t[i - 1];
  return {PusherPath(t, tips), PoseLog(t, poses)};
}

std::string logJson(const PathLogReport& r) {
  std::ostringstream os;
  os << "{\"samples\": " << r.samples << ", \"duplicates\": " << r.duplicates
     << ", \"repeats\": " << r.repeats << ", \"largest_gap\": " << jsonNumber(r.largest_gap)
     << ", \"largest_gap_time\": " << jsonNumber(r.largest_gap_time) << "}";
  return os.str();
}

// "a.csv,b.csv" -> its files (none empty).
std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) throw UsageError("an empty file name in '" + text + "'");
    out.push_back(item);
  }
  if (out.empty()) throw UsageError("no file given");
  return out;
}

std::string pairJson(const Eigen::Vector2d& v) {
  return "[" + jsonNumber(v.x()) + ", " + jsonNumber(v.y()) + "]";
}

// Every window's poses as the fit compared them: measured, nominal body's and identified body's.
void writeWindows(const std::string& dir, const IdentifyResult& r, const IdentifyParams& p) {
  makeDirectory(dir);
  AtomicFile f(dir + "/windows.csv");
  f.stream()
      << "window,recording,held_out,t,measured_x,measured_y,measured_theta,nominal_x,nominal_y,"
         "nominal_theta,identified_x,identified_y,identified_theta\n";
  for (size_t w = 0; w < r.before.size(); ++w) {
    const double t0 = r.before[w].start;
    const auto& before = r.before[w].predicted;
    const auto& after = r.after[w].predicted;
    const Eigen::Vector3d& s = r.before[w].start_pose;
    const int k_max = static_cast<int>(before.size());
    const std::string head = std::to_string(w) + ',' + std::to_string(r.before[w].recording + 1) +
                             ',' + (r.before[w].held_out ? "1" : "0") + ',';
    f.stream() << head << csvNumber(t0) << ',' << s(0) << ',' << s(1) << ',' << s(2) << ',' << s(0)
               << ',' << s(1) << ',' << s(2) << ',' << s(0) << ',' << s(1) << ',' << s(2) << '\n';
    for (int k = 0; k < k_max; ++k) {
      const double t = t0 + (k + 1) * p.window / k_max;
      const Eigen::Vector3d& m = r.before[w].measured[k];
      f.stream() << head << csvNumber(t) << ',' << m(0) << ',' << m(1) << ',' << m(2) << ','
                 << before[k](0) << ',' << before[k](1) << ',' << before[k](2) << ',' << after[k](0)
                 << ',' << after[k](1) << ',' << after[k](2) << '\n';
    }
  }
  f.commit();
}

}  // namespace

int runIdentify(const std::vector<std::string>& args) {
  const Options o(args, {{"body", true},
                         {"pusher-path", true},
                         {"poses", true},
                         {"out", true},
                         {"pusher-radius", true},
                         {"window", true},
                         {"sample-period", true},
                         {"contact-friction", true},
                         {"fit-contact-friction", false},
                         {"holdout", true},
                         {"penetration-tolerance", true},
                         {"max-iterations", true},
                         {"plot", true},
                         {"bag", true},
                         {"box-topic", true},
                         {"frame", true},
                         {"base-frame", true},
                         {"tip", true},
                         {"tip-frame", true},
                         {"same-frame", false},
                         {"turn-search", false},
                         {"help", false}});
  if (o.has("help")) {
    std::cout << kIdentifyHelp;
    return 0;
  }
  const Body nominal = Body::fromYamlFile(o.text("body"));
  const std::string out = o.text("out");
  IdentifyParams p;
  p.pusher_radius = o.optionalNumber("pusher-radius").value_or(0.0);
  requireRange("pusher-radius", p.pusher_radius, 0.0, 100.0, "m");
  p.window = o.optionalNumber("window").value_or(1.0);
  requireRange("window", p.window, 0.05, 60.0, "s");
  p.sample_period = o.optionalNumber("sample-period").value_or(0.1);
  requireRange("sample-period", p.sample_period, 1e-3, p.window, "s");
  p.fit_contact_friction = o.has("fit-contact-friction");
  const auto mu_c = o.optionalNumber("contact-friction", true);
  if (mu_c) requireNonNegative("contact-friction", *mu_c);
  p.contact_friction =
      mu_c.value_or(p.fit_contact_friction ? 0.5 : std::numeric_limits<double>::infinity());
  if (p.fit_contact_friction && !(p.contact_friction > 0.0 && p.contact_friction <= 10.0))
    throw UsageError("--contact-friction: the fit's start must be in (0, 10]");
  p.holdout = o.optionalNumber("holdout").value_or(0.0);
  if (!(p.holdout >= 0.0 && p.holdout < 1.0))
    throw UsageError("--holdout: must be in [0, 1) (got " + csvNumber(p.holdout) + ")");
  p.penetration_tolerance = o.optionalNumber("penetration-tolerance").value_or(0.001);
  requireRange("penetration-tolerance", p.penetration_tolerance, 0.0, 0.1, "m");
  const double iterations = o.optionalNumber("max-iterations").value_or(30);
  if (!(iterations >= 1 && iterations <= 1000 && iterations == std::floor(iterations)))
    throw UsageError("--max-iterations: a whole number in [1, 1000]");
  p.max_iterations = static_cast<int>(iterations);
  // A bag's poses are a tracker's, whose face naming may differ between recordings; CSV logs are
  // taken to be one frame (motion capture) unless --turn-search.
  p.search_turns = (o.has("bag") || o.has("turn-search")) && !o.has("same-frame");
  if (o.has("turn-search") && o.has("same-frame"))
    throw UsageError("--turn-search does not go with --same-frame");
  const std::optional<std::string> plot = o.optionalText("plot");

  std::vector<PushRecording> recordings;
  std::vector<PathLogReport> tip_logs, pose_logs;
  std::string source;
  if (const auto bags = o.optionalText("bag")) {
    for (const char* csv : {"pusher-path", "poses"})
      if (o.has(csv)) throw UsageError(std::string("--") + csv + " does not go with --bag");
    const std::string topic = o.optionalText("box-topic").value_or("/box_state");
    const std::string frame = o.optionalText("frame").value_or("odom");
    const auto tip_frame = o.optionalText("tip-frame");
    for (const char* other : {"tip", "base-frame"})
      if (tip_frame && o.has(other))
        throw UsageError(std::string("--") + other + " does not go with --tip-frame");
    // With --tip-frame the tip is that frame's origin: the "robot's frame" is the tip's own.
    const std::string base =
        tip_frame ? *tip_frame : o.optionalText("base-frame").value_or("base_link");
    const auto tip = o.optionalList("tip", 2);
    const Eigen::Vector2d offset = tip_frame ? Eigen::Vector2d::Zero()
                                   : tip     ? Eigen::Vector2d((*tip)(0), (*tip)(1))
                                             : Eigen::Vector2d(kDefaultPusherX, 0.0);
    if (!offset.allFinite() || offset.norm() > 10.0)
      throw UsageError("--tip: within 10 m of the robot's frame");
    for (const std::string& b : splitList(*bags)) {
      checkLog("bag", b);
      tip_logs.emplace_back();
      pose_logs.emplace_back();
      recordings.push_back(
          readBag(b, topic, frame, base, offset, tip_logs.back(), pose_logs.back()));
    }
    source = *bags + " (" + topic + ")";
  } else {
    for (const char* ros : {"box-topic", "frame", "base-frame", "tip", "tip-frame"})
      if (o.has(ros)) throw UsageError(std::string("--") + ros + " goes with --bag");
    const std::vector<std::string> tip_files = splitList(o.text("pusher-path"));
    const std::vector<std::string> pose_files = splitList(o.text("poses"));
    if (tip_files.size() != pose_files.size())
      throw UsageError("--pusher-path and --poses: " + std::to_string(tip_files.size()) + " and " +
                       std::to_string(pose_files.size()) + " files: one pose log per pusher log");
    tip_logs.resize(tip_files.size());
    pose_logs.resize(tip_files.size());
    for (size_t i = 0; i < tip_files.size(); ++i) {
      checkLog("pusher-path", tip_files[i]);
      checkLog("poses", pose_files[i]);
      recordings.push_back({PusherPath::fromCsv(tip_files[i], &tip_logs[i]),
                            PoseLog::fromCsv(pose_files[i], &pose_logs[i])});
    }
    source = o.text("pusher-path") + " and " + o.text("poses");
  }

  const IdentifyResult r = identifyFriction(nominal, recordings, p, [](const std::string& line) {
    std::cerr << "point_push " << line << "\n";
  });
  if (r.windows_refused > 0)
    std::cerr << "point_push identify: " << r.windows_refused
              << " window(s) left out: " << r.first_refusal << "\n";

  std::ostringstream comment;
  comment << "Identified by point_push identify from " << source << "\n(nominal: " << o.text("body")
          << "). The support friction reshaped; mass,"
          << " inertia and the\nfriction's overall scale are the nominal's.";
  if (r.contact_friction) comment << "\nThe tip's contact friction mu_c: " << *r.contact_friction;
  AtomicFile yaml(out);
  yaml.stream() << bodyYaml(r.body, comment.str());
  if (plot) {
    writeWindows(*plot, r, p);
    runPlotScript("plot_identify.py", *plot);
  }
  yaml.commit();

  int held = 0;
  for (const auto& w : r.before) held += w.held_out;
  std::ostringstream js;
  js << "{\"parameters\": {";
  for (size_t k = 0; k < r.names.size(); ++k)
    js << (k ? ", " : "") << jsonString(r.names[k]) << ": {\"value\": " << jsonNumber(r.shape[k])
       << ", \"sigma\": " << jsonNumber(r.shape_sigma[k]) << "}";
  js << "}";
  if (r.contact_friction)
    js << ", \"contact_friction\": {\"value\": " << jsonNumber(*r.contact_friction)
       << ", \"sigma\": " << jsonNumber(*r.contact_friction_sigma) << "}";
  js << ", \"friction_centre\": " << pairJson(r.friction_centre)
     << ", \"friction_centre_sigma\": " << pairJson(r.friction_centre_sigma)
     << ", \"nominal_friction_centre\": " << pairJson(r.nominal_friction_centre)
     << ", \"windows\": " << r.before.size() << ", \"held_out\": " << held
     << ", \"recording_turns\": [";
  for (size_t i = 0; i < r.recording_turns.size(); ++i)
    js << (i ? ", " : "") << jsonNumber(r.recording_turns[i]);
  js << "]"
     << ", \"windows_skipped\": " << r.windows_skipped
     << ", \"windows_refused\": " << r.windows_refused
     << ", \"fit_error_before\": " << pairJson(medianWindowError(r.before, false))
     << ", \"fit_error_after\": " << pairJson(medianWindowError(r.after, false))
     << ", \"holdout_error_before\": " << pairJson(medianWindowError(r.before, true))
     << ", \"holdout_error_after\": " << pairJson(medianWindowError(r.after, true))
     << ", \"iterations\": " << r.iterations;
  for (const auto* logs : {&tip_logs, &pose_logs}) {
    js << (logs == &tip_logs ? ", \"pusher_logs\": [" : "], \"pose_logs\": [");
    for (size_t i = 0; i < logs->size(); ++i) js << (i ? ", " : "") << logJson((*logs)[i]);
  }
  js << "]}";
  std::cout << js.str() << std::endl;
  return 0;
}

}  // namespace cli
}  // namespace point_push
