#include "point_push/campaign/episode.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "point_push/control/adaptive_law.h"
#include "point_push/util/error.h"

namespace point_push {

namespace {

bool finite3(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

std::string EpisodeSpec::validate() const {
  if (!finite3(goal)) return "goal: must be finite";
  if (!finite3(box_start)) return "box_start: must be finite";
  if (!finite3(robot_start)) return "robot_start: must be finite";
  if (!(time_limit > 0.0 && time_limit <= 3600.0)) return "time_limit: must be in (0, 3600] s";
  if (!(search_turn_rate >= 0.0 && search_turn_rate <= 3.0))
    return "search_turn_rate: must be in [0, 3] rad/s";
  if (!(control_period >= 0.005 && control_period <= 0.2))
    return "control_period: must be in [0.005, 0.2] s";
  return "";
}

bool EpisodeResult::delivered(double position, double angle) const {
  return !refused && error.allFinite() && error.head<2>().norm() <= position &&
         std::abs(error.z()) <= angle;
}

Eigen::Vector3d robotStartBehind(const Body& body, const FeedbackTable& table,
                                 const SupervisorParams& supervisor, const Eigen::Vector3d& box,
                                 double distance) {
  const Eigen::Vector3d pre = PushSupervisor(body, table, supervisor).preContactPose(box);
  return pre - distance * Eigen::Vector3d(std::cos(pre.z()), std::sin(pre.z()), 0.0);
}

std::vector<Obstacle> mapOf(const std::vector<Wall>& walls) {
  std::vector<Obstacle> map;
  for (const Wall& w : walls) map.push_back({w.center, w.size, w.yaw});
  return map;
}

std::string lawInUse(const PushLaw* law, const std::string& fallback) {
  if (const auto* adaptive = dynamic_cast<const AdaptiveLaw*>(law))
    return "adaptive: " + adaptive->status().phase;
  return law ? law->name() : fallback;
}

EpisodeResult runEpisode(const Body& body, const FeedbackTable& table,
                         const WorldConfig& world_config, const PushPlanner& planner,
                         const LawSettings& law, const SupervisorParams& supervisor_params,
                         const EpisodeSpec& spec, const EpisodeOptions& options) {
  if (const std::string bad = spec.validate(); !bad.empty()) throw SimError("episode: " + bad);
  for (const FrictionDisturbance& d : spec.disturbances)
    if (const std::string bad = d.validate(body.supports().size()); !bad.empty())
      throw SimError("episode: disturbance: " + bad);
  WorldConfig config = world_config;
  config.box_start = spec.box_start;
  config.robot_start = spec.robot_start;
  // The same box as the controller's, its centre of mass possibly elsewhere.
  if (spec.world_body && !spec.world_body->sameShapeAs(body))
    throw SimError(
        "episode: world_body: must have the controller's footprint and contact (about the "
        "footprint's centre)");
  World world(spec.world_body ? *spec.world_body : body, config);
  KnockScript knocks(spec.knocks);
  BoxTracker tracker{BoxTrackerParams{}};
  // The robot knows its room: the approach goes round the world's walls (as the node's
  // ~map_file), with the world's bumper radius.
  SupervisorParams params = supervisor_params;
  params.map = mapOf(config.walls);
  params.robot_radius = config.robot.radius;
  params.search_turn_rate = spec.search_turn_rate;
  PushSupervisor supervisor(body, table, params, makeLawFactory(law, planner, table, params.push));

  EpisodeResult r;
  SupervisorInput in;
  bool started = false;
  double start_time = 0.0, push_start = -1.0;
  const double dt = world.timestep();
  const long scan_every = std::max(1L, std::lround(1.0 / (config.laser.spec.rate * dt))),
             control_every = std::max(1L, std::lround(spec.control_period / dt));
  Eigen::Vector3d last_robot = world.robotPose();
  const std::string fallback = law.law;
  double off_the_box = 0.0;  // [s] of the current push stretch with the tip off the box
  std::optional<Eigen::Vector3d> last_stamp_laser;  // a swept scan's: the laser at its stamp
  double matched_time = -1.0;  // [s] the last scan whose box the tracker matched
  for (long k = 1; k * dt <= spec.time_limit; ++k) {
    world.step();
    knocks.update(world);
    if (world.bumperTouchesBox()) {
      ++r.bumper_steps;
      r.approach_bumper_steps += r.phase != PushPhase::PUSH;
    }
    if (r.phase == PushPhase::PUSH && !world.pusherTouchesBox()) {
      off_the_box += dt;
      r.max_push_without_contact = std::max(r.max_push_without_contact, off_the_box);
    } else {
      off_the_box = 0.0;
    }
    const double t = world.time();
    if (push_start >= 0.0 && !spec.disturbances.empty())
      world.applyFrictionDisturbances(spec.disturbances, t - push_start);
    if (k % scan_every == 0) {
      Scan scan = world.scan();
      // With a swept laser, the laser's pose at the stamp and its motion over the sweep (perfect
      // odometry), as the node takes them from tf.
      const Eigen::Vector3d laser = world.laserPoseAt(scan.stamp);
      if (scan.time_increment > 0.0) {
        scan.sensor_velocity = sensorVelocity(laser, world.laserPose(), t - scan.stamp);
        if (last_stamp_laser) scan.sensor_motion = sensorMotion(*last_stamp_laser, laser);
        last_stamp_laser = laser;
      }
      const TrackEstimate e = tracker.update(scan);
      in.box_lost = e.status == TrackStatus::LOST;
      if (e.status == TrackStatus::TRACKING && e.has_pose) {
        // Scan frame -> odom through the laser's pose (perfect odometry), as tf2 does in the node.
        in.box = composePose(laser, e.pose);
        in.box_stamp = t;
        in.have_box = true;
        r.max_tracking_error =
            std::max(r.max_tracking_error, (in.box.head<2>() - world.boxPose().head<2>()).norm());
        // The node feeds the law the matched poses (box_state: TRACKING and matched).
        if (e.matched) supervisor.observe(t, in.box), matched_time = t;
      }
    }
    if (k % control_every != 0) continue;
    in.time = t;
    in.robot = world.robotPose();
    r.path_length += (in.robot.head<2>() - last_robot.head<2>()).norm();
    last_robot = in.robot;
    if (!started) {
      // Without a search turn the robot stands until the tracker has the box; with one, the
      // supervisor turns it (SEARCH).
      if (!in.have_box && spec.search_turn_rate == 0.0) continue;
      const std::string refused = supervisor.start(spec.goal, in);
      if (!refused.empty()) {
        r.refused = true;
        r.reason = refused;
        r.error = poseInGoalFrame(world.boxPose(), spec.goal);
        return r;
      }
      started = true;
      start_time = t;
    }
    const SupervisorOutput out = supervisor.update(in);
    if (out.phase == PushPhase::PUSH && push_start < 0.0) push_start = t;
    EpisodeSample sample;
    sample.t = t;
    sample.box = world.boxPose();
    sample.tracked = in.box;
    sample.tracked_matched = matched_time == in.box_stamp && in.have_box;
    sample.robot = in.robot;
    sample.phase = out.phase;
    sample.phi = out.phi;
    sample.law = lawInUse(supervisor.law(), fallback);
    if (const auto* adaptive = dynamic_cast<const AdaptiveLaw*>(supervisor.law())) {
      const AdaptiveLawStatus st = adaptive->status();
      sample.friction_excess = st.estimate;
      sample.support_spread = st.spread;
    }
    sample.pusher_touches = world.pusherTouchesBox();
    sample.tip = world.pusherTip();
    if (options.on_tick) options.on_tick(sample);
    r.phase = out.phase;
    r.recontacts = out.recontacts;
    r.realignments = out.realignments;
    r.final_law = sample.law;
    if (options.keep_samples) r.samples.push_back(std::move(sample));
    world.command(out.command.v, out.command.omega);
    if (out.phase == PushPhase::DONE || out.phase == PushPhase::STOPPED) {
      r.reason = out.reason;
      break;
    }
  }
  if (r.phase != PushPhase::DONE && r.phase != PushPhase::STOPPED)
    r.reason = started ? "time limit" : "no box pose from the tracker";
  r.time = started ? world.time() - start_time : 0.0;
  r.push_time = push_start >= 0.0 ? world.time() - push_start : 0.0;
  // The base brakes and the box slides to rest (1 s of simulated time).
  world.command(0.0, 0.0);
  world.advanceTo(world.time() + 1.0);
  r.error = poseInGoalFrame(world.boxPose(), spec.goal);
  return r;
}

}  // namespace point_push
