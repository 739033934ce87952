// The simulated world (sim/world.h): configuration, the differential-drive base, the laser's ray
// casting, and a push by the robot itself. The model-vs-MuJoCo agreement of the box's dynamics is
// mujoco_agreement_test.cpp's (through the PD-pin harness).
#include "point_push/sim/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "point_push/util/yaml_fields.h"

namespace point_push {
namespace {

// Bitwise (NaN dropouts compare equal to themselves).
bool sameRanges(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

constexpr double kPi = 3.14159265358979323846;

WorldConfig emptyWorld() {
  WorldConfig c;
  c.box_start = {5.0, 5.0, 0.0};  // out of the way
  return c;
}

TEST(WorldConfig, TheShippedFileIsValidAndEveryFieldIsChecked) {
  const WorldConfig c =
      WorldConfig::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/world.yaml");
  EXPECT_EQ(c.validate(), "");
  EXPECT_EQ(c.laser.spec.model, "urg-04lx");
  EXPECT_FALSE(c.walls.empty());
  // The file's values reach the config (robot, laser over its preset, box).
  const WorldConfig with = WorldConfig::fromYamlString(
      "robot: {pusher_x: 0.25, max_torque: 6}\nlaser: {model: utm-30lx, noise_sigma: 0.004, beams: "
      "541}\n"
      "box: {com_height: 0.02, start: [1, 2, 0.5]}\n");
  EXPECT_EQ(with.robot.pusher_x, 0.25);
  EXPECT_EQ(with.robot.max_torque, 6.0);
  EXPECT_EQ(with.laser.spec.rate, 40.0);  // the preset's
  EXPECT_EQ(with.laser.spec.noise_sigma, 0.004);
  EXPECT_EQ(with.laser.spec.beams, 541);
  EXPECT_EQ(with.com_height, 0.02);
  EXPECT_EQ(with.box_start, Eigen::Vector3d(1, 2, 0.5));
}

TEST(WorldConfig, BadInputNamesTheField) {
  auto message = [](const std::string& yaml) {
    try {
      WorldConfig::fromYamlString(yaml, "w.yaml");
    } catch (const FieldError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("robot: {radius: -1}"),
            "w.yaml: robot.radius: must be finite and > 0 (got -1)");
  EXPECT_NE(message("robot: {radius: .nan}").find("robot.radius"), std::string::npos);
  EXPECT_NE(message("robot: {radius: x}").find("robot.radius: must be a number"),
            std::string::npos);
  EXPECT_NE(message("robt: {}").find("robt: unknown field"), std::string::npos);
  EXPECT_NE(message("laser: {model: lms100}").find("laser.model: unknown scanner 'lms100'"),
            std::string::npos);
  EXPECT_NE(message("laser: {beams: 1}").find("laser.beams"), std::string::npos);
  EXPECT_NE(
      message("walls: [{center: [0, 0], size: [1]}]").find("walls[0].size: must be a list of 2"),
      std::string::npos);
  EXPECT_NE(message("robot: [1, 2").find("w.yaml: malformed YAML at line"), std::string::npos);
  EXPECT_NE(message("laser: {mount: [0, 0, 0.5, 0]}").find("laser.mount[2]"), std::string::npos);
  EXPECT_EQ(message("laser: {model: utm-30lx}"), "accepted");
}

// The base follows a velocity command within its limits, and its wheels do not slide sideways.
TEST(World, DifferentialDriveFollowsTheCommandWithinItsLimits) {
  World w(Body::thesisBox(), emptyWorld());
  ASSERT_TRUE(w.command(0.3, 0.0));
  w.advanceTo(2.0);
  // 1 m/s^2 ramp: at speed after 0.3 s; the PI servo has no steady-state error (0.1 %).
  EXPECT_NEAR(w.robotVelocity()(0), 0.3, 3e-4);
  // Distance: 0.3 m/s for 2 s less the ramp's 0.045 m; 2 mm for the servo's lag.
  EXPECT_NEAR(w.robotPose().x(), 0.6 - 0.045, 2e-3);
  EXPECT_NEAR(w.robotPose().y(), 0.0, 1e-6);
  EXPECT_NEAR(w.robotPose().z(), 0.0, 1e-6);

  // An arc: v = 0.2, omega = 0.5 -> radius 0.4 m; after steady state the heading grows at 0.5.
  w.command(0.2, 0.5);
  w.advanceTo(3.0);
  const Eigen::Vector3d a = w.robotPose();
  w.advanceTo(4.0);
  const Eigen::Vector3d b = w.robotPose();
  EXPECT_NEAR(b.z() - a.z(), 0.5, 2e-3);
  // Unicycle: the displacement over a chord of angle 0.5 rad on a 0.4 m circle.
  EXPECT_NEAR((b - a).head<2>().norm(), 2 * 0.4 * std::sin(0.25), 2e-3);

  // Clamped to 0.7 m/s and 3.14 rad/s.
  w.command(5.0, -9.0);
  w.advanceTo(6.0);
  EXPECT_NEAR(w.robotVelocity()(0), 0.7, 1e-3);
  EXPECT_NEAR(w.robotVelocity()(1), -3.14, 5e-3);

  // A NaN command is refused and stops the robot.
  EXPECT_FALSE(w.command(std::numeric_limits<double>::quiet_NaN(), 0.0));
  w.advanceTo(8.0);
  EXPECT_NEAR(w.robotVelocity()(0), 0.0, 1e-4);
  EXPECT_NEAR(w.robotVelocity()(1), 0.0, 1e-3);
}

// Ray casting: a wall 2 m ahead and the box's face are where they are; the robot's own body, the
// floor and the support spheres are not seen.
TEST(World, LaserRaysHitWallsAndTheBoxShellOnly) {
  WorldConfig c;
  c.box_start = {1.0, 0.0, 0.0};                               // face at 0.85 m
  c.walls = {Wall{{2.0 + 0.05, 0.0}, {0.1, 10.0}, 0.0, 0.5}};  // its face at x = 2
  World w(Body::thesisBox(), c);
  const LaserSpec& spec = c.laser.spec;
  std::vector<int> surfaces;
  const std::vector<double> r = w.trueRanges(&surfaces);
  ASSERT_EQ(static_cast<int>(r.size()), spec.beams);
  for (int i = 0; i < spec.beams; ++i) {
    const double a = spec.angleMin() + i * spec.angleIncrement();
    const double y = r[i] * std::sin(a), x = r[i] * std::cos(a);
    if (std::abs(a) < std::atan2(0.15, 0.85) - 0.01) {
      EXPECT_NEAR(x, 0.85, 1e-9) << "beam " << i;  // the box face
    } else if (std::abs(a) > std::atan2(0.15, 0.85) + 0.02 && std::cos(a) > 0.2 &&
               std::abs(y) < 4.9) {
      EXPECT_NEAR(x, 2.0, 1e-9) << "beam " << i;  // the wall, behind the box
    } else if (std::cos(a) < -0.01) {
      EXPECT_TRUE(std::isinf(r[i])) << "beam " << i;  // nothing behind the robot
    }
  }
}

TEST(World, SameSeedSameScan) {
  WorldConfig c;
  World a(Body::thesisBox(), c), b(Body::thesisBox(), c);
  const std::vector<float> ra = a.scan().ranges;
  EXPECT_TRUE(sameRanges(ra, b.scan().ranges));
  c.seed = 2;
  World d(Body::thesisBox(), c);
  EXPECT_FALSE(sameRanges(ra, d.scan().ranges));
}

// The robot drives its pushing tip into the box's face centre at 0.1 m/s: the box sits still until
// touched, then slides along with the robot (a centred push on a symmetric box turns it not at
// all), in contact with the tip only.
TEST(World, TheRobotPushesTheBox) {
  WorldConfig c;
  c.box_start = {0.215 + 0.01 + 0.15 + 0.05, 0.0, 0.0};  // 5 cm gap
  World w(Body::thesisBox(), c);
  w.advanceTo(0.5);
  EXPECT_LT((w.boxPose() - c.box_start).norm(), 1e-4);  // at rest on its supports
  w.command(0.1, 0.0);
  w.advanceTo(4.0);
  const Eigen::Vector3d before = w.boxPose();
  int touching = 0, steps = 0;
  double max_gap = 0.0;
  while (w.time() < 5.0) {
    w.step();
    ++steps;
    touching += w.pusherTouchesBox();
    EXPECT_FALSE(w.bumperTouchesBox());
    max_gap = std::max(max_gap, w.boxPose().x() - 0.15 - w.robotPose().x() - 0.225);
  }
  // Mean speed over the last second: the robot's. On its compliant mount the tip stays on the
  // face (a rigid one, held by the stiff wheel servos, hammered it at about 100 Hz, touching in
  // about half the steps).
  EXPECT_NEAR(w.boxPose().x() - before.x(), 0.1, 1e-3);
  EXPECT_GT(touching, steps * 95 / 100);
  EXPECT_LT(max_gap, 1e-4);
  // A centred push on a symmetric box: it turns and drifts sideways by less than 1 mrad / 1 mm.
  EXPECT_NEAR(w.boxPose().z(), 0.0, 1e-3);
  EXPECT_NEAR(w.boxPose().y(), 0.0, 1e-3);
}

// Pushing at 0.4 rad off the face normal needs a tangential contact force of about a fifth of the
// normal one (the quasi-static push of the thesis's box), well inside mu_c = 0.5: Coulomb's law
// says the contact sticks, and the tip stays where it touched the face. It does on the compliant
// mount; the rigid tip, hammering the face and taking a vertical friction force, slides.
double tipSlideAlongTheFace(double pusher_stiffness) {
  WorldConfig c;
  c.robot.pusher_stiffness = pusher_stiffness;
  c.box_start = {0.215 + 0.01 + 0.15 + 0.002, 0.0, 0.0};  // 2 mm gap
  World w(Body::thesisBox(), c);
  const double phi = 0.4, speed = 0.1, d = c.robot.pusher_x;
  // The tip's velocity (world) from the base's (v, omega): v h + d omega h_perp; so for a wanted
  // tip velocity u, v = u.h and omega = u.h_perp / d (the offset point of a unicycle).
  auto tipAlongFace = [&] {
    const Eigen::Vector3d r = w.robotPose(), b = w.boxPose();
    const Eigen::Vector2d tip =
        r.head<2>() + d * Eigen::Vector2d(std::cos(r.z()), std::sin(r.z())) - b.head<2>();
    return -std::sin(b.z()) * tip.x() + std::cos(b.z()) * tip.y();
  };
  double y0 = 0.0;
  while (w.time() < 5.0) {
    const Eigen::Vector3d r = w.robotPose(), b = w.boxPose();
    const Eigen::Vector2d u = speed * Eigen::Vector2d(std::cos(b.z() + phi), std::sin(b.z() + phi));
    const Eigen::Vector2d h(std::cos(r.z()), std::sin(r.z())), hp(-h.y(), h.x());
    w.command(u.dot(h), u.dot(hp) / d);
    w.advanceTo(w.time() + 0.025);
    if (y0 == 0.0 && w.time() >= 1.0) y0 = tipAlongFace();  // after the first touch
  }
  return tipAlongFace() - y0;
}

TEST(World, TheTipSticksToTheFaceWhereCoulombSaysItSticks) {
  // Over 4 s (0.4 m of push): the round tip rolls its radius times the change of relative heading
  // (0.01 m x < 0.2 rad: 2 mm); beyond that (3 mm) the contact slid. Measured: 1.3 mm on the
  // mount, 14 mm with the rigid tip (1 cm: its failure, clear of both).
  EXPECT_LT(std::abs(tipSlideAlongTheFace(2000.0)), 0.003);
  EXPECT_GT(std::abs(tipSlideAlongTheFace(0.0)), 0.01);
}

}  // namespace
}  // namespace point_push
