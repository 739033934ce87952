// Re-planning off the control loop (async_replanning_law.h): the step never waits for a solve,
// a late answer is checked against the pose now, answers for another goal, body or push are never
// used, the deadline stops a solve and its answer is not used, and with wait_for_solve the law is
// the synchronous ReplanningLaw on the model. Solves are held in flight by a solver that blocks
// until the test releases it: no test here depends on how fast anything runs.
#include "point_push/control/async_replanning_law.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "point_push/control/closed_loop.h"
#include "point_push/control/friction_estimator.h"
#include "point_push/control/replanning_law.h"

using namespace point_push;
using namespace std::chrono_literals;

namespace {

// Holds each solve until the test releases it (one permit per solve), recording its query; then
// the real re-plan. A cancelled solve (the law's destructor) is let through at once, so no test
// can hang in the join.
struct Gate {
  std::mutex m;
  std::condition_variable cv;
  int permits = 0;
  std::vector<ReplanQuery> queries;

  void release(int n = 1) {
    std::lock_guard<std::mutex> l(m);
    permits += n;
    cv.notify_all();
  }
  /// Waits (up to 30 s: a hang guard, not a speed limit) until `n` solves have entered.
  bool entered(size_t n) {
    std::unique_lock<std::mutex> l(m);
    return cv.wait_for(l, 30s, [&] { return queries.size() >= n; });
  }
  ReplanQuery query(size_t k) {
    std::lock_guard<std::mutex> l(m);
    return queries.at(k);
  }
};

ReplanSolver gated(const std::shared_ptr<Gate>& gate) {
  return [gate](const ReplanQuery& q, const std::atomic<bool>* cancel) {
    {
      std::unique_lock<std::mutex> l(gate->m);
      gate->queries.push_back(q);
      gate->cv.notify_all();
      while (!gate->cv.wait_for(l, 1ms,
                                [&] { return gate->permits > 0 || (cancel && cancel->load()); })) {
      }
      if (gate->permits > 0) --gate->permits;
    }
    return solveReplan(q, cancel);
  };
}

// The plan's pose `since` [s] after its start (its RK4 samples are 20 ms apart or less; the
// sample at or after `since` is close enough for a test whose tolerance is 1 cm).
Eigen::Vector3d poseAt(const PlanResult& plan, double since) {
  for (const Eigen::Vector4d& s : plan.path)
    if (s(0) >= since) return s.tail<3>();
  return plan.path.back().tail<3>();
}

struct Fixture {
  Body box = Body::thesisBox();
  PushControllerParams p;
  PlannerOptions options = [] {
    PlannerOptions o;
    o.max_final_time = 30.0;  // direct approaches, as the table's plans
    return o;
  }();
  PushPlanner planner{box, options};
  FeedbackTable table =
      FeedbackTable::load(std::string(POINT_PUSH_SOURCE_DIR) + "/config/default.table");
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  Eigen::Vector3d start{-0.9, -0.7, 0.5};  // a thesis start
  AsyncReplanParams params = [] {
    AsyncReplanParams a;
    a.deadline = 0.0;  // the tests' solves are held by the gate, not by the clock
    return a;
  }();

  // What the law's first solve from `from` answers (the same query, solved here).
  PlanResult firstPlan(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
    return solveReplan(ReplanQuery{box, std::nullopt, options, p, from, to, 6, false, {}});
  }
};

}  // namespace

