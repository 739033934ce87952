// Building the default feedback table (thesis Sec. 4.2's grid: 580 distinct plans at 0.1 m/s,
// |phi| <= 0.45, N = 6, t_f <= 30 s) on all cores, wall time: the issue asks for at most 60 s on
// this 2-core machine. One iteration (it takes tens of seconds); counters: plans solved, samples.
#include <benchmark/benchmark.h>

#include "point_push/control/table_builder.h"

using namespace point_push;

namespace {

void BM_BuildDefaultTable(benchmark::State& state) {
  const Body box = Body::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml");
  PushTask task;
  task.speed = 0.1;
  task.segments = 6;
  task.max_angle = 0.45;
  PlannerOptions o;
  o.max_final_time = 30.0;
  TableBuild b;
  for (auto _ : state) b = buildTable(box, task, TableGrid(), o);
  state.counters["plans_solved"] = b.solved;
  state.counters["plans_failed"] = static_cast<double>(b.failed.size());
  state.counters["samples"] = static_cast<double>(b.samples.size());
}
BENCHMARK(BM_BuildDefaultTable)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
