#include "point_push/campaign/campaign.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "point_push/util/error.h"

namespace point_push {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Distance from point p to the box's footprint (pose b, half sizes h; 0 inside).
double distanceToFootprint(const Eigen::Vector2d& p, const Eigen::Vector3d& b,
                           const Eigen::Vector2d& centre, const Eigen::Vector2d& half) {
  const double c = std::cos(b.z()), s = std::sin(b.z());
  const Eigen::Vector2d d = p - b.head<2>();
  const Eigen::Vector2d local =
      Eigen::Vector2d(c * d.x() + s * d.y(), -s * d.x() + c * d.y()) - centre;
  const Eigen::Vector2d out = (local.cwiseAbs() - half).cwiseMax(0.0);
  return out.norm();
}

}  // namespace

std::string CampaignParams::validate() const {
  if (episodes < 1 || episodes > 100000) return "episodes: must be in [1, 100000]";
  if (!(half_room >= 2.0 && half_room <= 50.0)) return "half_room: must be in [2, 50] m";
  if (!(area > 0.0 && area + 1.0 < half_room)) return "area: must be > 0 and 1 m inside the room";
  if (!(min_goal_distance > 0.0 && min_goal_distance <= max_goal_distance &&
        max_goal_distance <= 2.0 * area))
    return "min_goal_distance, max_goal_distance: need 0 < min <= max <= 2 area";
  if (!(min_robot_distance >= 0.0 && min_robot_distance < max_robot_distance))
    return "min_robot_distance, max_robot_distance: need 0 <= min < max";
  if (!(mass_spread >= 0.0 && mass_spread < 1.0)) return "mass_spread: must be in [0, 1)";
  if (!(mu_low > 0.0 && mu_low <= mu_high && mu_high <= 10.0))
    return "mu_low, mu_high: need 0 < low <= high <= 10";
  if (!(disturbance_probability >= 0.0 && disturbance_probability <= 1.0))
    return "disturbance_probability: must be in [0, 1]";
  if (!(disturbance_low >= 0.0 && disturbance_low <= disturbance_high && disturbance_high <= 10.0))
    return "disturbance_low, disturbance_high: need 0 <= low <= high <= 10";
  if (!(time_limit > 0.0 && time_limit <= 3600.0)) return "time_limit: must be in (0, 3600] s";
  return "";
}

std::vector<Wall> campaignRoom(const CampaignParams& p) {
  const double h = p.half_room, t = 0.1, len = 2.0 * h + 2.0 * t;
  return {{{0.0, h + t / 2}, {len, t}, 0.0, 0.5},
          {{0.0, -h - t / 2}, {len, t}, 0.0, 0.5},
          {{h + t / 2, 0.0}, {t, len}, 0.0, 0.5},
          {{-h - t / 2, 0.0}, {t, len}, 0.0, 0.5}};
}

