#include "point_push/sim/world.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "mujoco_model.h"
#include "point_push/util/yaml_fields.h"

namespace point_push {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string bad(const std::string& field, const std::string& what, double got) {
  std::ostringstream s;
  s << field << ": " << what << " (got " << got << ")";
  return s.str();
}

double clampAbs(double x, double limit) { return std::max(-limit, std::min(limit, x)); }

// One mapping section of the world file: its numeric fields, read as "<section>.<name>".
using NumberFields = std::vector<std::pair<std::string, double*>>;

// Refuses keys that are neither `numbers` nor `others`.
void rejectUnknown(const YAML::Node& n, const std::string& section, const NumberFields& numbers,
                   std::set<std::string> others) {
  for (const auto& field : numbers) others.insert(field.first);
  yamlRejectUnknown(n, others, section + ".");
}

// Reads each number present; absent ones keep their values.
void readNumbers(const YAML::Node& n, const std::string& section, const NumberFields& numbers) {
  for (const auto& [name, value] : numbers)
    *value = yamlNumber(n[name], section + "." + name, *value);
}

Eigen::Vector3d pose3(const YAML::Node& n, const std::string& field) {
  const Eigen::VectorXd v = yamlNumbers(n, field, 3);
  return {v(0), v(1), v(2)};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Configuration

std::string WorldConfig::validate() const {
  if (!(timestep > 0.0 && timestep <= 0.005))
    return bad("timestep", "must be in (0, 0.005] s", timestep);
  const RobotSpec& r = robot;
  const std::pair<const char*, double> positive[] = {
      {"robot.radius", r.radius},
      {"robot.mass", r.mass},
      {"robot.max_linear", r.max_linear},
      {"robot.max_angular", r.max_angular},
      {"robot.max_linear_accel", r.max_linear_accel},
      {"robot.max_angular_accel", r.max_angular_accel},
      {"robot.max_force", r.max_force},
      {"robot.max_lateral_force", r.max_lateral_force},
      {"robot.max_torque", r.max_torque},
      {"robot.pusher_radius", r.pusher_radius},
      {"box.height", box_height},
      {"box.com_height", com_height},
      {"box.support_radius", support_radius}};
  for (const auto& [name, value] : positive)
    if (!(value > 0.0 && std::isfinite(value))) return bad(name, "must be finite and > 0", value);
  if (!(r.contact_friction >= 0.0 && std::isfinite(r.contact_friction)))
    return bad("robot.contact_friction", "must be finite and >= 0", r.contact_friction);
  if (!(r.servo_time_constant >= 2.0 * timestep && r.servo_time_constant <= 1.0))
    return bad("robot.servo_time_constant", "must be in [2 timestep, 1] s (stable servo)",
               r.servo_time_constant);
  if (!(r.pusher_x >= r.radius && r.pusher_x - r.pusher_radius < r.radius + 0.2 &&
        std::isfinite(r.pusher_x)))
    return bad("robot.pusher_x", "must put the tip ahead of the bumper by at most 0.2 m",
               r.pusher_x);
  if (!(r.pusher_stiffness >= 0.0 && std::isfinite(r.pusher_stiffness)))
    return bad("robot.pusher_stiffness", "must be finite and >= 0 (0: a rigid tip)",
               r.pusher_stiffness);
  if (r.pusher_stiffness > 0.0) {
    const std::pair<const char*, double> mount[] = {
        {"robot.pusher_damping", r.pusher_damping},
        {"robot.pusher_vertical_stiffness", r.pusher_vertical_stiffness},
        {"robot.pusher_vertical_damping", r.pusher_vertical_damping},
        {"robot.pusher_mass", r.pusher_mass}};
    for (const auto& [name, value] : mount)
      if (!(value > 0.0 && std::isfinite(value)))
        return bad(name, "must be finite and > 0 with a compliant tip", value);
    // The explicit integrator resolves a spring only well below its Nyquist rate.
    for (const auto& [name, k] :
         {std::pair<const char*, double>{"robot.pusher_stiffness", r.pusher_stiffness},
          {"robot.pusher_vertical_stiffness", r.pusher_vertical_stiffness}})
      if (std::sqrt(k / r.pusher_mass) * timestep > 0.5)
        return bad(name, "too stiff for robot.pusher_mass at this timestep (sqrt(k/m) dt > 0.5)",
                   k);
  }
  if (!(wall_friction >= 0.0 && std::isfinite(wall_friction)))
    return bad("box.wall_friction", "must be finite and >= 0", wall_friction);
  if (!(support_radius < com_height))
    return bad("box.support_radius", "must be < box.com_height", support_radius);
  if (!(com_height + 0.005 < box_height))
    return bad("box.com_height", "must be at least 5 mm below box.height", com_height);
  if (!robot_start.allFinite() || !box_start.allFinite())
    return "robot.start, box.start: must be finite";
  if (!laser.position.allFinite() || !std::isfinite(laser.yaw))
    return "laser.mount: must be finite";
  if (!(laser.position.z() > 0.003 && laser.position.z() < box_height))
    return bad("laser.mount[2]",
               "must be above the floor and below box.height (else it cannot see the box)",
               laser.position.z());
  if (const std::string e = laser.spec.validate(); !e.empty()) return e;
  for (size_t i = 0; i < walls.size(); ++i) {
    const Wall& w = walls[i];
    const std::string f = "walls[" + std::to_string(i) + "]";
    if (!(w.size.x() > 0 && w.size.y() > 0 && w.height > 0) || !w.center.allFinite() ||
        !std::isfinite(w.yaw) || !w.size.allFinite() || !std::isfinite(w.height))
      return f + ": needs finite center, yaw and size, height > 0";
  }
  return "";
}

WorldConfig WorldConfig::fromYamlString(const std::string& text, const std::string& origin) {
  const YAML::Node root = yamlLoad(text, origin);
  WorldConfig c;
  try {
    if (!root.IsMap())
      throw FieldError("the document must be a mapping (timestep, robot, laser, box, walls)");
    yamlRejectUnknown(root, {"timestep", "seed", "robot", "laser", "box", "walls"}, "");
    c.timestep = yamlNumber(root["timestep"], "timestep", c.timestep);
    c.seed = static_cast<std::uint64_t>(
        std::max(0, yamlInt(root["seed"], "seed", static_cast<int>(c.seed))));
    if (const YAML::Node r = root["robot"]) {
      if (!r.IsMap()) throw FieldError("robot: must be a mapping");
      RobotSpec& s = c.robot;
      const NumberFields numbers{{"radius", &s.radius},
                                 {"mass", &s.mass},
                                 {"contact_friction", &s.contact_friction},
                                 {"max_linear", &s.max_linear},
                                 {"max_angular", &s.max_angular},
                                 {"max_linear_accel", &s.max_linear_accel},
                                 {"max_angular_accel", &s.max_angular_accel},
                                 {"max_force", &s.max_force},
                                 {"max_lateral_force", &s.max_lateral_force},
                                 {"max_torque", &s.max_torque},
                                 {"servo_time_constant", &s.servo_time_constant},
                                 {"pusher_x", &s.pusher_x},
                                 {"pusher_radius", &s.pusher_radius},
                                 {"pusher_stiffness", &s.pusher_stiffness},
                                 {"pusher_damping", &s.pusher_damping},
                                 {"pusher_vertical_stiffness", &s.pusher_vertical_stiffness},
                                 {"pusher_vertical_damping", &s.pusher_vertical_damping},
                                 {"pusher_mass", &s.pusher_mass}};
      rejectUnknown(r, "robot", numbers, {"start"});
      if (r["start"]) c.robot_start = pose3(r["start"], "robot.start");
      readNumbers(r, "robot", numbers);
    }
    if (const YAML::Node l = root["laser"]) {
      if (!l.IsMap()) throw FieldError("laser: must be a mapping");
      LaserSpec& s = c.laser.spec;  // the preset's values, then overridden field by field
      const NumberFields numbers{{"fov", &s.fov},
                                 {"rate", &s.rate},
                                 {"range_min", &s.range_min},
                                 {"range_max", &s.range_max},
                                 {"noise_sigma", &s.noise_sigma},
                                 {"noise_sigma_per_m", &s.noise_sigma_per_m},
                                 {"bias_sigma", &s.bias_sigma},
                                 {"quantization", &s.quantization},
                                 {"dropout_probability", &s.dropout_probability},
                                 {"mixed_pixel_jump", &s.mixed_pixel_jump},
                                 {"mixed_pixel_probability", &s.mixed_pixel_probability}};
      rejectUnknown(l, "laser", numbers, {"model", "mount", "beams", "sweep"});
      try {
        c.laser.spec = LaserSpec::preset(yamlString(l["model"], "laser.model", "urg-04lx"));
      } catch (const SimError& e) {
        throw FieldError(e.what());
      }
      if (l["mount"]) {
        const Eigen::VectorXd m = yamlNumbers(l["mount"], "laser.mount", 4);
        c.laser.position = m.head<3>();
        c.laser.yaw = m(3);
      }
      readNumbers(l, "laser", numbers);
      s.beams = yamlInt(l["beams"], "laser.beams", s.beams);
      if (const YAML::Node w = l["sweep"]) {
        if (!w.IsScalar() || (w.Scalar() != "true" && w.Scalar() != "false"))
          throw FieldError("laser.sweep: must be true or false");
        s.sweep = w.Scalar() == "true";
      }
    }
    if (const YAML::Node b = root["box"]) {
      if (!b.IsMap()) throw FieldError("box: must be a mapping");
      const NumberFields numbers{{"height", &c.box_height},
                                 {"com_height", &c.com_height},
                                 {"support_radius", &c.support_radius},
                                 {"wall_friction", &c.wall_friction}};
      rejectUnknown(b, "box", numbers, {"start"});
      if (b["start"]) c.box_start = pose3(b["start"], "box.start");
      readNumbers(b, "box", numbers);
    }
    if (const YAML::Node w = root["walls"]) {
      if (!w.IsSequence()) throw FieldError("walls: must be a list of {center, size, yaw, height}");
      for (size_t i = 0; i < w.size(); ++i) {
        const std::string f = "walls[" + std::to_string(i) + "]";
        if (!w[i].IsMap())
          throw FieldError(f + ": must be a mapping {center: [x, y], size: [lx, ly], ...}");
        yamlRejectUnknown(w[i], {"center", "size", "yaw", "height"}, f + ".");
        Wall wall;
        wall.center = yamlNumbers(w[i]["center"], f + ".center", 2);
        wall.size = yamlNumbers(w[i]["size"], f + ".size", 2);
        wall.yaw = yamlNumber(w[i]["yaw"], f + ".yaw", 0.0);
        wall.height = yamlNumber(w[i]["height"], f + ".height", wall.height);
        c.walls.push_back(wall);
      }
    }
    if (const std::string e = c.validate(); !e.empty()) throw FieldError(e);
  } catch (const FieldError& e) {
    throw FieldError(origin + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw FieldError(origin + ": " + e.msg);
  }
  return c;
}

WorldConfig WorldConfig::fromYamlFile(const std::string& path) {
  return fromYamlString(readTextFile(path), path);
}

// ---------------------------------------------------------------------------------------------
// World

struct World::Impl {
  Body body;
  WorldConfig c;
  std::string xml;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int robot_body = -1, box_body = -1, bumper_geom = -1, pusher_geom = -1, shell_geom = -1;
  bool touches(int geom) const {
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& k = d->contact[i];
      if ((k.geom1 == geom && k.geom2 == shell_geom) || (k.geom2 == geom && k.geom1 == shell_geom))
        return true;
    }
    return false;
  }
  std::vector<int> support_geoms;  // in the body's support order
  int rx = 0, ry = 0, ryaw = 0;    // robot joints' qpos = dof addresses (slides and hinge: 1 each)
  int box_q = 0, box_v = 0;        // free joint addresses
  int mount_q = -1, mount_v = -1;  // the tip mount's two slide joints (-1: a rigid tip)
  double v_cmd = 0, w_cmd = 0;     // clamped command
  double v_ref = 0, w_ref = 0;     // ramped reference
  double i_fwd = 0, i_lat = 0, i_yaw = 0;  // servo integrals
  LaserNoise noise;
  // With laser.sweep: the state (qpos) after each physics step of the last sweep, oldest first,
  // for casting each beam in the world as it was at the beam's time.
  struct Past {
    double time;
    std::vector<mjtNum> qpos;
  };
  std::deque<Past> history;
  void record() {
    const LaserSpec& spec = c.laser.spec;
    if (!spec.sweep) return;
    const double keep = (spec.beams - 1) * spec.timeIncrement() + 2.0 * m->opt.timestep;
    while (!history.empty() && history.front().time < d->time - keep) history.pop_front();
    history.push_back({d->time, std::vector<mjtNum>(d->qpos, d->qpos + m->nq)});
  }
  // The recorded step nearest t (history not empty).
  const Past& nearest(double t) const {
    auto it = std::lower_bound(history.begin(), history.end(), t,
                               [](const Past& p, double x) { return p.time < x; });
    if (it == history.end()) return history.back();
    if (it != history.begin() && t - std::prev(it)->time < it->time - t) --it;
    return *it;
  }
  Impl(const Body& b, const WorldConfig& cfg) : body(b), c(cfg), noise(cfg.laser.spec, cfg.seed) {}
  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
  double robotInertia() const { return 0.5 * c.robot.mass * c.robot.radius * c.robot.radius; }
};

namespace {

// The opening of the tip's body on its spring-damper mount (empty for a rigid tip).
std::string pusherMount(const RobotSpec& rs, double zc) {
  if (!(rs.pusher_stiffness > 0.0)) return "";
  std::ostringstream x;
  x.precision(17);
  const double sag = rs.pusher_mass * 9.81 / rs.pusher_vertical_stiffness;
  x << "<body name='pusher_mount' pos='0 0 0'>"
    << "<joint name='pusher_along' type='slide' axis='1 0 0' stiffness='" << rs.pusher_stiffness
    << "' damping='" << rs.pusher_damping << "' limited='true' range='-0.02 0.02'/>"
    << "<joint name='pusher_vertical' type='slide' axis='0 0 1' stiffness='"
    << rs.pusher_vertical_stiffness << "' springref='" << sag << "' damping='"
    << rs.pusher_vertical_damping << "' limited='true' range='-0.005 0.005'/>"
    << "<inertial pos='" << rs.pusher_x << " 0 " << zc << "' mass='" << rs.pusher_mass
    << "' diaginertia='1e-5 1e-5 1e-5'/>";
  return x.str();
}

}  // namespace

World::World(const Body& body, const WorldConfig& config) {
  if (const std::string e = config.validate(); !e.empty()) throw SimError("world: " + e);
  impl_ = std::make_unique<Impl>(body, config);
  const WorldConfig& c = config;
  std::ostringstream x;
  x.precision(17);
  // Elliptic cones with impratio 10 hold friction nearly as hard as Coulomb's law (the pin
  // harness's settings, checked there against the planar model); solref 4 ms (>= 2 steps at the
  // default 1 ms) keeps the stiff contacts stable. Collision classes: 1 = the floor and the support
  // spheres, 2 = the box shell, the bumper and the walls; the laser sees geom group 0 only (shell,
  // walls), groups 1 (robot) and 3 (floor, spheres) not.
  const double zc = c.com_height, r = c.support_radius, clearance = 0.003;
  x << "<mujoco model='point_push_world'><compiler angle='radian'/>"
    << "<option timestep='" << c.timestep << "' cone='elliptic' impratio='10'/>"
    << "<worldbody><geom name='floor' type='plane' size='100 100 0.1' friction='1 0 0' contype='1' "
       "conaffinity='1' group='3'/>";
  for (size_t i = 0; i < c.walls.size(); ++i) {
    const Wall& w = c.walls[i];
    x << "<geom name='wall_" << i << "' type='box' pos='" << w.center.x() << ' ' << w.center.y()
      << ' ' << w.height / 2 << "' euler='0 0 " << w.yaw << "' size='" << w.size.x() / 2 << ' '
      << w.size.y() / 2 << ' ' << w.height / 2 << "' friction='" << c.wall_friction
      << " 0 0' contype='2' conaffinity='2' group='0'/>";
  }
  const RobotSpec& rs = c.robot;
  x << "<body name='robot' pos='0 0 0'>"
    << "<joint name='robot_x' type='slide' axis='1 0 0' damping='0'/>"
    << "<joint name='robot_y' type='slide' axis='0 1 0' damping='0'/>"
    << "<joint name='robot_yaw' type='hinge' axis='0 0 1' damping='0'/>"
    << "<inertial pos='0 0 0.05' mass='" << rs.mass << "' diaginertia='"
    << impl_->robotInertia() / 2 << ' ' << impl_->robotInertia() / 2 << ' ' << impl_->robotInertia()
    << "'/>"
    // The bumper: a sphere of the bumper's radius centred at the box's centre-of-mass height. Its
    // section at that height is the bumper circle and it touches a vertical face only there, so
    // the push tilts no load between the box's supports; sphere-box collision is MuJoCo's analytic
    // one (a cylinder's goes through the general convex solver). It collides with class 2 only,
    // never the floor. priority 2: its friction (mu_c) is the bumper-box contact's.
    << "<geom name='bumper' type='sphere' size='" << rs.radius << "' pos='0 0 " << zc
    << "' friction='" << rs.contact_friction
    << " 0 0' priority='2' condim='3' solref='0.004 1' contype='2' conaffinity='2' "
       "group='1' mass='0'/>"
    // The pushing tip, likewise (its rod is left out: it is above the box's top in a real robot),
    // on its mount (RobotSpec::pusher_stiffness): a body on two slide joints, the vertical one's
    // spring pre-loaded (springref) so that the tip rests at the centre-of-mass height.
    << pusherMount(rs, zc) << "<geom name='pusher' type='sphere' size='" << rs.pusher_radius
    << "' pos='" << rs.pusher_x << " 0 " << zc << "' friction='" << rs.contact_friction
    << " 0 0' priority='2' condim='3' solref='0.004 1' contype='2' "
       "conaffinity='2' group='1' mass='0'/>"
    << (rs.pusher_stiffness > 0.0 ? "</body>" : "") << "</body>";
  const Eigen::Vector2d half = body.footprint() / 2, fc = body.footprintCentre();
  x << "<body name='box' pos='0 0 " << zc << "'><freejoint name='box_free'/>"
    << "<inertial pos='0 0 0' mass='" << body.mass() << "' diaginertia='" << body.inertia() / 2
    << ' ' << body.inertia() / 2 << ' ' << body.inertia() << "'/>";
  for (const auto& s : body.supports())
    // priority 1: the sphere's friction (mu_i) is the floor contact's, not the floor's.
    x << "<geom name='support_" << &s - body.supports().data() << "' type='sphere' size='" << r
      << "' pos='" << s.position.x() << ' ' << s.position.y() << ' ' << r - zc << "' friction='"
      << s.mu
      << " 0 0' condim='3' solref='0.004 1' priority='1' contype='1' conaffinity='1' "
         "group='3' mass='0'/>";
  const double shell_bottom = clearance, shell_top = c.box_height;
  x << "<geom name='shell' type='box' size='" << half.x() << ' ' << half.y() << ' '
    << (shell_top - shell_bottom) / 2 << "' pos='" << fc.x() << ' ' << fc.y() << ' '
    << (shell_top + shell_bottom) / 2 - zc << "' solref='0.004 1' friction='" << c.wall_friction
    << " 0 0' contype='2' conaffinity='2' group='0' mass='0'/></body></worldbody></mujoco>";
  impl_->xml = x.str();

  impl_->m = mujoco_model::load(impl_->xml, "world");
  mjModel* m = impl_->m;
  impl_->d = mj_makeData(m);
  impl_->robot_body = mj_name2id(m, mjOBJ_BODY, "robot");
  impl_->box_body = mj_name2id(m, mjOBJ_BODY, "box");
  impl_->bumper_geom = mj_name2id(m, mjOBJ_GEOM, "bumper");
  impl_->pusher_geom = mj_name2id(m, mjOBJ_GEOM, "pusher");
  impl_->shell_geom = mj_name2id(m, mjOBJ_GEOM, "shell");
  for (size_t i = 0; i < body.supports().size(); ++i)
    impl_->support_geoms.push_back(
        mj_name2id(m, mjOBJ_GEOM, ("support_" + std::to_string(i)).c_str()));
  impl_->rx = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "robot_x")];
  impl_->ry = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "robot_y")];
  impl_->ryaw = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "robot_yaw")];
  const int free = mj_name2id(m, mjOBJ_JOINT, "box_free");
  impl_->box_q = m->jnt_qposadr[free];
  impl_->box_v = m->jnt_dofadr[free];
  if (const int along = mj_name2id(m, mjOBJ_JOINT, "pusher_along"); along >= 0) {
    impl_->mount_q = m->jnt_qposadr[along];  // the vertical joint follows it
    impl_->mount_v = m->jnt_dofadr[along];
  }
  placeRobot(c.robot_start);
  placeBox(c.box_start);
}

