// What a warm-started re-plan costs (replanning_law.h's solveReplan, which the async law's worker
// runs: async_replanning_law.h), and what the control step costs while one runs. The re-plans
// are the ones a real push asks for, recorded from the law on the model (wait_for_solve, so the
// same queries every run) and each solved once per repetition, so the percentiles are over the
// push's solves:
//   direct: the replanning law (t_f <= 30 s, no loops) from the thesis's start [-0.9, -0.7, 0.5]
//           under the temporary disturbance (+25 % on the +y side, 2-6 s), every warm-started
//           solve of the push;
//   loop:   the law with loops from a pose where no direct approach is left
//           ((-0.407, -0.283, 0.594), where +25 % for 2-6 s leaves the box), every warm-started
//           re-plan of the loop (t_f beyond 30 s).
// p95 and max are computed over the repetitions (ComputeStatistics).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <vector>

#include "point_push/control/async_replanning_law.h"
#include "point_push/control/closed_loop.h"

using namespace point_push;

namespace {

double percentile(const std::vector<double>& v, double q) {
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  if (s.empty()) return 0.0;
  // Nearest rank: the smallest value with at least q of the samples at or below it.
  const size_t rank = static_cast<size_t>(std::ceil(q * s.size()));
  return s[std::min(s.size(), std::max<size_t>(rank, 1)) - 1];
}
double p95(const std::vector<double>& v) { return percentile(v, 0.95); }
double maximum(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

// The warm-started queries of one push of the law on the model.
std::vector<ReplanQuery> recordPush(const Eigen::Vector3d& start,
                                    const std::vector<FrictionDisturbance>& d, bool loops) {
  const Body box = Body::thesisBox();
  PushControllerParams p;
  PlannerOptions o;
  o.max_final_time = 30.0;
  const PushPlanner planner(box, o);
  AsyncReplanParams a;
  a.allow_loops = loops;
  a.deadline = 0.0;
  a.wait_for_solve = true;
  std::vector<ReplanQuery> out;
  AsyncReplanningLaw law(planner, p, Eigen::Vector3d::Zero(), 6, a, nullptr,
                         [&](const ReplanQuery& q, const std::atomic<bool>* cancel) {
                           const bool in_loop =
                               !q.warm_start.empty() && q.warm_start.back() > o.max_final_time;
                           if (!q.warm_start.empty() && in_loop == loops) out.push_back(q);
                           return solveReplan(q, cancel);
                         });
  runClosedLoop(box, start, Eigen::Vector3d::Zero(), p, d, law, 120.0, 0.05,
                loops ? std::numeric_limits<double>::infinity() : 0.5);
  return out;
}

const std::vector<ReplanQuery>& directQueries() {
  static const std::vector<ReplanQuery> q = recordPush(
      Eigen::Vector3d(-0.9, -0.7, 0.5), {{0, 1.25, 2.0, 6.0}, {1, 1.25, 2.0, 6.0}}, false);
  return q;
}
const std::vector<ReplanQuery>& loopQueries() {
  static const std::vector<ReplanQuery> q =
      recordPush(Eigen::Vector3d(-0.407, -0.283, 0.594), {}, true);
  return q;
}

// One recorded re-plan per iteration, the next one each time.
void replay(benchmark::State& state, const std::vector<ReplanQuery>& queries) {
  static size_t next = 0;
  int solved = 0, n = 0;
  for (auto _ : state) {
    const PlanResult r = solveReplan(queries[next++ % queries.size()]);
    solved += r.success;
    ++n;
  }
  state.counters["solves_in_push"] = static_cast<double>(queries.size());
  state.counters["solved_fraction"] = n > 0 ? double(solved) / n : 0.0;
}

void BM_WarmReplanDirect(benchmark::State& state) { replay(state, directQueries()); }
void BM_WarmReplanLoop(benchmark::State& state) { replay(state, loopQueries()); }

// The control step while a solve is in flight (held by a solver that waits until released):
// what the 40 Hz timer pays for the law instead of the solve.
void BM_AsyncStepWhileSolving(benchmark::State& state) {
  std::mutex m;
  std::condition_variable cv;
  bool release = false;
  const PushPlanner planner(Body::thesisBox());
  PushControllerParams p;
  AsyncReplanParams a;
  a.deadline = 0.0;
  AsyncReplanningLaw law(planner, p, Eigen::Vector3d::Zero(), 6, a, nullptr,
                         [&](const ReplanQuery&, const std::atomic<bool>* cancel) {
                           std::unique_lock<std::mutex> l(m);
                           while (!cv.wait_for(l, std::chrono::milliseconds(1),
                                               [&] { return release || cancel->load(); })) {
                           }
                           return PlanResult();
                         });
  const Eigen::Vector3d pose(-0.9, -0.7, 0.5);
  double t = 0.0;
  for (auto _ : state) benchmark::DoNotOptimize(law.decide(t += 0.025, pose));
  {
    std::lock_guard<std::mutex> l(m);
    release = true;
  }
  cv.notify_all();
  law.waitForSolve();
}

}  // namespace

// Each repetition one solve (Iterations(1)), one repetition per recorded solve: the statistics
// are over the push's solves. The pushes are recorded before any timing starts.
int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const int direct = static_cast<int>(directQueries().size()),
            loop = static_cast<int>(loopQueries().size());
  benchmark::RegisterBenchmark("BM_WarmReplanDirect", BM_WarmReplanDirect)
      ->Iterations(1)
      ->Repetitions(direct)
      ->ComputeStatistics("p95", p95)
      ->ComputeStatistics("max", maximum)
      ->DisplayAggregatesOnly(true)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_WarmReplanLoop", BM_WarmReplanLoop)
      ->Iterations(1)
      ->Repetitions(loop)
      ->ComputeStatistics("p95", p95)
      ->ComputeStatistics("max", maximum)
      ->DisplayAggregatesOnly(true)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_AsyncStepWhileSolving", BM_AsyncStepWhileSolving)
      ->Iterations(2000)
      ->Repetitions(20)
      ->ComputeStatistics("p95", p95)
      ->DisplayAggregatesOnly(true)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
