#include "point_push/mechanics/stable_regions.h"

#include <cmath>

namespace point_push {

PushTrial straightPushTrial(const Body& body, const PushTrialParams& params, double disturbance) {
  if (!(params.speed > 0.0) || !(params.distance > 0.0) || !(params.pusher_radius > 0.0))
    throw BodyError("push trial: speed, distance and pusher radius must be > 0");
  ContactParams cp;
  cp.pusher_radius = params.pusher_radius;
  cp.contact_friction = params.contact_friction;
  cp.max_step = params.max_step;
  const ContactDynamics dyn(body, cp);
  PushTrial trial;
  if (!dyn.onFace(dyn.rolledContact(disturbance))) {
    trial.end_reason = "the disturbed start would put the contact beyond the end of the face";
    return trial;
  }
  const double duration = params.distance / params.speed;
  const ContactResult r = dyn.simulate(drivePush({{duration, params.speed, 0.0}}),
                                       dyn.rolledStart(disturbance, params.speed), 0.0, duration,
                                       params.sample_interval, true);
  trial.end_reason = r.end_reason;
  const double square = dyn.squareHeading();
  for (const auto& s : r.samples)
    trial.rho.emplace_back(params.speed * s.t,
                           std::remainder(s.state(state_index::kTheta) - square, 2 * M_PI));
  if (!r.end_reason.empty() || trial.rho.size() < 10) return trial;
  // Change of the rolling angle over the first and the last 10 % of the push: settled when the
  // last is below the tolerance, or has shrunk to under half the first (still converging at the
  // end of the push, as the slow settlers near the stability limit r_pc = n_fc do).
  const size_t n = trial.rho.size() - 1;
  const double first = std::abs(trial.rho[n / 10].y() - trial.rho.front().y());
  const double last = std::abs(trial.rho.back().y() - trial.rho[n - n / 10].y());
  trial.settled = last < params.settle_tolerance || last < 0.5 * first;
  return trial;
}

std::vector<PerimeterPoint> stableRegionMap(const Body& body, const StableMapParams& params,
                                            const std::function<void(int, int)>& progress) {
  if (params.points_per_side < 1) throw BodyError("stable map: points_per_side must be >= 1");
  const Eigen::Vector2d half = body.footprint() / 2.0, c = body.footprintCentre();
  // Faces counter-clockwise from +x: a start corner and the direction along the face.
  const Eigen::Vector2d start[4] = {c + Eigen::Vector2d(half.x(), -half.y()), c + half,
                                    c + Eigen::Vector2d(-half.x(), half.y()), c - half};
  const Eigen::Vector2d dir[4] = {{0, 1}, {-1, 0}, {0, -1}, {1, 0}};
  const double length[4] = {2 * half.y(), 2 * half.x(), 2 * half.y(), 2 * half.x()};
  std::vector<PerimeterPoint> out;
  const int total = 4 * params.points_per_side;
  double perimeter = 0.0;
  for (int f = 0; f < 4; ++f) {
    for (int k = 0; k < params.points_per_side; ++k) {
      const double along = length[f] * (k + 0.5) / params.points_per_side;
      PerimeterPoint p;
      p.face = f;
      p.contact = start[f] + along * dir[f];
      p.perimeter_position = perimeter + along;
      const Body b = body.withContact(p.contact);
      // Stable: settles undisturbed and from both signs of the smallest disturbance (an unstable
      // equilibrium pushed exactly would otherwise look stable); tolerance: the largest disturbance
      // before the first that loses it.
      auto survives = [&](double d) {
        return straightPushTrial(b, params.trial, d).settled &&
               straightPushTrial(b, params.trial, -d).settled;
      };
      p.stable = straightPushTrial(b, params.trial, 0.0).settled &&
                 (params.disturbances.empty() || survives(params.disturbances.front()));
      if (p.stable)
        for (double d : params.disturbances) {
          if (!survives(d)) break;
          p.tolerance = d;
        }
      out.push_back(p);
      if (progress) progress(static_cast<int>(out.size()), total);
    }
    perimeter += length[f];
  }
  return out;
}

}  // namespace point_push