World::~World() = default;

const WorldConfig& World::config() const { return impl_->c; }
const Body& World::body() const { return impl_->body; }
const std::string& World::mjcf() const { return impl_->xml; }
double World::time() const { return impl_->d->time; }
double World::timestep() const { return impl_->m->opt.timestep; }

void World::placeRobot(const Eigen::Vector3d& pose) {
  Impl& s = *impl_;
  s.d->qpos[s.rx] = pose.x(), s.d->qpos[s.ry] = pose.y(), s.d->qpos[s.ryaw] = pose.z();
  // Slide and hinge joints: qvel addresses equal qpos addresses for this body (1 dof each).
  const int dof = s.m->jnt_dofadr[s.m->body_jntadr[s.robot_body]];
  for (int k = 0; k < 3; ++k) s.d->qvel[dof + k] = 0.0;
  if (s.mount_q >= 0)  // the tip at rest on its mount
    for (int k = 0; k < 2; ++k) s.d->qpos[s.mount_q + k] = 0.0, s.d->qvel[s.mount_v + k] = 0.0;
  s.v_cmd = s.w_cmd = s.v_ref = s.w_ref = s.i_fwd = s.i_lat = s.i_yaw = 0.0;
  mj_forward(s.m, s.d);
  s.history.clear();  // a jump, not a motion: the sweep sees the new pose
  s.record();
}

