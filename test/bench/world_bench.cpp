// Speed of the simulated world (target: at least 10x real time with the laser on): one iteration
// is one simulated second of the robot pushing the box (contacts active) in the room of
// config/world.yaml, with the scanner's scans rendered at its rate (ray casting and the sensor
// model). "x_real_time" = simulated seconds per wall second. Both scanner presets, and the
// physics alone for comparison.
#include <benchmark/benchmark.h>

#include "point_push/sim/world.h"

using namespace point_push;

namespace {

void pushSecond(benchmark::State& state, const std::string& laser) {
  WorldConfig c =
      WorldConfig::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/world.yaml");
  if (!laser.empty()) c.laser.spec = LaserSpec::preset(laser);
  c.robot_start = {-1.0, 0.0, 0.0};
  c.box_start = {-1.0 + 0.225 + 0.15, 0.0, 0.2};  // the tip in contact, turned: not a trivial push
  World w(Body::thesisBox(), c);
  w.command(0.1, 0.05);
  const long steps = std::lround(1.0 / w.timestep());
  const long scan_every = std::lround(1.0 / (c.laser.spec.rate * w.timestep()));
  long k = 0, scans = 0;
  for (auto _ : state) {
    for (long i = 0; i < steps; ++i) {
      w.step();
      if (!laser.empty() && ++k % scan_every == 0) {
        const Scan s = w.scan();
        benchmark::DoNotOptimize(s.ranges.data());
        ++scans;
      }
    }
  }
  state.counters["x_real_time"] =
      benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["scans"] = static_cast<double>(scans);
}

}  // namespace

static void BM_WorldPhysicsOnly(benchmark::State& state) { pushSecond(state, ""); }
static void BM_WorldWithUrg04lx(benchmark::State& state) { pushSecond(state, "urg-04lx"); }
static void BM_WorldWithUtm30lx(benchmark::State& state) { pushSecond(state, "utm-30lx"); }
BENCHMARK(BM_WorldPhysicsOnly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WorldWithUrg04lx)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WorldWithUtm30lx)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
