#include "point_push/control/push_supervisor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace point_push {

namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

Eigen::Matrix2d rotation(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return (Eigen::Matrix2d() << c, -s, s, c).finished();
}

double clampAbs(double x, double limit) { return std::max(-limit, std::min(limit, x)); }

}  // namespace

const char* phaseName(PushPhase phase) {
  switch (phase) {
    case PushPhase::IDLE:
      return "idle";
    case PushPhase::APPROACH:
      return "approach";
    case PushPhase::CONTACT:
      return "contact";
    case PushPhase::PUSH:
      return "push";
    case PushPhase::DONE:
      return "done";
    case PushPhase::STOPPED:
      return "stopped";
    case PushPhase::BACK_OFF:
      return "back_off";
    case PushPhase::SEARCH:
      return "search";
  }
  return "?";
}

bool isMoving(PushPhase phase) {
  return phase == PushPhase::APPROACH || phase == PushPhase::CONTACT || phase == PushPhase::PUSH ||
         phase == PushPhase::BACK_OFF || phase == PushPhase::SEARCH;
}

std::string SupervisorParams::validate() const {
  if (const std::string e = push.validate(); !e.empty()) return e;
  const std::pair<const char*, double> positive[] = {
      {"box_timeout", box_timeout},
      {"contact_loss_distance", contact_loss_distance},
      {"approach_standoff", approach_standoff},
      {"approach_speed", approach_speed},
      {"approach_angular_speed", approach_angular_speed},
      {"approach_position_tolerance", approach_position_tolerance},
      {"approach_heading_tolerance", approach_heading_tolerance},
      {"contact_speed", contact_speed},
      {"contact_distance", contact_distance},
      {"final_position_tolerance", final_position_tolerance},
      {"final_angle_tolerance", final_angle_tolerance},
      {"contact_loss_offset", contact_loss_offset},
      {"contact_loss_timeout", contact_loss_timeout},
      {"back_off_speed", back_off_speed},
      {"back_off_timeout", back_off_timeout},
      {"robot_radius", robot_radius},
      {"approach_corner_tolerance", approach_corner_tolerance},
      {"bumper_margin", bumper_margin}};
  for (const auto& [name, v] : positive) {
    if (!(v > 0.0 && std::isfinite(v))) {
      std::ostringstream s;
      s << name << ": must be finite and > 0 (got " << v << ")";
      return s.str();
    }
  }
  if (!(pusher_radius >= 0.0 && pusher_radius < 0.1)) return "pusher_radius: must be in [0, 0.1) m";
  if (!domain_margin.allFinite() || (domain_margin.array() < 0.0).any())
    return "domain_margin: must be finite and >= 0";
  if (!(contact_gain >= 0.0 && contact_gain <= 20.0)) return "contact_gain: must be in [0, 20] 1/s";
  if (!(loop_margin > 0.0 && loop_margin <= 100.0)) return "loop_margin: must be in (0, 100] m";
  if (!(approach_margin >= 0.0 && approach_margin <= 1.0))
    return "approach_margin: must be in [0, 1] m";
  if (!(search_turn_rate >= 0.0 && search_turn_rate <= push.limits.max_angular))
    return "search_turn_rate: must be in [0, max_angular] rad/s";
  if (max_recontacts < 0 || max_recontacts > 100) return "max_recontacts: must be in [0, 100]";
  if (!(approach_blind_timeout >= 0.0 && approach_blind_timeout <= 600.0))
    return "approach_blind_timeout: must be in [0, 600] s";
  if (!(heading_guard_band >= 0.0 && heading_guard_band <= 1.0))
    return "heading_guard_band: must be in [0, 1] rad";
  if (!(heading_guard_distance >= 0.0 && heading_guard_distance <= 100.0))
    return "heading_guard_distance: must be in [0, 100] m";
  if (max_realignments < 0 || max_realignments > 1000)
    return "max_realignments: must be in [0, 1000]";
  if (near_miss_loops < 0 || near_miss_loops > 100) return "near_miss_loops: must be in [0, 100]";
  if (back_off_speed > push.limits.max_linear)
    return "back_off_speed: must not exceed the base's max_linear";
  if (const std::string e = approach_planner.validate(); !e.empty()) return "approach_planner." + e;
  for (size_t i = 0; i < map.size(); ++i)
    if (const std::string e = map[i].validate(); !e.empty())
      return "map[" + std::to_string(i) + "]: " + e;
  if (approach_speed > push.limits.max_linear)
    return "approach_speed: must not exceed the base's max_linear";
  if (contact_speed > approach_speed) return "contact_speed: must not exceed approach_speed";
  if (contact_distance >= contact_loss_distance)
    return "contact_distance: must be < contact_loss_distance";
  return "";
}

namespace {
SupervisorParams runningTask(SupervisorParams p, const FeedbackTable& table) {
  p.push.task = table.info().task;
  return p;
}
// The params, validated before the approach planner is built from them.
const SupervisorParams& checked(const SupervisorParams& p) {
  if (const std::string e = p.validate(); !e.empty()) throw ControlError(e);
  return p;
}
}  // namespace