// While a solve is held in flight, 40 control steps (1 s of the 40 Hz loop) all return, each the
// table law's decision (the fallback before the first plan), and no second solve is asked for.
// The steps run on another thread: a law that waited would fail the test at the guard instead of
// hanging it. Released, the answer is taken by the next step and followed.
TEST(AsyncReplanningLaw, TheStepNeverWaitsForASolve) {
  Fixture f;
  auto gate = std::make_shared<Gate>();
  AsyncReplanningLaw law(f.planner, f.p, f.goal, 6, f.params, &f.table, gated(gate));
  TableLaw table_law(f.table, f.p, f.goal);
  std::future<std::vector<double>> steps = std::async(std::launch::async, [&] {
    std::vector<double> phi;
    for (int k = 0; k < 40; ++k) phi.push_back(law.decide(0.025 * k, f.start).phi);
    return phi;
  });
  if (steps.wait_for(30s) != std::future_status::ready) {
    gate->release(100);
    FAIL() << "decide() waited for the solve in flight";
  }
  const std::vector<double> phi = steps.get();
  ASSERT_TRUE(gate->entered(1));  // the solve is in the solver, held
  EXPECT_TRUE(law.follower().solving());
  EXPECT_FALSE(law.follower().following());
  for (int k = 0; k < 40; ++k) EXPECT_EQ(phi[k], table_law.decide(0.025 * k, f.start).phi) << k;
  EXPECT_EQ(law.follower().stats().submitted, 1);
  EXPECT_EQ(law.follower().stats().used, 0);

  gate->release();
  law.waitForSolve();
  const PlanResult plan = f.firstPlan(f.start, f.goal);
  ASSERT_TRUE(plan.success) << plan.message;
  // At 1 s the box is where the plan puts it (it was pushed along it, say): the answer is used,
  // and the angle is the plan's at 1 s.
  const PushDecision d = law.decide(1.0, poseAt(plan, 1.0));
  EXPECT_EQ(law.follower().stats().used, 1);
  EXPECT_TRUE(law.follower().following());
  EXPECT_EQ(d.phi, std::clamp(plan.angles[static_cast<size_t>(1.0 / (plan.final_time / 6))],
                              -f.p.task.max_angle, f.p.task.max_angle));
}

// A late answer is checked against the pose measured when it is used, not the pose it was
// solved from: 0.5 s after the solve started, a box still at the start pose (where a check
// against the start would pass) is 5 cm from where the plan puts it — discarded, and the re-plan
// asked again at once from the pose now; a box where the plan puts it (5 cm from the start, where
// a check against the start would fail) — used. Tolerances: the law's, 1 cm and 0.025 rad.
TEST(AsyncReplanningLaw, ALateAnswerIsCheckedAgainstThePoseNow) {
  Fixture f;
  const PlanResult plan = f.firstPlan(f.start, f.goal);
  ASSERT_TRUE(plan.success) << plan.message;
  const Eigen::Vector3d moved = poseAt(plan, 0.5);
  ASSERT_GT((moved - f.start).head<2>().norm(), 0.04);  // the case needs the plan to move the box

  {
    auto gate = std::make_shared<Gate>();
    AsyncReplanningLaw law(f.planner, f.p, f.goal, 6, f.params, &f.table, gated(gate));
    law.decide(0.0, f.start);
    gate->release();
    law.waitForSolve();
    law.decide(0.5, f.start);  // the box has not moved
    EXPECT_EQ(law.follower().stats().stale, 1);
    EXPECT_EQ(law.follower().stats().used, 0);
    EXPECT_FALSE(law.follower().following());
    ASSERT_TRUE(gate->entered(2));             // asked again at once ...
    EXPECT_EQ(gate->query(1).start, f.start);  // ... from the pose now
    gate->release(100);
  }
  {
    auto gate = std::make_shared<Gate>();
    AsyncReplanningLaw law(f.planner, f.p, f.goal, 6, f.params, &f.table, gated(gate));
    law.decide(0.0, f.start);
    gate->release();
    law.waitForSolve();
    law.decide(0.5, moved);  // pushed along the plan meanwhile
    EXPECT_EQ(law.follower().stats().stale, 0);
    EXPECT_EQ(law.follower().stats().used, 1);
    EXPECT_TRUE(law.follower().following());
    gate->release(100);
  }
}

