// What the adaptive law (adaptive_law.h, beyond the thesis) costs per decision: one refit of
// the one-sided friction estimate (every 50 ms control step: a grid of 13 and 20 golden-section
// runs of the model over the 0.5 s window), and the Ipopt re-plans it makes every 0.25 s once a
// disturbance is seen — a direct one on the estimated body from the thesis's start
// [-0.9, -0.7, 0.5] 2 s into the push, and one with room for a loop (the planner's automatic
// t_f limit) from a pose the direct approach can no longer deliver from.
#include <benchmark/benchmark.h>

#include <cmath>

#include "point_push/control/friction_estimator.h"
#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/point_contact_model.h"
#include "point_push/planning/push_planner.h"

using namespace point_push;

namespace {

// 0.6 s of poses (every 50 ms) of the box under +50 % on its +y side, the angle sweeping.
struct Poses {
  std::vector<double> t, phi;
  std::vector<Eigen::Vector3d> pose;
};

const Poses& disturbedPoses() {
  static const Poses p = [] {
    Poses out;
    const PointContactModel model(withSideFriction(Body::thesisBox(), 0.5));
    PushState s(-0.9, -0.7, 0.5, 0.0);
    double phi = 0.0;
    for (int k = 0; k <= 12; ++k) {
      out.t.push_back(0.05 * k);
      out.pose.push_back(s.head<3>());
      out.phi.push_back(phi);
      phi = 0.3 * std::sin(2.0 * k * 0.05);
      auto f = [&](double, const PushState& y) { return model.derivative(y, 0.1, phi); };
      for (int i = 0; i < 10; ++i) s = rk4Step(f, 0.05 * k + 0.005 * i, s, 0.005);
    }
    return out;
  }();
  return p;
}

void BM_SideFrictionEstimatorRefit(benchmark::State& state) {
  const Body box = Body::thesisBox();
  const Poses& p = disturbedPoses();
  double c = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    SideFrictionEstimator e(box, PushTask());
    for (size_t k = 0; k + 1 < p.t.size(); ++k) e.add(p.t[k], p.pose[k], p.phi[k]);
    state.ResumeTiming();
    e.add(p.t.back(), p.pose.back(), p.phi.back());  // the window is full: one refit
    c = e.estimate();
  }
  state.counters["estimate"] = c;
}
BENCHMARK(BM_SideFrictionEstimatorRefit)->Unit(benchmark::kMillisecond);

void BM_AdaptiveReplanDirect(benchmark::State& state) {
  PlannerOptions o;
  o.max_final_time = 30.0;
  const PushPlanner planner(withSideFriction(Body::thesisBox(), 0.5), o);
  PlanRequest r;
  r.start =
      Eigen::Vector3d(-0.726, -0.620, 0.708);  // 2 s along the nominal plan from [-0.9, -0.7, 0.5]
  bool ok = false;
  for (auto _ : state) ok = planner.plan(r).success;
  state.counters["solved"] = ok;
}
BENCHMARK(BM_AdaptiveReplanDirect)->Unit(benchmark::kMillisecond);

void BM_AdaptiveReplanLoop(benchmark::State& state) {
  const PushPlanner planner(Body::thesisBox());  // automatic t_f limit: room for loops
  PlanRequest r;
  r.start =
      Eigen::Vector3d(-0.407, -0.283, 0.594);  // after +25 % for 2-6 s: no direct approach left
  double tf = 0.0;
  for (auto _ : state) tf = planner.plan(r).final_time;
  state.counters["final_time_s"] = tf;
}
BENCHMARK(BM_AdaptiveReplanLoop)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
