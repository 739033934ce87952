// rostest (test/ros/planner_load.test): the planner node under load and attack. A slow request
// in flight does not hold up a normal one; every request of a seeded stream of random and hostile
// ones is answered (success, or failure with a message) within the deadline + margin, and the
// node serves after them; requests the service used to answer with a service error or a wrong
// verdict; and SIGINT ends a node that is solving. Deadline, margin and counts are <param>s.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <future>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "point_push/PlanPush.h"

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Sec. 3.3.1's case: about 10 ms.
point_push::PlanPush normalRequest() {
  point_push::PlanPush srv;
  srv.request.goal.x = 1.0;
  srv.request.goal.y = 0.3;
  srv.request.speed = 0.1;
  srv.request.segments = 6;
  srv.request.max_angle = 0.45;
  return srv;
}

// A reachable goal 14 m away at 0.1 m/s: several seconds of solving (about 8 s on one core),
// beyond the test's 3 s deadline.
point_push::PlanPush slowRequest() {
  point_push::PlanPush srv = normalRequest();
  srv.request.goal.x = 10.0;
  srv.request.goal.y = 10.0;
  return srv;
}

/// One call on its own connection (so that calls from several threads are independent), timed.
struct Timed {
  bool called = false;
  point_push::PlanPush srv;
  double seconds = 0.0;
};
Timed timedCall(const std::string& service, point_push::PlanPush srv) {
  Timed t;
  const auto t0 = Clock::now();
  t.called = ros::service::call(service, srv);
  t.seconds = secondsSince(t0);
  t.srv = srv;
  return t;
}

class PlannerLoadTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ros::NodeHandle pnh("~");
    for (const auto& [name, value] :
         {std::pair<const char*, double*>{"service_timeout", &service_timeout_},
          {"deadline", &deadline_},
          {"margin", &margin_},
          {"sigint_exit", &sigint_exit_}}) {
      ASSERT_TRUE(pnh.getParam(name, *value)) << "missing <param name=\"" << name << "\">";
    }
    ASSERT_TRUE(pnh.getParam("fuzz_requests", fuzz_requests_));
    ASSERT_TRUE(pnh.getParam("fuzz_seed", fuzz_seed_));
    ASSERT_TRUE(ros::service::waitForService("plan_push", ros::Duration(service_timeout_)))
        << "no plan_push service after " << service_timeout_ << " s";
  }

  /// Answered as the service promises: the call succeeds, within deadline + margin, and the
  /// answer is a plan that reaches the goal or a failure that says why.
  void expectAnswered(const Timed& t) const {
    ASSERT_TRUE(t.called) << "the service call itself failed (node died, or a service error)";
    EXPECT_LE(t.seconds, deadline_ + margin_);
    const auto& res = t.srv.response;
    if (res.success) {
      ASSERT_EQ(res.terminal_error.size(), 3u);
      // The planner's tolerances (PlannerOptions: 0.1 mm, 0.1 mrad).
      EXPECT_LE(std::hypot(res.terminal_error[0], res.terminal_error[1]), 1.5e-4);
      EXPECT_LE(std::abs(res.terminal_error[2]), 1e-4);
      EXPECT_FALSE(res.path.poses.empty());
    } else {
      EXPECT_FALSE(res.message.empty());
    }
  }

  double service_timeout_ = 0.0;  // [s]
  double deadline_ = 0.0;         // [s]
  double margin_ = 0.0;           // [s]
  double sigint_exit_ = 0.0;      // [s]
  int fuzz_requests_ = 0;
  int fuzz_seed_ = 0;
};

// The "what must be shown": with a slow request in flight, a normal one is answered
// within its deadline + 1 s (here it takes milliseconds: it has its own thread), and the slow one
// is stopped at the deadline, saying so.
TEST_F(PlannerLoadTest, SlowRequestInFlightDoesNotHoldUpANormalOne) {
  auto slow = std::async(std::launch::async, [] { return timedCall("plan_push", slowRequest()); });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the slow one is solving
  const Timed normal = timedCall("plan_push", normalRequest());
  expectAnswered(normal);
  EXPECT_TRUE(normal.srv.response.success) << normal.srv.response.message;
  const Timed s = slow.get();
  ASSERT_TRUE(s.called);
  EXPECT_LE(s.seconds, deadline_ + margin_);
  EXPECT_FALSE(s.srv.response.success);
  EXPECT_EQ(s.srv.response.message.rfind("deadline", 0), 0u) << s.srv.response.message;
  EXPECT_EQ(s.srv.response.terminal_error.size(), 3u);  // the closest pose so far
}

// The costliest kind of request the planner accepts (0.01 m/s over 2.5 m: about 110 000 RK4 steps
// per evaluation, 0.3 s per iteration; about 2 minutes to solve) is stopped at the deadline too.
TEST_F(PlannerLoadTest, HeaviestAcceptedRequestStopsAtTheDeadline) {
  point_push::PlanPush srv = normalRequest();
  srv.request.goal.x = 2.5;
  srv.request.goal.y = 0.5;
  srv.request.speed = 0.01;
  const Timed t = timedCall("plan_push", srv);
  expectAnswered(t);
  EXPECT_FALSE(t.srv.response.success);
  EXPECT_EQ(t.srv.response.message.rfind("deadline", 0), 0u) << t.srv.response.message;
}

// Used to be a service error ("Duration is out of dual 32-bit range", from the path's stamps).
TEST_F(PlannerLoadTest, FarGoalIsRefusedNotAServiceError) {
  point_push::PlanPush srv = normalRequest();
  srv.request.goal.x = 1e9;
  const Timed t = timedCall("plan_push", srv);
  expectAnswered(t);
  EXPECT_FALSE(t.srv.response.success);
  EXPECT_NE(t.srv.response.message.find("goal.x"), std::string::npos) << t.srv.response.message;
}

