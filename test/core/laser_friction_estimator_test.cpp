// The friction estimate on laser poses (laser_friction_estimator.h) and the adaptive law's gate on
// it (adaptive_law.h, laser_poses): in the MuJoCo world with the simulated Hokuyo and the real box
// tracker (the pose source the robot has), and — for 20 seeded runs each, which the world is too
// slow for — on the model with tracker-like heading noise and unmatched scans whose statistics
// are the ones measured here in the world (MeasuredTrackerNoise prints them).
#include "point_push/control/laser_friction_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "point_push/control/adaptive_law.h"
#include "point_push/control/closed_loop.h"
#include "point_push/control/feedback_table.h"
#include "point_push/control/push_supervisor.h"
#include "point_push/control/table_law.h"
#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/point_contact_model.h"
#include "point_push/mechanics/steady_state.h"
#include "point_push/perception/box_tracker.h"
#include "point_push/planning/push_planner.h"
#include "point_push/sim/world.h"

namespace point_push {
namespace {

const std::string kRoot = POINT_PUSH_SOURCE_DIR;
constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// The world: whole_loop_test's loop (supervisor with the table law, poses from the tracker only),
// with the estimator and its gate fed beside it — the tracker's matched poses at their stamps,
// the supervisor's pushing angle at every 40 Hz tick of the push. Until the gate opens the
// adaptive law is this table law, so what the gate does here is what the adaptive law would do.

struct WorldRun {
  bool gate_opened = false;
  double detection_time = NAN;  ///< [s] since the push began
  int side = 0;
  double max_confidence = 0.0;  ///< over the fits
  double max_abs_excess = 0.0;  ///< over the fits with confidence >= the gate's
  double last_excess = 0.0;
  int fits = 0;
  double push_time = 0.0;
  // The tracker against the world's ground truth, over the push's scans:
  int scans = 0, matched = 0;
  std::vector<double> heading_error;     ///< [rad] tracked - true, per matched scan (in order)
  std::vector<double> x_error, y_error;  ///< [m]
};

// `start` relative to the goal (1.2, 0, 0); `excess` the sustained one-sided disturbance c from
// the push's start (0: none; > 0 the +y supports 0 and 1 x (1 + c), as the thesis's; < 0 the -y
// supports 2 and 3 x (1 - c)); the push ends at the goal, at `max_push` [s], or (`stop_on_open`)
// when the gate opens; `seed` the laser noise's.
WorldRun runWorld(const Eigen::Vector3d& start, double excess, double max_push,
                  std::uint64_t seed = 1, bool stop_on_open = false) {
  const Body body = Body::fromYamlFile(kRoot + "/config/box.yaml");
  const FeedbackTable table = FeedbackTable::load(kRoot + "/config/default.table");
  WorldConfig config = WorldConfig::fromYamlFile(kRoot + "/config/world.yaml");
  config.seed = seed;
  const Eigen::Vector3d goal(1.2, 0.0, 0.0);
  config.box_start = goal + start;
  SupervisorParams sp;
  PushSupervisor supervisor(body, table, sp);
  const Eigen::Vector3d pre = supervisor.preContactPose(config.box_start);
  config.robot_start = pre - 0.3 * Eigen::Vector3d(std::cos(pre.z()), std::sin(pre.z()), 0.0);
  World world(body, config);
  BoxTracker tracker{BoxTrackerParams{}};
  LaserFrictionEstimator estimator(body, sp.push.task.speed);
  FrictionGate gate;
  const FrictionGateParams gp;

  WorldRun r;
  SupervisorInput in;
  bool started = false;
  double push_start = -1.0;
  const double dt = world.timestep();
  const long scan_every = std::lround(1.0 / (config.laser.spec.rate * dt)),
             control_every = std::lround(0.025 / dt);
  const std::vector<FrictionDisturbance> d =
      excess >= 0.0 ? std::vector<FrictionDisturbance>{{0, 1.0 + excess}, {1, 1.0 + excess}}
                    : std::vector<FrictionDisturbance>{{2, 1.0 - excess}, {3, 1.0 - excess}};
  for (long k = 1; k * dt < 120.0; ++k) {
    world.step();
    const double t = k * dt;
    if (push_start >= 0.0 && excess != 0.0) world.applyFrictionDisturbances(d, t - push_start);
    if (k % scan_every == 0) {
      const TrackEstimate e = tracker.update(world.scan());
      in.box_lost = e.status == TrackStatus::LOST;
      if (push_start >= 0.0) ++r.scans;
      if (e.status == TrackStatus::TRACKING && e.has_pose) {
        in.box = composePose(world.laserPose(), e.pose);  // scan frame -> odom
        in.box_stamp = t;
        in.have_box = true;
        if (push_start >= 0.0 && e.matched) {
          ++r.matched;
          const Eigen::Vector3d truth = world.boxPose();
          // The square box's heading is known modulo pi/2.
          r.heading_error.push_back(std::remainder(in.box.z() - truth.z(), kPi / 2));
          r.x_error.push_back(in.box.x() - truth.x());
          r.y_error.push_back(in.box.y() - truth.y());
          if (estimator.measure(e.stamp - push_start, in.box)) {
            const FrictionEstimate& f = estimator.estimate();
            ++r.fits;
            r.max_confidence = std::max(r.max_confidence, f.confidence);
            if (f.confidence >= gp.min_confidence)
              r.max_abs_excess = std::max(r.max_abs_excess, std::abs(f.excess));
            r.last_excess = f.excess;
            if (!r.gate_opened && gate.update(f)) {
              r.gate_opened = true;
              r.detection_time = gate.openedAt();
              r.side = gate.side();
            }
          }
        }
      }
    }
    if (k % control_every == 0) {
      in.time = t;
      in.robot = world.robotPose();
      if (!started && in.have_box) {
        if (!supervisor.start(goal, in).empty()) return r;
        started = true;
      }
      const SupervisorOutput out = supervisor.update(in);
      if (out.phase == PushPhase::PUSH && push_start < 0.0) push_start = t;
      if (out.phase == PushPhase::PUSH) estimator.command(t - push_start, out.phi);
      world.command(out.command.v, out.command.omega);
      if (started && (out.phase == PushPhase::DONE || out.phase == PushPhase::STOPPED)) break;
      if (push_start >= 0.0 && t - push_start > max_push) break;
      if (stop_on_open && r.gate_opened) break;
    }
  }
  r.push_time = push_start >= 0.0 ? world.time() - push_start : 0.0;
  std::printf(
      "world start (%.2f, %.2f, %.2f) excess %.2f seed %d: push %.1f s, %d fits, max confidence "
      "%.1f, "
      "max |c| at confidence >= %.0f: %.3f, last c %.3f, gate %s at %.2f s side %+d\n",
      start.x(), start.y(), start.z(), excess, static_cast<int>(seed), r.push_time, r.fits,
      r.max_confidence, gp.min_confidence, r.max_abs_excess, r.last_excess,
      r.gate_opened ? "opened" : "closed", r.detection_time, r.side);
  return r;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}
double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return v.size() > 1 ? std::sqrt(s / (v.size() - 1)) : 0.0;
}
double lag1(const std::vector<double>& v) {
  const double m = mean(v);
  double num = 0.0, den = 0.0;
  for (size_t k = 0; k < v.size(); ++k) {
    den += (v[k] - m) * (v[k] - m);
    if (k) num += (v[k] - m) * (v[k - 1] - m);
  }
  return den > 0.0 ? num / den : 0.0;
}

// ---------------------------------------------------------------------------------------------
// The model runs' tracker noise: heading error sd kHeadingSigma with scan to scan correlation
// kHeadingLag1 (an AR(1) process), position error sd kPositionSigma per axis, unmatched scans
// kUnmatched. MeasuredTrackerNoise measures them in the world (thesis start A, laser seed 1:
// heading sd 0.0026 rad, lag-1 correlation 0.48, worst 0.0073 rad, position sd ~1.5 mm, no
// unmatched scan during the push) and checks that these are not below; they are set above
// (heading noise 2.3x, correlation 0.7, 5 % unmatched), so the model runs are a harder case.
constexpr double kHeadingSigma = 0.006;   // [rad]
constexpr double kHeadingLag1 = 0.7;      // [-]
constexpr double kPositionSigma = 0.004;  // [m]
constexpr double kUnmatched = 0.05;       // [-]
constexpr double kScanPeriod = 0.1;       // [s] the URG-04LX's 10 Hz

// What the model runs below take as the tracker's noise: its heading error against the world's
// ground truth during a push, the scan to scan correlation of that error, and the share of scans
// without a matched pose. Measured here (thesis start A, undisturbed, laser seed 1) and printed;
// the assertions keep the model's numbers honest: if the tracker or the simulated laser change so
// that the measured noise exceeds what the model runs assume, this fails.
TEST(LaserFrictionEstimatorWorld, MeasuredTrackerNoise) {
  const WorldRun r = runWorld({-0.9, 0.3, 0.0}, 0.0, 60.0);
  ASSERT_GT(r.matched, 50);
  double worst = 0.0;
  for (double e : r.heading_error) worst = std::max(worst, std::abs(e));
  std::printf(
      "tracker during the push: %d scans, %d matched (%.1f %% unmatched); heading error mean %.4f "
      "sd %.4f rad, "
      "lag-1 autocorrelation %.2f, worst %.4f rad; x error mean %.4f sd %.4f m, y error mean %.4f "
      "sd %.4f m\n",
      r.scans, r.matched, 100.0 * (r.scans - r.matched) / r.scans, mean(r.heading_error),
      stddev(r.heading_error), lag1(r.heading_error), worst, mean(r.x_error), stddev(r.x_error),
      mean(r.y_error), stddev(r.y_error));
  // The model runs' noise (kHeadingSigma ... below) must not be cleaner than this.
  EXPECT_LE(stddev(r.heading_error), kHeadingSigma);
  EXPECT_LE(lag1(r.heading_error), kHeadingLag1);
  EXPECT_LE(std::max(stddev(r.x_error), stddev(r.y_error)), kPositionSigma);
  EXPECT_LE(static_cast<double>(r.scans - r.matched) / r.scans, kUnmatched);
}

// ---------------------------------------------------------------------------------------------
// Unit behaviour on clean model poses.

// Poses of the model of `truth` at 10 Hz with the angle commanded at 40 Hz as a slow sine (the
// estimate must not rely on one angle), integrated with 1 ms RK4 steps including the rotation's
// transient, which the estimator leaves out.
// `outlier` [rad] is added to the heading of the pose at outlier_time [s].
// From `branch_time` [s] on the headings are reported pi/2 further (a new track of the square box
// on another branch of its symmetry).
FrictionEstimate observeModel(const Body& nominal, double c, double duration, double outlier = 0.0,
                              double outlier_time = -1.0,
                              const LaserFrictionEstimatorParams& params = {},
                              double branch_time = INFINITY) {
  LaserFrictionEstimator e(nominal, 0.1, params);
  const PointContactModel model(withSideFriction(nominal, c));
  PushState s(-0.9, 0.3, 0.2, 0.0);
  for (int k = 0; k * 0.025 <= duration + 1e-9; ++k) {
    const double t = k * 0.025, phi = 0.3 * std::sin(1.3 * t);
    const double off =
        (std::abs(t - outlier_time) < 1e-9 ? outlier : 0.0) + (t >= branch_time ? kPi / 2 : 0.0);
    if (k % 4 == 0) e.measure(t, s.head<3>() + Eigen::Vector3d(0.0, 0.0, off));
    e.command(t, phi);
    auto f = [&](double, const PushState& y) { return model.derivative(y, 0.1, phi); };
    for (int i = 0; i < 25; ++i) s = rk4Step(f, t + i * 0.001, s, 0.001);
  }
  return e.estimate();
}

// A known excess on either side comes out within 0.03 from 3 s of clean poses (the left-out
// transient, ~0.02 s of each 0.025 s command, biases the fit by less than that: 0.03 is an eighth
// of the gate's dead band), and with high confidence; none gives |c| < 0.03.
TEST(LaserFrictionEstimator, RecoversAKnownExcessFromCleanPoses) {
  const Body box = Body::thesisBox();
  for (double c : {0.5, -0.5, 1.0, 0.0}) {
    const FrictionEstimate e = observeModel(box, c, 3.0);
    ASSERT_TRUE(e.valid);
    EXPECT_NEAR(e.excess, c, 0.03) << "true excess " << c;
    EXPECT_EQ(e.poses, 21) << "2 s of 10 Hz poses";
    if (c != 0.0) {
      EXPECT_GT(e.confidence, 10.0) << "true excess " << c;
    }
  }
  // A range that is not a whole number of grid steps (the nodes are spaced evenly, closer).
  LaserFrictionEstimatorParams odd;
  odd.max_excess = 1.25;
  EXPECT_NEAR(observeModel(box, 0.6, 3.0, 0.0, -1.0, odd).excess, 0.6, 0.03);
  // The heading on another branch of the square's symmetry from 2 s on: the same estimate.
  EXPECT_NEAR(observeModel(box, 0.6, 3.0, 0.0, -1.0, {}, 2.0).excess,
              observeModel(box, 0.6, 3.0).excess, 1e-9);
}

// One mis-fitted scan (the tracker gates headings within 0.35 rad; 0.3 rad off here) at the end of
// the window, where it weighs most on the slope, moves the estimate of a clean undisturbed push by
// less than 0.05 (a fifth of the gate's dead band): the Huber fit bounds its pull. A least-squares
// fit (checked with the Huber threshold made infinite) is moved to 0.26, past the dead band.
TEST(LaserFrictionEstimator, OneOutlierDoesNotMoveTheEstimate) {
  const Body box = Body::thesisBox();
  const FrictionEstimate e = observeModel(box, 0.0, 3.0, 0.3, 3.0);
  EXPECT_LT(std::abs(e.excess), 0.05) << e.excess;
}

TEST(LaserFrictionEstimator, WaitsForPosesAndCommandsAndRefusesBadInput) {
  const Body box = Body::thesisBox();
  LaserFrictionEstimator e(box, 0.1);
  EXPECT_FALSE(e.measure(0.0, Eigen::Vector3d::Zero()));  // before the first command: not used
  e.command(0.05, 0.0);
  for (int k = 1; k < 8; ++k)
    EXPECT_FALSE(e.measure(0.1 * k, Eigen::Vector3d(0.01 * k, 0.0, 0.0))) << k;
  EXPECT_TRUE(e.measure(0.8, Eigen::Vector3d(0.08, 0.0, 0.0)));  // the 8th pose in the window
  EXPECT_THROW(e.measure(0.8, Eigen::Vector3d::Zero()), ControlError);  // time did not increase
  EXPECT_THROW(e.measure(0.9, Eigen::Vector3d(NAN, 0.0, 0.0)), ControlError);
  EXPECT_THROW(e.command(0.01, 0.0), ControlError);  // went back
  EXPECT_THROW(e.command(1.0, INFINITY), ControlError);
  e.reset();
  EXPECT_FALSE(e.estimate().valid);
  LaserFrictionEstimatorParams bad;
  bad.window = 0.0;
  EXPECT_THROW(LaserFrictionEstimator(box, 0.1, bad), ControlError);
  bad = LaserFrictionEstimatorParams();
  bad.correlation = 0.5;
  EXPECT_THROW(LaserFrictionEstimator(box, 0.1, bad), ControlError);
  EXPECT_THROW(LaserFrictionEstimator(box, 0.0), ControlError);
}

// ---------------------------------------------------------------------------------------------
// The second parameter, the support spread s (withSupportSpread).

// Clean model poses of `truth` at 10 Hz, 1 ms RK4 steps as observeModel: the angle a slow sine
// (amplitude 0.3 rad) until `loop_from` [s], then held at `loop_phi` (a loop one way round);
// the estimate at `duration`.
FrictionEstimate observeBody(const Body& nominal, const Body& truth, double duration,
                             const LaserFrictionEstimatorParams& params,
                             double loop_from = INFINITY, double loop_phi = 0.0) {
  LaserFrictionEstimator e(nominal, 0.1, params);
  const PointContactModel model(truth);
  PushState s(-0.9, 0.3, 0.2, 0.0);
  for (int k = 0; k * 0.025 <= duration + 1e-9; ++k) {
    const double t = k * 0.025, phi = t < loop_from ? 0.3 * std::sin(1.3 * t) : loop_phi;
    if (k % 4 == 0) e.measure(t, s.head<3>());
    e.command(t, phi);
    auto f = [&](double, const PushState& y) { return model.derivative(y, 0.1, phi); };
    for (int i = 0; i < 25; ++i) s = rk4Step(f, t + i * 0.001, s, 0.001);
  }
  return e.estimate();
}

LaserFrictionEstimatorParams withSpread(double max_spread = 0.4) {
  LaserFrictionEstimatorParams p;
  p.max_spread = max_spread;
  return p;
}

// The supports' spread scales the turn alike for both signs of the angle (it is symmetric), and
// the one-sided excess does not.
TEST(SupportSpread, TurnsLessForEitherSignAndKeepsTheLoads) {
  const Body box = Body::thesisBox();
  auto omega = [](const Body& b, double phi) {
    return dynamicSteadyOmega(PointContactModel(b), 0.1, phi);
  };
  const Body wide = withSupportSpread(box, 0.2);
  EXPECT_NEAR(omega(wide, 0.45), -omega(wide, -0.45), 1e-9);
  EXPECT_LT(std::abs(omega(wide, 0.45)), 0.9 * std::abs(omega(box, 0.45)));
  EXPECT_GT(std::abs(omega(withSupportSpread(box, -0.2), 0.45)), 1.1 * std::abs(omega(box, 0.45)));
  EXPECT_NEAR(wide.supports()[0].position.x(), 1.2 * box.supports()[0].position.x(), 1e-12);
  EXPECT_NEAR(wide.supports()[0].normal_force, box.supports()[0].normal_force, 1e-9);
  EXPECT_THROW(withSupportSpread(box, NAN), ControlError);
  EXPECT_THROW(withSupportSpread(box, -0.95), ControlError);
}

// A known (c, s) comes out of 30 s of clean poses with a varying angle: s within 0.03 (a tenth
// of the range searched on either side, and an eighth of the 0.25 the world's mismatch reaches;
// the left-out transient and the grid's bilinear interpolation bias it by about 0.01), c within
// 0.05 as before, and the shrinkage by the prior negligible (its standard error is far below the
// prior's 0.3). With s = 0 the two-parameter fit gives c as the one-parameter one.
TEST(LaserFrictionEstimator, RecoversAKnownExcessAndSpreadFromCleanPoses) {
  const Body box = Body::thesisBox();
  for (const auto& [c, sp] : std::vector<std::pair<double, double>>{
           {0.0, 0.2}, {0.5, -0.2}, {-0.5, 0.3}, {0.6, 0.0}, {0.0, -0.3}}) {
    const Body truth = withSideFriction(withSupportSpread(box, sp), c);
    const FrictionEstimate e = observeBody(box, truth, 32.0, withSpread());
    ASSERT_TRUE(e.valid);
    EXPECT_NEAR(e.spread_fit, sp, 0.03) << "true (c, s) " << c << ", " << sp;
    EXPECT_NEAR(e.spread, e.spread_fit, 0.01) << "true (c, s) " << c << ", " << sp;
    EXPECT_LT(e.spread_sigma, 0.05) << "true (c, s) " << c << ", " << sp;
    EXPECT_NEAR(e.excess, c, 0.05) << "true (c, s) " << c << ", " << sp;
  }
  // Off (max_spread 0): s stays 0, and the estimate is the one-parameter estimator's.
  const FrictionEstimate off = observeBody(box, withSideFriction(box, 0.5), 32.0, {});
  EXPECT_EQ(off.spread, 0.0);
  EXPECT_NEAR(off.excess, 0.5, 0.03);
}

// The reason for s: a body that turns less than the model (s = 0.2) under a one-sided +50 % (the
// thesis's sustained case). After 10 s of a varying angle (the direct push) the box is looped,
// 15 s at phi = +0.45 or -0.45. With c alone the estimate at the end of the loop depends on its
// direction, by 0.4 or more (the symmetric deficit reads as excess on the side the loop turns
// away from); with (c, s) it is within 0.1 of the truth in both.
TEST(LaserFrictionEstimator, TheExcessNoLongerFlipsWithTheLoopsDirection) {
  const Body box = Body::thesisBox();
  const Body truth = withSideFriction(withSupportSpread(box, 0.2), 0.5);
  const double one_plus = observeBody(box, truth, 25.0, {}, 10.0, 0.45).excess;
  const double one_minus = observeBody(box, truth, 25.0, {}, 10.0, -0.45).excess;
  EXPECT_GT(std::abs(one_plus - one_minus), 0.4) << one_plus << " vs " << one_minus;
  const FrictionEstimate two_plus = observeBody(box, truth, 25.0, withSpread(), 10.0, 0.45);
  const FrictionEstimate two_minus = observeBody(box, truth, 25.0, withSpread(), 10.0, -0.45);
  EXPECT_NEAR(two_plus.excess, 0.5, 0.1) << "s " << two_plus.spread;
  EXPECT_NEAR(two_minus.excess, 0.5, 0.1) << "s " << two_minus.spread;
  std::printf(
      "[ info ] c alone: %.3f (phi +0.45), %.3f (phi -0.45); (c, s): (%.3f, %.3f), "
      "(%.3f, %.3f)\n",
      one_plus, one_minus, two_plus.excess, two_plus.spread, two_minus.excess, two_minus.spread);
}

// The contact's offset along the face (the tip slides along it in the world): the model with the
// contact 2 cm off the centre under a known excess, the offset given with each command. c alone on
// the centred body reads the offset as an excess (2 cm: about -0.28, beyond the gate's dead band);
// with the offset c comes out within 0.05 (as the excess alone above), and so does the offset's
// model with the offset varying (1 to 3 cm over the window, linear between the table's nodes).
TEST(LaserFrictionEstimator, TakesTheMeasuredContactOffset) {
  const Body box = Body::thesisBox();
  LaserFrictionEstimatorParams with_offset;
  with_offset.max_offset = 0.06;
  auto run = [&](double c, double d0, double d1, const LaserFrictionEstimatorParams& params) {
    LaserFrictionEstimator e(box, 0.1, params);
    PushState s(-0.9, 0.3, 0.2, 0.0);
    const double duration = 3.0;
    for (int k = 0; k * 0.025 <= duration + 1e-9; ++k) {
      const double t = k * 0.025, phi = 0.3 * std::sin(1.3 * t);
      const double d = d0 + (d1 - d0) * t / duration;
      const PointContactModel model(
          withSideFriction(box.withContact(Eigen::Vector2d(-0.15, d)), c));
      if (k % 4 == 0) e.measure(t, s.head<3>());
      e.command(t, phi, d);
      auto f = [&](double, const PushState& y) { return model.derivative(y, 0.1, phi); };
      for (int i = 0; i < 25; ++i) s = rk4Step(f, t + i * 0.001, s, 0.001);
    }
    return e.estimate().excess;
  };
  const double alone = run(0.0, 0.02, 0.02, {});
  EXPECT_LT(alone, -0.2) << "c alone reads the offset as an excess";
  for (double c : {0.0, 0.5, -0.5}) {
    EXPECT_NEAR(run(c, 0.02, 0.02, with_offset), c, 0.05) << "true excess " << c;
    EXPECT_NEAR(run(c, 0.01, 0.03, with_offset), c, 0.05) << "true excess " << c;
  }
  LaserFrictionEstimatorParams bad = with_offset;
  bad.max_spread = 0.4;  // one second parameter at a time
  EXPECT_THROW(LaserFrictionEstimator(box, 0.1, bad), ControlError);
  bad = with_offset;
  bad.offset_step = 0.1;  // beyond max_offset
  EXPECT_THROW(LaserFrictionEstimator(box, 0.1, bad), ControlError);
  std::printf("[ info ] c alone with the contact 2 cm off: %.3f\n", alone);
}

TEST(LaserFrictionEstimator, RefusesBadSpreadParameters) {
  const Body box = Body::thesisBox();
  LaserFrictionEstimatorParams bad = withSpread(0.9);
  EXPECT_THROW(LaserFrictionEstimator(box, 0.1, bad), ControlError);
  bad = withSpread();
  bad.spread_window = 1.0;  // below the window
  EXPECT_THROW(LaserFrictionEstimator(box, 0.1, bad), ControlError);
  bad = withSpread();
  bad.spread_prior = 0.0;
  EXPECT_THROW(LaserFrictionEstimator(box, 0.1, bad), ControlError);
  bad = withSpread();
  bad.spread_period = -1.0;
  EXPECT_THROW(LaserFrictionEstimator(box, 0.1, bad), ControlError);
}

// The gate opens on `confirmations` passing fits in a row of one sign, not on fewer, not across a
// change of sign, not inside the dead band however confident, and stays open.
TEST(FrictionGate, NeedsConfirmedConfidentEstimatesOfOneSign) {
  FrictionGateParams p;  // dead band 0.25, z 4, 3 in a row
  FrictionGate g(p);
  auto fit = [](double c, double z, double t) {
    FrictionEstimate e;
    e.valid = true, e.excess = c, e.confidence = z, e.sigma = std::abs(c) / z, e.time = t;
    return e;
  };
  EXPECT_FALSE(g.update(fit(0.5, 5.0, 0.1)));
  EXPECT_FALSE(g.update(fit(0.5, 5.0, 0.2)));
  EXPECT_FALSE(g.update(fit(0.5, 3.0, 0.3)));  // not confident: the streak restarts
  EXPECT_FALSE(g.update(fit(0.5, 5.0, 0.4)));
  EXPECT_FALSE(g.update(fit(-0.5, 5.0, 0.5)));  // the other side: restarts
  EXPECT_FALSE(g.update(fit(0.2, 50.0, 0.6)));  // inside the dead band
  EXPECT_FALSE(g.update(fit(-0.5, 5.0, 0.7)));
  EXPECT_FALSE(g.update(fit(-0.5, 5.0, 0.8)));
  EXPECT_TRUE(g.update(fit(-0.5, 5.0, 0.9)));
  EXPECT_EQ(g.side(), -1);
  EXPECT_DOUBLE_EQ(g.openedAt(), 0.9);
  EXPECT_TRUE(g.update(fit(0.0, 0.0, 1.0)));  // latched
  g.reset();
  EXPECT_FALSE(g.open());
  FrictionGateParams bad;
  bad.confirmations = 0;
  EXPECT_THROW(FrictionGate{bad}, ControlError);
}

// ---------------------------------------------------------------------------------------------
// The adaptive law itself with laser_poses (its own estimator and gate, the phase it reports),
// 20 seeded runs each on the model with the tracker noise above (kHeadingSigma ...): the model
// is fast enough to run whole pushes of the law; the world runs below feed the same estimator
// and gate beside the supervisor's table law.

// The adaptive law (laser_poses) driven as on the robot: it decides from the newest tracker pose
// (held between scans) and observes each matched one at its stamp. Records when it left the
// table phase (or, stopping there, when its gate opened: the tick at which it would leave it).
class TrackedAdaptiveLaw : public PushLaw {
 public:
  TrackedAdaptiveLaw(AdaptiveLaw& law, std::uint64_t seed, bool stop_on_detection = false)
      : law_(law), seed_(seed), stop_on_detection_(stop_on_detection) {
    reset();
  }
  PushDecision decide(double t, const Eigen::Vector3d& box) override {
    if (t >= next_scan_ - 1e-9) {
      next_scan_ += kScanPeriod;
      heading_noise_ = kHeadingLag1 * heading_noise_ +
                       std::sqrt(1.0 - kHeadingLag1 * kHeadingLag1) * kHeadingSigma * normal_(rng_);
      if (uniform_(rng_) >= kUnmatched || !have_) {
        pose_ = box + Eigen::Vector3d(kPositionSigma * normal_(rng_),
                                      kPositionSigma * normal_(rng_), heading_noise_);
        have_ = true;
        law_.observe(t, pose_);
      }
    }
    // With stop_on_detection the run ends when the gate has opened (the runner stops on at_goal)
    // before the law's first re-plan: what the re-planner does next is push_controller_test's.
    if (stop_on_detection_ && law_.status().disturbance_seen) {
      if (std::isnan(detected_at_)) detected_at_ = t;
      PushDecision stop;
      stop.at_goal = true;
      return stop;
    }
    const PushDecision d = law_.decide(t, pose_);
    if (law_.replanning() && std::isnan(detected_at_)) {
      detected_at_ = t;
      // The law also re-plans once the (tracked) box is past the goal line (the goal is the
      // origin here): the table cannot bring it back. That is not the estimator's doing.
      past_the_line_ = pose_.x() >= 0.0;
    }
    return d;
  }
  void reset() override {
    law_.reset();
    rng_.seed(seed_);
    next_scan_ = 0.0;
    heading_noise_ = kHeadingSigma * normal_(rng_);
    have_ = false;
    detected_at_ = NAN;
    past_the_line_ = false;
  }
  std::string name() const override { return "tracked " + law_.name(); }
  double detectedAt() const { return detected_at_; }
  /// The switch to re-planning came with the box past the goal line, not from the estimator.
  bool pastTheLine() const { return past_the_line_; }

