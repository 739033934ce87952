// The simulated world (MuJoCo 2.2): the body of the body YAML sliding on small spheres at its
// support points (each with its own floor friction mu_i), inside a box-shaped shell that the robot
// and the laser see but that does not touch the floor; a Turtlebot-style round base with
// differential-drive kinematics, driven through velocity commands by force-limited wheel servos
// (a real dynamic body, not a mocap body: MuJoCo treats a mocap body's velocity as zero, which
// corrupts the contact friction — doc/design.md, "Physics notes"); robot-box contact friction
// mu_c; walls and obstacles from the world YAML; the simulated Hokuyo (laser.h) ray cast from its
// mount on the robot. It shares no code and no assumptions with the planner's model
// (point_contact_model.h): the closed loop is tested against physics, not against itself. MuJoCo
// types stay in the .cpp.
//
// Frames: the world frame is REP 105's odom (the robot starts wherever the YAML says; odometry is
// perfect). Poses are (x [m], y [m], theta [rad]); the box's is its body frame (the centre of
// mass, x along the footprint's length), the robot's its base_link (x forward, REP 103).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "point_push/mechanics/body.h"
#include "point_push/mechanics/friction_disturbance.h"
#include "point_push/mechanics/pusher.h"
#include "point_push/perception/box_tracker.h"
#include "point_push/sim/laser.h"
#include "point_push/sim/pin_push_harness.h"

namespace point_push {

/// A wall or obstacle: a fixed box standing on the floor.
struct Wall {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< [m]
  Eigen::Vector2d size{1.0, 0.1};                    ///< [m] along its own x and y
  double yaw = 0.0;                                  ///< [rad]
  double height = 0.5;                               ///< [m]
};

/// The round base. Defaults: a Turtlebot 2 (Kobuki base, 0.165 m radius, about 6.3 kg with its
/// plates and a laser; 0.7 m/s and 3.14 rad/s rated).
struct RobotSpec {
  double radius = 0.165;  ///< [m] bumper radius
  double mass = 6.3;      ///< [kg]
  double contact_friction =
      0.5;                  ///< [-] mu_c, bumper-box (atan 0.5 = 0.46 rad, the thesis's 0.45 cone)
  double max_linear = 0.7;  ///< [m/s] commands are clamped to these ...
  double max_angular = 3.14;       ///< [rad/s]
  double max_linear_accel = 1.0;   ///< [m/s^2] ... and the wheel servos' reference ramps at these
  double max_angular_accel = 5.0;  ///< [rad/s^2]
  /// [N] traction of the wheels along the heading (about 0.8 m g): the servo's force limit.
  double max_force = 50.0;
  /// [N] side grip of the wheels (the non-holonomic constraint, as a force-limited servo on zero
  /// lateral velocity).
  double max_lateral_force = 50.0;
  double max_torque = 8.0;  ///< [N m] about the vertical axis (0.8 m g times half the track)
  /// The pushing implement (thesis Sec. 3.3.2): a small round tip on a short rod ahead of the
  /// bumper, at the box's centre-of-mass height. With the bumper itself (its radius about half the
  /// box's face) the contact would roll r * (change of relative heading) along the face, and the
  /// point-contact model's pushing angle could not be realised; the tip rolls only its own radius.
  double pusher_x = kDefaultPusherX;  ///< [m] the tip's centre ahead of the robot's centre
  double pusher_radius = kDefaultPusherRadius;  ///< [m]
  /// The tip's mount: a spring-damper along the rod (x) and a vertical one, so that the tip is
  /// not held rigidly by the base's stiff wheel servos. Rigid (pusher_stiffness 0), the tip hammers
  /// the box at about 100 Hz (the normal force swings between 0 and 30 N around the ~6 N of a
  /// quasi-static push) and, held vertically by the base while the box stands on four stiff
  /// supports, it takes a vertical friction force that uses up the contact's friction cone: the
  /// contact slides along the face at the cone's edge where Coulomb's law says it sticks (the
  /// tangential force of a push at 0.45 rad is a quarter of the normal one), and the realised
  /// pushing angle falls 10-20 % short of the commanded one.
  double pusher_stiffness = 2000.0;          ///< [N/m] along the rod (0: the tip fixed to the base)
  double pusher_damping = 40.0;              ///< [N s/m] along the rod
  double pusher_vertical_stiffness = 100.0;  ///< [N/m] (the tip's weight is pre-loaded)
  double pusher_vertical_damping = 2.0;      ///< [N s/m]
  double pusher_mass = 0.05;                 ///< [kg] the tip and its share of the rod
  /// [s] the wheel servos' time constant (PI: proportional gain m / tau, integral time 5 tau).
  double servo_time_constant = 0.01;
};

/// The laser's pose on the robot (base_link) and the scanner.
struct LaserMount {
  Eigen::Vector3d position{0.0, 0.0, 0.1};  ///< [m] x, y, z in base_link
  double yaw = 0.0;                         ///< [rad]
  LaserSpec spec;
};

struct WorldConfig {
  double timestep = 0.001;  ///< [s] MuJoCo step
  std::uint64_t seed = 1;   ///< the laser noise's seed
  RobotSpec robot;
  Eigen::Vector3d robot_start = Eigen::Vector3d::Zero();  ///< odom pose
  LaserMount laser;
  Eigen::Vector3d box_start{0.8, 0.0, 0.0};  ///< odom pose of the body frame
  double box_height = 0.2;  ///< [m] the shell's top, what the laser sees (it starts 3 mm up)
  /// [m] height of the box's centre of mass. The planar model has none: the floor friction then
  /// tilts no load between the supports; 1.5 cm keeps that load transfer (mu h / half the support
  /// spacing, 3 %) small, and the bumper pushes at this height (no tilting moment).
  double com_height = 0.015;
  double support_radius = 0.005;  ///< [m] the spheres standing for the support points
  double wall_friction = 0.5;     ///< [-] box and robot against walls
  std::vector<Wall> walls;