PushSupervisor::PushSupervisor(const Body& body, const FeedbackTable& table,
                               const SupervisorParams& params, PushLawFactory law_factory)
    : body_(body),
      table_(table),
      p_(runningTask(params, table)),
      law_factory_(std::move(law_factory)),
      planner_(checked(p_).map, p_.approach_planner) {
  const auto n = body.contactFaceNormal();
  if (!n) throw ControlError("body: the contact is at a corner; the supervisor pushes on a face");
  normal_ = *n;
  if (table.samples().empty()) throw ControlError("table: no samples");
  domain_min_ = domain_max_ = table.samples().front().pose;
  for (const TableSample& t : table.samples()) {
    domain_min_ = domain_min_.cwiseMin(t.pose);
    domain_max_ = domain_max_.cwiseMax(t.pose);
  }
  domain_min_ -= params.domain_margin;
  domain_max_ += params.domain_margin;
  symmetry_ = p_.choose_face ? body.rotationalSymmetry() : 2 * kPi;
  // The heading limit, on the body at rest at the origin: the tip on the contact point, the base
  // turned by psi from the face's normal; the first psi (1 mrad steps) at which the bumper comes
  // within bumper_margin of the footprint, on the nearer side.
  const Obstacle footprint = boxObstacle(Eigen::Vector3d::Zero());
  const double normal_heading = std::atan2(normal_.y(), normal_.x());
  const Eigen::Vector2d tip = body.contact() - p_.pusher_radius * normal_;
  push_heading_limit_ = kPi / 2;
  for (const double side : {-1.0, 1.0})
    for (double psi = 0.0; psi < push_heading_limit_; psi += 1e-3) {
      const Eigen::Vector2d centre =
          tip - rotation(normal_heading + side * psi) * p_.push.pusher_point;
      if (distanceToObstacle(centre, footprint) < p_.robot_radius + p_.bumper_margin) {
        push_heading_limit_ = std::max(0.0, psi - 1e-3);
        break;
      }
    }
}

double PushSupervisor::approachClearance() const {
  return std::max(p_.robot_radius, p_.push.pusher_point.norm() + p_.pusher_radius) +
         p_.approach_margin;
}

Obstacle PushSupervisor::boxObstacle(const Eigen::Vector3d& box) const {
  return {box.head<2>() + rotation(box.z()) * body_.footprintCentre(), body_.footprint(), box.z()};
}

double PushSupervisor::boxClearance(const Eigen::Vector3d& box) const {
  // The pre-contact pose must stay reachable: with a short standoff it is nearer the box than
  // the clearance (1 mm inside it, so that pose itself counts as clear).
  const double at_pre_contact =
      distanceToObstacle(Eigen::Vector2d(preContactPose(box).head<2>()), boxObstacle(box));
  return std::min(approachClearance(), at_pre_contact - 1e-3);
}

bool PushSupervisor::robotClear(const Eigen::Vector2d& position, const Eigen::Vector3d& box) const {
  return planner_.mapDistance(position) >= approachClearance() &&
         distanceToObstacle(position, boxObstacle(box)) >= boxClearance(box);
}

Eigen::Vector3d PushSupervisor::canonicalBox(const Eigen::Vector3d& box) const {
  if (symmetry_ >= 2 * kPi - 1e-9 || !box.allFinite()) return box;
  Eigen::Vector3d b = box;
  b.z() += symmetry_ * std::round((heading_ref_ - box.z()) / symmetry_);
  return b;
}

std::string PushSupervisor::chooseFace(const Eigen::Vector3d& box, const Eigen::Vector3d& goal,
                                       Eigen::Vector3d* chosen_box,
                                       Eigen::Vector3d* chosen_goal) const {
  const int n = static_cast<int>(std::lround(2 * kPi / symmetry_));
  double best = std::numeric_limits<double>::infinity();
  bool best_in_domain = false;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d b(box.x(), box.y(), wrap(box.z() + k * symmetry_));
    // A face whose pre-contact pose is in a wall cannot be pushed from.
    if (planner_.mapDistance(preContactPose(b).head<2>()) < approachClearance()) continue;
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector3d g(goal.x(), goal.y(), wrap(goal.z() + j * symmetry_));
      const Eigen::Vector3d rel = poseInGoalFrame(b, g);
      const bool in_domain = inDomain(b, g);
      // Least turn, least sideways offset, and the box short of the goal line (a push carries
      // it forward).
      const double cost =
          std::abs(rel.z()) + std::abs(std::atan2(rel.y(), -rel.x())) + (rel.x() > 0.0 ? kPi : 0.0);
      if ((in_domain && !best_in_domain) || (in_domain == best_in_domain && cost < best)) {
        best = cost;
        best_in_domain = in_domain;
        *chosen_box = b;
        *chosen_goal = g;
      }
    }
  }
  if (!std::isfinite(best))
    return n == 1 ? "the pre-contact pose is within the robot's clearance of the map's walls"
                  : "no face of the box can be pushed from: every pre-contact pose is within the "
                    "robot's clearance of the map's walls";
  return "";
}