 private:
  AdaptiveLaw& law_;
  std::uint64_t seed_;
  bool stop_on_detection_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
  std::uniform_real_distribution<double> uniform_;
  double next_scan_ = 0.0, heading_noise_ = 0.0, detected_at_ = NAN;
  Eigen::Vector3d pose_ = Eigen::Vector3d::Zero();
  bool have_ = false;
  bool past_the_line_ = false;
};

class TrackedModelRuns : public ::testing::Test {
 protected:
  static PlannerOptions directOnly() {
    PlannerOptions o;
    o.max_final_time = 30.0;
    return o;
  }
  static AdaptiveLawParams laser() {
    AdaptiveLawParams a;
    a.laser_poses = true;
    return a;
  }
  const Body box = Body::thesisBox();
  const FeedbackTable table = FeedbackTable::load(kRoot + "/config/default.table");
  const PushControllerParams p;
  const PushPlanner planner{box, directOnly()};
  AdaptiveLaw law{planner, p, Eigen::Vector3d::Zero(), 6, laser(), &table};
  const Eigen::Vector3d starts[2] = {{-0.9, 0.3, 0.0}, {-0.9, -0.7, 0.5}};  // the thesis's A and B
};

// No disturbance: in none of 20 seeded runs (10 from each thesis start, each the whole push to
// the goal at the robot's 40 Hz) does the estimator's gate open, and the law leaves the table
// phase only where the tracked box has passed the goal line at the end of the push (the law then
// re-plans to bring it back; AdaptiveLaw::decide).
TEST_F(TrackedModelRuns, NoiseAloneNeverLeavesTheTablePhase) {
  int switched = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    TrackedAdaptiveLaw tracked(law, seed);
    const ClosedLoopRun run =
        runClosedLoop(box, starts[seed % 2], Eigen::Vector3d::Zero(), p, {}, tracked, 60.0, 0.025);
    EXPECT_FALSE(law.status().disturbance_seen)
        << "seed " << seed << ": the gate opened, estimate " << law.estimate();
    EXPECT_TRUE(std::isnan(tracked.detectedAt()) || tracked.pastTheLine())
        << "seed " << seed << " left the table phase at " << tracked.detectedAt()
        << " s before the goal line, estimate " << law.estimate();
    EXPECT_GT(run.time, 10.0) << "seed " << seed << ": a whole push";
    switched += !std::isnan(tracked.detectedAt());
    EXPECT_TRUE(law.status().phase == "table" || tracked.pastTheLine()) << "seed " << seed;
  }
  std::printf("undisturbed, 20 runs with tracker noise: %d re-planned past the goal line\n",
              switched);
}

