#include "point_push/sim/pin_push_harness.h"

#include <mujoco/mujoco.h>

#include <cmath>
#include <sstream>

#include "mujoco_model.h"

namespace point_push {

std::string PinHarnessParams::validate() const {
  if (!(timestep > 0.0 && timestep <= 0.01)) return "timestep: must be in (0, 0.01] s";
  if (!(com_height > 0.0)) return "com_height: must be > 0 m";
  if (!(support_radius > 0.0)) return "support_radius: must be > 0 m";
  if (!(pin_stiffness > 0.0)) return "pin_stiffness: must be > 0 N/m";
  if (!(settle_time >= 0.0)) return "settle_time: must be >= 0 s";
  return "";
}

struct PinPushHarness::Impl {
  Body body;
  PinHarnessParams p;
  std::string xml;
  mjModel* model = nullptr;
  int box = -1;
  Impl(const Body& b, const PinHarnessParams& params) : body(b), p(params) {}
  ~Impl() {
    if (model) mj_deleteModel(model);
  }
};

PinPushHarness::PinPushHarness(const Body& body, const PinHarnessParams& params)
    : impl_(std::make_unique<Impl>(body, params)) {
  if (const std::string bad = params.validate(); !bad.empty())
    throw SimError("pin harness: " + bad);
  std::ostringstream x;
  x.precision(17);
  const double h = params.com_height, r = params.support_radius;
  // Elliptic friction cones with impratio 10 make MuJoCo's soft contacts hold friction nearly as
  // hard as Coulomb's law; solref 4 ms (> 2 steps) keeps them stable.
  x << "<mujoco model='pin_push'><option timestep='" << params.timestep
    << "' cone='elliptic' impratio='10'/>"
    << "<worldbody><geom name='floor' type='plane' size='50 50 0.1' friction='1 0 0'/>"
    << "<body name='box' pos='0 0 " << h + r << "'><freejoint/>"
    << "<inertial pos='0 0 0' mass='" << body.mass() << "' diaginertia='" << body.inertia() / 2
    << ' ' << body.inertia() / 2 << ' ' << body.inertia() << "'/>";
  for (const auto& s : body.supports())
    // priority 1: the sphere's friction, not the floor's, is the contact's (mu_i per support).
    x << "<geom type='sphere' size='" << r << "' pos='" << s.position.x() << ' ' << s.position.y()
      << ' ' << -h << "' friction='" << s.mu
      << " 0 0' condim='3' solref='0.004 1' priority='1' mass='0'/>";
  const Eigen::Vector2d half = body.footprint() / 2, c = body.footprintCentre();
  x << "<geom type='box' size='" << half.x() << ' ' << half.y() << ' ' << h << "' pos='" << c.x()
    << ' ' << c.y() << " 0' contype='0' conaffinity='0' mass='0'/></body></worldbody></mujoco>";
  impl_->xml = x.str();

  impl_->model = mujoco_model::load(impl_->xml, "pin harness");
  impl_->box = mj_name2id(impl_->model, mjOBJ_BODY, "box");
}

PinPushHarness::~PinPushHarness() = default;

const std::string& PinPushHarness::mjcf() const { return impl_->xml; }

double PinPushHarness::steadyOmega(double v, double phi, double duration, double average) const {
  if (!(v > 0.0) || !std::isfinite(phi) || !(duration > average) || !(average > 0.0))
    throw SimError("pin harness: need v > 0, a finite phi and duration > average > 0");
  const mjModel* m = impl_->model;
  mjData* d = mj_makeData(m);
  const int id = impl_->box;
  const double dt = m->opt.timestep;
  for (double t = 0; t < impl_->p.settle_time; t += dt) mj_step(m, d);
  const double xc = impl_->body.contact().x(), yc = impl_->body.contact().y();
  d->qvel[0] = v * std::cos(phi),
  d->qvel[1] = v * std::sin(phi);  // moving with the contact, omega = 0
  double px = d->xpos[3 * id] + xc, py = d->xpos[3 * id + 1] + yc;  // the pin's anchor
  const double k = impl_->p.pin_stiffness, c = 2.0 * std::sqrt(k * impl_->body.mass());
  double sum = 0.0;
  long n = 0;
  for (double t = 0; t < duration; t += dt) {
    const mjtNum* q = d->qpos + 3;  // free joint quaternion (w, x, y, z)
    const double th = mujoco_model::yaw(q);
    const double ct = std::cos(th), st = std::sin(th);
    const double rx = ct * xc - st * yc, ry = st * xc + ct * yc;  // contact relative to the centre
    mjtNum vel[6];  // (angular, linear) at the body's origin, world frame
    mj_objectVelocity(m, d, mjOBJ_BODY, id, vel, 0);
    const double cvx = vel[3] - vel[2] * ry, cvy = vel[4] + vel[2] * rx;
    const double pvx = v * std::cos(th + phi),
                 pvy = v * std::sin(th + phi);  // body-fixed direction
    const double cx = d->xpos[3 * id] + rx, cy = d->xpos[3 * id + 1] + ry;
    mjtNum force[3] = {k * (px - cx) + c * (pvx - cvx), k * (py - cy) + c * (pvy - cvy), 0.0};
    mjtNum torque[3] = {0.0, 0.0, 0.0}, point[3] = {cx, cy, d->xpos[3 * id + 2]};
    mju_zero(d->qfrc_applied, m->nv);
    mj_applyFT(m, d, force, torque, point, id, d->qfrc_applied);
    mj_step(m, d);
    px += pvx * dt, py += pvy * dt;
    if (t >= duration - average) sum += vel[2], ++n;
  }
  mj_deleteData(d);
  return sum / n;
}

}  // namespace point_push