BaseCommand PushSupervisor::unicycle(double v, double omega, const Eigen::Vector3d& robot,
                                     double dt) const {
  // Within the acceleration limits as well: (v, omega) as the tip centre's velocity, which
  // baseCommand maps back to (v, omega) and ramps from the previous command.
  const Eigen::Vector2d& b = p_.push.pusher_point;
  const Eigen::Vector2d tip_velocity =
      rotation(robot.z()) * Eigen::Vector2d(v - omega * b.y(), omega * b.x());
  return movePusher(tip_velocity, robot, robot, dt);
}

bool PushSupervisor::inDomain(const Eigen::Vector3d& box, const Eigen::Vector3d& goal) const {
  const Eigen::Vector3d rel = poseInGoalFrame(box, goal);
  // NaN compares false: a non-finite relative pose is outside.
  return (rel.array() >= domain_min_.array()).all() && (rel.array() <= domain_max_.array()).all();
}

Eigen::Vector2d PushSupervisor::pusherPoint(const Eigen::Vector3d& robot,
                                            const Eigen::Vector3d& box) const {
  // The tip's centre, then its surface point facing the face (-n is the face's outward normal).
  const Eigen::Vector2d tip = robot.head<2>() + rotation(robot.z()) * p_.push.pusher_point;
  return tip + p_.pusher_radius * (rotation(box.z()) * normal_);
}

Eigen::Vector2d PushSupervisor::contactPoint(const Eigen::Vector3d& box) const {
  return box.head<2>() + rotation(box.z()) * body_.contact();
}

Eigen::Vector3d PushSupervisor::preContactPose(const Eigen::Vector3d& box) const {
  // Heading along the face's inward normal (phi = 0), the tip approach_standoff behind the
  // contact point.
  const Eigen::Vector2d n = rotation(box.z()) * normal_;
  const double heading = std::atan2(n.y(), n.x());
  const Eigen::Vector2d tip = contactPoint(box) - (p_.approach_standoff + p_.pusher_radius) * n;
  const Eigen::Vector2d centre = tip - rotation(heading) * p_.push.pusher_point;
  return {centre.x(), centre.y(), heading};
}

double PushSupervisor::gap(const Eigen::Vector3d& robot, const Eigen::Vector3d& box) const {
  const Eigen::Vector2d n = rotation(box.z()) * normal_;
  return (contactPoint(box) - pusherPoint(robot, box)).dot(n);
}

BaseCommand PushSupervisor::movePusher(const Eigen::Vector2d& velocity,
                                       const Eigen::Vector3d& robot, const Eigen::Vector3d&,
                                       double dt) const {
  // The tip's centre is a robot-fixed point off the wheel axis: a unicycle moves it with any
  // velocity (baseCommand).
  return baseCommand(velocity, robot.z(), p_.push, previous_, dt);
}

std::string PushSupervisor::start(const Eigen::Vector3d& given_goal,
                                  const SupervisorInput& given_now) {
  if (!given_goal.allFinite()) return "goal: must be finite";
  const bool fresh = given_now.have_box && !given_now.box_lost && given_now.box.allFinite() &&
                     given_now.time - given_now.box_stamp <= p_.box_timeout;
  if (!fresh && p_.search_turn_rate > 0.0) {
    // Not in view: turn in place until the tracker has it (update()), then begin as below.
    const bool moving = isMoving(phase_) || previous_.v != 0.0 || previous_.omega != 0.0;
    if (!moving) {
      previous_ = BaseCommand{};
      have_previous_time_ = false;
    }
    law_.reset();
    search_goal_ = given_goal;
    search_start_ = given_now.time;
    phase_ = PushPhase::SEARCH;
    reason_.clear();
    return "";
  }
  return begin(given_goal, given_now);
}