// The thesis's sustained disturbance (+50 % on the two +y supports from the start): in all of 20
// seeded runs the law leaves the table phase within 3 s of the push's start, with the +y side.
TEST_F(TrackedModelRuns, TheSustainedDisturbanceIsDetectedWithin3s) {
  const std::vector<FrictionDisturbance> d = {{0, 1.5}, {1, 1.5}};
  double worst = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    TrackedAdaptiveLaw tracked(law, seed, true);
    runClosedLoop(box, starts[seed % 2], Eigen::Vector3d::Zero(), p, d, tracked, 3.0, 0.025);
    EXPECT_LE(tracked.detectedAt(), 3.0)
        << "seed " << seed << " not detected in 3 s";  // NaN fails too
    EXPECT_GT(law.estimate(), 0.25) << "seed " << seed << ": the +y side";
    if (!std::isnan(tracked.detectedAt())) worst = std::max(worst, tracked.detectedAt());
  }
  std::printf(
      "+50 %% on the +y side, 20 runs with tracker noise: detected within %.2f s at worst\n",
      worst);
  // Run on, the law leaves the table phase at the step after (seed 1 from B, to 2 s).
  TrackedAdaptiveLaw on(law, 1);
  runClosedLoop(box, starts[1], Eigen::Vector3d::Zero(), p, d, on, 2.0, 0.025);
  EXPECT_TRUE(law.replanning());
  EXPECT_EQ(law.status().phase, "replan");
  EXPECT_GT(law.status().confidence, FrictionGateParams().min_confidence);
}

