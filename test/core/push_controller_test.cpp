// The feedback law's pure parts (push_controller.h): goal-frame poses, the clamp and the stop, the
// differential-drive conversion and its limits, and the closed loop on the model.
#include "point_push/control/push_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "point_push/control/adaptive_law.h"
#include "point_push/control/closed_loop.h"
#include "point_push/control/open_loop_law.h"
#include "point_push/control/replanning_law.h"
#include "point_push/control/table_law.h"
#include "point_push/mechanics/friction_disturbance.h"

using namespace point_push;

namespace {

// A table whose angle is a known linear field phi = 0.5 x - 2 y + 0.3 theta on a grid of poses.
FeedbackTable linearTable() {
  std::vector<TableSample> s;
  for (double x = -1.0; x <= 0.01; x += 0.25)
    for (double y = -0.5; y <= 0.51; y += 0.25)
      for (double th = -1.0; th <= 1.01; th += 0.5)
        s.push_back({Eigen::Vector3d(x, y, th), 0.5 * x - 2 * y + 0.3 * th});
  TableInfo info;
  info.body_description = "test";
  info.task.speed = 0.1;
  info.task.max_angle = 0.45;
  return FeedbackTable(s, info);
}

}  // namespace

// The goal frame: translate, then rotate by -theta_goal; headings wrapped (exact arithmetic:
// 1e-12).
TEST(PushController, PoseInGoalFrame) {
  const Eigen::Vector3d goal(1.0, 2.0, M_PI / 2);
  const Eigen::Vector3d rel = poseInGoalFrame(Eigen::Vector3d(1.0, 1.0, M_PI / 2 + 3.0), goal);
  EXPECT_NEAR(rel(0), -1.0, 1e-12);  // one metre behind the goal along its heading (+y)
  EXPECT_NEAR(rel(1), 0.0, 1e-12);
  EXPECT_NEAR(rel(2), 3.0, 1e-12);
  EXPECT_NEAR(poseInGoalFrame(Eigen::Vector3d(0, 0, 3.0), Eigen::Vector3d(0, 0, -3.0))(2),
              6.0 - 2 * M_PI, 1e-12);
}

// The law reads the table in the goal frame, clamps to the friction cone, and stops at the goal.
TEST(PushController, DecideClampsAndStops) {
  const FeedbackTable table = linearTable();
  PushControllerParams p;
  const Eigen::Vector3d goal(0.5, 0.0, 0.0);
  PushDecision d =
      decide(table, p, Eigen::Vector3d(0.0, 0.05, 0.2), goal);  // rel (-0.5, 0.05, 0.2)
  EXPECT_TRUE(d.inside_table);
  EXPECT_FALSE(d.clamped);
  EXPECT_NEAR(d.phi, 0.5 * -0.5 - 2 * 0.05 + 0.3 * 0.2, 1e-9);  // linear field: exact inside a cell
  d = decide(table, p, Eigen::Vector3d(0.0, -0.45, 0.0), goal);  // field -0.25 + 0.9 = 0.65 > 0.45
  EXPECT_TRUE(d.clamped);
  EXPECT_NEAR(d.phi, 0.45, 1e-12);
  d = decide(table, p, Eigen::Vector3d(0.49, 0.005, 0.01), goal);
  EXPECT_TRUE(d.at_goal);
  d = decide(table, p, Eigen::Vector3d(-2.0, 0.0, 0.0), goal);  // far outside the samples
  EXPECT_FALSE(d.inside_table);
}