std::string PushSupervisor::begin(const Eigen::Vector3d& given_goal,
                                  const SupervisorInput& given_now) {
  SupervisorInput now = given_now;
  Eigen::Vector3d goal = given_goal;
  if (!now.have_box) return "no box pose yet: is the tracker running and the box in view?";
  if (now.box_lost) return "the tracker has lost the box";
  if (!now.box.allFinite()) return "the box pose is not finite";
  if (now.time - now.box_stamp > p_.box_timeout) {
    std::ostringstream s;
    s << "the box pose is " << now.time - now.box_stamp << " s old (box_timeout " << p_.box_timeout
      << " s)";
    return s.str();
  }
  if (const std::string e = chooseFace(given_now.box, given_goal, &now.box, &goal); !e.empty())
    return e;
  // The domain is checked before the table is looked up: a goal far outside it (1e300 m) would
  // reach the table's exact-arithmetic hull fallback with numbers it cannot represent.
  const bool in_domain = inDomain(now.box, goal);
  if (!in_domain && !atGoal(now.box, goal, p_.push) && !law_factory_) {
    const Eigen::Vector3d rel = poseInGoalFrame(now.box, goal);
    std::ostringstream s;
    s << "the box, at (" << rel.x() << ", " << rel.y() << ", " << rel.z()
      << ") relative to the goal, is outside the feedback table's domain";
    return s.str();
  }
  std::unique_ptr<PushLaw> law;
  if (law_factory_) {
    try {
      law = law_factory_(goal, now.box, in_domain);
    } catch (const ControlError& e) {
      return e.what();
    }
    if (!law) return "no pushing law for this goal";
  }
  // One look-up now, for its cursor: the push's first walk then starts at the box's cell.
  FeedbackTable::Cursor cursor;
  if (in_domain) decide(table_, p_.push, now.box, goal, &cursor);
  // A goal given while the robot moves (a preemption) keeps the last command and its time: the
  // new goal's first commands ramp from it within the acceleration limits, as the rest do.
  const bool moving = isMoving(phase_) || previous_.v != 0.0 || previous_.omega != 0.0;
  goal_ = goal;
  phase_ = PushPhase::APPROACH;
  reason_.clear();
  if (!moving) {
    previous_ = BaseCommand{};
    have_previous_time_ = false;
  }
  cursor_ = cursor;
  law_ = std::move(law);
  law_started_ = false;
  last_observed_ = -std::numeric_limits<double>::infinity();
  may_recross_ = false;
  // A box that starts beyond the goal line has not crossed it: only a crossing from before the
  // line is judged (a re-planning law brings such a box round; the table's domain ends short of
  // the line).
  before_goal_line_ = poseInGoalFrame(now.box, goal).x() < 0.0;
  start_distance_ = (now.box.head<2>() - goal.head<2>()).norm();
  heading_ref_ = now.box.z();
  seen_box_ = now.box;
  seen_time_ = now.time;
  path_ = ApproachPath{};
  arrived_ = false;
  paused_ = false;
  recontacts_ = 0;
  realignments_ = 0;
  near_misses_ = 0;
  loss_since_ = std::numeric_limits<double>::quiet_NaN();
  return "";
}

void PushSupervisor::observe(double stamp, const Eigen::Vector3d& box) {
  if (!law_ || !law_started_ || phase_ != PushPhase::PUSH || !box.allFinite() ||
      !std::isfinite(stamp))
    return;
  const double t = stamp - law_t0_;
  if (t < 0.0 || t <= last_observed_) return;  // before the push began, or seen already
  last_observed_ = t;
  law_->observe(t, canonicalBox(box));
}

void PushSupervisor::cancel(const std::string& reason) {
  previous_ = BaseCommand{};  // immediate, even while braking at the goal
  if (phase_ == PushPhase::IDLE || phase_ == PushPhase::DONE || phase_ == PushPhase::STOPPED)
    return;
  phase_ = PushPhase::STOPPED;
  reason_ = reason;
}

SupervisorOutput PushSupervisor::stop(SupervisorOutput out, PushPhase phase,
                                      const std::string& reason) {
  phase_ = phase;
  reason_ = reason;
  previous_ = BaseCommand{};
  out.command = BaseCommand{};
  out.phase = phase;
  out.reason = reason;
  return out;
}

BaseCommand PushSupervisor::rampToZero(const BaseLimits& lim, double dt) const {
  // One common scale for both axes (as baseCommand's), so the tip keeps its direction while
  // it slows down.
  double a = 1.0;
  if (std::abs(previous_.v) > lim.max_linear_accel * dt)
    a = std::min(a, lim.max_linear_accel * dt / std::abs(previous_.v));
  if (std::abs(previous_.omega) > lim.max_angular_accel * dt)
    a = std::min(a, lim.max_angular_accel * dt / std::abs(previous_.omega));
  BaseCommand cmd;
  cmd.v = previous_.v * (1.0 - a);
  cmd.omega = previous_.omega * (1.0 - a);
  return cmd;
}

SupervisorOutput PushSupervisor::brake(SupervisorOutput out, PushPhase phase,
                                       const std::string& reason, const BaseLimits& lim,
                                       double dt) {
  phase_ = phase;
  reason_ = reason;
  out.command = rampToZero(lim, dt);
  previous_ = out.command;
  out.phase = phase;
  out.reason = reason;
  return out;
}

