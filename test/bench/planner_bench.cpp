// Planning speed (thesis ch. 3, Table 3.1's case): goal [1, 0.3, 0] from the origin at 0.1 m/s,
// |phi| <= 0.45, contact at the face centre. Ipopt (exact sensitivities, L-BFGS) against the
// thesis's own method, Nelder-Mead on an exact penalty, on the same model in the same run. The
// counters report each method's final time [s] and iterations, so "faster at an equal or shorter
// final time" can be read off one table. Ipopt with our dense KKT solver (the default) and with
// MUMPS side by side.
#include <benchmark/benchmark.h>

#include "point_push/planning/push_planner.h"
#include "point_push/planning/rolling_problem.h"

using namespace point_push;

namespace {

PlanRequest thesisCase(int segments) {
  PlanRequest r;
  r.goal = Eigen::Vector3d(1.0, 0.3, 0.0);
  r.task.speed = 0.1;
  r.task.segments = segments;
  r.task.max_angle = 0.45;
  return r;
}

const Body& box() {
  static const Body b = Body::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml");
  return b;
}

void report(benchmark::State& state, const PlanResult& p) {
  state.counters["final_time_s"] = p.final_time;
  state.counters["iterations"] = p.iterations;
  state.counters["success"] = p.success ? 1 : 0;
}

void BM_PlanIpopt(benchmark::State& state) {
  PlannerOptions o;
  o.multi_start = state.range(1) != 0;
  o.linear_solver = state.range(2) == 0 ? "dense" : "mumps";
  const PushPlanner planner(box(), o);
  const PlanRequest r = thesisCase(static_cast<int>(state.range(0)));
  PlanResult p;
  for (auto _ : state) benchmark::DoNotOptimize(p = planner.plan(r));
  report(state, p);
}
// (segments, multi-start, Ipopt's linear solver: 0 our dense KKT solver, the default; 1 MUMPS)
BENCHMARK(BM_PlanIpopt)
    ->Args({6, 0, 0})
    ->Args({6, 1, 0})
    ->Args({18, 0, 0})
    ->Args({6, 0, 1})
    ->Args({18, 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->DisplayAggregatesOnly(true);

void BM_PlanNelderMead(benchmark::State& state) {
  const PushPlanner planner(box());
  const PlanRequest r = thesisCase(static_cast<int>(state.range(0)));
  PlanResult p;
  for (auto _ : state) benchmark::DoNotOptimize(p = planner.planNelderMead(r));
  report(state, p);
}
BENCHMARK(BM_PlanNelderMead)
    ->Arg(6)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3)
    ->DisplayAggregatesOnly(true);

// The curved-fence variant (Sec. 3.3.2, Fig. 3.9's case: 50 mm robot, N = 6), all five starts of
// planRolling; one plan per repetition (seconds each).
void BM_PlanRollingFence(benchmark::State& state) {
  RollingPlanRequest q;
  q.robot_radius = state.range(0) / 1000.0;
  RollingPlanResult p;
  for (auto _ : state) benchmark::DoNotOptimize(p = planRolling(box(), q));
  state.counters["final_time_s"] = p.final_time;
  state.counters["iterations"] = p.iterations;
  state.counters["success"] = p.success ? 1 : 0;
  state.counters["ms_per_iteration"] = p.iterations > 0 ? p.solve_ms / p.iterations : 0.0;
}
BENCHMARK(BM_PlanRollingFence)->Arg(50)->Arg(500)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
