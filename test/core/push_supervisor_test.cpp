// The supervisor's state machine (push_supervisor.h) without MuJoCo: parameter validation, the
// refusals of start(), the pre-contact geometry, the phase sequence APPROACH -> CONTACT -> PUSH on
// a kinematic unicycle (robot pose += dt (v cos th, v sin th, omega)) with a static box, every
// safety stop from PUSH, the stop at the goal, and the limits on the command. The real table
// (config/default.table, built for config/box.yaml = Body::thesisBox()) is used, so the domain
// and the law's angles are the ones the controller node runs with.
#include "point_push/control/push_supervisor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "point_push/control/feedback_table.h"
#include "point_push/control/push_law.h"
#include "point_push/mechanics/body.h"
#include "point_push/util/error.h"

namespace point_push {
namespace {

const std::string kRoot = POINT_PUSH_SOURCE_DIR;
constexpr double kDt = 0.05;  ///< [s] the controller node's tick (20 Hz)
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Matrix2d rot(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return (Eigen::Matrix2d() << c, -s, s, c).finished();
}

bool isZero(const BaseCommand& c) { return c.v == 0.0 && c.omega == 0.0; }

// Euler step of the unicycle: exactly the model the supervisor's commands are meant for.
Eigen::Vector3d integrate(const Eigen::Vector3d& robot, const BaseCommand& c, double dt) {
  return robot +
         dt * Eigen::Vector3d(c.v * std::cos(robot.z()), c.v * std::sin(robot.z()), c.omega);
}

class PushSupervisorTest : public ::testing::Test {
 protected:
  // Loading and triangulating the 10530 samples takes a while: once for the suite.
  static void SetUpTestSuite() {
    table_ = std::make_unique<FeedbackTable>(FeedbackTable::load(kRoot + "/config/default.table"));
  }
  static void TearDownTestSuite() { table_.reset(); }

  // A turned goal, so that every pose goes through the goal frame (x along the goal's heading).
  const Eigen::Vector3d goal_{1.2, 0.3, 0.4};
  const Body body_ = Body::thesisBox();
  SupervisorParams params_;

  /// The box pose (fixed frame) at `rel` in the goal frame.
  Eigen::Vector3d fromGoal(const Eigen::Vector3d& rel) const {
    const Eigen::Vector2d p = goal_.head<2>() + rot(goal_.z()) * rel.head<2>();
    return {p.x(), p.y(), goal_.z() + rel.z()};
  }
  /// A start well inside the table's domain (x in [-1.12, 0.1], |y| <= 1.05, |theta| <= 1.77
  /// with the default margins): the thesis's turned start (whole_loop_test.cpp).
  Eigen::Vector3d box() const { return fromGoal({-0.9, -0.7, 0.5}); }

  static SupervisorInput input(double time, const Eigen::Vector3d& robot,
                               const Eigen::Vector3d& box) {
    SupervisorInput in;
    in.time = time;
    in.robot = robot;
    in.have_box = true;
    in.box = box;
    in.box_stamp = time;
    return in;
  }

  /// The robot pose whose tip centre is r behind the contact point (the pusher point on it, gap
  /// 0), shifted `along` the face (tangent R(theta) (0, 1) for this face) and with its heading
  /// `turn` off the face's inward normal.
  Eigen::Vector3d touching(const PushSupervisor& s, const Eigen::Vector3d& box, double along = 0.0,
                           double turn = 0.0) const {
    const Eigen::Vector2d n = rot(box.z()) * Eigen::Vector2d(1.0, 0.0), t(-n.y(), n.x());
    const Eigen::Vector2d tip = s.contactPoint(box) - params_.pusher_radius * n + along * t;
    const double heading = box.z() + turn;
    const Eigen::Vector2d centre = tip - rot(heading) * params_.push.pusher_point;
    return {centre.x(), centre.y(), heading};
  }

  /// 0.3 m behind the pre-contact pose, facing it (as in whole_loop_test.cpp).
  static Eigen::Vector3d behind(const PushSupervisor& s, const Eigen::Vector3d& box) {
    const Eigen::Vector3d pre = s.preContactPose(box);
    return pre - 0.3 * Eigen::Vector3d(std::cos(pre.z()), std::sin(pre.z()), 0.0);
  }

  struct Run {
    std::vector<SupervisorInput> inputs;
    std::vector<SupervisorOutput> outputs;
    SupervisorInput last;  ///< the input of the last update
  };
  /// Starts from `robot` and integrates the commands with the box static until the phase is
  /// `until` (or not moving any more, or max_ticks).
  Run drive(PushSupervisor& s, Eigen::Vector3d robot, const Eigen::Vector3d& box, PushPhase until,
            int max_ticks = 2000) const {
    Run r;
    double t = 10.0;
    EXPECT_EQ(s.start(goal_, input(t, robot, box)), "");
    for (int k = 0; k < max_ticks; ++k) {
      const SupervisorInput in = input(t, robot, box);
      const SupervisorOutput out = s.update(in);
      r.inputs.push_back(in);
      r.outputs.push_back(out);
      r.last = in;
      if (out.phase == until || out.phase == PushPhase::DONE || out.phase == PushPhase::STOPPED)
        break;
      robot = integrate(robot, out.command, kDt);
      t += kDt;
    }
    return r;
  }
  /// A supervisor in PUSH, reached by the approach from 0.3 m behind the pre-contact pose.
  SupervisorInput reachPush(PushSupervisor& s) const {
    const Run r = drive(s, behind(s, box()), box(), PushPhase::PUSH);
    EXPECT_EQ(r.outputs.back().phase, PushPhase::PUSH) << r.outputs.back().reason;
    return r.last;
  }