SupervisorOutput PushSupervisor::update(const SupervisorInput& given) {
  SupervisorInput in = given;
  in.box = canonicalBox(given.box);
  if (in.box.allFinite() && in.have_box) heading_ref_ = in.box.z();
  SupervisorOutput out;
  out.phase = phase_;
  out.reason = reason_;
  out.recontacts = recontacts_;
  out.realignments = realignments_;
  // baseCommand skips its acceleration limit for dt = 0: two updates at one time may not change
  // the command at all (1 us lets it move by the limit's 1e-6 share only).
  const double dt = have_previous_time_ ? std::max(1e-6, in.time - previous_time_) : 0.05;
  previous_time_ = in.time;
  have_previous_time_ = true;
  if (in.have_box && in.box.allFinite() && phase_ != PushPhase::IDLE) {
    const Eigen::Vector3d rel = poseInGoalFrame(in.box, goal_);
    out.distance_to_goal = rel.head<2>().norm();
    out.angle_to_goal = rel.z();
    if (in.robot.allFinite()) out.contact_gap = gap(in.robot, in.box);
  }
  if (phase_ == PushPhase::IDLE || phase_ == PushPhase::DONE || phase_ == PushPhase::STOPPED) {
    // A push that ended at its goal brakes within the acceleration limits (brake()); every other
    // stop zeroed previous_ at once, so this is the zero command.
    out.command = rampToZero(p_.push.limits, dt);
    previous_ = out.command;
    return out;
  }
  // Safety first, in every moving phase.
  if (!std::isfinite(in.time) || !in.robot.allFinite())
    return stop(out, PushPhase::STOPPED, "robot pose not finite");
  if (phase_ == PushPhase::SEARCH) {
    const bool found = in.have_box && !in.box_lost && in.box.allFinite() &&
                       in.time - in.box_stamp <= p_.box_timeout;
    if (!found) {
      if (in.time - search_start_ > 2 * kPi / p_.search_turn_rate) {
        std::ostringstream s;
        s << "the box was not found in one turn in place (search_turn_rate " << p_.search_turn_rate
          << " rad/s)";
        return stop(out, PushPhase::STOPPED, s.str());
      }
      // On the spot, towards the rate within the acceleration limits.
      const BaseLimits& lim = p_.push.limits;
      BaseCommand c;
      c.v = previous_.v - clampAbs(previous_.v, lim.max_linear_accel * dt);
      c.omega = previous_.omega +
                clampAbs(p_.search_turn_rate - previous_.omega, lim.max_angular_accel * dt);
      previous_ = c;
      out.command = c;
      return out;
    }
    if (const std::string e = begin(search_goal_, given); !e.empty())
      return stop(out, PushPhase::STOPPED, "the box was found, but the goal is refused: " + e);
    in.box = canonicalBox(given.box);
    heading_ref_ = in.box.z();
    out.phase = phase_;
  }
  box_fresh_ =
      in.have_box && !in.box_lost && in.box.allFinite() && in.time - in.box_stamp <= p_.box_timeout;
  if (box_fresh_) {
    seen_box_ = in.box;
    seen_time_ = in.time;
  } else if ((phase_ == PushPhase::APPROACH || phase_ == PushPhase::BACK_OFF) &&
             p_.approach_blind_timeout > 0.0 && in.time - seen_time_ <= p_.approach_blind_timeout) {
    // Out of the laser's view while going round it: the box has not been touched since.
    in.have_box = true;
    in.box_lost = false;
    in.box = seen_box_;
    in.box_stamp = in.time;
  }
  if (!in.have_box) return stop(out, PushPhase::STOPPED, "no box pose");
  if (in.box_lost) return stop(out, PushPhase::STOPPED, "box lost by the tracker");
  if (!in.box.allFinite()) return stop(out, PushPhase::STOPPED, "box pose not finite");
  if (in.time - in.box_stamp > p_.box_timeout) {
    std::ostringstream s;
    s << "box pose stale (" << in.time - in.box_stamp << " s old)";
    return stop(out, PushPhase::STOPPED, s.str());
  }

  if (phase_ == PushPhase::CONTACT || phase_ == PushPhase::PUSH) {
    const Eigen::Vector2d n = rotation(in.box.z()) * normal_;
    if (std::abs(wrap(std::atan2(n.y(), n.x()) - in.robot.z())) > 1.2)
      return stop(out, PushPhase::STOPPED, "the robot has turned away from the contact face");
  }
  // The phases in order: one that is done hands over to the next within the same update.
  BaseCommand cmd;
  if (phase_ == PushPhase::APPROACH && approachStep(in, out, dt, &cmd)) return out;
  if (phase_ == PushPhase::CONTACT && contactStep(in, out, dt, &cmd)) return out;
  if (phase_ == PushPhase::PUSH && pushStep(in, out, dt, &cmd)) return out;
  if (phase_ == PushPhase::BACK_OFF && backOffStep(in, out, dt, &cmd)) return out;
  // Never a non-finite or over-limit command.
  if (!std::isfinite(cmd.v) || !std::isfinite(cmd.omega))
    return stop(out, PushPhase::STOPPED, "non-finite command");
  const BaseLimits& lim = p_.push.limits;
  cmd.v = clampAbs(cmd.v, lim.max_linear);
  cmd.omega = clampAbs(cmd.omega, lim.max_angular);
  previous_ = cmd;
  out.command = cmd;
  out.phase = phase_;
  out.reason = reason_;
  out.recontacts = recontacts_;
  out.realignments = realignments_;
  return out;
}