// Every answer carries the goal, the body and the push it was for: a solve started for goal A
// and answered after the goal became B is never followed (the table law for B decides, and the
// re-plan is asked at once for B, whose answer is then used); the same for another body (the
// adaptive law's estimated one) and for a new push to the same goal (reset()).
TEST(AsyncReplanningLaw, AnswersForAnotherGoalBodyOrPushAreNeverUsed) {
  Fixture f;
  const Eigen::Vector3d other_goal(0.2, 0.3, 0.4);
  {
    auto gate = std::make_shared<Gate>();
    AsyncReplanningLaw law(f.planner, f.p, f.goal, 6, f.params, &f.table, gated(gate));
    law.decide(0.0, f.start);
    law.setGoal(other_goal);
    gate->release();
    law.waitForSolve();
    const PushDecision d = law.decide(0.025, f.start);
    EXPECT_EQ(law.follower().stats().foreign, 1);
    EXPECT_EQ(law.follower().stats().used, 0);
    EXPECT_FALSE(law.follower().following());
    EXPECT_EQ(d.phi, TableLaw(f.table, f.p, other_goal).decide(0.025, f.start).phi);
    ASSERT_TRUE(gate->entered(2));
    EXPECT_EQ(gate->query(1).goal, other_goal);
    gate->release();
    law.waitForSolve();
    law.decide(0.05, f.start);  // 25 ms after its start: 2.5 mm at 0.1 m/s, within 1 cm
    EXPECT_EQ(law.follower().stats().used, 1);
  }
  {
    auto gate = std::make_shared<Gate>();
    AsyncPlanFollower follower(f.p, f.goal, 6, f.params, gated(gate));
    const Body estimated = withSideFriction(f.box, 0.5);
    follower.step(f.box, f.options, nullptr, 0.0, f.start);
    follower.step(estimated, f.options, nullptr, 0.025, f.start);  // in flight: nothing asked
    gate->release();
    follower.waitForSolve();
    follower.step(estimated, f.options, nullptr, 0.05, f.start);
    EXPECT_EQ(follower.stats().foreign, 1);
    EXPECT_EQ(follower.stats().used, 0);
    ASSERT_TRUE(gate->entered(2));
    EXPECT_EQ(gate->query(1).body.canonicalDescription(), estimated.canonicalDescription());
    gate->release(100);
  }
  {
    auto gate = std::make_shared<Gate>();
    AsyncReplanningLaw law(f.planner, f.p, f.goal, 6, f.params, &f.table, gated(gate));
    law.decide(0.0, f.start);
    law.reset();  // a new push (the robot's next goal is the same pose)
    gate->release();
    law.waitForSolve();
    law.decide(0.0, f.start);
    EXPECT_EQ(law.follower().stats().foreign, 1);
    EXPECT_EQ(law.follower().stats().used, 0);
    gate->release(100);
  }
}

// The deadline reaches the planner: a re-plan far too big for 50 ms (0.02 m/s, where the omega
// transient's decay rate makes the RK4 steps short: about 72 000 over the 1 m, a tenth of a second
// per evaluation) stops at the planner's time limit (its status and message say so) instead of
// running on. And an answer stopped by
// its deadline is not followed: with a deadline no solve can meet (1 us) the law stays on the
// table and counts the solve as failed.
TEST(AsyncReplanningLaw, TheDeadlineStopsASolveAndItsAnswerIsNotUsed) {
  Fixture f;
  PushControllerParams slow = f.p;
  slow.task.speed = 0.02;
  ReplanQuery q{f.box,
                std::nullopt,
                PlannerOptions(),
                slow,
                Eigen::Vector3d(-1.0, 0.3, 0.3),
                f.goal,
                6,
                false,
                {}};
  q.deadline = 0.05;
  const PlanResult stopped = solveReplan(q);
  EXPECT_EQ(stopped.status, PlanStatus::kDeadline) << stopped.message;
  EXPECT_NE(stopped.message.find("time limit"), std::string::npos) << stopped.message;

  AsyncReplanParams a = f.params;
  a.deadline = 1e-6;
  a.wait_for_solve = true;
  AsyncReplanningLaw law(f.planner, f.p, f.goal, 6, a, &f.table);
  const PushDecision d = law.decide(0.0, f.start);
  EXPECT_EQ(law.follower().stats().failed, 1);
  EXPECT_EQ(law.follower().stats().used, 0);
  EXPECT_FALSE(law.follower().following());
  EXPECT_EQ(d.phi, TableLaw(f.table, f.p, f.goal).decide(0.0, f.start).phi);
}