void World::placeBox(const Eigen::Vector3d& pose) {
  Impl& s = *impl_;
  mjtNum* q = s.d->qpos + s.box_q;
  q[0] = pose.x(), q[1] = pose.y(), q[2] = s.c.com_height;
  q[3] = std::cos(pose.z() / 2), q[4] = 0.0, q[5] = 0.0, q[6] = std::sin(pose.z() / 2);
  for (int k = 0; k < 6; ++k) s.d->qvel[s.box_v + k] = 0.0;
  mj_forward(s.m, s.d);
  s.history.clear();
  s.record();
}

void World::setSupportFriction(int i, double mu) {
  Impl& s = *impl_;
  if (i < 0 || i >= static_cast<int>(s.support_geoms.size()))
    throw SimError("world: no support " + std::to_string(i) + " (the body has " +
                   std::to_string(s.support_geoms.size()) + ")");
  if (!(mu >= 0.0 && std::isfinite(mu)))
    throw SimError("world: support friction must be finite and >= 0");
  // priority 1 on the spheres: this coefficient is the contact's (MuJoCo reads the model's
  // friction at every collision, so a change takes effect at the next step).
  s.m->geom_friction[3 * s.support_geoms[static_cast<size_t>(i)]] = mu;
}

void World::applyFrictionDisturbances(const std::vector<FrictionDisturbance>& disturbances,
                                      double t) {
  const std::vector<SupportSpec> now =
      disturbedSupports(impl_->body.supportSpecs(), disturbances, t);
  for (size_t i = 0; i < now.size(); ++i) setSupportFriction(static_cast<int>(i), now[i].mu);
}