EpisodeDraw drawEpisode(const CampaignParams& p, int index, const Body& body) {
  if (const std::string bad = p.validate(); !bad.empty()) throw SimError("campaign: " + bad);
  EpisodeDraw d;
  d.index = index;
  // One stream per episode, from the campaign's seed and the index: an episode is rerun alone.
  std::seed_seq seq{static_cast<std::uint32_t>(p.seed), static_cast<std::uint32_t>(p.seed >> 32),
                    static_cast<std::uint32_t>(index)};
  std::mt19937_64 rng(seq);
  d.seed = rng();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  const Eigen::Vector2d half = body.footprint() / 2, centre = body.footprintCentre();
  // The box and its goal: both inside the area, the stated distance apart, any headings.
  for (int tries = 0;; ++tries) {
    if (tries > 10000) throw SimError("campaign: cannot place a start and goal in the area");
    const Eigen::Vector3d box(uniform(-p.area, p.area), uniform(-p.area, p.area),
                              uniform(-kPi, kPi));
    const double distance = uniform(p.min_goal_distance, p.max_goal_distance),
                 direction = uniform(-kPi, kPi);
    const Eigen::Vector3d goal(box.x() + distance * std::cos(direction),
                               box.y() + distance * std::sin(direction), uniform(-kPi, kPi));
    if (std::abs(goal.x()) > p.area || std::abs(goal.y()) > p.area) continue;
    d.spec.box_start = box;
    d.spec.goal = goal;
    break;
  }
  // The robot: anywhere on the floor clear of the walls, at least min_robot_distance from the
  // box's footprint, any heading.
  const double reach = p.half_room - 0.5;
  for (int tries = 0;; ++tries) {
    if (tries > 10000) throw SimError("campaign: cannot place the robot");
    const Eigen::Vector2d r(uniform(-reach, reach), uniform(-reach, reach));
    const double gap = distanceToFootprint(r, d.spec.box_start, centre, half);
    if (gap < p.min_robot_distance || gap > p.max_robot_distance) continue;
    d.spec.robot_start = {r.x(), r.y(), uniform(-kPi, kPi)};
    break;
  }
  // The hidden body: mass (and inertia, the density scaled) and each support's mu.
  d.mass_scale = uniform(1.0 - p.mass_spread, 1.0 + p.mass_spread);
  std::vector<SupportSpec> supports = body.supportSpecs();
  for (SupportSpec& s : supports) {
    d.mu_scales.push_back(uniform(p.mu_low, p.mu_high));
    s.mu *= d.mu_scales.back();
  }
  d.spec.world_body = body.withSupports(supports).withDensityScaled(d.mass_scale);
  // A one-side friction disturbance (thesis Sec. 4.3's family), with the stated probability.
  if (unit(rng) < p.disturbance_probability) {
    d.disturbed_side = unit(rng) < 0.5 ? 1 : -1;
    d.disturbance_level = uniform(p.disturbance_low, p.disturbance_high);
    d.temporary = unit(rng) < 0.5;
    for (size_t i = 0; i < supports.size(); ++i)
      if (supports[i].position.y() * d.disturbed_side > 0.0)
        d.spec.disturbances.push_back(
            {static_cast<int>(i), 1.0 + d.disturbance_level, d.temporary ? 2.0 : 0.0,
             d.temporary ? 6.0 : std::numeric_limits<double>::infinity()});
  }
  d.spec.time_limit = p.time_limit;
  d.spec.search_turn_rate = p.search_turn_rate;
  return d;
}

double nearestRankPercentile(std::vector<double> values, double q) {
  if (values.empty()) throw std::invalid_argument("nearestRankPercentile: no values");
  std::sort(values.begin(), values.end());
  const size_t k = static_cast<size_t>(std::ceil(q * values.size()));
  return values[std::min(values.size() - 1, k == 0 ? 0 : k - 1)];
}

double symmetryPeriod(const Body& body) {
  const Eigen::Vector2d f = body.footprint();
  return std::abs(f.x() - f.y()) <= 1e-9 * f.maxCoeff() ? kPi / 2 : kPi;
}

EpisodeOutcome judge(const EpisodeDraw& draw, const EpisodeResult& result, const Body& body) {
  EpisodeOutcome o;
  o.draw = draw;
  o.result = result;
  // The heading error modulo the footprint's symmetry: the laser sees a square box's heading
  // only modulo pi/2 (a rectangle's modulo pi), so the controller delivers modulo that too.
  const double period = symmetryPeriod(body);
  o.heading_error = std::remainder(result.error.z(), period);
  o.delivered =
      !result.refused && result.error.head<2>().norm() <= 0.05 && std::abs(o.heading_error) <= 0.1;
  o.contact_lost = result.recontacts > 0 || result.reason.find("contact lost") != std::string::npos;
  o.drove_without_contact = result.max_push_without_contact > 0.3;
  o.robot_box_collision = result.bumper_steps > 0;
  return o;
}

CampaignSummary summarize(const std::vector<EpisodeOutcome>& outcomes) {
  CampaignSummary s;
  s.episodes = static_cast<int>(outcomes.size());
  if (outcomes.empty()) return s;
  std::vector<double> errors, times, paths;
  for (const EpisodeOutcome& o : outcomes) {
    s.delivered += o.delivered;
    s.contact_losses += o.contact_lost;
    s.drive_without_contact += o.drove_without_contact;
    s.robot_box_collisions += o.robot_box_collision;
    errors.push_back(o.result.error.head<2>().norm());
    times.push_back(o.result.time);
    paths.push_back(o.result.path_length);
  }
  // Nearest-rank percentiles over every episode, delivered or not.
  auto percentile = nearestRankPercentile;
  s.rate = static_cast<double>(s.delivered) / s.episodes;
  s.median_error = percentile(errors, 0.5);
  s.p95_error = percentile(errors, 0.95);
  s.median_time = percentile(times, 0.5);
  s.median_path_length = percentile(paths, 0.5);
  return s;
}

}  // namespace point_push
