// The simulated Hokuyo's sweep (LaserSpec::sweep) and the tracker's de-skew against it
// (campaign/sweep_study.h): the figures in doc/perception.md come from `point_push sweep-study`.
#include "point_push/campaign/sweep_study.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "point_push/mechanics/body.h"
#include "point_push/sim/world.h"

namespace point_push {
namespace {

const std::string kRoot = POINT_PUSH_SOURCE_DIR;
constexpr double kDeg = M_PI / 180.0;

// A sweep of a world at rest is the instant scan: the same ranges (the same noise draws), stamped
// at its first beam, (beams - 1) time_increment before now, with the Hokuyo's beam period.
TEST(Sweep, AWorldAtRestSweepsToTheInstantScan) {
  WorldConfig c = WorldConfig::fromYamlFile(kRoot + "/config/world.yaml");
  c.laser.spec.sweep = false;
  World instant(Body::fromYamlFile(kRoot + "/config/box.yaml"), c);
  c.laser.spec.sweep = true;
  World swept(Body::fromYamlFile(kRoot + "/config/box.yaml"), c);
  for (int k = 0; k < 100; ++k) instant.step(), swept.step();
  const Scan a = instant.scan(), b = swept.scan();
  const LaserSpec& spec = c.laser.spec;
  // URG-04LX preset: 682 beams over 240 deg, a turn in 0.1 s: 0.3524 deg a beam, 97.9 us.
  EXPECT_NEAR(b.time_increment, 0.1 * (240.0 / 681) / 360.0, 1e-12);
  EXPECT_EQ(a.time_increment, 0.0);
  EXPECT_NEAR(b.stamp, swept.time() - (spec.beams - 1) * b.time_increment, 1e-12);
  EXPECT_EQ(a.stamp, instant.time());
  ASSERT_EQ(a.ranges.size(), b.ranges.size());
  int same = 0;
  for (size_t i = 0; i < a.ranges.size(); ++i)
    same += a.ranges[i] == b.ranges[i] || (std::isnan(a.ranges[i]) && std::isnan(b.ranges[i]));
  EXPECT_EQ(same, static_cast<int>(a.ranges.size()));
}

// The robot turning back and forth at 1 rad/s, the box 1 m ahead (seeded laser noise, 6 s):
// - each scan's box, found in the scan alone, is 3.3 cm and 1.9 deg off in theory (its beams
//   33 ms into the 67 ms sweep) without de-skew: above 2 cm at the median;
// - de-skewed it is within the 1 cm and 1 deg (p95; the noise-free skew left is the
//   box's own few-ms shear);
// - the tracker's published pose, de-skewed and carried by the laser's motion between scans, is
//   within 1 cm and 1 deg too (p95), also where the turn reverses.
TEST(Sweep, DeskewTakesTheTurnOutOfTheScan) {
  const Body body = Body::fromYamlFile(kRoot + "/config/box.yaml");
  const WorldConfig c = WorldConfig::fromYamlFile(kRoot + "/config/world.yaml");
  SweepStudyParams p;
  p.turn_rate = 1.0;
  p.swing = 0.6;
  p.duration = 6.0;
  p.deskew = false;
  const SweepStudyResult raw = runSweepStudy(body, c, p);
  p.deskew = true;
  const SweepStudyResult fixed = runSweepStudy(body, c, p);
  std::printf(
      "1 rad/s: scan alone %.1f / %.1f mm, %.2f / %.2f deg as swept; %.1f / %.1f mm, "
      "%.2f / %.2f deg de-skewed; tracker %.1f / %.1f mm, %.2f / %.2f deg de-skewed\n",
      1e3 * raw.measured_centre.median, 1e3 * raw.measured_centre.p95,
      raw.measured_heading.median / kDeg, raw.measured_heading.p95 / kDeg,
      1e3 * fixed.measured_centre.median, 1e3 * fixed.measured_centre.p95,
      fixed.measured_heading.median / kDeg, fixed.measured_heading.p95 / kDeg,
      1e3 * fixed.centre.median, 1e3 * fixed.centre.p95, fixed.heading.median / kDeg,
      fixed.heading.p95 / kDeg);
  ASSERT_GT(raw.scans, 40);
  // Every scored scan sees the box (it never leaves the field of view), either way.
  EXPECT_EQ(raw.measured, raw.scans);
  EXPECT_EQ(fixed.measured, fixed.scans);
  EXPECT_EQ(fixed.tracked, fixed.scans);
  EXPECT_GT(raw.measured_centre.median, 0.02);
  EXPECT_LT(fixed.measured_centre.p95, 0.01);
  EXPECT_LT(fixed.measured_heading.p95, 1.0 * kDeg);
  EXPECT_LT(fixed.centre.p95, 0.01);
  EXPECT_LT(fixed.heading.p95, 1.0 * kDeg);
}

// Turning on and on at 1 rad/s (10 s): the box is in view for part of each turn and tracked again
// each time it comes in (at least a third of the scans); de-skewed, the tracker's poses are
// within 1 cm and 1 deg (p95), and without the laser's motion its p95 is above 1 cm (the filter
// has to follow the box round at 1 m/s).
TEST(Sweep, ATurningRobotTracksTheBoxWithin1cm) {
  const Body body = Body::fromYamlFile(kRoot + "/config/box.yaml");
  const WorldConfig c = WorldConfig::fromYamlFile(kRoot + "/config/world.yaml");
  SweepStudyParams p;
  p.turn_rate = 1.0;
  p.swing = 0.0;
  p.duration = 10.0;
  p.deskew = true;
  const SweepStudyResult fixed = runSweepStudy(body, c, p);
  p.deskew = false;
  const SweepStudyResult raw = runSweepStudy(body, c, p);
  std::printf(
      "turning on at 1 rad/s: tracker %d of %d scans, %.1f / %.1f mm, %.2f / %.2f deg "
      "de-skewed; %.1f / %.1f mm as swept\n",
      fixed.tracked, fixed.scans, 1e3 * fixed.centre.median, 1e3 * fixed.centre.p95,
      fixed.heading.median / kDeg, fixed.heading.p95 / kDeg, 1e3 * raw.centre.median,
      1e3 * raw.centre.p95);
  EXPECT_GE(3 * fixed.tracked, fixed.scans);
  EXPECT_LT(fixed.centre.p95, 0.01);
  EXPECT_LT(fixed.heading.p95, 1.0 * kDeg);
  EXPECT_GT(raw.centre.p95, 0.01);
}

TEST(Sweep, BadStudyParamsAreNamed) {
  const Body body = Body::fromYamlFile(kRoot + "/config/box.yaml");
  const WorldConfig c;
  SweepStudyParams p;
  p.turn_rate = 0.0;
  EXPECT_EQ(p.validate().rfind("turn_rate", 0), 0u);
  EXPECT_THROW(runSweepStudy(body, c, p), SimError);
  p = SweepStudyParams{};
  p.settle = p.duration;
  EXPECT_EQ(p.validate().rfind("settle", 0), 0u);
}

}  // namespace
}  // namespace point_push
