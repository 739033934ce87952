// Speed of the feedback law's lookup (thesis Sec. 4.2), which the controller runs at every control
// tick: a table of 600 plans x 40 samples = 24000 samples (feedback_table_synthetic.h: smooth
// trajectories from starts on x = -1 m, y in [-1, 1] m, theta in [-pi/2, pi/2] rad, to the goal),
// queried along 50 held-out trajectories at 400 poses each (3-4 mm apart, a controller's ticks),
// fixed seeds. The issue asks for a median of at most 5 us per lookup with the cursor hint.
// Each lookup is timed on its own (manual time); the counters median_us and p99_us are over all
// lookups of the run, the reported time per iteration is their mean.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include "../core/feedback_table_synthetic.h"
#include "point_push/control/feedback_table.h"

using namespace point_push;

namespace {

using Clock = std::chrono::steady_clock;

const FeedbackTable& planTable() {
  static const FeedbackTable table(synthetic::planSamples(600, 40, 1), TableInfo{});
  return table;
}

const std::vector<Eigen::Vector3d>& trajectoryQueries() {
  static const std::vector<Eigen::Vector3d> queries = [] {
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> y(-1.0, 1.0), theta(-M_PI / 2, M_PI / 2);
    std::vector<Eigen::Vector3d> q;
    for (int plan = 0; plan < 50; ++plan) {
      const std::vector<Eigen::Vector3d> t = synthetic::trajectory(y(rng), theta(rng), 400);
      q.insert(q.end(), t.begin(), t.end());
    }
    return q;
  }();
  return queries;
}

void lookups(benchmark::State& state, bool hinted) {
  const FeedbackTable& table = planTable();
  const std::vector<Eigen::Vector3d>& queries = trajectoryQueries();
  std::vector<double> times;
  times.reserve(1 << 20);
  FeedbackTable::Cursor cursor;
  size_t i = 0;
  long outside = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& q = queries[i];
    i = i + 1 == queries.size() ? 0 : i + 1;
    const auto t0 = Clock::now();
    const FeedbackTable::Lookup l = table.lookup(q, hinted ? &cursor : nullptr);
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(l);
    outside += !l.inside;
    const double dt = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(dt);
    if (times.size() < times.capacity()) times.push_back(dt);
  }
  std::sort(times.begin(), times.end());
  if (!times.empty()) {
    state.counters["median_us"] = 1e6 * times[times.size() / 2];
    state.counters["p99_us"] = 1e6 * times[times.size() * 99 / 100];
  }
  state.counters["outside_pct"] = 100.0 * outside / std::max<double>(1.0, state.iterations());
  if (hinted)
    state.counters["same_cell_pct"] =
        100.0 * cursor.reuses() / std::max<double>(1.0, state.iterations());
}

void BM_FeedbackTableLookup_Hinted(benchmark::State& state) { lookups(state, true); }
BENCHMARK(BM_FeedbackTableLookup_Hinted)->UseManualTime()->Unit(benchmark::kMicrosecond);

void BM_FeedbackTableLookup_NoHint(benchmark::State& state) { lookups(state, false); }
BENCHMARK(BM_FeedbackTableLookup_NoHint)->UseManualTime()->Unit(benchmark::kMicrosecond);

// Building the 24000-sample table (Delaunay triangulation, hull tree): what load() costs on top of
// parsing.
void BM_FeedbackTableBuild_24000(benchmark::State& state) {
  const std::vector<TableSample> samples = synthetic::planSamples(600, 40, 1);
  for (auto _ : state) {
    const FeedbackTable table(samples, TableInfo{});
    benchmark::DoNotOptimize(table.vertexCount());
  }
}
BENCHMARK(BM_FeedbackTableBuild_24000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
