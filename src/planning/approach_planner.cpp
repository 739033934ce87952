#include "point_push/planning/approach_planner.h"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>

#include "point_push/util/error.h"

namespace point_push {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// p in the rectangle's frame, centred.
Eigen::Vector2d local(const Eigen::Vector2d& p, const Obstacle& o) {
  const double c = std::cos(o.yaw), s = std::sin(o.yaw);
  const Eigen::Vector2d d = p - o.centre;
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

double pointToBox(const Eigen::Vector2d& q, const Eigen::Vector2d& half) {
  return (q.cwiseAbs() - half).cwiseMax(0.0).norm();
}

double pointToSegment(const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                      const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - q).norm();
}

// Liang-Barsky: does the segment a-b meet the box [-half, half]?
bool segmentMeetsBox(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                     const Eigen::Vector2d& half) {
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = b - a;
  for (int k = 0; k < 2; ++k) {
    const double p[2] = {-d[k], d[k]}, q[2] = {a[k] + half[k], half[k] - a[k]};
    for (int i = 0; i < 2; ++i) {
      if (p[i] == 0.0) {
        if (q[i] < 0.0) return false;
      } else {
        const double r = q[i] / p[i];
        if (p[i] < 0.0)
          t0 = std::max(t0, r);
        else
          t1 = std::min(t1, r);
        if (t0 > t1) return false;
      }
    }
  }
  return true;
}

// The sampler with its own seed (OMPL's default draws one from a process-wide generator, so a
// plan would depend on how many were made before it).
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, unsigned seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

// Exact motion checks: the swept segment against every rectangle.
class SegmentValidator : public ob::MotionValidator {
 public:
  using Check = std::function<bool(const Eigen::Vector2d&, const Eigen::Vector2d&)>;
  SegmentValidator(const ob::SpaceInformationPtr& si, Check check)
      : ob::MotionValidator(si), check_(std::move(check)) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = check_(point(s1), point(s2));
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    if (checkMotion(s1, s2)) return true;
    // Only the start is known valid (RRT-Connect's connect step uses the other overload).
    if (last_valid.first) si_->copyState(last_valid.first, s1);
    last_valid.second = 0.0;
    return false;
  }
  static Eigen::Vector2d point(const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    return {v->values[0], v->values[1]};
  }

 private:
  Check check_;
};

}  // namespace

std::string Obstacle::validate() const {
  if (!centre.allFinite() || !std::isfinite(yaw)) return "must be finite";
  if (!(size.x() > 0.0 && size.y() > 0.0 && size.allFinite()))
    return "size: must be finite and > 0";
  return "";
}

double distanceToObstacle(const Eigen::Vector2d& p, const Obstacle& o) {
  return pointToBox(local(p, o), o.size / 2);
}

double distanceToObstacle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Obstacle& o) {
  const Eigen::Vector2d la = local(a, o), lb = local(b, o), half = o.size / 2;
  if (segmentMeetsBox(la, lb, half)) return 0.0;
  // Disjoint convex sets: the nearest pair has an end of the segment or a corner of the box.
  double d = std::min(pointToBox(la, half), pointToBox(lb, half));
  for (const double sx : {-1.0, 1.0})
    for (const double sy : {-1.0, 1.0})
      d = std::min(d, pointToSegment(Eigen::Vector2d(sx * half.x(), sy * half.y()), la, lb));
  return d;
}

std::string ApproachPlannerParams::validate() const {
  if (!(max_solve_time > 0.0 && max_solve_time <= 10.0))
    return "max_solve_time: must be in (0, 10] s";
  if (!(region_margin >= 0.0 && region_margin <= 100.0))
    return "region_margin: must be in [0, 100] m";
  if (!(range > 0.0 && range <= 100.0)) return "range: must be in (0, 100] m";
  return "";
}

double ApproachPath::length() const {
  double l = 0.0;
  for (size_t i = 1; i < points.size(); ++i) l += (points[i] - points[i - 1]).norm();
  return l;
}

ApproachPlanner::ApproachPlanner(std::vector<Obstacle> map, const ApproachPlannerParams& params)
    : map_(std::move(map)), params_(params) {
  if (const std::string e = params_.validate(); !e.empty()) throw PlanningError("approach: " + e);
  for (size_t i = 0; i < map_.size(); ++i)
    if (const std::string e = map_[i].validate(); !e.empty()) {
      std::ostringstream s;
      s << "approach: map obstacle " << i << ": " << e;
      throw PlanningError(s.str());
    }
}

bool ApproachPlanner::clear(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                            const std::vector<Obstacle>& moving, double clearance,
                            double box_clearance) const {
  box_clearance = std::min(box_clearance, clearance);
  for (const Obstacle& o : map_)
    if (distanceToObstacle(a, b, o) < clearance) return false;
  for (const Obstacle& o : moving)
    if (distanceToObstacle(a, b, o) < box_clearance) return false;
  return true;
}

double ApproachPlanner::mapDistance(const Eigen::Vector2d& p) const {
  double d = std::numeric_limits<double>::infinity();
  for (const Obstacle& o : map_) d = std::min(d, distanceToObstacle(p, o));
  return d;
}

