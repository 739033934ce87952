// Speed of the model the planner runs millions of times: a 10 s push at 1 ms RK4 steps of the
// fixed-contact model (Eq. 2.17) with the four supports of Table 2.2. The issue asks for at least
// one million steps per second on one core; items_per_second below counts RK4 steps.
#include <benchmark/benchmark.h>

#include "point_push/mechanics/contact_dynamics.h"
#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/point_contact_model.h"

using namespace point_push;

namespace {

Body defaultBody() {
  return Body::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml");
}

void BM_PointContactRk4_10s_1ms(benchmark::State& state) {
  const PointContactModel model(defaultBody());
  const double v = 0.5, phi = 0.5, h = 1e-3;
  auto f = [&](double, const PushState& s) { return model.derivative(s, v, phi); };
  for (auto _ : state) {
    PushState s = PushState::Zero();
    for (int k = 0; k < 10000; ++k) s = rk4Step(f, k * h, s, h);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations() * 10000);
}
BENCHMARK(BM_PointContactRk4_10s_1ms)->Unit(benchmark::kMicrosecond);

// The same push with the adaptive Dormand-Prince integrator (tolerance 1e-9), for comparison:
// items are accepted steps.
void BM_PointContactAdaptive_10s(benchmark::State& state) {
  const PointContactModel model(defaultBody());
  const double v = 0.5, phi = 0.5;
  auto f = [&](double, const PushState& s) { return model.derivative(s, v, phi); };
  long steps = 0;
  for (auto _ : state) {
    AdaptiveIntegrator integ;
    PushState s = PushState::Zero();
    integ.advance(f, 0.0, s, 10.0);
    steps += integ.acceptedSteps();
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(steps);
}
BENCHMARK(BM_PointContactAdaptive_10s)->Unit(benchmark::kMicrosecond);

// The 3-DOF sliding-contact model (mu_c = 0.5), 10 s sampled at 10 ms: what `simulate
// --contact-friction` costs.
void BM_ContactDynamics_10s(benchmark::State& state) {
  ContactParams p;
  p.contact_friction = 0.5;
  const ContactDynamics dyn(defaultBody(), p);
  for (auto _ : state) {
    const ContactResult r = dyn.simulate(
        bodyFixedPush(0.5, 0.3), dyn.initialBodyFixed({0, 0, 0}, 0.5, 0.3), 0.0, 10.0, 0.01, true);
    benchmark::DoNotOptimize(r.samples.data());
  }
}
BENCHMARK(BM_ContactDynamics_10s)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