double World::supportFriction(int i) const {
  const Impl& s = *impl_;
  if (i < 0 || i >= static_cast<int>(s.support_geoms.size()))
    throw SimError("world: no support " + std::to_string(i));
  return s.m->geom_friction[3 * s.support_geoms[static_cast<size_t>(i)]];
}

bool World::command(double v, double omega) {
  Impl& s = *impl_;
  if (!std::isfinite(v) || !std::isfinite(omega)) {
    s.v_cmd = s.w_cmd = 0.0;
    return false;
  }
  s.v_cmd = clampAbs(v, s.c.robot.max_linear);
  s.w_cmd = clampAbs(omega, s.c.robot.max_angular);
  return true;
}

void World::step() {
  Impl& s = *impl_;
  const RobotSpec& rs = s.c.robot;
  const double dt = s.m->opt.timestep;
  // The reference ramps towards the command within the acceleration limits.
  s.v_ref += clampAbs(s.v_cmd - s.v_ref, rs.max_linear_accel * dt);
  s.w_ref += clampAbs(s.w_cmd - s.w_ref, rs.max_angular_accel * dt);
  // Force-limited PI wheel servos in the robot frame: forward speed to v_ref, lateral speed to 0
  // (the wheels' side grip: the differential drive's non-holonomic constraint), yaw rate to
  // w_ref. The integral stops while its output saturates (no wind-up).
  const double th = s.d->qpos[s.ryaw], ct = std::cos(th), st = std::sin(th);
  const double vx = s.d->qvel[s.rx], vy = s.d->qvel[s.ry], w = s.d->qvel[s.ryaw];
  const double v_fwd = ct * vx + st * vy, v_lat = -st * vx + ct * vy;
  const double tau = rs.servo_time_constant, ti = 5.0 * tau;
  auto servo = [dt, ti](double gain, double error, double limit, double* integral) {
    const double u = gain * (error + *integral / ti);
    if (std::abs(u) < limit) *integral += error * dt;
    return clampAbs(u, limit);
  };
  const double f_fwd = servo(rs.mass / tau, s.v_ref - v_fwd, rs.max_force, &s.i_fwd);
  const double f_lat = servo(rs.mass / tau, -v_lat, rs.max_lateral_force, &s.i_lat);
  const double torque = servo(s.robotInertia() / tau, s.w_ref - w, rs.max_torque, &s.i_yaw);
  mju_zero(s.d->qfrc_applied, s.m->nv);
  s.d->qfrc_applied[s.rx] = ct * f_fwd - st * f_lat;
  s.d->qfrc_applied[s.ry] = st * f_fwd + ct * f_lat;
  s.d->qfrc_applied[s.ryaw] = torque;
  mj_step(s.m, s.d);
  s.record();
}