// The pusher point moves with the commanded velocity: integrate the unicycle over a short step and
// compare the point's displacement (first order in dt: 1e-6 relative at dt = 1e-6 s).
TEST(PushController, BaseCommandMovesThePusherPoint) {
  PushControllerParams p;
  p.pusher_point = Eigen::Vector2d(0.165, 0.04);
  p.limits.max_linear_accel = p.limits.max_angular_accel = 1e9;  // no acceleration limit here
  for (double heading : {0.0, 0.7, -2.0})
    for (const Eigen::Vector2d& V :
         {Eigen::Vector2d(0.1, 0.0), Eigen::Vector2d(0.05, 0.08), Eigen::Vector2d(-0.02, -0.1)}) {
      const BaseCommand c = baseCommand(V, heading, p, BaseCommand(), 0.0);
      ASSERT_FALSE(c.limited);
      const double dt = 1e-6;
      auto point = [&](double x, double y, double g) {
        return Eigen::Vector2d(
            x + std::cos(g) * p.pusher_point.x() - std::sin(g) * p.pusher_point.y(),
            y + std::sin(g) * p.pusher_point.x() + std::cos(g) * p.pusher_point.y());
      };
      const Eigen::Vector2d before = point(0, 0, heading);
      const Eigen::Vector2d after =
          point(c.v * std::cos(heading) * dt, c.v * std::sin(heading) * dt, heading + c.omega * dt);
      EXPECT_LT(((after - before) / dt - V).norm(), 1e-6 * (1 + V.norm()));
    }
}

// The push task's own check names the field; the controller's parameters check their task with it.
TEST(PushTask, ValidateNamesTheField) {
  EXPECT_EQ(PushTask().validate(), "");
  PushTask t;
  for (double speed : {0.0, -0.1, std::nan(""), HUGE_VAL}) {
    t.speed = speed;
    EXPECT_EQ(t.validate(), "speed: must be > 0 [m/s]") << speed;
  }
  t = PushTask();
  for (double max_angle : {0.0, -0.1, M_PI / 2, std::nan("")}) {
    t.max_angle = max_angle;
    EXPECT_EQ(t.validate(), "max_angle: must be in (0, pi/2) [rad]") << max_angle;
  }
  t = PushTask();
  t.segments = 0;
  EXPECT_EQ(t.validate(), "segments: must be >= 1");
  PushControllerParams p;
  p.task.max_angle = 2.0;
  EXPECT_EQ(p.validate(), "max_angle: must be in (0, pi/2) [rad]");
}

// Limits: a command beyond the velocity limits is scaled down with its direction kept; the
// acceleration limit bounds the change from the previous command over dt.
TEST(PushController, BaseCommandRespectsTheLimits) {
  PushControllerParams p;  // Turtlebot 2: 0.7 m/s, 3.14 rad/s, 0.3 m/s^2, 3.5 rad/s^2
  const BaseCommand fast = baseCommand(Eigen::Vector2d(0.0, 2.0), 0.0, p, BaseCommand(), 0.0);
  EXPECT_TRUE(fast.limited);
  EXPECT_LE(std::abs(fast.omega), 3.14 + 1e-12);
  EXPECT_LE(std::abs(fast.v), 0.7 + 1e-12);
  BaseCommand prev;
  prev.v = 0.1;
  const BaseCommand step = baseCommand(Eigen::Vector2d(0.5, 0.0), 0.0, p, prev, 0.1);
  EXPECT_NEAR(step.v, 0.1 + 0.3 * 0.1, 1e-12);
  EXPECT_TRUE(step.limited);
  PushControllerParams bad = p;
  bad.pusher_point = Eigen::Vector2d(0.0, 0.1);  // on the wheel axis: not holonomic
  EXPECT_NE(bad.validate(), "");
}

