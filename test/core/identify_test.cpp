// The friction identification (identify/friction_identification.h): its family and logs, a fit on
// the model's own pushes (where the truth is in the family), and the test — bodies the
// identification does not know, pushed in the MuJoCo world (physics that shares nothing with the
// replay model), identified from the true poses (motion capture) and from the laser tracker's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>

#include "point_push/campaign/episode.h"
#include "point_push/identify/friction_identification.h"
#include "point_push/mechanics/contact_dynamics.h"

namespace point_push {
namespace {

const std::string kRoot = POINT_PUSH_SOURCE_DIR;

Body nominalBox() { return Body::fromYamlFile(kRoot + "/config/box.yaml"); }

TEST(FrictionFamily, TermsFollowTheSupportLayout) {
  // Four corners: x^2 + y^2 is the same at each, so it is left out; the three others span every
  // ratio between four supports.
  const FrictionFamily corners(nominalBox());
  EXPECT_EQ(corners.names(), (std::vector<std::string>{"a", "b", "c"}));
  const Body grid(2.0, 0.03, {0.3, 0.3}, {-0.15, 0.0}, Body::gridSupports({0.3, 0.3}, 4, 4, 0.3));
  EXPECT_EQ(FrictionFamily(grid).names(), (std::vector<std::string>{"a", "b", "c", "d"}));

  // Zero is the nominal; a > 0 moves the centre of friction to +x, b > 0 to +y; the total friction
  // force stays the nominal's.
  const double zero[3] = {0, 0, 0}, ax[3] = {0.5, 0, 0}, by[3] = {0, -0.5, 0};
  EXPECT_LT(corners.frictionCentre(zero).norm(), 1e-12);
  EXPECT_GT(corners.frictionCentre(ax).x(), 0.02);
  EXPECT_NEAR(corners.frictionCentre(ax).y(), 0.0, 1e-12);
  EXPECT_LT(corners.frictionCentre(by).y(), -0.02);
  const Body shifted = corners.apply(ax);
  double total = 0.0, nominal_total = 0.0;
  for (size_t i = 0; i < 4; ++i) {
    total += shifted.supports()[i].mu * shifted.supports()[i].normal_force;
    nominal_total += nominalBox().supports()[i].mu * nominalBox().supports()[i].normal_force;
  }
  EXPECT_NEAR(total, nominal_total, 1e-9 * nominal_total);
  // The body's own friction centre is the family's.
  EXPECT_LT((shifted.frictionCentre() - corners.frictionCentre(ax)).norm(), 1e-12);
}

TEST(BodyYaml, ReadsBackToTheSameBody) {
  const Body b = Body::thesisBox({0.03, -0.02});
  const Body again = Body::fromYamlString(bodyYaml(b, "a comment\nover two lines"));
  EXPECT_NEAR(again.mass(), b.mass(), 1e-12);
  EXPECT_LT((again.footprintCentre() - b.footprintCentre()).norm(), 1e-12);
  ASSERT_EQ(again.supports().size(), b.supports().size());
  for (size_t i = 0; i < b.supports().size(); ++i) {
    EXPECT_LT((again.supports()[i].position - b.supports()[i].position).norm(), 1e-11);
    EXPECT_NEAR(again.supports()[i].mu, b.supports()[i].mu, 1e-11);
    EXPECT_NEAR(again.supports()[i].normal_force, b.supports()[i].normal_force, 1e-9);
  }
}

TEST(PoseLog, UnwrapsAndInterpolates) {
  const PoseLog log({0.0, 1.0, 2.0}, {{0, 0, 3.0}, {1, 0, -3.0}, {2, 0, -2.9}});
  // -3.0 after 3.0 is a turn of 2 pi - 6 = 0.28 rad on, not -6 rad back.
  EXPECT_NEAR(log.at(1.0).z(), 2 * M_PI - 3.0, 1e-12);
  EXPECT_NEAR(log.at(0.5).z(), 0.5 * (3.0 + 2 * M_PI - 3.0), 1e-12);
  EXPECT_NEAR(log.at(1.5).x(), 1.5, 1e-12);
  EXPECT_THROW(PoseLog({0.0, 0.0}, {{0, 0, 0}, {1, 0, 0}}), PathError);
  EXPECT_THROW(PoseLog({0.0, 1.0}, {{0, 0, 0}, {NAN, 0, 0}}), PathError);
}

// Pushes replayed by the identification's own model with a known reshaped body: the fit must
// find it (the truth is in the family and the poses are exact), so the tolerance is tight: the
// centre of friction within 1 mm, the held-out windows' errors down to a tenth of the nominal's.
// Two pushes, on the -x and on the -y face: one face's pushes tell the centre of friction across
// the push well and along it poorly (several shapes fit them to 0.1 mm).
TEST(IdentifyFriction, RecoversAShapeOfItsOwnModel) {
  const FrictionFamily family(nominalBox());
  const double truth[3] = {0.4, -0.3, 0.2};
  const Body hidden = family.apply(truth);
  IdentifyParams p;
  p.pusher_radius = 0.01;
  p.contact_friction = 0.5;
  p.holdout = 0.3;
  ContactParams cp;
  cp.pusher_radius = p.pusher_radius;
  cp.contact_friction = p.contact_friction;
  std::vector<PushRecording> recordings;
  for (const Eigen::Vector2d& normal : {Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1)}) {
    // The tip at 0.1 m/s into the face, weaving across it (+-0.3 rad, 4 s period) so that the
    // rotation's sign and rate vary.
    const Eigen::Vector2d across(-normal.y(), normal.x());
    std::vector<double> t;
    std::vector<Eigen::Vector2d> tip;
    for (int k = 0; k <= 800; ++k) {
      const double time = 0.01 * k;
      t.push_back(time);
      tip.push_back((-0.16 + 0.1 * time) * normal +
                    0.02 * std::sin(2 * M_PI * time / 4.0) * across);
    }
    const PusherPath path(t, tip);
    ContactDynamics dyn(hidden, cp);
    const ContactResult r =
        dyn.simulate(pathPush(path), dyn.initialForPath(Eigen::Vector3d::Zero(), path), 0.0,
                     path.endTime(), 0.01, false);
    ASSERT_EQ(r.samples.size(), 801u) << r.end_reason;
    std::vector<double> pt;
    std::vector<Eigen::Vector3d> poses;
    for (const auto& s : r.samples) pt.push_back(s.t), poses.push_back(s.state.head<3>());
    recordings.push_back({path, PoseLog(pt, poses)});
  }
  const IdentifyResult id = identifyFriction(nominalBox(), recordings, p);  // one frame
  const Eigen::Vector2d before = medianWindowError(id.before, true);
  const Eigen::Vector2d after = medianWindowError(id.after, true);
  std::printf(
      "own model: centre of friction (%.4f, %.4f) vs (%.4f, %.4f); held out %.2f mm / "
      "%.4f rad before, %.3f mm / %.5f rad after; %s\n",
      id.friction_centre.x(), id.friction_centre.y(), hidden.frictionCentre().x(),
      hidden.frictionCentre().y(), 1e3 * before.x(), before.y(), 1e3 * after.x(), after.y(),
      id.solver_report.c_str());
  EXPECT_LT((id.friction_centre - hidden.frictionCentre()).norm(), 1e-3);
  EXPECT_LT(after.x(), 0.1 * before.x());
  EXPECT_LT(after.y(), 0.1 * before.y());
  EXPECT_GT(before.x(), 1e-3);  // the nominal body does predict worse: the test has teeth

