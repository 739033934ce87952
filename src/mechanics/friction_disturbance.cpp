#include "point_push/mechanics/friction_disturbance.h"

#include <cmath>
#include <sstream>

namespace point_push {

std::string FrictionDisturbance::validate(size_t supports) const {
  std::ostringstream s;
  if (support < 0 || static_cast<size_t>(support) >= supports) {
    s << "support " << support << " does not exist (the body has " << supports << ")";
  } else if (!(scale >= 0.0) || !std::isfinite(scale)) {
    s << "scale must be finite and >= 0 (got " << scale << ")";
  } else if (std::isnan(t_start) || std::isnan(t_end) || !(t_end >= t_start)) {
    s << "t_end must be >= t_start (got " << t_start << ", " << t_end << ")";
  }
  return s.str();
}

std::vector<SupportSpec> disturbedSupports(const std::vector<SupportSpec>& supports,
                                           const std::vector<FrictionDisturbance>& disturbances,
                                           double t) {
  std::vector<SupportSpec> out = supports;
  for (const FrictionDisturbance& d : disturbances) {
    if (const std::string e = d.validate(supports.size()); !e.empty())
      throw BodyError("disturbance: " + e);
    if (d.activeAt(t)) out[static_cast<size_t>(d.support)].mu *= d.scale;
  }
  return out;
}

}  // namespace point_push
