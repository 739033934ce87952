// Time of one approach plan (planning/approach_planner.h), which the supervisor makes inside a
// control tick (40 Hz: 25 ms): in config/world.yaml's 6 m room with the 0.3 m box, the robot's
// disc 0.275 m (the tip's reach plus the 5 cm margin), from in front of the box to its
// pre-contact pose behind it (RRT-Connect, then the visibility-graph shortcut), and the common
// case with the way clear (one exact segment check, no sampling).
#include <benchmark/benchmark.h>

#include "point_push/planning/approach_planner.h"

using namespace point_push;

namespace {

std::vector<Obstacle> room() {
  return {{{0.0, 3.05}, {6.2, 0.1}, 0.0},
          {{0.0, -3.05}, {6.2, 0.1}, 0.0},
          {{3.05, 0.0}, {0.1, 6.0}, 0.0},
          {{-3.05, 0.0}, {0.1, 6.0}, 0.0}};
}

const std::vector<Obstacle> kBox = {{{0.3, 0.3}, {0.3, 0.3}, 0.0}};

}  // namespace

static void BM_ApproachRoundTheBox(benchmark::State& state) {
  const ApproachPlanner planner(room());
  for (auto _ : state) {
    ApproachPath p = planner.plan({1.0, 0.3}, {-0.195, 0.3}, kBox, 0.275, 0.275);
    if (!p.found) state.SkipWithError(p.message.c_str());
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_ApproachRoundTheBox)->Unit(benchmark::kMicrosecond);

static void BM_ApproachStraight(benchmark::State& state) {
  const ApproachPlanner planner(room());
  for (auto _ : state) {
    ApproachPath p = planner.plan({-1.5, -1.0}, {-0.195, 0.3}, kBox, 0.275, 0.275);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_ApproachStraight)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
