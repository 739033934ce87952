#include "point_push/mechanics/quasi_static_model.h"

#include <cmath>
#include <stdexcept>

namespace point_push {

QuasiStaticModel::QuasiStaticModel(const Body& body) : exact_(body, 1e-12) {}

double QuasiStaticModel::psi(double phi) const {
  // Unit pushing speed: psi is omega at v = 1 m/s.
  auto m = [&](double s) { return exact_.frictionMoment(1.0, phi, s); };
  const double m0 = m(0.0);
  if (m0 == 0.0) return 0.0;
  // The moment is decreasing in omega: the root lies on the side of sign(m0).
  const double dir = m0 > 0.0 ? 1.0 : -1.0;
  double lo = 0.0, hi = dir;
  while (m(hi) * dir > 0.0) {
    lo = hi;
    hi *= 2.0;
    if (std::abs(hi) > 1e9)
      throw std::runtime_error("quasi-static model: no root of the friction moment");
  }
  for (int i = 0; i < 200 && std::abs(hi - lo) > 1e-14 * std::max(1.0, std::abs(hi)); ++i) {
    const double mid = 0.5 * (lo + hi);
    (m(mid) * dir > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Eigen::Vector3d QuasiStaticModel::derivative(const Eigen::Vector3d& pose, double v,
                                             double phi) const {
  const double w = v * psi(phi);
  const PushState d = exact_.derivative(PushState(pose(0), pose(1), pose(2), w), v, phi);
  return d.head<3>();
}

}  // namespace point_push