// observe() is for laser_poses only; bad estimator or gate parameters are refused by name.
TEST_F(TrackedModelRuns, ObserveNeedsLaserPosesAndBadParametersAreNamed) {
  AdaptiveLaw plain(planner, p, Eigen::Vector3d::Zero(), 6, {}, &table);
  EXPECT_THROW(plain.observe(0.1, Eigen::Vector3d::Zero()), ControlError);
  EXPECT_EQ(plain.status().phase, "table");
  AdaptiveLawParams bad = laser();
  bad.gate.confirmations = 0;
  EXPECT_NE(bad.validate().find("gate.confirmations"), std::string::npos) << bad.validate();
  EXPECT_THROW(AdaptiveLaw(planner, p, Eigen::Vector3d::Zero(), 6, bad, &table), ControlError);
  bad = laser();
  bad.laser_estimator.window = -1.0;
  EXPECT_NE(bad.validate().find("laser_estimator.window"), std::string::npos) << bad.validate();
  EXPECT_THROW(law.observe(NAN, Eigen::Vector3d::Zero()), ControlError);
}

// The estimator made for model poses (SideFrictionEstimator: the model run from the window's first
// pose and its heading difference) on the same tracker-like poses, undisturbed: its estimate leaves
// the adaptive law's dead band (0.05), i.e. the law it fed would have switched on noise alone.
TEST_F(TrackedModelRuns, TheModelPoseEstimatorIsFooledByTrackerNoise) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  const PointContactModel model(box);
  SideFrictionEstimator e(box, PushTask());
  PushState s(-0.9, 0.3, 0.0, 0.0);
  double worst = 0.0, noise = 0.0;
  for (int k = 0; k <= 100; ++k) {  // 10 s at 10 Hz, the angle held over each scan interval
    const double t = k * kScanPeriod, phi = 0.1 * std::sin(0.5 * t);
    noise = kHeadingLag1 * noise +
            std::sqrt(1.0 - kHeadingLag1 * kHeadingLag1) * kHeadingSigma * normal(rng);
    e.add(t,
          s.head<3>() +
              Eigen::Vector3d(kPositionSigma * normal(rng), kPositionSigma * normal(rng), noise),
          phi);
    worst = std::max(worst, std::abs(e.estimate()));
    auto f = [&](double, const PushState& y) { return model.derivative(y, 0.1, phi); };
    for (int i = 0; i < 20; ++i) s = rk4Step(f, t + i * 0.005, s, 0.005);
  }
  std::printf("model-pose estimator on tracker-like poses, undisturbed: max |c| %.2f\n", worst);
  EXPECT_GT(worst, 0.05);
}