  static std::unique_ptr<FeedbackTable> table_;
};

std::unique_ptr<FeedbackTable> PushSupervisorTest::table_;

// ---------------------------------------------------------------------------------------------
// 1. Parameters: each bad field is named first in the message, and the constructor refuses it.

TEST_F(PushSupervisorTest, DefaultParamsAreValid) { EXPECT_EQ(params_.validate(), ""); }

TEST_F(PushSupervisorTest, EachBadParamIsNamed) {
  struct Case {
    const char* name;
    void (*spoil)(SupervisorParams&);
  };
  const Case cases[] = {
      {"box_timeout", [](SupervisorParams& p) { p.box_timeout = -0.1; }},
      {"box_timeout", [](SupervisorParams& p) { p.box_timeout = kNaN; }},
      {"contact_loss_distance", [](SupervisorParams& p) { p.contact_loss_distance = 0.0; }},
      {"approach_standoff", [](SupervisorParams& p) { p.approach_standoff = -0.05; }},
      {"approach_angular_speed", [](SupervisorParams& p) { p.approach_angular_speed = 0.0; }},
      {"approach_position_tolerance",
       [](SupervisorParams& p) { p.approach_position_tolerance = kNaN; }},
      {"contact_speed", [](SupervisorParams& p) { p.contact_speed = -0.01; }},
      {"final_angle_tolerance", [](SupervisorParams& p) { p.final_angle_tolerance = 0.0; }},
      {"pusher_radius", [](SupervisorParams& p) { p.pusher_radius = -0.01; }},
      {"pusher_radius", [](SupervisorParams& p) { p.pusher_radius = 0.2; }},
      {"domain_margin", [](SupervisorParams& p) { p.domain_margin.y() = -0.1; }},
      {"contact_gain", [](SupervisorParams& p) { p.contact_gain = 25.0; }},
      {"loop_margin", [](SupervisorParams& p) { p.loop_margin = 0.0; }},
      {"loop_margin", [](SupervisorParams& p) { p.loop_margin = kNaN; }},
      {"near_miss_loops", [](SupervisorParams& p) { p.near_miss_loops = -1; }},
      // Relations between fields.
      {"approach_speed",
       [](SupervisorParams& p) { p.approach_speed = p.push.limits.max_linear + 0.1; }},
      {"contact_speed", [](SupervisorParams& p) { p.contact_speed = p.approach_speed + 0.01; }},
      {"contact_distance",
       [](SupervisorParams& p) { p.contact_distance = p.contact_loss_distance; }},
      // The law's own parameters (PushControllerParams::validate) come through.
      {"max_linear", [](SupervisorParams& p) { p.push.limits.max_linear = -1.0; }},
      {"pusher_point",
       [](SupervisorParams& p) {
         p.push.pusher_point = {0.0, 0.0};
       }},
  };
  for (const Case& c : cases) {
    SupervisorParams p;
    c.spoil(p);
    const std::string e = p.validate();
    EXPECT_EQ(e.rfind(c.name, 0), 0u)
        << "expected a message naming " << c.name << ", got \"" << e << "\"";
    EXPECT_THROW((PushSupervisor{body_, *table_, p}), ControlError) << c.name;
  }
}

TEST_F(PushSupervisorTest, RefusesAContactAtACorner) {
  const Body corner = body_.withContact({-0.15, 0.15});
  EXPECT_THROW((PushSupervisor{corner, *table_, params_}), ControlError);
}

// ---------------------------------------------------------------------------------------------
// 2. start() refusals: a message saying why, the phase stays IDLE and update() commands nothing.

TEST_F(PushSupervisorTest, StartRefusals) {
  PushSupervisor s(body_, *table_, params_);
  const Eigen::Vector3d robot = behind(s, box());
  const double t = 10.0;
  struct Case {
    const char* what;
    Eigen::Vector3d goal;
    SupervisorInput in;
    const char* message;  ///< a part of the message that says why
  };
  std::vector<Case> cases;
  cases.push_back({"NaN goal", {kNaN, 0.0, 0.0}, input(t, robot, box()), "goal"});
  cases.push_back({"infinite goal",
                   {1.0, 0.0, std::numeric_limits<double>::infinity()},
                   input(t, robot, box()),
                   "goal"});
  SupervisorInput no_box = input(t, robot, box());
  no_box.have_box = false;
  cases.push_back({"no box", goal_, no_box, "no box pose yet"});
  SupervisorInput stale = input(t, robot, box());
  stale.box_stamp = t - params_.box_timeout - 0.05;
  cases.push_back({"stale box", goal_, stale, "box_timeout"});
  SupervisorInput lost = input(t, robot, box());
  lost.box_lost = true;
  cases.push_back({"lost box", goal_, lost, "lost"});
  cases.push_back({"NaN box", goal_, input(t, robot, {kNaN, 0.0, 0.0}), "not finite"});
  // 3 m behind the goal: the table's samples reach x = -1.02 m (domain -1.12 m with the margin).
  cases.push_back(
      {"outside the domain", goal_, input(t, robot, fromGoal({-3.0, 0.0, 0.0})), "domain"});
  cases.push_back(
      {"beside the domain", goal_, input(t, robot, fromGoal({-0.5, 1.2, 0.0})), "domain"});
  for (const Case& c : cases) {
    const std::string why = s.start(c.goal, c.in);
    EXPECT_NE(why.find(c.message), std::string::npos) << c.what << ": \"" << why << "\"";
    EXPECT_EQ(s.phase(), PushPhase::IDLE) << c.what;
    const SupervisorOutput out = s.update(input(t, robot, box()));
    EXPECT_EQ(out.phase, PushPhase::IDLE) << c.what;
    EXPECT_TRUE(isZero(out.command)) << c.what;
  }
  // Good inputs are accepted (the refusals above were for the stated reason), a box pose 50 ms
  // younger than box_timeout included.
  SupervisorInput fresh = input(t, robot, box());
  fresh.box_stamp = t - params_.box_timeout + 0.05;
  EXPECT_EQ(s.start(goal_, fresh), "");
  EXPECT_EQ(s.phase(), PushPhase::APPROACH);
}

// ---------------------------------------------------------------------------------------------
// 3. The pre-contact pose, for a turned box: the tip centre (robot + R pusher_point) lies
// approach_standoff + pusher_radius behind the contact point along the face's inward normal,
// the heading along it. A few rotations and additions of O(1) numbers: 1e-12.

TEST_F(PushSupervisorTest, PreContactPoseGeometry) {
  PushSupervisor s(body_, *table_, params_);
  for (double theta : {0.0, 0.8, -2.5, 3.1}) {
    const Eigen::Vector3d b(0.5, -0.3, theta);
    const Eigen::Vector2d n =
        rot(theta) * Eigen::Vector2d(1.0, 0.0);  // the -x face's inward normal
    const Eigen::Vector2d contact = b.head<2>() + rot(theta) * Eigen::Vector2d(-0.15, 0.0);
    EXPECT_LT((s.contactPoint(b) - contact).norm(), 1e-12);
    const Eigen::Vector3d pre = s.preContactPose(b);
    EXPECT_NEAR(std::remainder(pre.z() - theta, 2 * M_PI), 0.0, 1e-12) << theta;
    const Eigen::Vector2d tip = pre.head<2>() + rot(pre.z()) * params_.push.pusher_point;
    const Eigen::Vector2d d = contact - tip;
    EXPECT_NEAR(d.dot(n), params_.approach_standoff + params_.pusher_radius, 1e-12) << theta;
    EXPECT_NEAR(d.x() * n.y() - d.y() * n.x(), 0.0, 1e-12)
        << theta;  // on the normal through the contact
    // The tip's surface point facing the face is approach_standoff short of it.
    EXPECT_LT((s.pusherPoint(pre, b) - (contact - params_.approach_standoff * n)).norm(), 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// 4. The phase sequence on the kinematic unicycle with the box static.

TEST_F(PushSupervisorTest, ApproachContactPushSequence) {
  PushSupervisor s(body_, *table_, params_);
  const Run r = drive(s, behind(s, box()), box(), PushPhase::PUSH);
  std::vector<PushPhase> seq;
  for (const SupervisorOutput& o : r.outputs)
    if (seq.empty() || seq.back() != o.phase) seq.push_back(o.phase);
  ASSERT_EQ(seq, (std::vector<PushPhase>{PushPhase::APPROACH, PushPhase::CONTACT, PushPhase::PUSH}))
      << "ended in " << phaseName(r.outputs.back().phase) << " (" << r.outputs.back().reason << ")";
  // It takes 0.3 m at <= 0.2 m/s and 0.12 m at 0.05 m/s (+ ramps): more than 4 s, well under 30 s.
  EXPECT_GT(r.outputs.size() * kDt, 4.0);
  EXPECT_LT(r.outputs.size() * kDt, 30.0);

  const BaseLimits& lim = params_.push.limits;
  for (size_t k = 0; k < r.outputs.size(); ++k) {
    const SupervisorOutput& o = r.outputs[k];
    ASSERT_TRUE(std::isfinite(o.command.v) && std::isfinite(o.command.omega)) << k;
    EXPECT_LE(std::abs(o.command.v), lim.max_linear) << k;
    EXPECT_LE(std::abs(o.command.omega), lim.max_angular) << k;
    if (o.phase == PushPhase::APPROACH || o.phase == PushPhase::CONTACT) {
      // The approach's own speeds; 1e-9 only forgives rounding.
      EXPECT_LE(std::abs(o.command.v), params_.approach_speed + 1e-9) << k;
      EXPECT_LE(std::abs(o.command.omega), params_.approach_angular_speed + 1e-9) << k;
    }
    if (o.phase == PushPhase::CONTACT) {
      // The creep: contact_speed along the normal plus the lateral correction (gain 1/s on an
      // offset within the approach's 2 cm): at most 2 cm/s more.
      EXPECT_LE(std::abs(o.command.v), params_.contact_speed + 0.02) << k;
    }
  }
  // CONTACT starts where the approach says: within its position and heading tolerances of the
  // pre-contact pose (the pose of that update's input).
  size_t first_contact = 0;
  while (r.outputs[first_contact].phase != PushPhase::CONTACT) ++first_contact;
  const Eigen::Vector3d pre = s.preContactPose(box()), at = r.inputs[first_contact].robot;
  EXPECT_LE((at.head<2>() - pre.head<2>()).norm(), params_.approach_position_tolerance);
  EXPECT_LE(std::abs(std::remainder(at.z() - pre.z(), 2 * M_PI)),
            params_.approach_heading_tolerance);
  // PUSH starts when the tip reaches the face, and not before.
  const SupervisorOutput& push = r.outputs.back();
  EXPECT_LE(push.contact_gap, params_.contact_distance);
  EXPECT_GT(push.contact_gap, -0.01);  // it did not drive through the face to get there
  EXPECT_GT(r.outputs[r.outputs.size() - 2].contact_gap, params_.contact_distance);
  // ... on the contact point: the creep steers the pusher point's offset along the face from the
  // approach's 2 cm tolerance towards 0 (gain 1/s over > 2 s: well under 1 cm).
  const Eigen::Vector2d n = rot(box().z()) * Eigen::Vector2d(1.0, 0.0);
  const Eigen::Vector2d off = s.pusherPoint(r.last.robot, box()) - s.contactPoint(box());
  EXPECT_LT(std::abs(off.x() * n.y() - off.y() * n.x()), 0.01);
  // The push commands motion towards the face.
  EXPECT_GT(push.command.v, 0.0);
}

// Acceleration limits hold in every moving phase, the approach included (the header promises
// "a base command that is always finite and within the limits"; BaseLimits has the Kobuki
// smoother's 0.3 m/s^2 and 3.5 rad/s^2). 1e-9 forgives rounding.
TEST_F(PushSupervisorTest, AccelerationLimitsFromStartToPush) {
  PushSupervisor s(body_, *table_, params_);
  // Starting beside the box, facing away from the pre-contact pose: a large turn first.
  Eigen::Vector3d robot = behind(s, box());
  robot.z() += 2.5;
  const Run r = drive(s, robot, box(), PushPhase::PUSH);
  ASSERT_EQ(r.outputs.back().phase, PushPhase::PUSH) << r.outputs.back().reason;
  const BaseLimits& lim = params_.push.limits;
  BaseCommand previous;  // start() begins from rest
  for (size_t k = 0; k < r.outputs.size(); ++k) {
    const BaseCommand& c = r.outputs[k].command;
    EXPECT_LE(std::abs(c.v - previous.v), lim.max_linear_accel * kDt + 1e-9)
        << "tick " << k << " (" << phaseName(r.outputs[k].phase) << "): v " << previous.v << " -> "
        << c.v;
    EXPECT_LE(std::abs(c.omega - previous.omega), lim.max_angular_accel * kDt + 1e-9)
        << "tick " << k << " (" << phaseName(r.outputs[k].phase) << "): omega " << previous.omega
        << " -> " << c.omega;
    previous = c;
  }
}

// ---------------------------------------------------------------------------------------------
// 5. Safety stops from PUSH: each stops on the very update that sees it, with a zero command.

TEST_F(PushSupervisorTest, StaleBoxPoseStops) {
  PushSupervisor s(body_, *table_, params_);
  SupervisorInput in = reachPush(s);
  const double stamp = in.time;
  // The robot held still, the pose not renewed: ages up to 10 ms short of box_timeout keep
  // pushing, 10 ms beyond it stops (10 ms: far above rounding, below a tick).
  const double timeout = params_.box_timeout;
  for (double age : {0.4 * timeout, 0.8 * timeout, timeout - 0.01}) {
    in.time = stamp + age;
    const SupervisorOutput out = s.update(in);
    ASSERT_EQ(out.phase, PushPhase::PUSH) << age << ": " << out.reason;
    EXPECT_FALSE(isZero(out.command)) << age;
  }
  in.time = stamp + timeout + 0.01;
  const SupervisorOutput out = s.update(in);
  EXPECT_EQ(out.phase, PushPhase::STOPPED);
  EXPECT_NE(out.reason.find("stale"), std::string::npos) << out.reason;
  EXPECT_TRUE(isZero(out.command));
}

TEST_F(PushSupervisorTest, LostBoxStops) {
  PushSupervisor s(body_, *table_, params_);
  SupervisorInput in = reachPush(s);
  in.time += kDt;
  in.box_stamp = in.time;
  in.box_lost = true;
  const SupervisorOutput out = s.update(in);
  EXPECT_EQ(out.phase, PushPhase::STOPPED);
  EXPECT_NE(out.reason.find("lost"), std::string::npos) << out.reason;
  EXPECT_TRUE(isZero(out.command));
}

// The box 10 cm away from the tip for contact_loss_timeout: lost. Without re-contacts allowed
// the robot stops at once.
TEST_F(PushSupervisorTest, LostContactStopsWithoutRecontacts) {
  params_.max_recontacts = 0;
  PushSupervisor s(body_, *table_, params_);
  SupervisorInput in = reachPush(s);
  const Eigen::Vector2d n = rot(in.box.z()) * Eigen::Vector2d(1.0, 0.0);
  const Eigen::Vector3d at = in.box;
  // 3 cm away (gap <= 3.5 cm, within contact_loss_distance = 4 cm): still pushing.
  in.time += kDt;
  in.box_stamp = in.time;
  in.box.head<2>() = at.head<2>() + 0.03 * n;
  SupervisorOutput out = s.update(in);
  ASSERT_EQ(out.phase, PushPhase::PUSH) << out.reason;
  // 10 cm away from the tip: pushing on until the timeout (0.2 s: 4 ticks of 0.05 s), then lost.
  in.box.head<2>() = at.head<2>() + 0.1 * n;
  const double lost_at = in.time + kDt;
  for (in.time = lost_at; in.time < lost_at + params_.contact_loss_timeout - 1e-9; in.time += kDt) {
    in.box_stamp = in.time;
    ASSERT_EQ(s.update(in).phase, PushPhase::PUSH) << in.time - lost_at;
  }
  in.box_stamp = in.time;
  out = s.update(in);
  EXPECT_EQ(out.phase, PushPhase::STOPPED);
  EXPECT_NE(out.reason.find("contact lost"), std::string::npos) << out.reason;
  EXPECT_NE(out.reason.find("max_recontacts 0"), std::string::npos) << out.reason;
  EXPECT_NEAR(out.contact_gap, 0.1,
              params_.contact_distance + 1e-9);  // it was <= 5 mm short before
  EXPECT_TRUE(isZero(out.command));
}

// The box knocked 10 cm sideways (along the face; the tip still behind it): the contact is lost,
// the robot backs off, approaches the box where it is now, and pushes again; after
// max_recontacts re-approaches the next loss stops it.
TEST_F(PushSupervisorTest, LostContactBacksOffAndApproachesAgain) {
  params_.max_recontacts = 2;
  PushSupervisor s(body_, *table_, params_);
  SupervisorInput in = reachPush(s);
  Eigen::Vector3d robot = in.robot, box = in.box;
  double t = in.time;
  for (int knock = 1; knock <= 3; ++knock) {
    const Eigen::Vector2d side = rot(box.z()) * Eigen::Vector2d(0.0, 1.0);
    box.head<2>() += 0.1 * side;
    std::vector<PushPhase> phases;
    SupervisorOutput out;
    double previous_v = INFINITY;
    for (int k = 0; k < 2000; ++k) {
      t += kDt;
      out = s.update(input(t, robot, box));
      if (phases.empty() || phases.back() != out.phase) phases.push_back(out.phase);
      // Backing off: the command ramps down from the push and on to reversing, within the limits.
      if (out.phase == PushPhase::BACK_OFF) {
        EXPECT_LE(out.command.v, previous_v + 1e-12) << k;
        EXPECT_GE(out.command.v, -params_.back_off_speed - 1e-12) << k;
        previous_v = out.command.v;
      }
      // Never nearer the box than the approach's clearance once backed off (the tip's disc).
      if (out.phase == PushPhase::APPROACH) {
        const Eigen::Vector2d c = rot(box.z()) * body_.footprintCentre() + box.head<2>();
        const double d =
            distanceToObstacle(robot.head<2>(), Obstacle{c, body_.footprint(), box.z()});
        EXPECT_GE(d, s.approachClearance() - 0.02) << knock << " tick " << k;
      }
      if (out.phase == PushPhase::STOPPED || (phases.size() > 2 && out.phase == PushPhase::PUSH))
        break;
      robot = integrate(robot, out.command, kDt);
    }
    if (knock <= params_.max_recontacts) {
      ASSERT_EQ(out.phase, PushPhase::PUSH) << knock << ": " << out.reason;
      EXPECT_EQ(out.recontacts, knock);
      ASSERT_GE(phases.size(), 3u);
      EXPECT_EQ(phases[0], PushPhase::PUSH);      // until the timeout
      EXPECT_EQ(phases[1], PushPhase::BACK_OFF);  // then back
      EXPECT_NE(std::find(phases.begin(), phases.end(), PushPhase::CONTACT), phases.end());
    } else {
      EXPECT_EQ(out.phase, PushPhase::STOPPED);
      EXPECT_NE(out.reason.find("after 2 re-approaches (max_recontacts 2)"), std::string::npos)
          << out.reason;
      EXPECT_TRUE(isZero(out.command));
    }
  }
}

TEST_F(PushSupervisorTest, CancelStops) {
  PushSupervisor s(body_, *table_, params_);
  SupervisorInput in = reachPush(s);
  s.cancel();
  EXPECT_EQ(s.phase(), PushPhase::STOPPED);
  in.time += kDt;
  in.box_stamp = in.time;
  const SupervisorOutput out = s.update(in);
  EXPECT_EQ(out.phase, PushPhase::STOPPED);
  EXPECT_EQ(out.reason, "cancelled");
  EXPECT_TRUE(isZero(out.command));
}

TEST_F(PushSupervisorTest, NonFiniteRobotPoseStops) {
  for (int i = 0; i < 3; ++i) {
    PushSupervisor s(body_, *table_, params_);
    SupervisorInput in = reachPush(s);
    in.time += kDt;
    in.box_stamp = in.time;
    in.robot(i) = i == 1 ? std::numeric_limits<double>::infinity() : kNaN;
    const SupervisorOutput out = s.update(in);
    EXPECT_EQ(out.phase, PushPhase::STOPPED) << i;
    EXPECT_NE(out.reason.find("not finite"), std::string::npos) << out.reason;
    EXPECT_TRUE(isZero(out.command)) << i;
  }
}

// After a stop, good inputs do not restart the motion; only a new start() does.
TEST_F(PushSupervisorTest, StoppedStaysStoppedUntilANewStart) {
  PushSupervisor s(body_, *table_, params_);
  SupervisorInput in = reachPush(s);
  in.time += kDt;
  in.box_stamp = in.time;
  in.box_lost = true;
  ASSERT_EQ(s.update(in).phase, PushPhase::STOPPED);
  in.box_lost = false;
  for (int k = 0; k < 20; ++k) {
    in.time += kDt;
    in.box_stamp = in.time;
    const SupervisorOutput out = s.update(in);
    EXPECT_EQ(out.phase, PushPhase::STOPPED) << k;
    EXPECT_NE(out.reason.find("lost"), std::string::npos) << out.reason;  // the reason is kept
    EXPECT_TRUE(isZero(out.command)) << k;
  }
  s.cancel();  // cancelling a stopped push changes nothing
  EXPECT_NE(s.update(in).reason.find("lost"), std::string::npos);
  // A new goal moves again (from rest: the first command within one tick's acceleration).
  ASSERT_EQ(s.start(goal_, in), "");
  in.robot = behind(s, in.box);
  const SupervisorOutput out = s.update(in);
  EXPECT_EQ(out.phase, PushPhase::APPROACH);
  EXPECT_EQ(out.reason, "");
  EXPECT_FALSE(isZero(out.command));
}

// The robot placed lined up with the face (heading along the normal, the tip on the normal through
// the contact point) needs no approach: touching, it pushes within a tick or two; 5 cm short, it
// creeps on. Either way it never backs up (v >= 0) nor turns away (heading within the approach's
// 0.03 rad of the normal). Placed 5 cm beside the contact point it is not lined up and does
// approach (the pre-contact pose, 12 cm behind, is then straight behind it: it turns around).
TEST_F(PushSupervisorTest, FromALinedUpPoseItPushesWithoutBackingUp) {
  const Eigen::Vector2d n = rot(box().z()) * Eigen::Vector2d(1.0, 0.0);
  for (double short_of_face : {0.0, 0.05}) {
    PushSupervisor s(body_, *table_, params_);
    Eigen::Vector3d robot = touching(s, box());
    robot.head<2>() -= short_of_face * n;
    const Run r = drive(s, robot, box(), PushPhase::PUSH);
    ASSERT_EQ(r.outputs.back().phase, PushPhase::PUSH)
        << short_of_face << ": " << r.outputs.back().reason;
    // Touching: at most 2 ticks; 5 cm at 0.05 m/s after a 0.17 s ramp: about 1.1 s (22 ticks) + 50
    // %.
    EXPECT_LE(r.outputs.size(), short_of_face == 0.0 ? 2u : 33u) << short_of_face;
    for (size_t k = 0; k < r.outputs.size(); ++k) {
      EXPECT_NE(r.outputs[k].phase, PushPhase::APPROACH) << short_of_face << " tick " << k;
      EXPECT_GE(r.outputs[k].command.v, 0.0) << short_of_face << " tick " << k;
      const double heading_error = std::remainder(r.inputs[k].robot.z() - box().z(), 2 * M_PI);
      EXPECT_LE(std::abs(heading_error), params_.approach_heading_tolerance)
          << short_of_face << " tick " << k;
    }
  }
  // Touching the box there, it first backs clear of it (its disc within the approach clearance).
  PushSupervisor s(body_, *table_, params_);
  const Run r = drive(s, touching(s, box(), 0.05), box(), PushPhase::PUSH);
  ASSERT_EQ(r.outputs.back().phase, PushPhase::PUSH) << r.outputs.back().reason;
  EXPECT_EQ(r.outputs.front().phase, PushPhase::BACK_OFF);
  EXPECT_TRUE(std::any_of(r.outputs.begin(), r.outputs.end(), [](const SupervisorOutput& o) {
    return o.phase == PushPhase::APPROACH;
  }));
  EXPECT_GT(r.outputs.size(), 40u);  // back, turn, drive, turn, creep 12 cm: several seconds
}

// ---------------------------------------------------------------------------------------------
// 6. The stop at the goal, and the goal line.

TEST_F(PushSupervisorTest, DoneAtTheGoalAndAtTheGoalLine) {
  struct Case {
    Eigen::Vector3d rel;  ///< box relative to the goal
    PushPhase phase;
    const char* reason;
  };
  // push.goal_*_tolerance 0.02 m, 0.05 rad; final_*_tolerance 0.05 m, 0.1 rad. Each case sits a
  // clear margin (>= 5 mm, 0.02 rad) from the tolerance it tests.
  const Case cases[] = {
      {{0.005, 0.01, 0.02}, PushPhase::DONE, "goal reached"},
      {{-0.01, -0.01, -0.03}, PushPhase::DONE, "goal reached"},
      {{0.01, 0.04, 0.08},
       PushPhase::DONE,
       "within the final tolerances"},  // past the line, inside final
      {{0.02, -0.03, -0.07}, PushPhase::DONE, "within the final tolerances"},
      {{0.01, 0.07, 0.0}, PushPhase::STOPPED, "passed the goal"},  // 7 cm off: beyond 5 cm
      {{0.01, 0.0, 0.15}, PushPhase::STOPPED, "passed the goal"},  // 0.15 rad: beyond 0.1 rad
      {{-0.01, 0.07, 0.0}, PushPhase::PUSH, ""},  // not yet at the line: pushing on
      {{-0.03, 0.0, 0.0}, PushPhase::PUSH, ""},   // 3 cm short: not yet within 2 cm
  };
  const BaseLimits& lim = params_.push.limits;
  for (const Case& c : cases) {
    PushSupervisor s(body_, *table_, params_);
    SupervisorInput in = reachPush(s);
    // One pushing tick first, so that a command is on the wire when the case's pose comes.
    in.time += kDt;
    in.box_stamp = in.time;
    in.robot = touching(s, in.box);
    const BaseCommand pushing = s.update(in).command;
    ASSERT_FALSE(isZero(pushing));
    in.time += kDt;
    in.box_stamp = in.time;
    in.box = fromGoal(c.rel);
    in.robot = touching(s, in.box);
    const SupervisorOutput out = s.update(in);
    EXPECT_EQ(out.phase, c.phase) << c.rel.transpose() << ": " << out.reason;
    EXPECT_NE(out.reason.find(c.reason), std::string::npos)
        << c.rel.transpose() << ": " << out.reason;
    EXPECT_NEAR(out.distance_to_goal, c.rel.head<2>().norm(), 1e-12);
    EXPECT_NEAR(out.angle_to_goal, c.rel.z(), 1e-12);
    if (c.phase == PushPhase::PUSH) {
      EXPECT_FALSE(isZero(out.command));
    } else if (c.phase == PushPhase::STOPPED) {
      EXPECT_TRUE(isZero(out.command));  // a safety stop is immediate
      EXPECT_EQ(s.phase(), c.phase);
    } else {
      // At the goal the base brakes within its acceleration limits (1e-12: rounding of the
      // common scale), and is standing within ceil(|v| / (a dt)) + 1 ticks.
      EXPECT_EQ(s.phase(), c.phase);
      BaseCommand previous = pushing, now = out.command;
      int ticks = 0;
      while (!isZero(now) && ticks < 100) {
        EXPECT_LE(std::abs(now.v - previous.v), lim.max_linear_accel * kDt + 1e-12)
            << c.rel.transpose();
        EXPECT_LE(std::abs(now.omega - previous.omega), lim.max_angular_accel * kDt + 1e-12)
            << c.rel.transpose();
        EXPECT_LE(std::abs(now.v), std::abs(previous.v));
        in.time += kDt;
        in.box_stamp = in.time;
        previous = now;
        now = s.update(in).command;
        EXPECT_EQ(s.phase(), c.phase);
        ++ticks;
      }
      const int bound = static_cast<int>(std::ceil(
                            std::max(std::abs(pushing.v) / (lim.max_linear_accel * kDt),
                                     std::abs(pushing.omega) / (lim.max_angular_accel * kDt)))) +
                        1;
      EXPECT_TRUE(isZero(now)) << c.rel.transpose();
      EXPECT_LE(ticks, bound) << c.rel.transpose();
    }
  }
}

// Issue 14, item 1: the push runs at its table's task (speed, angle clamp); the params' copy of
// it is not read (the controller node used to copy the table's values into it, twice). A
// supervisor given another speed and an invalid angle limit commands exactly what one with the
// defaults does.
TEST_F(PushSupervisorTest, PushesAtItsTablesTask) {
  SupervisorParams other = params_;
  other.push.task.speed = 0.3;
  other.push.task.max_angle = -1.0;
  PushSupervisor a(body_, *table_, params_), b(body_, *table_, other);
  SupervisorInput in_a = reachPush(a), in_b = reachPush(b);
  for (int k = 0; k < 20; ++k) {  // 1 s of pushing
    for (auto [s, in] : {std::pair<PushSupervisor*, SupervisorInput*>{&a, &in_a}, {&b, &in_b}}) {
      in->time += kDt;
      in->box_stamp = in->time;
      in->robot = touching(*s, in->box);
    }
    const SupervisorOutput out_a = a.update(in_a), out_b = b.update(in_b);
    ASSERT_EQ(out_a.phase, PushPhase::PUSH) << out_a.reason;
    EXPECT_EQ(out_b.phase, out_a.phase);
    EXPECT_EQ(out_b.command.v, out_a.command.v) << k;
    EXPECT_EQ(out_b.command.omega, out_a.command.omega) << k;
  }
}

// Issue 13, item 10: a new goal while pushing (a preemption) continues from the command on the
// wire within the acceleration limits; before, the first command of the new goal stepped from
// zero (3.8 m/s^2 against 0.3 m/s^2 in the controller node).
TEST_F(PushSupervisorTest, APreemptingGoalRampsFromTheCurrentCommand) {
  const BaseLimits& lim = params_.push.limits;
  PushSupervisor s(body_, *table_, params_);
  SupervisorInput in = reachPush(s);
  BaseCommand previous;
  for (int k = 0; k < 20; ++k) {  // 1 s of pushing: the command is up to speed
    in.time += kDt;
    in.box_stamp = in.time;
    in.robot = touching(s, in.box);
    previous = s.update(in).command;
  }
  ASSERT_EQ(s.phase(), PushPhase::PUSH);
  ASSERT_GT(std::abs(previous.v),
            2.0 * lim.max_linear_accel * kDt);  // a step to zero would break the limit
  // The new goal: the same goal turned by 0.2 rad, in the domain from here.
  const Eigen::Vector3d other = goal_ + Eigen::Vector3d(0.0, 0.0, 0.2);
  in.time += kDt;
  in.box_stamp = in.time;
  ASSERT_EQ(s.start(other, in), "");
  for (int k = 0; k < 40; ++k) {
    const BaseCommand now = s.update(in).command;
    EXPECT_LE(std::abs(now.v - previous.v), lim.max_linear_accel * kDt + 1e-12) << "tick " << k;
    EXPECT_LE(std::abs(now.omega - previous.omega), lim.max_angular_accel * kDt + 1e-12)
        << "tick " << k;
    previous = now;
    in.robot = integrate(in.robot, now, kDt);
    in.time += kDt;
    in.box_stamp = in.time;
    if (s.phase() == PushPhase::STOPPED) break;
  }
}

// Issue 13, item 1: a goal at 1e300 m (or any pose the table's exact arithmetic cannot take) is
// refused by the domain check before the table is looked up; before, the lookup's hull
// fallback died of SIGFPE in GMP.
TEST_F(PushSupervisorTest, AbsurdGoalsAreRefusedBeforeTheTableIsLookedUp) {
  const Eigen::Vector3d goals[] = {{1e300, 0.0, 0.0},
                                   {0.0, -1e300, 0.0},
                                   {1e200, 1e200, 0.0},
                                   {1.2, 0.3, 1e300},
                                   {-1e308, 1e308, -1e308}};
  for (const Eigen::Vector3d& g : goals) {
    PushSupervisor s(body_, *table_, params_);
    const Eigen::Vector3d b = box();
    const std::string refused = s.start(g, input(10.0, behind(s, b), b));
    EXPECT_NE(refused.find("outside the feedback table's domain"), std::string::npos)
        << g.transpose() << ": " << refused;
    EXPECT_EQ(s.phase(), PushPhase::IDLE);
  }
  // While pushing, a box pose that jumps to 1e300 m stops the robot at once, without a lookup.
  PushSupervisor s(body_, *table_, params_);
  SupervisorInput in = reachPush(s);
  in.time += kDt;
  in.box_stamp = in.time;
  in.box = Eigen::Vector3d(1e300, -1e300, 0.0);
  const SupervisorOutput out = s.update(in);
  EXPECT_EQ(out.phase, PushPhase::STOPPED) << out.reason;
  EXPECT_TRUE(isZero(out.command));
}

// ---------------------------------------------------------------------------------------------
// 7. Limits under extreme inputs: a fixed-seed sequence of jumps of the box across the domain
// (far to the side: the law at its 0.45 rad clamp), the tip up to 30 cm along the face from the
// contact point with contact_gain 20 (a 6 m/s pull), the heading up to 1 rad off the normal, and
// uneven ticks. Every command within the velocity limits (1e-12: rounding of the clamp) and
// within the acceleration limits of the previous one over that tick (1e-9: rounding).

// ---------------------------------------------------------------------------------------------
// The law factory (the controller's ~law other than table): the factory's law decides, sees the
// measured poses while pushing, may refuse a goal, and the table's domain bounds neither.

// A law with a fixed angle that records what it is given.
class RecordingLaw : public PushLaw {
 public:
  explicit RecordingLaw(double phi, bool may_recross = false, bool replanned = false)
      : phi_(phi), may_recross_(may_recross), replanned_(replanned) {}
  PushDecision decide(double t, const Eigen::Vector3d&) override {
    decided.push_back(t);
    PushDecision d;
    d.phi = phi_;
    d.may_recross = may_recross_;
    d.replanned = replanned_;
    return d;
  }
  void resume() override { ++resumed; }
  int resumed = 0;
  void observe(double t, const Eigen::Vector3d&) override { observed.push_back(t); }
  void reset() override {}
  std::string name() const override { return "recording"; }
  std::vector<double> decided, observed;

 private:
  double phi_;
  bool may_recross_, replanned_;
};

// The heading guard (issue 16): a re-planned angle of 0.4 rad, with the base turned to the same
// side by psi within heading_guard_band (0.2 rad) of pushHeadingLimit(), is scaled by
// 1 - (psi - (limit - band)) / band; on the other side, or from a table (not re-planned), it is
// left as it is.
TEST_F(PushSupervisorTest, TheHeadingGuardTrimsOnlyReplannedAnglesNearTheLimit) {
  for (const bool replanned : {true, false}) {
    PushSupervisor s(
        body_, *table_, params_,
        [&](const Eigen::Vector3d&, const Eigen::Vector3d&, bool) -> std::unique_ptr<PushLaw> {
          return std::make_unique<RecordingLaw>(0.4, true, replanned);
        });
    SupervisorInput in = reachPush(s);
    const double limit = s.pushHeadingLimit(), band = params_.heading_guard_band;
    struct Case {
      double psi, phi;
    };
    const double inside = limit - band / 4;  // three quarters into the band
    for (const Case c : {Case{0.1, 0.4}, Case{inside, replanned ? 0.1 : 0.4}, Case{-inside, 0.4},
                         Case{limit - band - 0.01, 0.4}}) {
      in.time += kDt;
      in.box_stamp = in.time;
      in.robot = touching(s, in.box, 0.0, c.psi);
      const SupervisorOutput out = s.update(in);
      ASSERT_EQ(out.phase, PushPhase::PUSH) << out.reason;
      EXPECT_NEAR(out.phi, c.phi, 1e-9) << "psi " << c.psi << ", replanned " << replanned;
    }
  }
}

TEST_F(PushSupervisorTest, AFactorysLawDecidesAndSeesTheMeasuredPoses) {
  RecordingLaw* law = nullptr;
  bool in_domain = false;
  PushSupervisor s(
      body_, *table_, params_,
      [&](const Eigen::Vector3d&, const Eigen::Vector3d&, bool inside) -> std::unique_ptr<PushLaw> {
        in_domain = inside;
        auto l = std::make_unique<RecordingLaw>(0.123);
        law = l.get();
        return l;
      });
  s.observe(1.0, box());  // no push yet: ignored
  SupervisorInput in = reachPush(s);
  ASSERT_NE(law, nullptr);
  EXPECT_TRUE(in_domain);
  EXPECT_EQ(s.law(), law);
  ASSERT_EQ(law->decided.size(), 1u);  // the first PUSH tick
  EXPECT_EQ(law->decided[0], 0.0);     // the law's clock starts with its first decision
  in.time += kDt;
  in.box_stamp = in.time;
  const SupervisorOutput out = s.update(in);
  EXPECT_EQ(out.phi, 0.123);
  ASSERT_EQ(law->decided.size(), 2u);
  EXPECT_NEAR(law->decided[1], kDt, 1e-12);
  // Poses at the scan stamps, on the law's clock; repeated and older stamps are dropped.
  s.observe(in.time - 0.01, in.box);
  s.observe(in.time - 0.01, in.box);
  s.observe(in.time - 0.02, in.box);
  s.observe(in.time - 10.0, in.box);  // before the push began
  ASSERT_EQ(law->observed.size(), 1u);
  EXPECT_NEAR(law->observed[0], kDt - 0.01, 1e-12);
}

TEST_F(PushSupervisorTest, AFactoryCanRefuseAGoalAndTheDomainDoesNotBoundIt) {
  PushSupervisor refusing(
      body_, *table_, params_,
      [](const Eigen::Vector3d&, const Eigen::Vector3d&, bool) -> std::unique_ptr<PushLaw> {
        throw ControlError("goal: too far for the planner");
      });
  const Eigen::Vector3d robot = behind(refusing, box());
  EXPECT_EQ(refusing.start(goal_, input(10.0, robot, box())), "goal: too far for the planner");
  EXPECT_EQ(refusing.phase(), PushPhase::IDLE);
  // 3 m behind the goal: outside the table's domain (x >= -1.12 m), refused without a factory ...
  const Eigen::Vector3d far = fromGoal({-3.0, 0.0, 0.0});
  PushSupervisor table_only(body_, *table_, params_);
  EXPECT_NE(table_only.start(goal_, input(10.0, behind(table_only, far), far))
                .find("outside the feedback table"),
            std::string::npos);
  // ... accepted with one, which is told the box is outside; pushing there does not stop.
  bool in_domain = true;
  PushSupervisor s(
      body_, *table_, params_,
      [&](const Eigen::Vector3d&, const Eigen::Vector3d&, bool inside) -> std::unique_ptr<PushLaw> {
        in_domain = inside;
        return std::make_unique<RecordingLaw>(0.0);
      });
  const Run r = drive(s, behind(s, far), far, PushPhase::PUSH);
  EXPECT_FALSE(in_domain);
  ASSERT_EQ(r.outputs.back().phase, PushPhase::PUSH) << r.outputs.back().reason;
  SupervisorInput in = r.last;
  in.time += kDt;
  in.box_stamp = in.time;
  EXPECT_EQ(s.update(in).phase, PushPhase::PUSH);
}

TEST_F(PushSupervisorTest, LimitsHoldUnderExtremeInputs) {
  params_.contact_gain = 20.0;  // the largest validate() allows
  // The box jumps between poses here: no face choice (it follows the heading continuously) and
  // no contact loss for the tip placed 0.3 m along the face.
  params_.choose_face = false;
  params_.contact_loss_offset = 1.0;
  params_.robot_radius = 0.01;  // and no bumper to swing into the box at the turned headings
  PushSupervisor s(body_, *table_, params_);
  SupervisorInput in = reachPush(s);
  const BaseLimits& lim = params_.push.limits;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-0.9, -0.3), uy(-1.0, 1.0), uth(-1.5, 1.5),
      ualong(-0.3, 0.3), uturn(-1.0, 1.0), udt(0.01, 0.1);
  BaseCommand previous = s.update(in).command;
  ASSERT_EQ(s.phase(), PushPhase::PUSH);
  int limited = 0, at_angular_limit = 0;
  for (int k = 0; k < 400; ++k) {
    const double dt = udt(rng);
    in.time += dt;
    in.box_stamp = in.time;
    // Ten ticks at each pose: the command ramps towards what the law wants there.
    if (k % 10 == 0) {
      in.box = fromGoal({ux(rng), uy(rng), uth(rng)});
      in.robot = touching(s, in.box, ualong(rng), uturn(rng));
    }
    const SupervisorOutput out = s.update(in);
    ASSERT_EQ(out.phase, PushPhase::PUSH) << k << ": " << out.reason;
    const BaseCommand& c = out.command;
    ASSERT_TRUE(std::isfinite(c.v) && std::isfinite(c.omega)) << k;
    EXPECT_LE(std::abs(c.v), lim.max_linear + 1e-12) << k;
    EXPECT_LE(std::abs(c.omega), lim.max_angular + 1e-12) << k;
    EXPECT_LE(std::abs(c.v - previous.v), lim.max_linear_accel * dt + 1e-9) << k;
    EXPECT_LE(std::abs(c.omega - previous.omega), lim.max_angular_accel * dt + 1e-9) << k;
    limited += c.limited;
    at_angular_limit += std::abs(c.omega) > 0.9 * lim.max_angular;
    previous = c;
  }
  // The inputs were extreme: the limits acted on most ticks, and omega reached its limit.
  EXPECT_GT(limited, 300);
  EXPECT_GT(at_angular_limit, 10);
}

// The bumper's heading limit for the default robot (tip 0.215 m ahead, radius 0.01 m; bumper
// 0.165 m + 1 cm margin) at the middle of the 0.3 m face: at psi the base's centre is
// 0.215 cos(psi) + 0.01 behind the face and 0.215 sin(psi) < 0.15 aside, so that is its distance
// to the footprint: 0.175 m at psi = acos(0.165 / 0.215) = 0.696 rad. Turned beyond it while
// pushing, the robot backs off and lines up again.
TEST_F(PushSupervisorTest, RealignsBeforeTheBumperSwingsIntoTheBox) {
  PushSupervisor s(body_, *table_, params_);
  EXPECT_NEAR(s.pushHeadingLimit(), std::acos(0.165 / 0.215), 2e-3);  // the 1 mrad scan
  SupervisorInput in = reachPush(s);
  in.time += kDt;
  in.box_stamp = in.time;
  in.robot = touching(s, in.box, 0.0, s.pushHeadingLimit() - 0.01);
  SupervisorOutput out = s.update(in);
  EXPECT_EQ(out.phase, PushPhase::PUSH) << out.reason;
  in.time += kDt;
  in.box_stamp = in.time;
  in.robot = touching(s, in.box, 0.0, -(s.pushHeadingLimit() + 0.01));
  out = s.update(in);
  EXPECT_EQ(out.phase, PushPhase::BACK_OFF) << out.reason;
  EXPECT_EQ(out.realignments, 1);
  EXPECT_EQ(out.recontacts, 0);
}

// With search_turn_rate, a goal given while the box is out of view is accepted: the robot turns in
// place (v = 0, omega ramping to the rate) until a fresh pose comes, then approaches; one turn
// without one stops it. Without (the default) such a goal is refused (StartRefusals).
TEST_F(PushSupervisorTest, SearchesForABoxOutOfView) {
  params_.search_turn_rate = 0.3;
  PushSupervisor s(body_, *table_, params_);
  SupervisorInput in = input(1.0, behind(s, box()), box());
  in.have_box = false;
  ASSERT_EQ(s.start(goal_, in), "");
  EXPECT_EQ(s.phase(), PushPhase::SEARCH);
  SupervisorOutput out;
  for (int k = 0; k < 40; ++k) {
    in.time += kDt;
    out = s.update(in);
    ASSERT_EQ(out.phase, PushPhase::SEARCH) << out.reason;
    EXPECT_EQ(out.command.v, 0.0);
    EXPECT_GE(out.command.omega, 0.0);
    EXPECT_LE(out.command.omega, 0.3 + 1e-12);
  }
  EXPECT_NEAR(out.command.omega, 0.3, 1e-9);  // ramped up within 2 s (3.5 rad/s^2)
  in.time += kDt;
  in.have_box = true;
  in.box_stamp = in.time;
  out = s.update(in);
  EXPECT_EQ(out.phase, PushPhase::APPROACH) << out.reason;
  // Not found within one turn (2 pi / 0.3 = 21 s): stopped, zero command.
  PushSupervisor lost(body_, *table_, params_);
  in.have_box = false;
  ASSERT_EQ(lost.start(goal_, in), "");
  const double t0 = in.time;
  while (in.time < t0 + 2 * M_PI / 0.3 - kDt) {
    in.time += kDt;
    ASSERT_EQ(lost.update(in).phase, PushPhase::SEARCH);
  }
  in.time += 2 * kDt;
  out = lost.update(in);
  EXPECT_EQ(out.phase, PushPhase::STOPPED);
  EXPECT_NE(out.reason.find("not found in one turn"), std::string::npos) << out.reason;
  EXPECT_TRUE(isZero(out.command));
}

// The approach from in front of the box (on the goal side, facing it): round the box, never
// nearer than the approach clearance (less the follower's 1.5 cm), to the pre-contact pose.
TEST_F(PushSupervisorTest, ApproachesFromInFrontAroundTheBox) {
  PushSupervisor s(body_, *table_, params_);
  const Eigen::Vector3d b = box();
  const Eigen::Vector2d n = rot(b.z()) * Eigen::Vector2d(1.0, 0.0);
  Eigen::Vector3d robot;
  robot.head<2>() = b.head<2>() + 0.8 * n;
  robot.z() = std::atan2(-n.y(), -n.x());  // facing the box
  const Run r = drive(s, robot, b, PushPhase::PUSH, 4000);
  ASSERT_EQ(r.outputs.back().phase, PushPhase::PUSH) << r.outputs.back().reason;
  const Obstacle footprint{b.head<2>(), body_.footprint(), b.z()};
  double nearest = INFINITY;
  for (size_t k = 0; k < r.inputs.size(); ++k)
    if (r.outputs[k].phase == PushPhase::APPROACH)
      nearest = std::min(nearest, distanceToObstacle(r.inputs[k].robot.head<2>(), footprint));
  EXPECT_GE(nearest, s.approachClearance() - 0.015);
  EXPECT_LT(nearest, s.approachClearance() + 0.1);  // it went round, close by
}

// A square box with symmetric supports is pushed from the face that suits the goal: a goal
// straight ahead of the box's +y face is pushed from the -y face, to the goal heading turned
// by the same quarter turn; a body without the symmetry keeps its face.
TEST_F(PushSupervisorTest, ChoosesTheFaceThatSuitsTheGoal) {
  EXPECT_DOUBLE_EQ(body_.rotationalSymmetry(), M_PI / 2);
  PushSupervisor s(body_, *table_, params_);
  const Eigen::Vector3d b(0.0, 0.0, 0.0), goal(0.0, 1.0, 0.0);
  ASSERT_EQ(s.start(goal, input(1.0, {-1.0, -1.0, 0.0}, b)), "");
  EXPECT_NEAR(std::remainder(s.canonicalBox(b).z() - M_PI / 2, 2 * M_PI), 0.0, 1e-12);
  EXPECT_NEAR(std::remainder(s.goal().z() - M_PI / 2, 2 * M_PI), 0.0, 1e-12);
  // The pre-contact pose is behind the -y face, facing +y.
  const Eigen::Vector3d pre = s.preContactPose(s.canonicalBox(b));
  EXPECT_LT(pre.y(), -0.3);
  EXPECT_NEAR(pre.x(), 0.0, 1e-9);
  // The tracker's heading may come a quarter turn off: read as the same face.
  EXPECT_NEAR(s.canonicalBox({0.0, 0.0, 0.02 - M_PI / 2}).z(), M_PI / 2 + 0.02, 1e-12);
  const Body lopsided = body_.withSupports({{{0.1, 0.1}, 0.3, {}},
                                            {{0.1, -0.1}, 0.3, {}},
                                            {{-0.1, 0.1}, 0.3, {}},
                                            {{-0.1, -0.1}, 0.5, {}}});
  EXPECT_DOUBLE_EQ(lopsided.rotationalSymmetry(), 2 * M_PI);
}

// The default near_miss_loops, 0: a law that may bring the box back ends the push at a crossing
// within the final tolerances, as a law that cannot does.
TEST_F(PushSupervisorTest, ANearMissIsDoneByDefault) {
  params_.choose_face = false;
  ASSERT_EQ(SupervisorParams{}.near_miss_loops, 0);
  PushSupervisor s(
      body_, *table_, params_,
      [&](const Eigen::Vector3d&, const Eigen::Vector3d&, bool) -> std::unique_ptr<PushLaw> {
        return std::make_unique<RecordingLaw>(0.0, true);
      });
  SupervisorInput in = reachPush(s);
  auto tick = [&](const Eigen::Vector3d& rel) {
    in.time += kDt;
    in.box_stamp = in.time;
    in.box = fromGoal(rel);
    in.robot = touching(s, in.box);
    return s.update(in);
  };
  ASSERT_EQ(tick({-0.2, 0.0, 0.0}).phase, PushPhase::PUSH);
  const SupervisorOutput done = tick({0.01, 0.04, 0.08});  // 4 cm, 0.08 rad: within final
  EXPECT_EQ(done.phase, PushPhase::DONE);
  EXPECT_NE(done.reason.find("within the final tolerances"), std::string::npos) << done.reason;
}

// A law that may bring the box back across the goal line (a re-planning law with loops) is not
// stopped when the box crosses it off the goal, nor while the box is beyond it; a crossing within
// the final tolerances is taken round again near_miss_loops times and then ends the push (DONE);
// a crossing for a law that cannot come back ends it at once. The box farther than loop_margin
// beyond its start distance stops the push.
TEST_F(PushSupervisorTest, ALawThatMayRecrossTheGoalLineIsNotStoppedThere) {
  params_.choose_face = false;  // the box jumps by up to 1 rad between ticks here
  params_.near_miss_loops = 1;  // (the default, 0, is the next test's)
  for (const bool may_recross : {false, true}) {
    PushSupervisor s(
        body_, *table_, params_,
        [&](const Eigen::Vector3d&, const Eigen::Vector3d&, bool) -> std::unique_ptr<PushLaw> {
          return std::make_unique<RecordingLaw>(0.0, may_recross);
        });
    SupervisorInput in = reachPush(s);
    const double start_distance = (in.box.head<2>() - goal_.head<2>()).norm();
    auto tick = [&](const Eigen::Vector3d& rel) {
      in.time += kDt;
      in.box_stamp = in.time;
      in.box = fromGoal(rel);
      in.robot = touching(s, in.box);
      return s.update(in);
    };
    ASSERT_EQ(tick({-0.2, 0.0, 0.0}).phase, PushPhase::PUSH);  // a decision: may_recross known
    const SupervisorOutput crossed = tick({0.01, 0.3, 0.4});   // crossing 30 cm off
    if (!may_recross) {
      EXPECT_EQ(crossed.phase, PushPhase::STOPPED);
      EXPECT_NE(crossed.reason.find("passed the goal"), std::string::npos) << crossed.reason;
      continue;
    }
    EXPECT_EQ(crossed.phase, PushPhase::PUSH) << crossed.reason;
    // Beyond the line the pose is not judged as a crossing: 40 cm past, aligned, pushing on.
    EXPECT_EQ(tick({0.4, 0.01, 0.0}).phase, PushPhase::PUSH);
    // Back before the line, then a crossing within the final tolerances (4 cm, 0.08 rad) but not
    // the goal's: taken round again near_miss_loops (1) times, and DONE at the next one.
    EXPECT_EQ(tick({-0.3, 0.2, 1.0}).phase, PushPhase::PUSH);
    const SupervisorOutput near_miss = tick({0.01, 0.04, 0.08});
    EXPECT_EQ(near_miss.phase, PushPhase::PUSH) << near_miss.reason;
    EXPECT_EQ(tick({-0.3, 0.2, 1.0}).phase, PushPhase::PUSH);
    const SupervisorOutput done = tick({0.01, 0.04, 0.08});
    EXPECT_EQ(done.phase, PushPhase::DONE);
    EXPECT_NE(done.reason.find("within the final tolerances"), std::string::npos) << done.reason;
    // A push whose box starts beyond the goal line has not crossed it.
    {
      PushSupervisor beyond(
          body_, *table_, params_,
          [&](const Eigen::Vector3d&, const Eigen::Vector3d&, bool) -> std::unique_ptr<PushLaw> {
            return std::make_unique<RecordingLaw>(0.0, false);
          });
      const Eigen::Vector3d past = fromGoal({0.3, 0.4, 2.0});
      const Run r = drive(beyond, behind(beyond, past), past, PushPhase::PUSH);
      EXPECT_EQ(r.outputs.back().phase, PushPhase::PUSH) << r.outputs.back().reason;
    }
    // A new push wandering beyond loop_margin (2.5 m) past its start distance is stopped.
    in = reachPush(s);
    const double d0 = (in.box.head<2>() - goal_.head<2>()).norm();
    ASSERT_NEAR(d0, start_distance, 1e-9);
    EXPECT_EQ(tick({-(d0 + params_.loop_margin - 0.05), 0.0, 0.0}).phase, PushPhase::PUSH);
    const SupervisorOutput astray = tick({-(d0 + params_.loop_margin + 0.05), 0.0, 0.0});
    EXPECT_EQ(astray.phase, PushPhase::STOPPED);
    EXPECT_NE(astray.reason.find("loop_margin"), std::string::npos) << astray.reason;
    EXPECT_TRUE(isZero(astray.command));
  }
}

}  // namespace
}  // namespace point_push
