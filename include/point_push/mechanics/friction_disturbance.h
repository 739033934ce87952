// Support-friction disturbances (thesis Sec. 4.3, Figs. 4.5-4.15): a support's floor friction
// coefficient scaled over an interval of time. One type for every place that applies them: the
// closed-loop model runner (control/closed_loop.h), the MuJoCo world's sim node, and the CLI.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "point_push/mechanics/body.h"

namespace point_push {

/// Support `support` has its mu scaled by `scale` from t_start to t_end [s] (t_end = infinity:
/// sustained).
struct FrictionDisturbance {
  int support = 0;
  double scale = 1.0;
  double t_start = 0.0;
  double t_end = std::numeric_limits<double>::infinity();

  bool activeAt(double t) const { return t >= t_start && t < t_end; }
  /// What is wrong for a body of `supports` supports ("" if nothing): the index, a negative or
  /// non-finite scale, t_end before t_start.
  std::string validate(size_t supports) const;
};

/// The supports at time t: each one's mu multiplied by the scale of every disturbance active on it
/// then, in list order (two active on one support compose; an inactive one changes nothing).
/// Throws BodyError for an invalid disturbance.
std::vector<SupportSpec> disturbedSupports(const std::vector<SupportSpec>& supports,
                                           const std::vector<FrictionDisturbance>& disturbances,
                                           double t);

}  // namespace point_push