// A loop planned with a lead-in (ReplanQuery::loop_lead_in) ends at the pose that far behind the
// goal on its heading, within the planner's goal tolerances (2 cm, 0.05 rad); without one, at the
// goal. From 0.3 m past the goal line, no direct approach exists: both are loops (t_f beyond the
// options' 30 s direct limit).
TEST(SolveReplan, ALoopComesRoundToItsLeadIn) {
  Fixture f;
  for (const double lead_in : {0.0, 0.5}) {
    ReplanQuery q{f.box, std::nullopt, f.options, f.p, Eigen::Vector3d(0.3, 0.2, 0.6), f.goal,
                  6,     true,         {}};
    q.loop_lead_in = lead_in;
    const PlanResult loop = solveReplan(q);
    ASSERT_TRUE(loop.success) << lead_in << ": " << loop.message;
    EXPECT_GT(loop.final_time, 30.0) << lead_in;
    EXPECT_NEAR(loop.final_pose.x(), f.goal.x() - lead_in, 0.02) << lead_in;
    EXPECT_NEAR(loop.final_pose.y(), f.goal.y(), 0.02) << lead_in;
    EXPECT_NEAR(std::remainder(loop.final_pose.z() - f.goal.z(), 2 * M_PI), 0.0, 0.05) << lead_in;
  }
  EXPECT_THROW(PlanFollower(f.p, f.goal, 6, 0.25, true, -0.1), ControlError);
}

// With wait_for_solve (and no deadline) the law is ReplanningLaw on the model: from the thesis's
// start [-0.9, -0.7, 0.5] under the temporary disturbance of push_controller_test (+25 % on the
// +y side, 2-6 s) both deliver, along the same path, in the same number of steps. The one
// difference is the warm start's final time, shortened by the measured time since the last solve
// instead of the nominal period — equal but for rounding (1e-16 s), which Ipopt may resolve
// differently within its tolerances (1e-4 m, 1e-4 rad). Measured: the angles agree to 2.1e-5 rad
// and the end to 5e-7 m (from [-0.9, 0.3, 0]: to 1e-14). Tolerances: 1e-3 rad and 1e-4 m, the
// solver's tolerances with room.
TEST(AsyncReplanningLaw, WaitingForEachSolveIsTheReplanningLaw) {
  Fixture f;
  const Eigen::Vector3d& start = f.start;
  const std::vector<FrictionDisturbance> d = {{0, 1.25, 2.0, 6.0}, {1, 1.25, 2.0, 6.0}};
  const ClosedLoopRun sync = runClosedLoop(f.box, start, f.goal, f.p, d,
                                           ReplanningLaw(f.planner, f.p, f.goal, 6, 0.25), 60);
  AsyncReplanParams a = f.params;
  a.wait_for_solve = true;
  AsyncReplanningLaw law(f.planner, f.p, f.goal, 6, a);
  const ClosedLoopRun async = runClosedLoop(f.box, start, f.goal, f.p, d, law, 60);
  ASSERT_TRUE(sync.reached);
  EXPECT_TRUE(async.reached) << async.final_error.transpose();
  EXPECT_EQ(async.time, sync.time);
  EXPECT_LE((async.final_error - sync.final_error).norm(), 1e-4);
  ASSERT_EQ(async.trajectory.size(), sync.trajectory.size());
  double worst = 0.0;
  for (size_t k = 0; k < sync.trajectory.size(); ++k)
    worst = std::max(worst, std::abs(sync.trajectory[k](4) - async.trajectory[k](4)));
  EXPECT_LE(worst, 1e-3);
  const AsyncReplanStats& s = law.follower().stats();
  EXPECT_EQ(s.used, s.submitted);
  EXPECT_EQ(s.stale + s.foreign + s.failed, 0);
}