  // The second push's poses as a laser tracker may give them: the box frame turned a quarter
  // (another face called x). The fit over the four turns finds the one that undoes it.
  std::vector<Eigen::Vector3d> turned;
  std::vector<double> times;
  for (int k = 0; k <= 800; ++k) {
    times.push_back(0.01 * k);
    turned.push_back(recordings[1].poses.at(0.01 * k) + Eigen::Vector3d(0.0, 0.0, M_PI / 2));
  }
  recordings[1].poses = PoseLog(times, turned);
  p.search_turns = true;
  const IdentifyResult again = identifyFriction(nominalBox(), recordings, p);
  ASSERT_EQ(again.recording_turns.size(), 2u);
  EXPECT_NEAR(std::remainder(again.recording_turns[1] + M_PI / 2, 2 * M_PI), 0.0, 1e-9);
  EXPECT_LT((again.friction_centre - hidden.frictionCentre()).norm(), 1e-3);
}

TEST(IdentifyFriction, RefusesLogsThatDoNotOverlap) {
  const PusherPath tip({0.0, 1.0, 2.0}, {{-0.16, 0}, {-0.06, 0}, {0.04, 0}});
  const PoseLog poses({5.0, 6.0, 7.0}, {{0, 0, 0}, {0.1, 0, 0}, {0.2, 0, 0}});
  IdentifyParams p;
  p.pusher_radius = 0.01;
  try {
    identifyFriction(nominalBox(), {{tip, poses}}, p);
    FAIL() << "no error";
  } catch (const PathError& e) {
    EXPECT_NE(std::string(e.what()).find("do not overlap"), std::string::npos) << e.what();
  }
  EXPECT_THROW(identifyFriction(nominalBox(), {}, p), PathError);
}

// ---------------------------------------------------------------------------------------------
// Hidden bodies in the physics world
// ---------------------------------------------------------------------------------------------

// A box like config/box.yaml whose load is shifted toward a corner (its centre of mass 2-4.5 cm
// off the footprint's centre in each direction, signs drawn) and whose supports' mu are each the
// nominal's times U(0.7, 1.3) — drawn from `seed`.
Body hiddenBody(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> offset(0.02, 0.045), scale(0.7, 1.3), sign(-1.0, 1.0);
  const Eigen::Vector2d com(std::copysign(offset(rng), sign(rng)),
                            std::copysign(offset(rng), sign(rng)));
  std::vector<SupportSpec> supports;
  for (const Eigen::Vector2d& corner :
       {Eigen::Vector2d(0.15, 0.15), Eigen::Vector2d(-0.15, 0.15), Eigen::Vector2d(-0.15, -0.15),
        Eigen::Vector2d(0.15, -0.15)})
    supports.push_back({corner - com, 0.3 * scale(rng), std::nullopt});
  return Body(2.0, 0.03 + 2.0 * com.squaredNorm(), {0.3, 0.3}, Eigen::Vector2d(-0.15, 0.0) - com,
              supports, -com);
}

struct WorldPushes {
  std::vector<PushRecording> truth, tracked;
};

// Two pushes of `hidden` by the controller (which knows only the nominal box) in the MuJoCo world:
// from the thesis's start A, and from a start turned a quarter, so that another face is pushed.
// Logged every control tick as identify reads them: the tip's true centre, and the box's pose in
// the nominal's frame (the footprint's centre) — true, and the laser tracker's matched poses.
WorldPushes pushInTheWorld(const Body& hidden) {
  const Body nominal = nominalBox();
  const FeedbackTable table = FeedbackTable::load(kRoot + "/config/default.table");
  const WorldConfig world = WorldConfig::fromYamlFile(kRoot + "/config/world.yaml");
  const PushPlanner planner(nominal, replannerOptions());
  LawSettings law;
  law.synchronous = true;
  law.deadline = 0.0;
  WorldPushes out;
  for (const Eigen::Vector3d& start :
       {Eigen::Vector3d(-0.9, 0.3, 0.0), Eigen::Vector3d(-0.9, -0.3, M_PI / 2)}) {
    EpisodeSpec spec;
    spec.goal = {1.2, 0.0, 0.0};
    spec.box_start = spec.goal + start;
    spec.world_body = hidden;
    spec.time_limit = 30.0;  // ~25 s of pushing each: the held-out 30 % are 5-8 windows
    const SupervisorParams supervisor;
    spec.robot_start = robotStartBehind(nominal, table, supervisor, spec.box_start);
    std::vector<double> t, tt;
    std::vector<Eigen::Vector2d> tip;
    std::vector<Eigen::Vector3d> truth, tracked;
    EpisodeOptions options;
    options.on_tick = [&](const EpisodeSample& s) {
      const Eigen::Vector2d c = hidden.footprintCentre();
      t.push_back(s.t);
      tip.push_back(s.tip);
      truth.push_back(composePose(s.box, Eigen::Vector3d(c.x(), c.y(), 0.0)));
      if (s.tracked_matched && (tt.empty() || s.tracked != tracked.back()))
        tt.push_back(s.t), tracked.push_back(s.tracked);
    };
    runEpisode(nominal, table, world, planner, law, supervisor, spec, options);
    const PusherPath path(t, tip);
    out.truth.push_back({path, PoseLog(t, truth)});
    out.tracked.push_back({path, PoseLog(tt, tracked)});
  }
  return out;
}

// The criteria: the held-out windows (the last 30 % of each push, not fitted) predicted
// at least 2x better than by the nominal body, in position and in heading, and the centre of
// friction within 1 cm of the truth. The truth is the hidden body's centre of friction about the
// footprint's centre (what the nominal's frame is placed on). Its normal loads are the Body's
// (linear over the four supports, as a rigid box on equal soft contacts has them); the world's
// box also tilts some load forward as it slides (its centre of mass is 1.5 cm up: mu h = 4.5 mm),
// which the identification sees as part of the friction's distribution.
void expectIdentified(const Body& hidden, const std::vector<PushRecording>& recordings,
                      double penetration_tolerance, const std::string& what) {
  const WorldConfig world = WorldConfig::fromYamlFile(kRoot + "/config/world.yaml");
  IdentifyParams p;
  p.pusher_radius = world.robot.pusher_radius;
  p.contact_friction = world.robot.contact_friction;
  p.penetration_tolerance = penetration_tolerance;
  p.holdout = 0.3;
  const IdentifyResult id = identifyFriction(nominalBox(), recordings, p);
  const Eigen::Vector2d truth = hidden.frictionCentre() - hidden.footprintCentre();
  const Eigen::Vector2d before = medianWindowError(id.before, true);
  const Eigen::Vector2d after = medianWindowError(id.after, true);
  std::printf(
      "%s: centre of friction (%.4f, %.4f) +- (%.4f, %.4f), truth (%.4f, %.4f); %zu "
      "windows; held out %.2f mm / %.4f rad nominal, %.2f mm / %.4f rad identified; %s\n",
      what.c_str(), id.friction_centre.x(), id.friction_centre.y(), id.friction_centre_sigma.x(),
      id.friction_centre_sigma.y(), truth.x(), truth.y(), id.before.size(), 1e3 * before.x(),
      before.y(), 1e3 * after.x(), after.y(), id.solver_report.c_str());
  EXPECT_LT((id.friction_centre - truth).norm(), 0.01) << what;
  EXPECT_LT(after.x(), 0.5 * before.x()) << what;
  EXPECT_LT(after.y(), 0.5 * before.y()) << what;
}

class HiddenBody : public ::testing::TestWithParam<unsigned> {};

TEST_P(HiddenBody, IsIdentifiedFromItsPushes) {
  const Body hidden = hiddenBody(GetParam());
  const WorldPushes pushes = pushInTheWorld(hidden);
  const std::string seed = "seed " + std::to_string(GetParam());
  // Motion capture: the poses are exact, the tip touches within MuJoCo's contact softness.
  expectIdentified(hidden, pushes.truth, 1e-3, seed + ", true poses");
  // The laser tracker's matched poses: a few millimetres off toward the faces it sees (a tip may
  // seem up to 1 cm inside), and noisy. The same criteria; seed 1 meets the centre's with the
  // least margin (8.8 mm; doc/mechanics.md).
  expectIdentified(hidden, pushes.tracked, 0.01, seed + ", tracked poses");
}

INSTANTIATE_TEST_SUITE_P(Seeds, HiddenBody, ::testing::Values(1u, 2u, 3u));

}  // namespace
}  // namespace point_push