void World::advanceTo(double t) {
  const double dt = timestep();
  while (time() + 0.5 * dt < t) step();
}

Eigen::Vector3d World::robotPose() const {
  const Impl& s = *impl_;
  return {s.d->qpos[s.rx], s.d->qpos[s.ry], s.d->qpos[s.ryaw]};
}

Eigen::Vector2d World::robotVelocity() const {
  const Impl& s = *impl_;
  const double th = s.d->qpos[s.ryaw];
  return {std::cos(th) * s.d->qvel[s.rx] + std::sin(th) * s.d->qvel[s.ry], s.d->qvel[s.ryaw]};
}

Eigen::Vector3d World::boxPose() const {
  const Impl& s = *impl_;
  const mjtNum* q = s.d->qpos + s.box_q;
  return {q[0], q[1], mujoco_model::yaw(q + 3)};
}

Eigen::Vector3d World::boxVelocity() const {
  const Impl& s = *impl_;
  // Free joint: linear velocity in the world frame, angular in the body's frame (z is vertical
  // for a box on the floor, up to its small tilt).
  const mjtNum* v = s.d->qvel + s.box_v;
  return {v[0], v[1], v[5]};
}

Eigen::Vector3d World::laserPose() const {
  const Eigen::Vector3d r = robotPose();
  const Eigen::Vector3d& p = impl_->c.laser.position;
  const double c = std::cos(r.z()), s = std::sin(r.z());
  return {r.x() + c * p.x() - s * p.y(), r.y() + s * p.x() + c * p.y(), r.z() + impl_->c.laser.yaw};
}