// Answers that arrive late, as on the robot, still deliver: on the model at the controller's
// 40 Hz, every answer is taken exactly 0.1 s (4 steps) after its solve was asked for — a
// deterministic stand-in for a solve's wall time, about twice a loop's p95 — so each plan is
// followed from 0.1 s into it, after the staleness check against the pose then. From the thesis's
// start [-0.9, -0.7, 0.5] under +25 % on the +y side for 2-6 s the law delivers within the goal
// tolerances (2 cm, 0.05 rad) as the synchronous law does, in about the same time (0.5 s: a few
// control steps, where a wrong plan would cost seconds); a right answer is never judged stale
// (the box followed the previous plan for 0.1 s, 1 cm, which differs from the new one by far less
// than the 1 cm / 0.025 rad tolerance).
TEST(AsyncReplanningLaw, AnswersTakenLateStillDeliver) {
  Fixture f;
  struct Late : PushLaw {
    AsyncReplanningLaw& law;
    double latency, asked_at = 0.0;
    Late(AsyncReplanningLaw& l, double s) : law(l), latency(s) {}
    PushDecision decide(double t, const Eigen::Vector3d& box) override {
      if (law.follower().solving() && t - asked_at >= latency - 1e-9) law.waitForSolve();
      const int before = law.follower().stats().submitted;
      const PushDecision d = law.decide(t, box);
      if (law.follower().stats().submitted != before) asked_at = t;
      return d;
    }
    void reset() override { law.reset(); }
    std::string name() const override { return "late"; }
  };
  const std::vector<FrictionDisturbance> d = {{0, 1.25, 2.0, 6.0}, {1, 1.25, 2.0, 6.0}};
  AsyncReplanningLaw law(f.planner, f.p, f.goal, 6, f.params, &f.table);
  Late late(law, 0.1);
  const ClosedLoopRun run = runClosedLoop(f.box, f.start, f.goal, f.p, d, late, 60, 0.025);
  const ClosedLoopRun sync = runClosedLoop(
      f.box, f.start, f.goal, f.p, d, ReplanningLaw(f.planner, f.p, f.goal, 6, 0.25), 60, 0.025);
  ASSERT_TRUE(sync.reached);
  EXPECT_TRUE(run.reached) << run.final_error.transpose() << " after " << run.time << " s";
  const AsyncReplanStats& s = law.follower().stats();
  EXPECT_GT(s.used, 10);
  EXPECT_EQ(s.stale + s.foreign + s.failed, 0);
  EXPECT_NEAR(run.time, sync.time, 0.5);  // measured: 12.0 s against 11.975 s
}

// Bad parameters are refused, naming the field; without a table the law pushes straight (phi 0)
// until its first plan.
TEST(AsyncReplanningLaw, RefusesBadParameters) {
  Fixture f;
  auto refused = [&](AsyncReplanParams a, const std::string& field) {
    try {
      AsyncReplanningLaw(f.planner, f.p, f.goal, 6, a);
      ADD_FAILURE() << field << " accepted";
    } catch (const ControlError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  AsyncReplanParams a;
  a.replan_period = 0.0;
  refused(a, "replan_period");
  a = AsyncReplanParams();
  a.deadline = -1.0;
  refused(a, "deadline");
  a.deadline = NAN;
  refused(a, "deadline");
  a = AsyncReplanParams();
  a.stale_position_tolerance = 0.0;
  refused(a, "stale_position_tolerance");
  a = AsyncReplanParams();
  a.stale_angle_tolerance = INFINITY;
  refused(a, "stale_angle_tolerance");
  EXPECT_THROW(AsyncReplanningLaw(f.planner, f.p, f.goal, 0, AsyncReplanParams()), ControlError);

  auto gate = std::make_shared<Gate>();
  AsyncReplanningLaw law(f.planner, f.p, f.goal, 6, f.params, nullptr, gated(gate));
  EXPECT_EQ(law.decide(0.0, f.start).phi, 0.0);
  gate->release(100);
}