bool PushSupervisor::approachStep(const SupervisorInput& in, SupervisorOutput& out, double dt,
                                  BaseCommand* cmd) {
  // Already lined up between the pre-contact pose and the face (heading along the normal, the
  // tip on the normal through the contact point): creep on from here instead of backing up.
  const Eigen::Vector2d n = rotation(in.box.z()) * normal_;
  const Eigen::Vector2d off =
      contactPoint(in.box) - pusherPoint(in.robot, in.box) - out.contact_gap * n;
  if (std::abs(wrap(std::atan2(n.y(), n.x()) - in.robot.z())) <= p_.approach_heading_tolerance &&
      off.norm() <= p_.approach_position_tolerance && out.contact_gap >= -p_.contact_distance &&
      out.contact_gap <= p_.approach_standoff + p_.approach_position_tolerance && box_fresh_) {
    phase_ = PushPhase::CONTACT;
    return false;
  }
  const Eigen::Vector3d target = preContactPose(in.box);
  const Eigen::Vector2d position = in.robot.head<2>();
  // A path round the box and the walls (approach_planner.h), planned again only when the one it
  // follows no longer holds: the box (the tracker's pose, with its noise) has moved so that the
  // rest of the path, ending at the pre-contact pose of now, is not clear of it any more, or the
  // robot has left the path by more than half the margin it was planned with. (Planning again at
  // every small move would switch between ways round the box.)
  bool replan = path_.points.size() < 2;
  if (!replan) {
    const size_t c = std::min(path_corner_, path_.points.size() - 1);
    const Eigen::Vector2d a = path_.points[c - 1], b = path_.points[c];
    const double l2 = (b - a).squaredNorm();
    const double t = l2 > 0.0 ? std::clamp((position - a).dot(b - a) / l2, 0.0, 1.0) : 0.0;
    replan = (a + t * (b - a) - position).norm() > std::max(p_.approach_margin / 2, 0.01);
    const std::vector<Obstacle> box = {boxObstacle(in.box)};
    const double clearance = approachClearance(), box_clearance = boxClearance(in.box);
    std::vector<Eigen::Vector2d> rest(path_.points.begin() + static_cast<long>(c),
                                      path_.points.end());
    rest.back() = target.head<2>();
    for (size_t i = 1; i < rest.size() && !replan; ++i)
      replan = !planner_.clear(rest[i - 1], rest[i], box, clearance, box_clearance);
    // From the robot to its corner: the follower's deviation allowed.
    replan =
        replan || !planner_.clear(position, rest.front(), box, clearance - p_.approach_margin / 2,
                                  box_clearance - p_.approach_margin / 2);
  }
  if (replan) {
    if (!robotClear(position, in.box)) {
      // Too near the box or a wall to plan from (a lost contact, a box pushed towards the robot):
      // back clear first.
      backOff(in.time, false);
      return false;
    }
    ApproachPath p = planner_.plan(position, target.head<2>(), {boxObstacle(in.box)},
                                   approachClearance(), boxClearance(in.box));
    if (!p.found) {
      out = stop(out, PushPhase::STOPPED, p.message);
      return true;
    }
    path_ = std::move(p);
    path_corner_ = 1;
  }
  // Small moves of the box between plans: the path ends at the pre-contact pose of now.
  path_.points.back() = target.head<2>();
  while (path_corner_ + 1 < path_.points.size() &&
         (path_.points[path_corner_] - position).norm() <= p_.approach_corner_tolerance)
    ++path_corner_;
  const bool last = path_corner_ + 1 >= path_.points.size();
  const Eigen::Vector2d to = path_.points[path_corner_] - position;
  const double distance = to.norm();
  // Arrived: turn to the face there, unless the pre-contact pose (with the tracker's noise on the
  // box's heading, a centimetre or so at this lever) moves off by three tolerances. Without the
  // hysteresis the robot would turn back and forth towards a point a tolerance away.
  if (last && distance <= p_.approach_position_tolerance) arrived_ = true;
  if (!last || distance > 3 * p_.approach_position_tolerance) arrived_ = false;
  double v = 0.0, omega = 0.0;
  if (!arrived_) {
    // Turn towards the corner, then drive to it steering (a unicycle go-to-point). It drives only
    // while within 0.15 rad of the bearing, so it stays within about 1.5 cm of the path's straight
    // pieces; it slows to the corner (v <= distance) and turns there on the spot.
    const double bearing = wrap(std::atan2(to.y(), to.x()) - in.robot.z());
    omega = clampAbs(2.0 * bearing, p_.approach_angular_speed);
    v = std::abs(bearing) > 0.15 ? 0.0
                                 : std::min(p_.approach_speed, 1.0 * distance) * std::cos(bearing);
  } else {
    const double error = wrap(target.z() - in.robot.z());
    if (std::abs(error) <= p_.approach_heading_tolerance) {
      if (!box_fresh_) {  // facing the box: wait until the tracker has it again
        *cmd = rampToZero(p_.push.limits, dt);
        return false;
      }
      phase_ = PushPhase::CONTACT;
      path_ = ApproachPath{};
      arrived_ = false;
      return false;
    }
    omega = clampAbs(2.0 * error, p_.approach_angular_speed);
  }
  *cmd = unicycle(v, omega, in.robot, dt);
  return false;
}