// The closed loop on the model with a law that points the contact at the goal: the runner stops at
// the goal, counts hull fallbacks, and applies a friction disturbance only in its time window.
TEST(PushController, ClosedLoopRunnerStopsAndDisturbs) {
  const Body box = Body::thesisBox();
  PushControllerParams p;
  // phi = 0 always: the contact pushed straight along the box's heading.
  class Straight : public PushLaw {
   public:
    explicit Straight(const PushControllerParams& p) : p_(p) {}
    PushDecision decide(double, const Eigen::Vector3d& pose) override {
      PushDecision d;
      d.at_goal = atGoal(pose, Eigen::Vector3d::Zero(), p_);
      d.inside_table = true;
      return d;
    }
    void reset() override {}
    std::string name() const override { return "straight"; }

   private:
    PushControllerParams p_;
  } straight(p);
  const ClosedLoopRun ok =
      runClosedLoop(box, Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d::Zero(), p, {}, straight, 30);
  EXPECT_TRUE(ok.reached);
  EXPECT_NEAR(ok.time, 9.8, 0.06);  // 0.98 m at 0.1 m/s: within 2 cm of the goal, one control step
  EXPECT_NEAR(ok.path_length, 0.98, 0.01);
  // Doubling the friction of the two +y supports for 2 s turns the box: it misses the goal.
  const ClosedLoopRun disturbed =
      runClosedLoop(box, Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d::Zero(), p,
                    {{0, 2.0, 2.0, 4.0}, {1, 2.0, 2.0, 4.0}}, straight, 30);
  EXPECT_FALSE(disturbed.reached);
  EXPECT_GT(std::abs(disturbed.final_error(2)), 0.05);
  EXPECT_THROW(runClosedLoop(box, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), p, {{7, 2.0}},
                             straight, 1),
               ControlError);
}

// The optimizer as the feedback (replanningLaw): from the thesis's start [-0.9, 0.3, 0] it delivers
// the box undisturbed, and under a temporary disturbance the table law misses (25 % on the +y side,
// 2-6 s: `reproduce control` shows the table law 6.7 cm off) it re-solves its way to the goal —
// within the law's stopping tolerances, 2 cm and 0.05 rad, which `reached` checks.
TEST(PushController, ReplanningLawDeliversUnderATemporaryDisturbance) {
  const Body box = Body::thesisBox();
  PushControllerParams p;
  PlannerOptions o;
  o.max_final_time = 30.0;
  const PushPlanner planner(box, o);
  const Eigen::Vector3d start(-0.9, 0.3, 0.0);
  const ClosedLoopRun calm =
      runClosedLoop(box, start, Eigen::Vector3d::Zero(), p, {},
                    ReplanningLaw(planner, p, Eigen::Vector3d::Zero(), 6, 0.25), 60);
  EXPECT_TRUE(calm.reached) << calm.final_error.transpose();
  const ClosedLoopRun disturbed = runClosedLoop(
      box, start, Eigen::Vector3d::Zero(), p, {{0, 1.25, 2.0, 6.0}, {1, 1.25, 2.0, 6.0}},
      ReplanningLaw(planner, p, Eigen::Vector3d::Zero(), 6, 0.25), 60);
  EXPECT_TRUE(disturbed.reached) << disturbed.final_error.transpose();
  EXPECT_THROW(ReplanningLaw(planner, p, Eigen::Vector3d::Zero(), 0, 0.25), ControlError);
  EXPECT_THROW(ReplanningLaw(planner, p, Eigen::Vector3d::Zero(), 6, 0.0), ControlError);
}

// The adaptive law (beyond the thesis) on the model, the criterion for the closed loop:
// from both thesis starts, undisturbed and with the temporary disturbance (the two +y supports'
// friction x (1 + level), 2-6 s) at every level to 100 %, the box ends within the goal tolerances
// (2 cm, 0.05 rad: PushControllerParams' defaults, thesis Sec. 4.2). From [-0.9, 0.3, 0] at
// +50 % and more no direct approach exists any more (the informed-plan column of `reproduce
// control`), so the law loops around the goal: runs get 120 s and are not cut off past the goal.
TEST(PushController, AdaptiveLawDeliversUnderTheTemporaryDisturbance) {
  const Body box = Body::thesisBox();
  const FeedbackTable table =
      FeedbackTable::load(std::string(POINT_PUSH_SOURCE_DIR) + "/config/default.table");
  PushControllerParams p;
  PlannerOptions o;
  o.max_final_time = 30.0;  // direct approaches as the table's plans; loops only when needed
  const PushPlanner planner(box, o);
  for (const Eigen::Vector3d& start :
       {Eigen::Vector3d(-0.9, 0.3, 0.0), Eigen::Vector3d(-0.9, -0.7, 0.5)})
    for (double level : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      const std::vector<FrictionDisturbance> d = {{0, 1.0 + level, 2.0, 6.0},
                                                  {1, 1.0 + level, 2.0, 6.0}};
      const ClosedLoopRun run = runClosedLoop(
          box, start, Eigen::Vector3d::Zero(), p, d,
          AdaptiveLaw(planner, p, Eigen::Vector3d::Zero(), 6, {}, &table), 120.0, 0.05, INFINITY);
      EXPECT_TRUE(run.reached) << "start " << start.transpose() << ", +" << 100 * level
                               << " %: ended " << run.final_error.transpose() << " after "
                               << run.time << " s";
    }
}