Eigen::Vector2d World::pusherTip() const {
  const mjtNum* p = impl_->d->geom_xpos + 3 * impl_->pusher_geom;
  return {p[0], p[1]};
}

bool World::pusherTouchesBox() const { return impl_->touches(impl_->pusher_geom); }
bool World::bumperTouchesBox() const { return impl_->touches(impl_->bumper_geom); }

void World::castBeams(int first, int end, double* ranges, int* surfaces) const {
  const Impl& s = *impl_;
  // mj_step leaves the geoms' poses of the step's start: bring them to the current state.
  mj_kinematics(s.m, s.d);
  const LaserSpec& spec = s.c.laser.spec;
  const Eigen::Vector3d lp = laserPose();
  const mjtNum origin[3] = {lp.x(), lp.y(), s.c.laser.position.z()};
  const mjtByte groups[mjNGROUP] = {1, 0, 0, 0, 0, 0};
  const double a0 = spec.angleMin(), da = spec.angleIncrement();
  for (int i = first; i < end; ++i) {
    const double a = lp.z() + a0 + i * da;
    const mjtNum dir[3] = {std::cos(a), std::sin(a), 0.0};
    int geom = -1;
    const mjtNum d = mj_ray(s.m, s.d, origin, dir, groups, 1, s.robot_body, &geom);
    ranges[i] = d < 0 ? std::numeric_limits<double>::infinity() : d;
    surfaces[i] = geom;
  }
}

