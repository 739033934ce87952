// The planner's limits and verdicts (issue 13): what a request may ask for, the wall-clock time
// limit and the cancel flag, concurrent plans, and the verdict judged by the terminal error (a far
// goal the closest-approach fallback reaches, a start that is already the goal).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <thread>

#include "point_push/planning/push_planner.h"

using namespace point_push;

namespace {

using Clock = std::chrono::steady_clock;

Body defaultBody() {
  return Body::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml");
}

PlanRequest request(const Eigen::Vector3d& start, const Eigen::Vector3d& goal, double speed = 0.1,
                    int segments = 6) {
  PlanRequest r;
  r.start = start;
  r.goal = goal;
  r.task.speed = speed;
  r.task.segments = segments;
  r.task.max_angle = 0.45;
  return r;
}

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The reproduction: every time-optimal start runs out of iterations far from this goal,
// and the closest-approach fallback lands on it (terminal error ~3e-10 m); it used to be called
// unreachable. Reached is judged by the terminal error against the planner's tolerances.
TEST(PlannerVerdict, FarGoalReachedByTheFallbackIsSolved) {
  const PlannerOptions o;
  const PlanResult p = PushPlanner(defaultBody(), o).plan(request({0, 0, 0}, {10, 10, 0}));
  ASSERT_TRUE(p.success) << p.message;
  EXPECT_EQ(p.status, PlanStatus::kSolved);
  EXPECT_LE(p.terminal_error.head<2>().cwiseAbs().maxCoeff(), o.position_tolerance);
  EXPECT_LE(std::abs(p.terminal_error(2)), o.angle_tolerance);
  // Not faster than the straight line at the contact's speed: 14.14 m at 0.1 m/s.
  EXPECT_GT(p.final_time, std::hypot(10.0, 10.0) / 0.1);
  ASSERT_FALSE(p.path.empty());
  EXPECT_NEAR(p.path.back()(0), p.final_time, 1e-9);
}

TEST(PlannerVerdict, StartAtTheGoalIsSolvedWithZeroTime) {
  const PushPlanner planner(defaultBody());
  // The second: the same pose with the heading one turn on (headings compare on the circle).
  for (const Eigen::Vector3d& goal :
       {Eigen::Vector3d(0.5, -0.2, 0.3), Eigen::Vector3d(0.5, -0.2, 0.3 + 2 * M_PI)}) {
    const PlanResult p = planner.plan(request({0.5, -0.2, 0.3}, goal));
    ASSERT_TRUE(p.success) << p.message;
    EXPECT_EQ(p.status, PlanStatus::kSolved);
    EXPECT_EQ(p.final_time, 0.0);
    EXPECT_EQ(p.angles.size(), 6u);
    ASSERT_EQ(p.path.size(), 1u);
    EXPECT_LE(p.terminal_error.norm(), 1e-12);
  }
}

TEST(PlannerLimits, EachOutOfRangeFieldIsRefusedByName) {
  const PushPlanner planner(defaultBody());
  const double nan = std::numeric_limits<double>::quiet_NaN(),
               inf = std::numeric_limits<double>::infinity();
  struct Case {
    PlanRequest r;
    const char* field;
  };
  std::vector<Case> cases;
  const PlanRequest ok = request({0, 0, 0}, {1, 0.3, 0});
  const char* pose_fields[2][3] = {{"start.x", "start.y", "start.theta"},
                                   {"goal.x", "goal.y", "goal.theta"}};
  for (int p = 0; p < 2; ++p) {
    for (int i = 0; i < 3; ++i) {
      for (double v : {nan, inf, -inf, 1e300, -1e9}) {
        PlanRequest r = ok;
        (p == 0 ? r.start : r.goal)(i) = v;
        cases.push_back({r, pose_fields[p][i]});
      }
    }
  }
  for (double v : {0.0, -0.1, 0.001, 1e-300, 1e300, nan, inf}) {
    PlanRequest r = ok;
    r.task.speed = v;
    cases.push_back({r, "speed"});
  }
  for (int n : {0, -1, 1000}) {
    PlanRequest r = ok;
    r.task.segments = n;
    cases.push_back({r, "segments"});
  }
  cases.push_back({request({0, 0, 0}, {100, 100, 0}), "goal must be within"});
  // Well inside every field's range, but 0.01 m/s over 12 m needs about 2 million RK4 steps.
  cases.push_back({request({0, 0, 0}, {12, 0, 0}, 0.01), "RK4 steps"});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.field);
    const auto t0 = Clock::now();
    const PlanResult p = planner.plan(c.r);
    EXPECT_EQ(p.status, PlanStatus::kInvalidRequest);
    EXPECT_FALSE(p.success);
    EXPECT_NE(p.message.find(c.field), std::string::npos) << p.message;
    EXPECT_LT(msSince(t0), 100.0);  // refused before any solve (a refusal takes microseconds)
  }
}