// Undisturbed, the estimate stays in the dead band and the adaptive law is the table law: the same
// angles at every step (bit for bit: the same calls).
TEST(PushController, AdaptiveLawIsTheTableLawWhileNothingIsSeen) {
  const Body box = Body::thesisBox();
  const FeedbackTable table =
      FeedbackTable::load(std::string(POINT_PUSH_SOURCE_DIR) + "/config/default.table");
  PushControllerParams p;
  const PushPlanner planner(box);
  const Eigen::Vector3d start(-0.9, -0.7, 0.5);
  const ClosedLoopRun plain = runClosedLoop(box, start, Eigen::Vector3d::Zero(), p, {},
                                            TableLaw(table, p, Eigen::Vector3d::Zero()), 60.0);
  const ClosedLoopRun adaptive =
      runClosedLoop(box, start, Eigen::Vector3d::Zero(), p, {},
                    AdaptiveLaw(planner, p, Eigen::Vector3d::Zero(), 6, {}, &table), 60.0);
  ASSERT_TRUE(plain.reached);
  ASSERT_EQ(plain.trajectory.size(), adaptive.trajectory.size());
  for (size_t k = 0; k < plain.trajectory.size(); ++k)
    EXPECT_EQ(plain.trajectory[k](4), adaptive.trajectory[k](4)) << k;
  AdaptiveLawParams bad;
  bad.replan_period = 0.0;
  EXPECT_THROW(AdaptiveLaw(planner, p, Eigen::Vector3d::Zero(), 6, bad, &table), ControlError);
  bad = AdaptiveLawParams();
  bad.dead_band = -0.1;
  EXPECT_THROW(AdaptiveLaw(planner, p, Eigen::Vector3d::Zero(), 6, bad, &table), ControlError);
  EXPECT_THROW(AdaptiveLaw(planner, p, Eigen::Vector3d::Zero(), 0, {}, &table), ControlError);
}

// Start B [-0.9, -0.7, 0.5] with the two +y supports' friction +50 % throughout (the thesis's
// sustained disturbance, Figs. 4.12-4.15), and what the laws need for it: the thesis grid's table
// and a planner of direct approaches (t_f <= 30 s, as the table's plans).
class SustainedDisturbance : public ::testing::Test {
 protected:
  static PlannerOptions directOnly() {
    PlannerOptions o;
    o.max_final_time = 30.0;
    return o;
  }
  const Body box = Body::thesisBox();
  const FeedbackTable table =
      FeedbackTable::load(std::string(POINT_PUSH_SOURCE_DIR) + "/config/default.table");
  const PushControllerParams p;
  const PushPlanner planner{box, directOnly()};
  const Eigen::Vector3d start{-0.9, -0.7, 0.5};
  const std::vector<FrictionDisturbance> d = {{0, 1.5}, {1, 1.5}};
};

// Under the sustained disturbance (thesis Figs. 4.12-4.15: both the optimizer and the table law
// fail) the adaptive law delivers from [-0.9, -0.7, 0.5] at +50 % without a loop (within the
// thesis's 12 s plan time + 2 s), where the table law ends more than 5 cm away.
TEST_F(SustainedDisturbance, AdaptiveLawDelivers) {
  const ClosedLoopRun plain = runClosedLoop(box, start, Eigen::Vector3d::Zero(), p, d,
                                            TableLaw(table, p, Eigen::Vector3d::Zero()), 60.0);
  const ClosedLoopRun adaptive = runClosedLoop(
      box, start, Eigen::Vector3d::Zero(), p, d,
      AdaptiveLaw(planner, p, Eigen::Vector3d::Zero(), 6, {}, &table), 120.0, 0.05, INFINITY);
  EXPECT_FALSE(plain.reached);
  EXPECT_GT(plain.final_error.head<2>().norm(), 0.05);
  EXPECT_TRUE(adaptive.reached) << adaptive.final_error.transpose();
  EXPECT_LT(adaptive.time, 14.0);
}