std::vector<double> World::trueRanges(std::vector<int>* surfaces) const {
  const int n = impl_->c.laser.spec.beams;
  std::vector<double> ranges(static_cast<size_t>(n));
  std::vector<int> ids(ranges.size(), -1);
  castBeams(0, n, ranges.data(), ids.data());
  if (surfaces) *surfaces = std::move(ids);
  return ranges;
}

Eigen::Vector3d World::laserPoseAt(double t) const {
  const Impl& s = *impl_;
  if (s.history.empty()) return laserPose();
  const double* q = s.nearest(t).qpos.data();
  const Eigen::Vector3d& p = s.c.laser.position;
  const double c = std::cos(q[s.ryaw]), sn = std::sin(q[s.ryaw]);
  return {q[s.rx] + c * p.x() - sn * p.y(), q[s.ry] + sn * p.x() + c * p.y(),
          q[s.ryaw] + s.c.laser.yaw};
}

Scan World::scan() {
  Impl& s = *impl_;
  const LaserSpec& spec = s.c.laser.spec;
  std::vector<int> surfaces;
  std::vector<double> truth;
  Scan out;
  out.stamp = time();
  if (spec.sweep && !s.history.empty()) {
    // Beam i at stamp + i dt, the last one now: each run of beams that falls nearest one recorded
    // step is cast with the world put back in that step's state, then the present is restored.
    const double dt = spec.timeIncrement();
    out.stamp = time() - (spec.beams - 1) * dt;
    out.time_increment = dt;
    const std::vector<mjtNum> present(s.d->qpos, s.d->qpos + s.m->nq);
    truth.assign(static_cast<size_t>(spec.beams), 0.0);
    surfaces.assign(truth.size(), -1);
    for (int i = 0; i < spec.beams;) {
      const Impl::Past& p = s.nearest(out.stamp + i * dt);
      int j = i + 1;
      while (j < spec.beams && &s.nearest(out.stamp + j * dt) == &p) ++j;
      std::copy(p.qpos.begin(), p.qpos.end(), s.d->qpos);
      castBeams(i, j, truth.data(), surfaces.data());
      i = j;
    }
    std::copy(present.begin(), present.end(), s.d->qpos);
    mj_kinematics(s.m, s.d);
  } else {
    truth = trueRanges(&surfaces);
  }
  out.angle_min = spec.angleMin();
  out.angle_increment = spec.angleIncrement();
  out.angle_max = spec.angleMin() + (spec.beams - 1) * spec.angleIncrement();
  out.range_min = spec.range_min;
  out.range_max = spec.range_max;
  out.scan_time = 1.0 / spec.rate;
  out.ranges = impl_->noise.measure(truth, surfaces);
  return out;
}

