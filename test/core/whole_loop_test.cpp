// The whole pusher without ROS: the MuJoCo world (physics that shares nothing with the planner's
// model), the simulated Hokuyo, the laser box tracker (the only source of the box pose), the
// supervisor with the feedback table (config/default.table) — from the thesis's start poses to
// the goal. The ROS system (controller node) runs the same pieces; this test pins down what they
// achieve together, fast and deterministically (seeded laser noise).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "point_push/control/feedback_table.h"
#include "point_push/control/push_supervisor.h"
#include "point_push/perception/box_tracker.h"
#include "point_push/sim/world.h"

namespace point_push {
namespace {

const std::string kRoot = POINT_PUSH_SOURCE_DIR;

struct LoopResult {
  PushPhase phase = PushPhase::IDLE;
  std::string reason;
  Eigen::Vector3d error = Eigen::Vector3d::Zero();  ///< true box pose minus goal (theta wrapped)
  double push_time = 0.0;                           ///< [s] from the first push command
  double max_tracking_error = 0.0;                  ///< [m] tracked vs true box centre
  int bumper_contacts = 0;  ///< steps with the robot's body touching the box
};

// `start` relative to the goal (the goal frame is the world's, turned by nothing); a temporary
// disturbance multiplies the friction of supports 0 and 1 (the +y side) by 1 + level from 2 s to
// 6 s into the push (thesis Fig. 4.8).
LoopResult runLoop(const Eigen::Vector3d& start, double level = 0.0) {
  const Body body = Body::fromYamlFile(kRoot + "/config/box.yaml");
  const FeedbackTable table = FeedbackTable::load(kRoot + "/config/default.table");
  WorldConfig config = WorldConfig::fromYamlFile(kRoot + "/config/world.yaml");
  const Eigen::Vector3d goal(1.2, 0.0, 0.0);
  config.box_start = goal + start;
  SupervisorParams sp;
  PushSupervisor supervisor(body, table, sp);
  // The robot 0.3 m behind the pre-contact pose, facing the box.
  const Eigen::Vector3d pre = supervisor.preContactPose(config.box_start);
  config.robot_start = pre - 0.3 * Eigen::Vector3d(std::cos(pre.z()), std::sin(pre.z()), 0.0);
  World world(body, config);
  BoxTracker tracker{BoxTrackerParams{}};

  LoopResult r;
  SupervisorInput in;
  bool started = false;
  double push_start = -1.0;
  const double dt = world.timestep();
  const long scan_every = std::lround(1.0 / (config.laser.spec.rate * dt)),
             control_every = std::lround(0.025 / dt);  // the controller node's 40 Hz
  for (long k = 1; k * dt < 120.0; ++k) {
    world.step();
    r.bumper_contacts += world.bumperTouchesBox();
    const double t = k * dt;
    if (push_start >= 0.0 && level > 0.0) {
      const std::vector<FrictionDisturbance> d = {{0, 1.0 + level, 2.0, 6.0},
                                                  {1, 1.0 + level, 2.0, 6.0}};
      world.applyFrictionDisturbances(d, t - push_start);
    }
    if (k % scan_every == 0) {
      const TrackEstimate e = tracker.update(world.scan());
      in.box_lost = e.status == TrackStatus::LOST;
      if (e.status == TrackStatus::TRACKING && e.has_pose) {
        // Scan frame -> odom through the laser's pose (perfect odometry), as tf2 does in the node.
        const Eigen::Vector3d l = world.laserPose();
        const double c = std::cos(l.z()), s = std::sin(l.z());
        in.box = {l.x() + c * e.pose.x() - s * e.pose.y(), l.y() + s * e.pose.x() + c * e.pose.y(),
                  l.z() + e.pose.z()};
        in.box_stamp = t;
        in.have_box = true;
        r.max_tracking_error =
            std::max(r.max_tracking_error, (in.box.head<2>() - world.boxPose().head<2>()).norm());
      }
    }
    if (k % control_every == 0) {
      in.time = t;
      in.robot = world.robotPose();
      if (!started && in.have_box) {
        const std::string refused = supervisor.start(goal, in);
        EXPECT_EQ(refused, "");
        if (!refused.empty()) return r;
        started = true;
      }
      const SupervisorOutput out = supervisor.update(in);
      if (out.phase == PushPhase::PUSH && push_start < 0.0) push_start = t;
      // WHOLE_LOOP_TRACE=1: a line every 0.5 s (debugging aid; nothing is asserted on it).
      if (std::getenv("WHOLE_LOOP_TRACE") && k % (10 * control_every) == 0) {
        const Eigen::Vector3d b = world.boxPose(), rb = world.robotPose();
        const Eigen::Vector2d touch = supervisor.pusherPoint(rb, b) - b.head<2>();
        std::printf("  offset along the face %.3f m\n",
                    -std::sin(b.z()) * touch.x() + std::cos(b.z()) * touch.y());
        std::printf(
            "  t %.1f %s box (%.3f %.3f %.3f) tracked (%.3f %.3f %.3f) robot (%.3f %.3f %.3f) phi "
            "%.3f gap %.4f cmd (%.3f %.3f) touch %d\n",
            t, phaseName(out.phase), b.x() - goal.x(), b.y(), b.z(), in.box.x() - goal.x(),
            in.box.y(), in.box.z(), rb.x(), rb.y(), rb.z(), out.phi, out.contact_gap, out.command.v,
            out.command.omega, world.pusherTouchesBox() + 2 * world.bumperTouchesBox());
      }
      world.command(out.command.v, out.command.omega);
      if (started && (out.phase == PushPhase::DONE || out.phase == PushPhase::STOPPED)) {
        r.phase = out.phase;
        r.reason = out.reason;
        break;
      }
    }
  }
  world.command(0.0, 0.0);
  world.advanceTo(world.time() + 1.0);  // the box slides to rest
  r.error = world.boxPose() - goal;
  r.error.z() = std::remainder(r.error.z(), 2 * 3.14159265358979323846);
  r.push_time = push_start >= 0.0 ? world.time() - push_start : 0.0;
  std::printf(
      "start (%.2f, %.2f, %.2f) level %.2f: %s (%s), error (%.3f, %.3f, %.3f), push %.1f s, max "
      "tracking error %.4f m\n",
      start.x(), start.y(), start.z(), level, phaseName(r.phase), r.reason.c_str(), r.error.x(),
      r.error.y(), r.error.z(), r.push_time, r.max_tracking_error);
  return r;
}

// Issue 7's tolerance for the laser-only system: 5 cm and 0.1 rad (the supervisor stops within
// its goal tolerances, 2 cm and 0.05 rad, of the tracked pose; the tracker's and the world's own
// errors come on top).
void expectDelivered(const LoopResult& r) {
  EXPECT_EQ(r.phase, PushPhase::DONE) << r.reason;
  EXPECT_EQ(r.bumper_contacts, 0) << "the robot's body touched the box: only the pushing tip may";
  EXPECT_LE(r.error.head<2>().norm(), 0.05);
  EXPECT_LE(std::abs(r.error.z()), 0.1);
}

TEST(WholeLoop, ThesisStartSymmetricGoal) { expectDelivered(runLoop({-0.9, 0.3, 0.0})); }
TEST(WholeLoop, ThesisStartTurned) { expectDelivered(runLoop({-0.9, -0.7, 0.5})); }
// Thesis Fig. 4.8's temporary disturbance (the friction of the two supports on the box's +y side
// raised for 4 s from 2 s into the push), from the start the thesis studies it from,
// [-0.9, -0.7, 0.5], at 50, 75 and 100 %; and at 50 % from the other start. At 100 % from
// [-0.9, 0.3, 0] (not a thesis case) the box crosses the goal line 10 cm off: not delivered
// (README, "What it achieves").
TEST(WholeLoop, TemporaryDisturbanceTurned50) { expectDelivered(runLoop({-0.9, -0.7, 0.5}, 0.5)); }
TEST(WholeLoop, TemporaryDisturbanceTurned75) { expectDelivered(runLoop({-0.9, -0.7, 0.5}, 0.75)); }
TEST(WholeLoop, TemporaryDisturbanceTurned100) { expectDelivered(runLoop({-0.9, -0.7, 0.5}, 1.0)); }
TEST(WholeLoop, TemporaryDisturbanceSymmetricGoal50) {
  expectDelivered(runLoop({-0.9, 0.3, 0.0}, 0.5));
}

}  // namespace
}  // namespace point_push