// ---------------------------------------------------------------------------------------------
// The world itself: the real simulated Hokuyo and tracker.

// Undisturbed: 20 seeded pushes (laser noise seeds 1-20, the two thesis starts in turn), each the
// whole push to the goal: the gate never opens. The world's own mismatch with the model reads as
// confident |c| of 0.10-0.16 (printed; about -0.1 from A, +0.1 from B, whatever the seed: a
// bias, not noise), which is why the gate's dead band is 0.25 and not the model's 0.05.
TEST(LaserFrictionEstimatorWorld, UndisturbedPushesNeverOpenTheGate) {
  const Eigen::Vector3d starts[2] = {{-0.9, 0.3, 0.0}, {-0.9, -0.7, 0.5}};
  int opened = 0;
  double worst_c = 0.0, worst_z = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const WorldRun r = runWorld(starts[seed % 2], 0.0, 60.0, seed);
    EXPECT_GT(r.fits, 80) << "seed " << seed << ": a whole push";
    EXPECT_FALSE(r.gate_opened) << "seed " << seed << " at " << r.detection_time << " s";
    opened += r.gate_opened;
    worst_c = std::max(worst_c, r.max_abs_excess);
    worst_z = std::max(worst_z, r.max_confidence);
  }
  std::printf(
      "world, undisturbed, 20 seeded pushes: the gate opened in %d; confident |c| up to %.3f, "
      "confidence up to %.1f\n",
      opened, worst_c, worst_z);
}