std::string BoxKnock::validate() const {
  if (!(after >= 0.0 && after <= 3600.0)) return "after: must be in [0, 3600] s";
  if (!offset.allFinite() || offset.norm() > 10.0) return "offset: must be finite, at most 10 m";
  if (!(std::abs(turn) <= 10.0)) return "turn: must be finite, at most 10 rad";
  return "";
}

KnockScript::KnockScript(std::vector<BoxKnock> knocks) : knocks_(std::move(knocks)) {
  for (size_t i = 0; i < knocks_.size(); ++i)
    if (const std::string e = knocks_[i].validate(); !e.empty())
      throw SimError("box knock " + std::to_string(i) + ": " + e);
}

bool KnockScript::update(World& world) {
  if (next_ >= knocks_.size()) return false;
  if (world.pusherTouchesBox()) touching_ += world.timestep();
  if (touching_ < knocks_[next_].after) return false;
  const BoxKnock& k = knocks_[next_++];
  const Eigen::Vector3d b = world.boxPose();
  const double c = std::cos(b.z()), s = std::sin(b.z());
  world.placeBox({b.x() + c * k.offset.x() - s * k.offset.y(),
                  b.y() + s * k.offset.x() + c * k.offset.y(), b.z() + k.turn});
  touching_ = 0.0;
  return true;
}

}  // namespace point_push