// A heading given with extra turns is the same request on the circle: the same plan.
TEST(PlannerLimits, HeadingsAreNormalised) {
  const PushPlanner planner(defaultBody());
  const PlanResult a = planner.plan(request({0, 0, 0.2}, {1, 0.3, 0.2}));
  const PlanResult b = planner.plan(request({0, 0, 0.2 + 6 * M_PI}, {1, 0.3, 0.2 - 4 * M_PI}));
  ASSERT_TRUE(a.success) << a.message;
  ASSERT_TRUE(b.success) << b.message;
  EXPECT_NEAR(b.final_time, a.final_time, 1e-9 * a.final_time);
  EXPECT_NEAR(b.path.front()(3), 0.2, 1e-12);  // wrapped into [-pi, pi]
}

// The 10 m goal above takes seconds: a 0.3 s limit stops it. Tolerance 1 s: the limit is checked
// after every Ipopt iteration (about 10 ms here), then the closest pose's path is integrated once.
TEST(PlannerLimits, TimeLimitStopsTheSolve) {
  PlannerOptions o;
  o.time_limit = 0.3;
  const auto t0 = Clock::now();
  const PlanResult p = PushPlanner(defaultBody(), o).plan(request({0, 0, 0}, {10, 10, 0}));
  const double ms = msSince(t0);
  EXPECT_EQ(p.status, PlanStatus::kDeadline);
  EXPECT_FALSE(p.success);
  EXPECT_NE(p.message.find("deadline"), std::string::npos) << p.message;
  EXPECT_GE(ms, 300.0);
  EXPECT_LT(ms, 1300.0);
  EXPECT_FALSE(p.path.empty());  // the closest attempt so far
  EXPECT_NEAR((p.final_pose - Eigen::Vector3d(10, 10, 0) - p.terminal_error).norm(), 0.0, 1e-9);
}

TEST(PlannerLimits, CancelFromAnotherThreadStopsTheSolve) {
  const PushPlanner planner(defaultBody());
  std::atomic<bool> cancel{false};
  const auto t0 = Clock::now();
  auto plan = std::async(std::launch::async, [&] {
    return planner.plan(request({0, 0, 0}, {10, 10, 0}), &cancel);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  cancel = true;
  const PlanResult p = plan.get();
  EXPECT_EQ(p.status, PlanStatus::kCancelled);
  EXPECT_NE(p.message.find("cancelled"), std::string::npos) << p.message;
  EXPECT_LT(msSince(t0), 1200.0);  // 0.2 s, then within an iteration and one path, as above
}

// Concurrent plans on one planner give what sequential ones give (nothing shared is written).
TEST(PlannerLimits, ConcurrentPlansMatchSequentialOnes) {
  const PushPlanner planner(defaultBody());
  const PlanRequest a = request({0, 0, 0}, {1, 0.3, 0}),
                    b = request({0, 0, 0}, {1, -0.3, 0.3}, 0.1, 8);
  const PlanResult sa = planner.plan(a), sb = planner.plan(b);
  ASSERT_TRUE(sa.success && sb.success);
  for (int round = 0; round < 3; ++round) {
    auto fa = std::async(std::launch::async, [&] { return planner.plan(a); });
    auto fb = std::async(std::launch::async, [&] { return planner.plan(b); });
    const PlanResult ca = fa.get(), cb = fb.get();
    EXPECT_EQ(ca.final_time, sa.final_time);
    EXPECT_EQ(cb.final_time, sb.final_time);
    EXPECT_EQ(ca.angles, sa.angles);
    EXPECT_EQ(cb.angles, sb.angles);
  }
}

}  // namespace
