// What the friction estimate on laser poses (laser_friction_estimator.h) costs: one update with
// its window full (a tracker pose arrives, 2 s of 10 Hz poses and 40 Hz commands are refitted:
// the scan of the c grid with a Huber fit per node), which the controller does once per scan;
// a command (every 40 Hz tick); and building the rate table (once per law, at construction).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "point_push/control/friction_estimator.h"
#include "point_push/control/laser_friction_estimator.h"
#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/point_contact_model.h"

using namespace point_push;

namespace {

// 2.5 s of the box under +50 % on its +y side from [-0.9, -0.7, 0.5]: the angle commanded every
// 25 ms, a pose with 6 mrad of heading noise every 100 ms.
struct Stream {
  std::vector<std::pair<double, double>> commands;
  std::vector<std::pair<double, Eigen::Vector3d>> poses;
};

const Stream& disturbedStream() {
  static const Stream st = [] {
    Stream out;
    const PointContactModel model(withSideFriction(Body::thesisBox(), 0.5));
    std::mt19937_64 rng(1);
    std::normal_distribution<double> normal;
    PushState s(-0.9, -0.7, 0.5, 0.0);
    for (int k = 0; k <= 100; ++k) {
      const double t = 0.025 * k, phi = 0.3 * std::sin(2.0 * t);
      if (k % 4 == 0)
        out.poses.emplace_back(t, s.head<3>() + Eigen::Vector3d(0.0, 0.0, 0.006 * normal(rng)));
      out.commands.emplace_back(t, phi);
      auto f = [&](double, const PushState& y) { return model.derivative(y, 0.1, phi); };
      for (int i = 0; i < 5; ++i) s = rk4Step(f, t + 0.005 * i, s, 0.005);
    }
    return out;
  }();
  return st;
}

// The estimator fed everything but the last pose (the window is then full).
LaserFrictionEstimator primed() {
  const Stream& st = disturbedStream();
  LaserFrictionEstimator e(Body::thesisBox(), 0.1);
  size_t c = 0;
  for (size_t k = 0; k + 1 < st.poses.size(); ++k) {
    while (c < st.commands.size() && st.commands[c].first <= st.poses[k].first)
      e.command(st.commands[c].first, st.commands[c].second), ++c;
    e.measure(st.poses[k].first, st.poses[k].second);
  }
  while (c < st.commands.size() && st.commands[c].first < st.poses.back().first)
    e.command(st.commands[c].first, st.commands[c].second), ++c;
  return e;
}

void BM_LaserFrictionEstimatorUpdate(benchmark::State& state) {
  const LaserFrictionEstimator ready = primed();
  const auto& last = disturbedStream().poses.back();
  double c = 0.0;
  int poses = 0;
  for (auto _ : state) {
    state.PauseTiming();
    LaserFrictionEstimator e = ready;
    state.ResumeTiming();
    e.measure(last.first, last.second);  // the refit
    c = e.estimate().excess;
    poses = e.estimate().poses;
  }
  state.counters["estimate"] = c;
  state.counters["poses"] = poses;
}
BENCHMARK(BM_LaserFrictionEstimatorUpdate)->Unit(benchmark::kMicrosecond);

void BM_LaserFrictionEstimatorCommand(benchmark::State& state) {
  LaserFrictionEstimator e(Body::thesisBox(), 0.1);
  double t = 0.0;
  for (auto _ : state) e.command(t += 0.025, 0.1);
}
BENCHMARK(BM_LaserFrictionEstimatorCommand)->Unit(benchmark::kNanosecond);

void BM_LaserFrictionEstimatorRateTable(benchmark::State& state) {
  const Body box = Body::thesisBox();
  for (auto _ : state) benchmark::DoNotOptimize(LaserFrictionEstimator(box, 0.1));
}
BENCHMARK(BM_LaserFrictionEstimatorRateTable)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