ApproachPath ApproachPlanner::plan(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                   const std::vector<Obstacle>& moving, double clearance,
                                   double box_clearance) const {
  ApproachPath path;
  if (!start.allFinite() || !goal.allFinite() || !std::isfinite(clearance) || clearance < 0.0 ||
      !std::isfinite(box_clearance)) {
    path.message = "approach: start, goal and clearances must be finite";
    return path;
  }
  box_clearance = std::min(box_clearance, clearance);
  // Which obstacle a point is too close to ("" when clear): the message of a refused end.
  auto blocker = [&](const Eigen::Vector2d& p) -> std::string {
    for (size_t i = 0; i < map_.size(); ++i)
      if (distanceToObstacle(p, map_[i]) < clearance) return "map obstacle " + std::to_string(i);
    for (const Obstacle& o : moving)
      if (distanceToObstacle(p, o) < box_clearance) return "the box";
    return "";
  };
  auto clear = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return this->clear(a, b, moving, clearance, box_clearance);
  };
  for (const auto& [name, p] : {std::pair<const char*, Eigen::Vector2d>{"start", start},
                                std::pair<const char*, Eigen::Vector2d>{"goal", goal}}) {
    if (const std::string b = blocker(p); !b.empty()) {
      std::ostringstream s;
      s << "approach: the " << name << " (" << p.x() << ", " << p.y() << ") is within the robot's "
        << (b == "the box" ? box_clearance : clearance) << " m clearance of " << b;
      path.message = s.str();
      return path;
    }
  }
  path.found = true;
  if (clear(start, goal)) {  // the common case, no sampling
    path.points = {start, goal};
    return path;
  }

  // The sampled region: start, goal and every obstacle's corners, grown by region_margin.
  Eigen::Vector2d lo = start.cwiseMin(goal), hi = start.cwiseMax(goal);
  auto include = [&](const Obstacle& o) {
    const double r = o.size.norm() / 2;
    lo = lo.cwiseMin(o.centre - Eigen::Vector2d::Constant(r));
    hi = hi.cwiseMax(o.centre + Eigen::Vector2d::Constant(r));
  };
  for (const Obstacle& o : moving) include(o);
  for (const Obstacle& o : map_) include(o);
  lo -= Eigen::Vector2d::Constant(params_.region_margin);
  hi += Eigen::Vector2d::Constant(params_.region_margin);

  static std::once_flag quiet;
  std::call_once(quiet, [] { ompl::msg::setLogLevel(ompl::msg::LOG_WARN); });
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, lo.x());
  bounds.setLow(1, lo.y());
  bounds.setHigh(0, hi.x());
  bounds.setHigh(1, hi.y());
  space->setBounds(bounds);
  const unsigned seed = params_.seed;
  space->setStateSamplerAllocator(
      [seed](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, seed); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(
      [&](const ob::State* s) { return blocker(SegmentValidator::point(s)).empty(); });
  si->setMotionValidator(std::make_shared<SegmentValidator>(si, clear));
  si->setup();
  auto problem = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<ob::RealVectorStateSpace> s(space), g(space);
  s[0] = start.x(), s[1] = start.y(), g[0] = goal.x(), g[1] = goal.y();
  problem->setStartAndGoalStates(s, g);
  og::RRTConnect planner(si);
  planner.setRange(params_.range);
  planner.setProblemDefinition(problem);
  planner.setup();
  const ob::PlannerStatus status =
      planner.solve(ob::timedPlannerTerminationCondition(params_.max_solve_time));
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    std::ostringstream m;
    m << "approach: no path from (" << start.x() << ", " << start.y() << ") to (" << goal.x()
      << ", " << goal.y() << ") within " << params_.max_solve_time << " s (" << status.asString()
      << ")";
    path.found = false;
    path.message = m.str();
    return path;
  }
  const auto& states = problem->getSolutionPath()->as<og::PathGeometric>()->getStates();
  std::vector<Eigen::Vector2d> raw;
  for (const ob::State* st : states) raw.push_back(SegmentValidator::point(st));
  // Shortcut: the shortest path through the points of RRT-Connect's path cut into 5 cm pieces,
  // any two joined where the straight segment between them is clear (Dijkstra on that
  // visibility graph). Deterministic; the corners come to lie near the clearance's edge instead of
  // at the random samples.
  std::vector<Eigen::Vector2d> dense = {raw.front()};
  for (size_t i = 1; i < raw.size(); ++i) {
    const int pieces =
        std::max(1, static_cast<int>(std::ceil((raw[i] - raw[i - 1]).norm() / 0.05)));
    for (int k = 1; k < pieces; ++k)
      dense.push_back(raw[i - 1] + (raw[i] - raw[i - 1]) * (static_cast<double>(k) / pieces));
    dense.push_back(raw[i]);
  }
  const size_t n = dense.size();
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<size_t> from(n, 0);
  std::vector<bool> done(n, false);
  cost[0] = 0.0;
  for (size_t round = 0; round < n; ++round) {
    size_t u = n;
    for (size_t i = 0; i < n; ++i)
      if (!done[i] && (u == n || cost[i] < cost[u])) u = i;
    if (u == n || !std::isfinite(cost[u]) || u == n - 1) break;
    done[u] = true;
    for (size_t v = 0; v < n; ++v) {
      if (done[v]) continue;
      const double c = cost[u] + (dense[v] - dense[u]).norm();
      // Neighbours on RRT-Connect's path are joined by construction; others when clear.
      if (c < cost[v] && (v == u + 1 || u == v + 1 || clear(dense[u], dense[v]))) {
        cost[v] = c;
        from[v] = u;
      }
    }
  }
  path.points.clear();
  for (size_t v = n - 1;; v = from[v]) {
    path.points.push_back(dense[v]);
    if (v == 0) break;
  }
  std::reverse(path.points.begin(), path.points.end());
  return path;
}

}  // namespace point_push