// Used to be "not reached": nothing to push is a plan of t_f = 0.
TEST_F(PlannerLoadTest, StartAtTheGoalIsAPlanOfZeroTime) {
  point_push::PlanPush srv = normalRequest();
  srv.request.start = srv.request.goal;
  const Timed t = timedCall("plan_push", srv);
  expectAnswered(t);
  EXPECT_TRUE(t.srv.response.success) << t.srv.response.message;
  EXPECT_EQ(t.srv.response.final_time, 0.0);
  EXPECT_EQ(t.srv.response.path.poses.size(), 1u);
}

// A number as a careless or hostile client may send it: one time in five a special value (so
// that about a fifth of the requests have none and are solved, or stopped at the deadline).
double hostile(std::mt19937& rng, double lo, double hi) {
  const double nan = std::numeric_limits<double>::quiet_NaN(),
               inf = std::numeric_limits<double>::infinity();
  static const std::vector<double> specials = {nan,   inf, -inf, 1e300,  -1e300, 1e9,  -1e9, 1e4,
                                               100.5, 0.0, -0.0, 1e-300, 5e-324, -1.0, 25.0, 0.001};
  if (std::uniform_int_distribution<int>(0, 4)(rng) == 0)
    return specials[std::uniform_int_distribution<size_t>(0, specials.size() - 1)(rng)];
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

int hostileSegments(std::mt19937& rng) {
  static const std::vector<int> specials = {0,
                                            1,
                                            -1,
                                            2,
                                            200,
                                            201,
                                            1000,
                                            std::numeric_limits<int>::max(),
                                            std::numeric_limits<int>::min()};
  if (std::uniform_int_distribution<int>(0, 4)(rng) == 0)
    return specials[std::uniform_int_distribution<size_t>(0, specials.size() - 1)(rng)];
  return std::uniform_int_distribution<int>(1, 12)(rng);
}

TEST_F(PlannerLoadTest, SeededHostileRequestsAreAllAnswered) {
  std::mt19937 rng(static_cast<unsigned>(fuzz_seed_));
  int succeeded = 0, refused = 0;
  const auto t0 = Clock::now();
  for (int i = 0; i < fuzz_requests_; ++i) {
    point_push::PlanPush srv;
    srv.request.start.x = hostile(rng, -2, 2);
    srv.request.start.y = hostile(rng, -2, 2);
    srv.request.start.theta = hostile(rng, -4, 4);
    srv.request.goal.x = hostile(rng, -2, 2);
    srv.request.goal.y = hostile(rng, -2, 2);
    srv.request.goal.theta = hostile(rng, -4, 4);
    srv.request.speed = hostile(rng, 0.02, 1.0);
    srv.request.segments = hostileSegments(rng);
    srv.request.max_angle = hostile(rng, 0.05, 1.6);
    SCOPED_TRACE("request " + std::to_string(i));
    const Timed t = timedCall("plan_push", srv);
    expectAnswered(t);
    if (!t.called) break;  // the node is gone: the rest would only repeat the failure
    (t.srv.response.success ? succeeded : refused) += 1;
  }
  std::cout << fuzz_requests_ << " requests in " << secondsSince(t0) << " s: " << succeeded
            << " plans, " << refused << " refused, unreachable or stopped" << std::endl;
  // Both kinds occur, so the stream tests both paths (fixed seed: the counts are the same every
  // run).
  EXPECT_GT(succeeded, 0);
  EXPECT_GT(refused, 0);
  // Still serving.
  const Timed after = timedCall("plan_push", normalRequest());
  expectAnswered(after);
  EXPECT_TRUE(after.srv.response.success) << after.srv.response.message;
}

// A second planner node, started here (so that this test knows its pid), gets SIGINT while it
// solves the slow request with a long deadline: it stops solving and exits cleanly.
TEST_F(PlannerLoadTest, SigintEndsANodeThatIsSolving) {
  const std::string body = std::string("_body_file:=") + POINT_PUSH_SOURCE_DIR + "/config/box.yaml";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(PLANNER_NODE_EXECUTABLE, PLANNER_NODE_EXECUTABLE, "__name:=sigint_planner",
          "__ns:=/sigint_test", body.c_str(), "_deadline:=120.0", static_cast<char*>(nullptr));
    _exit(127);
  }
  bool exited = false;
  int status = 0;
  if (ros::service::waitForService("/sigint_test/plan_push", ros::Duration(service_timeout_))) {
    auto slow = std::async(std::launch::async,
                           [] { return timedCall("/sigint_test/plan_push", slowRequest()); });
    std::this_thread::sleep_for(std::chrono::seconds(1));  // solving, seconds from its end
    ASSERT_EQ(kill(pid, SIGINT), 0);
    const auto t0 = Clock::now();
    while (!exited && secondsSince(t0) < 20.0) {
      exited = waitpid(pid, &status, WNOHANG) == pid;
      if (!exited) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const double took = secondsSince(t0);
    EXPECT_TRUE(exited) << "the node ignored SIGINT for 20 s";
    EXPECT_LE(took, sigint_exit_);
    const Timed s = slow.get();  // answered "cancelled", or the connection closed
    if (s.called) {
      EXPECT_FALSE(s.srv.response.success) << s.srv.response.message;
    }
  } else {
    ADD_FAILURE() << "the second planner node did not come up";
  }
  if (!exited) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  } else {
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  }
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "planner_load_test");
  ros::NodeHandle keep_node_up;  // the node shuts down when its last NodeHandle goes
  return RUN_ALL_TESTS();
}