// A law is reset by the runner: the same law object run twice gives the same run bit for bit
// (the adaptive law's estimate, phase and plans are forgotten; before the laws were objects a
// law was a fresh lambda per run). Start B with the sustained +50 % on the +y side: the adaptive
// law estimates, re-plans and follows plans, so every piece of its state is exercised.
TEST_F(SustainedDisturbance, ALawRunTwiceRunsTheSame) {
  AdaptiveLaw adaptive(planner, p, Eigen::Vector3d::Zero(), 6, {}, &table);
  TableLaw plain(table, p, Eigen::Vector3d::Zero());
  for (PushLaw* law : {static_cast<PushLaw*>(&adaptive), static_cast<PushLaw*>(&plain)}) {
    const ClosedLoopRun first =
        runClosedLoop(box, start, Eigen::Vector3d::Zero(), p, d, *law, 20.0);
    const ClosedLoopRun second =
        runClosedLoop(box, start, Eigen::Vector3d::Zero(), p, d, *law, 20.0);
    ASSERT_EQ(first.trajectory.size(), second.trajectory.size()) << law->name();
    for (size_t k = 0; k < first.trajectory.size(); ++k)
      ASSERT_EQ(first.trajectory[k], second.trajectory[k]) << law->name() << " step " << k;
  }
  EXPECT_TRUE(adaptive.replanning())
      << "the disturbance was not seen: the test exercises the table phase only";
}

// Disturbances compose per support in list order, and an inactive one changes nothing. The sim
// node applied them entry by entry, setting the support's friction each time, so an inactive entry
// listed after an active one on the same support reset it to nominal; it now uses this function.
TEST(FrictionDisturbance, ComposePerSupportAndInactiveOnesChangeNothing) {
  const std::vector<SupportSpec> supports = Body::thesisBox().supportSpecs();
  const double mu0 = supports[0].mu, mu1 = supports[1].mu;
  const std::vector<FrictionDisturbance> d = {
      {0, 2.0, 1.0, 3.0}, {0, 5.0, 4.0, 6.0}, {0, 1.5, 2.0, 10.0}, {1, 3.0, 0.0, 1.0}};
  const auto at = [&](double t) { return disturbedSupports(supports, d, t); };
  EXPECT_EQ(at(0.5)[0].mu, mu0);  // none active on 0
  EXPECT_EQ(at(0.5)[1].mu, mu1 * 3.0);
  EXPECT_EQ(at(1.5)[0].mu, mu0 * 2.0);  // the first; the later inactive entry must not reset it
  EXPECT_EQ(at(1.5)[1].mu, mu1);        // support 1's ended at 1 s
  EXPECT_EQ(at(2.5)[0].mu, mu0 * 2.0 * 1.5);  // two active: composed
  EXPECT_EQ(at(4.5)[0].mu, mu0 * 5.0 * 1.5);
  EXPECT_EQ(at(20.0)[0].mu, mu0);
  for (size_t i = 2; i < supports.size(); ++i) EXPECT_EQ(at(2.5)[i].mu, supports[i].mu);
  EXPECT_THROW(disturbedSupports(supports, {{7, 2.0}}, 0.0), BodyError);
  EXPECT_THROW(disturbedSupports(supports, {{0, -1.0}}, 0.0), BodyError);
  EXPECT_THROW(disturbedSupports(supports, {{0, 2.0, 3.0, 1.0}}, 0.0), BodyError);
  EXPECT_NE((FrictionDisturbance{0, std::nan(""), 0.0, 1.0}.validate(4)), "");
  EXPECT_EQ((FrictionDisturbance{3, 2.0, 0.0, 1.0}.validate(4)), "");
}
