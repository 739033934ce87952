// Time per scan of the laser box tracker (targets: <= 60 us per 1081-beam scan, <= 30 us per
// 360-beam scan): a synthetic scan (Hokuyo UTM-30LX geometry, 1081 beams over 270 deg; or an
// RPLidar's, 360 beams over the whole turn) of a 0.3 m x 0.3 m box in a 5 m x 4 m room, 5 mm
// noise, fixed seed; the 360-beam one with every fifth beam on the box without a return, and also
// with the real recordings' box (0.444 x 0.194 m), its size estimated.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "../core/box_tracker_synthetic.h"
#include "point_push/perception/box_tracker.h"

using namespace point_push;

namespace {

Scan benchScan(int beams = 1081, double length = 0.3, double width = 0.3) {
  std::mt19937 rng(42);
  Scan s = beams == 1081 ? synthetic::emptyScan(0.0)
                         : synthetic::emptyScan(0.0, beams, 2.0 * M_PI * (beams - 1) / beams);
  std::vector<synthetic::Wall> walls = synthetic::room(-2.0, 3.0, -1.8, 2.2);
  const auto box = synthetic::boxSides(Eigen::Vector3d(1.2, 0.3, 0.5), length, width);
  walls.insert(walls.end(), box.begin(), box.end());
  synthetic::cast(s, walls, 0.005, rng);
  if (beams != 1081) {  // every fifth beam on the box without a return
    for (size_t i = 0; i < s.ranges.size(); i += 5) {
      const double a = s.angle_min + i * s.angle_increment;
      if (std::abs(std::remainder(a - std::atan2(0.3, 1.2), 2.0 * M_PI)) < 0.2)
        s.ranges[i] = INFINITY;
    }
  }
  return s;
}

}  // namespace

// The whole per-scan work of the tracker: validate, segment, find boxes, gate, filter. The stamp
// advances 25 ms (40 Hz) so the track stays alive.
static void BM_TrackerUpdate(benchmark::State& state) {
  Scan scan = benchScan();
  BoxTracker tracker{BoxTrackerParams{}};
  for (auto _ : state) {
    scan.stamp += 0.025;
    const TrackEstimate e = tracker.update(scan);
    benchmark::DoNotOptimize(e.pose);
  }
  state.counters["tracking"] = tracker.status() == TrackStatus::TRACKING ? 1 : 0;
}
BENCHMARK(BM_TrackerUpdate)->Unit(benchmark::kMicrosecond);

// The same for a 360-beam scan over the whole turn (RPLidar geometry), 12.6 Hz.
static void BM_TrackerUpdate360(benchmark::State& state) {
  Scan scan = benchScan(360);
  BoxTracker tracker{BoxTrackerParams{}};
  for (auto _ : state) {
    scan.stamp += 0.079;
    const TrackEstimate e = tracker.update(scan);
    benchmark::DoNotOptimize(e.pose);
  }
  state.counters["tracking"] = tracker.status() == TrackStatus::TRACKING ? 1 : 0;
}
BENCHMARK(BM_TrackerUpdate360)->Unit(benchmark::kMicrosecond);

// 360 beams with the real recordings' box (0.444 m x 0.194 m) of a size known to +-5 cm, +-3 cm,
// so every hypothesis is refined by the outline fit (the synthetic box is sharp: radius 0).
static void BM_TrackerUpdate360SizeEstimated(benchmark::State& state) {
  Scan scan = benchScan(360, 0.444, 0.194);
  BoxTrackerParams p;
  p.length = 0.444;
  p.width = 0.194;
  p.length_tolerance = 0.05;
  p.width_tolerance = 0.03;
  BoxTracker tracker{p};
  for (auto _ : state) {
    scan.stamp += 0.079;
    const TrackEstimate e = tracker.update(scan);
    benchmark::DoNotOptimize(e.pose);
  }
  state.counters["tracking"] = tracker.status() == TrackStatus::TRACKING ? 1 : 0;
}
BENCHMARK(BM_TrackerUpdate360SizeEstimated)->Unit(benchmark::kMicrosecond);

// BM_TrackerUpdate and BM_TrackerUpdate360 with the faces fitted by OpenCV's cv::fitLine (Huber
// loss) instead of total least squares: the side-by-side figure in doc/perception.md.
static void BM_TrackerUpdateHuber(benchmark::State& state) {
  const int beams = static_cast<int>(state.range(0));
  Scan scan = benchScan(beams);
  BoxTrackerParams p;
  p.face_fit = FaceFit::kHuber;
  BoxTracker tracker{p};
  for (auto _ : state) {
    scan.stamp += beams == 1081 ? 0.025 : 0.079;
    const TrackEstimate e = tracker.update(scan);
    benchmark::DoNotOptimize(e.pose);
  }
  state.counters["tracking"] = tracker.status() == TrackStatus::TRACKING ? 1 : 0;
}
BENCHMARK(BM_TrackerUpdateHuber)->Arg(1081)->Arg(360)->Unit(benchmark::kMicrosecond);

// Segmentation alone (breakpoints, split-and-merge, line fits).
static void BM_SegmentScan(benchmark::State& state) {
  const Scan scan = benchScan();
  const BoxTrackerParams params;
  for (auto _ : state) {
    const Segmentation seg = segmentScan(scan, params);
    benchmark::DoNotOptimize(seg.segments.data());
  }
}
BENCHMARK(BM_SegmentScan)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