  /// Reads a world YAML (config/world.yaml documents every field); throws FieldError naming the
  /// file and the field.
  static WorldConfig fromYamlFile(const std::string& path);
  static WorldConfig fromYamlString(const std::string& text,
                                    const std::string& origin = "<string>");
  /// What is wrong ("<field>: ..."), or empty.
  std::string validate() const;
};

class World {
 public:
  /// Builds the MuJoCo model; throws SimError on an invalid config or a model MuJoCo refuses.
  World(const Body& body, const WorldConfig& config);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// The velocity command (cmd_vel): forward [m/s], counter-clockwise [rad/s], held until the
  /// next. Clamped to the limits; a non-finite command is refused (false) and stops the robot.
  bool command(double v, double omega);
  /// One MuJoCo step.
  void step();
  /// Steps until time() >= t.
  void advanceTo(double t);
  double time() const;
  double timestep() const;

  Eigen::Vector3d robotPose() const;      ///< base_link in odom
  Eigen::Vector2d robotVelocity() const;  ///< measured forward [m/s] and angular [rad/s] velocity
  Eigen::Vector3d boxPose() const;        ///< body frame in odom
  Eigen::Vector3d boxVelocity() const;    ///< [m/s, m/s, rad/s] in odom
  Eigen::Vector3d laserPose() const;      ///< laser in odom
  /// [m] The pushing tip's centre in odom (x, y), where its spring mount holds it (as of the last
  /// step's kinematics: one timestep behind the poses above).
  Eigen::Vector2d pusherTip() const;
  /// The pushing tip / the bumper (the robot's body) touches the box.
  bool pusherTouchesBox() const;
  bool bumperTouchesBox() const;

  /// The laser scan that ends now, in the laser frame: each beam the first surface along its ray
  /// (box shell, walls; not the robot itself, the floor or the support spheres), then the sensor
  /// model of laser.h. Without laser.sweep every beam is cast at one instant, stamp = time();
  /// with it beam i is cast in the world as it was at stamp + i time_increment (the state of the
  /// nearest physics step, recorded since: robot, box and tip), the last beam now, and the stamp
  /// is the first beam's time (LaserScan's convention). sensor_velocity is left zero (a node
  /// gets it from tf).
  Scan scan();
  /// The laser's pose in odom at time t (<= time()): the recorded physics step nearest t, within
  /// the last sweep (before the history starts, its first entry; without a sweep, now).
  Eigen::Vector3d laserPoseAt(double t) const;
  /// The noise-free ranges (+inf: nothing hit) and the surface ids they hit.
  std::vector<double> trueRanges(std::vector<int>* surfaces = nullptr) const;

  /// Sets every support's floor friction to the body's, scaled by the disturbances active at time
  /// t (disturbedSupports(): composed per support); throws BodyError for an invalid disturbance.
  void applyFrictionDisturbances(const std::vector<FrictionDisturbance>& disturbances, double t);
  /// Sets support `i`'s floor friction coefficient (a friction disturbance, thesis Sec. 4.3);
  /// throws SimError for a bad index or a negative / non-finite mu.
  void setSupportFriction(int i, double mu);
  double supportFriction(int i) const;

  /// Moves the box / the robot to a pose, at rest.
  void placeBox(const Eigen::Vector3d& pose);
  void placeRobot(const Eigen::Vector3d& pose);

  const WorldConfig& config() const;
  const Body& body() const;
  const std::string& mjcf() const;

 private:
  /// Beams [first, end) cast in the world's current state into ranges[i], surfaces[i].
  void castBeams(int first, int end, double* ranges, int* surfaces) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A scripted world event: the box moved by `offset` [m] in its own frame (x along its heading)
/// and turned by `turn` [rad], at rest, once the pushing tip has touched it for `after` [s] (world
/// time, counted since the previous knock or the start) — a box knocked aside mid-push, at a
/// point of the push that does not depend on how long the approach took.
struct BoxKnock {
  double after = 1.0;
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  double turn = 0.0;
  std::string validate() const;  ///< what is wrong, or empty
};

/// Runs a list of knocks on a world, in order.
class KnockScript {
 public:
  /// Throws SimError naming the first invalid knock.
  explicit KnockScript(std::vector<BoxKnock> knocks);
  /// Call after each World::step(): counts the tip's touching time and knocks the box when due.
  /// True when it knocked in this call.
  bool update(World& world);
  size_t done() const { return next_; }  ///< knocks so far

 private:
  std::vector<BoxKnock> knocks_;
  size_t next_ = 0;
  double touching_ = 0.0;  ///< [s] since the previous knock
};

}  // namespace point_push