// +50 % on the +y side throughout (the thesis's sustained disturbance), 20 seeded pushes as above:
// the gate opens within 3 s of the push's start, on that side. And the -y side is told apart (one
// push from each start).
TEST(LaserFrictionEstimatorWorld, TheSustainedDisturbanceIsDetectedWithin3s) {
  const Eigen::Vector3d starts[2] = {{-0.9, 0.3, 0.0}, {-0.9, -0.7, 0.5}};
  double worst = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const WorldRun r = runWorld(starts[seed % 2], 0.5, 3.0, seed, true);
    EXPECT_TRUE(r.gate_opened) << "seed " << seed;
    EXPECT_LE(r.detection_time, 3.0) << "seed " << seed;
    EXPECT_EQ(r.side, 1) << "seed " << seed;
    if (r.gate_opened) worst = std::max(worst, r.detection_time);
  }
  std::printf("world, +50 %% on the +y side, 20 seeded pushes: detected within %.2f s at worst\n",
              worst);
  for (const Eigen::Vector3d& start : starts) {
    const WorldRun r = runWorld(start, -0.5, 3.0, 1, true);
    EXPECT_LE(r.detection_time, 3.0) << start.transpose();
    EXPECT_EQ(r.side, -1) << start.transpose();
  }
}

}  // namespace
}  // namespace point_push