void PushSupervisor::backOff(double time, bool from_push) {
  phase_ = PushPhase::BACK_OFF;
  back_off_start_ = time;
  // From the push: back to the standoff, and the law resumes at the next PUSH.
  back_off_to_standoff_ = from_push;
  paused_ = paused_ || from_push;
  loss_since_ = std::numeric_limits<double>::quiet_NaN();
}

bool PushSupervisor::backOffStep(const SupervisorInput& in, SupervisorOutput& out, double dt,
                                 BaseCommand* cmd) {
  const Eigen::Vector2d position = in.robot.head<2>();
  // After a lost contact, back to the standoff (from there the robot is usually lined up again);
  // else only clear of the box.
  if (robotClear(position, in.box) &&
      (!back_off_to_standoff_ || out.contact_gap >= p_.approach_standoff)) {
    // Clear: approach again (a new path from here), from a standstill.
    phase_ = PushPhase::APPROACH;
    path_ = ApproachPath{};
    arrived_ = false;
    *cmd = rampToZero(p_.push.limits, dt);
    return false;
  }
  if (in.time - back_off_start_ > p_.back_off_timeout) {
    std::ostringstream s;
    s << "could not back clear of the box within back_off_timeout " << p_.back_off_timeout << " s";
    out = stop(out, PushPhase::STOPPED, s.str());
    return true;
  }
  // Straight along the heading, the way that leaves the box (backwards when it is in front).
  const Eigen::Vector2d heading(std::cos(in.robot.z()), std::sin(in.robot.z()));
  const Obstacle box = boxObstacle(in.box);
  const double ahead = distanceToObstacle(Eigen::Vector2d(position + 0.05 * heading), box),
               behind = distanceToObstacle(Eigen::Vector2d(position - 0.05 * heading), box);
  const double direction = behind >= ahead ? -1.0 : 1.0;
  // Never into a wall: the bumper must keep off the map.
  if (planner_.mapDistance(position + direction * 0.05 * heading) < p_.robot_radius + 0.01) {
    out = stop(out, PushPhase::STOPPED, "cannot back clear of the box: a wall is in the way");
    return true;
  }
  *cmd = unicycle(direction * p_.back_off_speed, 0.0, in.robot, dt);
  return false;
}

bool PushSupervisor::contactStep(const SupervisorInput& in, SupervisorOutput& out, double dt,
                                 BaseCommand* cmd) {
  if (out.contact_gap <= p_.contact_distance) {
    phase_ = PushPhase::PUSH;
    // Back at the box after a back-off: the law goes on from where the box is now.
    if (law_ && law_started_ && paused_) law_->resume();
    paused_ = false;
    return false;
  }
  if (out.contact_gap > p_.approach_standoff + 0.1) {
    out = stop(out, PushPhase::STOPPED, "the box moved away during the approach");
    return true;
  }
  // Creep along the face normal, steering the pusher point onto the contact point.
  const Eigen::Vector2d n = rotation(in.box.z()) * normal_;
  const Eigen::Vector2d lateral =
      contactPoint(in.box) - pusherPoint(in.robot, in.box) - out.contact_gap * n;
  const Eigen::Vector2d v = p_.contact_speed * n + 1.0 * lateral;
  *cmd = movePusher(v, in.robot, in.box, dt);
  return false;
}

