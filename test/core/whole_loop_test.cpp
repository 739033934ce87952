// The whole pusher without ROS (campaign/episode.h): the MuJoCo world (physics that shares
// nothing with the planner's model), the simulated Hokuyo, the laser box tracker (the only source
// of the box pose), the supervisor with a pushing law — from the thesis's start poses to the goal.
// The ROS system (controller node) runs the same pieces; this test pins down what they achieve
// together, fast and deterministically (seeded laser noise, re-plans solved inside the tick).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>

#include "point_push/campaign/campaign.h"
#include "point_push/campaign/episode.h"

namespace point_push {
namespace {

const std::string kRoot = POINT_PUSH_SOURCE_DIR;
const Eigen::Vector3d kGoal(1.2, 0.0, 0.0);  // the system tests' goal

enum class Disturbance { kNone, kTemporary, kSustained };

struct Fixture {
  Body body = Body::fromYamlFile(kRoot + "/config/box.yaml");
  FeedbackTable table = FeedbackTable::load(kRoot + "/config/default.table");
  WorldConfig world = WorldConfig::fromYamlFile(kRoot + "/config/world.yaml");
  PushPlanner planner{body, replannerOptions()};  // the controller node's re-planner
};

// `start` relative to the goal. The temporary disturbance multiplies the friction of supports 0
// and 1 (the +y side) by 1 + level from 2 s to 6 s into the push (thesis Fig. 4.8); the sustained
// one by 1 + level throughout (Sec. 4.3's failing case).
// `change` may alter the episode and the supervisor's parameters (a start in front, knocks).
EpisodeResult run(const std::string& law, const Eigen::Vector3d& start,
                  Disturbance kind = Disturbance::kNone, double level = 0.0,
                  const std::function<void(EpisodeSpec&, SupervisorParams&)>& change = {}) {
  static const Fixture f;
  EpisodeSpec spec;
  spec.goal = kGoal;
  spec.box_start = kGoal + start;
  SupervisorParams supervisor;
  spec.robot_start = robotStartBehind(f.body, f.table, supervisor, spec.box_start);
  if (kind == Disturbance::kTemporary)
    spec.disturbances = {{0, 1.0 + level, 2.0, 6.0}, {1, 1.0 + level, 2.0, 6.0}};
  if (kind == Disturbance::kSustained) spec.disturbances = {{0, 1.0 + level}, {1, 1.0 + level}};
  if (change) change(spec, supervisor);
  LawSettings settings;
  settings.law = law;
  settings.synchronous = true;
  settings.deadline = 0.0;  // reproducible: no wall-clock limit on a solve
  EpisodeOptions options;
  // WHOLE_LOOP_TRACE=1: a line every 0.5 s (debugging aid; nothing is asserted on it).
  if (std::getenv("WHOLE_LOOP_TRACE"))
    options.on_tick = [next = 0.0](const EpisodeSample& s) mutable {
      if (s.t < next) return;
      next = s.t + 0.5;
      std::printf("  t %.1f %s %s box (%.3f %.3f %.3f) tracked (%.3f %.3f %.3f) phi %.3f\n", s.t,
                  phaseName(s.phase), s.law.c_str(), s.box.x(), s.box.y(), s.box.z(), s.tracked.x(),
                  s.tracked.y(), s.tracked.z(), s.phi);
    };
  const EpisodeResult r =
      runEpisode(f.body, f.table, f.world, f.planner, settings, supervisor, spec, options);
  std::printf(
      "%s from (%.2f, %.2f, %.2f), disturbance %d at %.2f: %s (%s), error (%.4f, %.4f, %.4f), "
      "%.1f s, path %.2f m, max tracking error %.4f m, bumper on the box in %d steps\n",
      law.c_str(), start.x(), start.y(), start.z(), static_cast<int>(kind), level,
      phaseName(r.phase), r.reason.c_str(), r.error.x(), r.error.y(), r.error.z(), r.time,
      r.path_length, r.max_tracking_error, r.bumper_steps);
  return r;
}

// The true final error within `position` [m] and `angle` [rad] (the heading modulo
// `heading_period`: the square box with symmetric supports is the same box a quarter turn on, and
// the supervisor pushes the face that suits the goal); only the tip touched the box — on a loop the
// base's heading lags behind the tip's path, and the supervisor lines it up again before the
// bumper would reach the box (PushSupervisor::pushHeadingLimit).
void expectDelivered(const EpisodeResult& r, double position, double angle,
                     double heading_period = 2 * M_PI) {
  EXPECT_EQ(r.phase, PushPhase::DONE) << r.reason;
  EXPECT_EQ(r.bumper_steps, 0) << "the robot's body touched the box: only the pushing tip may";
  EXPECT_LE(r.error.head<2>().norm(), position);
  EXPECT_LE(std::abs(std::remainder(r.error.z(), heading_period)), angle);
}

// The table law (the thesis's controller), issue 7's tolerance for the laser-only system: 5 cm and
// 0.1 rad (the supervisor stops within its goal tolerances, 2 cm and 0.05 rad, of the tracked
// pose; the tracker's and the world's own errors come on top). Fig. 4.8's temporary disturbance
// from the start the thesis studies it from, [-0.9, -0.7, 0.5], at 50 and 100 %.
TEST(WholeLoop, TableLawThesisStartSymmetricGoal) {
  expectDelivered(run("table", {-0.9, 0.3, 0.0}), 0.05, 0.1);
}
TEST(WholeLoop, TableLawThesisStartTurned) {
  expectDelivered(run("table", {-0.9, -0.7, 0.5}), 0.05, 0.1);
}
TEST(WholeLoop, TableLawTemporaryDisturbanceTurned50) {
  expectDelivered(run("table", {-0.9, -0.7, 0.5}, Disturbance::kTemporary, 0.5), 0.05, 0.1);
}
TEST(WholeLoop, TableLawTemporaryDisturbanceTurned100) {
  expectDelivered(run("table", {-0.9, -0.7, 0.5}, Disturbance::kTemporary, 1.0), 0.05, 0.1);
}
// From the other start even 50 % is too much for the table law: it crosses the goal line about
// 9.5 cm off (on the model 15.7 cm, doc/control.md), where the adaptive law delivers at 100 %.
TEST(WholeLoop, TableLawMissesTemporaryDisturbanceSymmetricGoal50) {
  const EpisodeResult r = run("table", {-0.9, 0.3, 0.0}, Disturbance::kTemporary, 0.5);
  EXPECT_EQ(r.phase, PushPhase::STOPPED);
  EXPECT_GT(r.error.head<2>().norm(), 0.05);
}

// The adaptive law (the controller's default), issue 15's tolerances: undisturbed and under the
// temporary +100 % within the goal tolerances themselves (2 cm, 0.05 rad); under the sustained
// +50 %, where the thesis's law fails, within 5 cm and 0.1 rad; and from a start no direct plan of
// at most 30 s reaches (`plan --start -0.9,0.3,0.6 --goal 0,0,0 --speed 0.1 --segments 6
// --multi-start --max-time 30`: 0.74 rad short), by a loop, within 5 cm and 0.1 rad.
TEST(WholeLoop, AdaptiveLawThesisStarts) {
  expectDelivered(run("adaptive", {-0.9, 0.3, 0.0}), 0.02, 0.05);
  expectDelivered(run("adaptive", {-0.9, -0.7, 0.5}), 0.02, 0.05);
}
TEST(WholeLoop, AdaptiveLawTemporaryDisturbance100) {
  expectDelivered(run("adaptive", {-0.9, 0.3, 0.0}, Disturbance::kTemporary, 1.0), 0.02,
                  0.05);  // a loop
  expectDelivered(run("adaptive", {-0.9, -0.7, 0.5}, Disturbance::kTemporary, 1.0), 0.02, 0.05);
}
TEST(WholeLoop, AdaptiveLawSustainedDisturbance50) {
  expectDelivered(run("adaptive", {-0.9, 0.3, 0.0}, Disturbance::kSustained, 0.5), 0.05,
                  0.1);  // a loop
  expectDelivered(run("adaptive", {-0.9, -0.7, 0.5}, Disturbance::kSustained, 0.5), 0.05, 0.1);
}
TEST(WholeLoop, AdaptiveLawLoopsWhereNoDirectPlanReaches) {
  const EpisodeResult r = run("adaptive", {-0.9, 0.3, 0.6});
  expectDelivered(r, 0.05, 0.1);
  EXPECT_GT(r.path_length, 3.0) << "a direct push is about 1 m: delivered without a loop?";
}

// Issue 16 (the rostests system_push_front, _knocked and _recontact_limit run the same in real
// time): the campaign's tolerance, 5 cm and 0.1 rad, the heading modulo a quarter turn.
// The robot in front of the box on the goal side, facing it: round the box, body never on it.
TEST(WholeLoop, FromInFrontOfTheBox) {
  const EpisodeResult r =
      run("adaptive", {-0.9, 0.3, 0.0}, Disturbance::kNone, 0.0,
          [](EpisodeSpec& spec, SupervisorParams&) {
            spec.robot_start = {spec.box_start.x() + 0.7, spec.box_start.y(), M_PI};
          });
  expectDelivered(r, 0.05, 0.1, M_PI / 2);
  EXPECT_GT(r.path_length, 2.0) << "round the box: the straight way is through it";
}
// Knocked 10 cm along its contact face (towards -y) 3 s into the push: back off, re-approach,
// deliver.
TEST(WholeLoop, KnockedAsideMidPush) {
  const EpisodeResult r = run("adaptive", {-0.9, 0.3, 0.0}, Disturbance::kNone, 0.0,
                              [](EpisodeSpec& spec, SupervisorParams&) {
                                spec.knocks = {{3.0, {0.0, -0.1}, 0.0}};
                              });
  expectDelivered(r, 0.05, 0.1, M_PI / 2);
  EXPECT_EQ(r.recontacts, 1);
}
// With one re-approach allowed, the second knock ends the push with the limit named.
TEST(WholeLoop, TheLostContactAfterTheLastReapproachEnds) {
  const EpisodeResult r = run("adaptive", {-0.9, 0.3, 0.0}, Disturbance::kNone, 0.0,
                              [](EpisodeSpec& spec, SupervisorParams& supervisor) {
                                spec.knocks = {{3.0, {0.0, 0.1}, 0.0}, {3.0, {0.0, -0.1}, 0.0}};
                                supervisor.max_recontacts = 1;
                              });
  EXPECT_EQ(r.phase, PushPhase::STOPPED);
  EXPECT_NE(r.reason.find("after 1 re-approaches (max_recontacts 1)"), std::string::npos)
      << r.reason;
  EXPECT_EQ(r.recontacts, 1);
}

// The ROS-level campaign's world file is config/world.yaml in the campaign's room.
TEST(WholeLoop, TheCampaignWorldFileIsTheCampaignsRoom) {
  const WorldConfig campaign = WorldConfig::fromYamlFile(kRoot + "/config/campaign_world.yaml");
  const WorldConfig world = WorldConfig::fromYamlFile(kRoot + "/config/world.yaml");
  const std::vector<Wall> room = campaignRoom(CampaignParams{});
  ASSERT_EQ(campaign.walls.size(), room.size());
  for (size_t i = 0; i < room.size(); ++i) {
    EXPECT_NEAR((campaign.walls[i].center - room[i].center).norm(), 0.0, 1e-12) << i;
    EXPECT_NEAR((campaign.walls[i].size - room[i].size).norm(), 0.0, 1e-12) << i;
  }
  EXPECT_EQ(campaign.robot.radius, world.robot.radius);
  EXPECT_EQ(campaign.robot.pusher_x, world.robot.pusher_x);
  EXPECT_EQ(campaign.robot.pusher_stiffness, world.robot.pusher_stiffness);
  EXPECT_EQ(campaign.laser.spec.model, world.laser.spec.model);
  EXPECT_EQ(campaign.timestep, world.timestep);
}

// The table law cannot deliver there: it crosses the goal line far off (what makes the case a
// test of the loop).
TEST(WholeLoop, TableLawMissesWhereNoDirectPlanReaches) {
  const EpisodeResult r = run("table", {-0.9, 0.3, 0.6});
  EXPECT_EQ(r.phase, PushPhase::STOPPED);
  EXPECT_GT(r.error.head<2>().norm(), 0.1);
}

}  // namespace
}  // namespace point_push