bool PushSupervisor::pushStep(const SupervisorInput& in, SupervisorOutput& out, double dt,
                              BaseCommand* cmd) {
  // Contact lost: the tip short of the face, or off the contact point along it, for
  // contact_loss_timeout. Back off and approach again (the law goes on where it was), up to
  // max_recontacts times.
  const Eigen::Vector2d n = rotation(in.box.z()) * normal_;
  const double offset =
      (contactPoint(in.box) - pusherPoint(in.robot, in.box) - out.contact_gap * n).norm();
  if (out.contact_gap > p_.contact_loss_distance || offset > p_.contact_loss_offset) {
    if (!std::isfinite(loss_since_)) loss_since_ = in.time;
    if (in.time - loss_since_ >= p_.contact_loss_timeout) {
      std::ostringstream s;
      s << "contact lost (the tip " << out.contact_gap << " m short of the face, " << offset
        << " m along it from the contact point)";
      loss_since_ = std::numeric_limits<double>::quiet_NaN();
      if (recontacts_ >= p_.max_recontacts) {
        s << " after " << recontacts_ << " re-approaches (max_recontacts " << p_.max_recontacts
          << ")";
        out = stop(out, PushPhase::STOPPED, s.str());
        return true;
      }
      ++recontacts_;
      out.recontacts = recontacts_;
      backOff(in.time, true);
      // Stop, then back off: zero at once (the pose it pushed by cannot be trusted, as for the
      // safety stops); the back-off ramps from rest from the next update on.
      previous_ = BaseCommand{};
      out.command = BaseCommand{};
      out.phase = phase_;
      out.reason.clear();
      return true;
    }
  } else {
    loss_since_ = std::numeric_limits<double>::quiet_NaN();
  }
  // Goal first, then the domain, and only then the table (see start()).
  if (atGoal(in.box, goal_, p_.push)) {
    out = brake(out, PushPhase::DONE, "goal reached", p_.push.limits, dt);
    return true;
  }
  const Eigen::Vector3d rel = poseInGoalFrame(in.box, goal_);
  // The goal line is judged when the box crosses it: a law that cannot bring the box back (the
  // table law, re-planning without loops) stops there; one that may (may_recross) goes on, and
  // is judged again at its next crossing.
  const bool crossing = rel.x() >= 0.0 && before_goal_line_;
  before_goal_line_ = rel.x() < 0.0;
  if (crossing) {
    std::ostringstream s;
    s << "crossed the goal line " << std::abs(rel.y()) << " m and " << std::abs(rel.z())
      << " rad off the goal";
    const bool within_final = std::abs(rel.y()) <= p_.final_position_tolerance &&
                              std::abs(rel.z()) <= p_.final_angle_tolerance;
    if (within_final && may_recross_ && near_misses_ < p_.near_miss_loops) {
      ++near_misses_;  // round again for the goal tolerances
    } else if (within_final) {
      out = brake(out, PushPhase::DONE, s.str() + " (within the final tolerances)", p_.push.limits,
                  dt);
      return true;
    }
    if (!may_recross_) {
      out = stop(out, PushPhase::STOPPED, "passed the goal: " + s.str());
      return true;
    }
  }
  // A loop gone astray: the box much farther from the goal than where the push began.
  if (const double d = (in.box.head<2>() - goal_.head<2>()).norm();
      d > start_distance_ + p_.loop_margin) {
    std::ostringstream s;
    s << "the box is " << d << " m from the goal, more than loop_margin " << p_.loop_margin
      << " m beyond the " << start_distance_ << " m it started from";
    out = stop(out, PushPhase::STOPPED, s.str());
    return true;
  }
  // The bumper swinging towards the box (the heading's lag in a tight turn): back off and line up
  // again.
  if (std::abs(wrap(in.robot.z() - std::atan2(n.y(), n.x()))) > push_heading_limit_) {
    if (realignments_ >= p_.max_realignments) {
      std::ostringstream s;
      s << "the base turned more than " << push_heading_limit_
        << " rad off the face's normal (its bumper would touch the box) after " << realignments_
        << " re-alignments (max_realignments " << p_.max_realignments << ")";
      out = stop(out, PushPhase::STOPPED, s.str());
      return true;
    }
    ++realignments_;
    out.realignments = realignments_;
    backOff(in.time, true);
    return false;
  }
  if (!law_ && !inDomain(in.box, goal_)) {
    out = stop(out, PushPhase::STOPPED, "the box left the feedback table's domain");
    return true;
  }
  PushDecision d;
  if (law_) {
    if (!law_started_) law_t0_ = in.time, law_started_ = true;
    const Eigen::Vector2d face = rotation(in.box.z()) * Eigen::Vector2d(-normal_.y(), normal_.x());
    law_->observeContact((pusherPoint(in.robot, in.box) - contactPoint(in.box)).dot(face));
    d = law_->decide(in.time - law_t0_, in.box);
    if (!std::isfinite(d.phi)) {
      out = stop(out, PushPhase::STOPPED,
                 "the pushing law (" + law_->name() + ") gave no finite angle");
      return true;
    }
  } else {
    d = decide(table_, p_.push, in.box, goal_, &cursor_);
  }
  // The heading guard: the base's heading off the face's normal is about the pushing angle plus
  // its lag behind the tip's turning path, on the same side (a centred push at phi turns the box
  // away from phi). Within heading_guard_band of pushHeadingLimit() the angle on that side is
  // scaled down, to 0 at the limit, so the base lines up again as it pushes. Only for an angle
  // from a plan made again from where the box is (PushDecision::replanned: it loops, where the lag
  // is largest, and plans again from where this put the box); a table's angles are left as they
  // are (the thesis's optimal feedback), and the re-alignment above guards the bumper.
  const double psi = wrap(in.robot.z() - std::atan2(n.y(), n.x()));
  // Not on the way in to the goal (within heading_guard_distance): there the plan's angle is
  // followed as planned, for the goal's sake (the guard's trimmed loops came in 4 cm off in the
  // rostests), and the re-alignment alone keeps the bumper off.
  const bool guarded = out.distance_to_goal > p_.heading_guard_distance;
  if (d.replanned && guarded && d.phi * psi > 0.0 && p_.heading_guard_band > 0.0) {
    const double into =
        (std::abs(psi) - (push_heading_limit_ - p_.heading_guard_band)) / p_.heading_guard_band;
    d.phi *= 1.0 - std::clamp(into, 0.0, 1.0);
  }
  out.phi = d.phi;
  out.inside_table = d.inside_table;
  may_recross_ = d.may_recross;
  // The law's contact velocity, plus a pull of the pusher point onto the contact point.
  const Eigen::Vector2d v =
      contactVelocity(p_.push.task.speed, in.box.z(), d.phi) +
      p_.contact_gain * (contactPoint(in.box) - pusherPoint(in.robot, in.box));
  *cmd = movePusher(v, in.robot, in.box, dt);
  return false;
}

}  // namespace point_push
