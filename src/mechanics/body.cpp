#include "point_push/mechanics/body.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "point_push/util/yaml_fields.h"

namespace point_push {
namespace {

// Geometric tolerance [m] for "the contact lies on the footprint boundary" and corner tests.
constexpr double kGeomTol = 1e-6;

std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void requireFinite(double v, const std::string& field) {
  if (!std::isfinite(v)) throw BodyError(field + ": must be a finite number (got " + fmt(v) + ")");
}

void requirePositive(double v, const std::string& field) {
  requireFinite(v, field);
  if (v <= 0.0) throw BodyError(field + ": must be > 0 (got " + fmt(v) + ")");
}

void requireRange(double v, double lo, double hi, const std::string& field,
                  const std::string& unit) {
  requirePositive(v, field);
  if (v < lo || v > hi)
    throw BodyError(field + ": must be in [" + fmt(lo) + ", " + fmt(hi) + "] " + unit + " (got " +
                    fmt(v) + ")");
}

// A coordinate in the body frame [m]: finite and within kMaxBodySize of the centre of mass.
void requireCoordinate(double v, const std::string& field) {
  requireFinite(v, field);
  if (std::abs(v) > kMaxBodySize)
    throw BodyError(field + ": must be within +-" + fmt(kMaxBodySize) + " m (got " + fmt(v) + ")");
}

// Statically consistent loads: sum N = m g, sum N p = 0 (no moment about the centre of mass).
// Least-squares nearest to equal shares: N = N0 + A^T (A A^T)^-1 (b - A N0), with supports that
// would go negative removed (set to zero) and the rest solved again (active set).
std::vector<double> consistentLoads(double weight, const std::vector<SupportSpec>& s) {
  const int n = static_cast<int>(s.size());
  std::vector<bool> active(n, true);
  for (int iter = 0; iter <= n; ++iter) {
    std::vector<int> idx;
    for (int i = 0; i < n; ++i)
      if (active[i]) idx.push_back(i);
    const int k = static_cast<int>(idx.size());
    Eigen::MatrixXd A(3, k);
    for (int j = 0; j < k; ++j) A.col(j) << 1.0, s[idx[j]].position.x(), s[idx[j]].position.y();
    const Eigen::Vector3d b(weight, 0.0, 0.0);
    const Eigen::VectorXd n0 = Eigen::VectorXd::Constant(k, weight / n);
    const Eigen::Matrix3d AAt = A * A.transpose();
    Eigen::FullPivLU<Eigen::Matrix3d> lu(AAt);
    lu.setThreshold(1e-12);
    if (lu.rank() < 3)
      throw BodyError(
          "supports: the support points are collinear (or fewer than 3 carry load), so they cannot "
          "balance the body");
    const Eigen::VectorXd sol = n0 + A.transpose() * lu.solve(b - A * n0);
    bool changed = false;
    for (int j = 0; j < k; ++j)
      if (sol(j) < -1e-12 * weight) {
        active[idx[j]] = false;
        changed = true;
      }
    if (!changed) {
      std::vector<double> out(n, 0.0);
      for (int j = 0; j < k; ++j) out[idx[j]] = std::max(0.0, sol(j));
      return out;
    }
  }
  throw BodyError("supports: the centre of mass lies outside the support polygon");
}

}  // namespace

Body::Body(double mass, double inertia, const Eigen::Vector2d& footprint,
           const Eigen::Vector2d& contact, const std::vector<SupportSpec>& supports,
           const Eigen::Vector2d& footprint_centre)
    : mass_(mass),
      inertia_(inertia),
      footprint_(footprint),
      footprint_centre_(footprint_centre),
      contact_(contact),
      specs_(supports) {
  requireRange(mass, kMinBodyMass, kMaxBodyMass, "mass", "kg");
  requireRange(inertia, kMinBodyInertia, kMaxBodyInertia, "inertia", "kg m^2");
  requireRange(footprint.x(), kMinBodySize, kMaxBodySize, "footprint[0]", "m");
  requireRange(footprint.y(), kMinBodySize, kMaxBodySize, "footprint[1]", "m");
  if (inertia > mass * footprint.squaredNorm())
    throw BodyError("inertia: " + fmt(inertia) +
                    " kg m^2 is more than mass * (length^2 + width^2) = " +
                    fmt(mass * footprint.squaredNorm()) +
                    " kg m^2: the radius of gyration must not exceed the footprint's diagonal");
  requireCoordinate(footprint_centre.x(), "footprint_center[0]");
  requireCoordinate(footprint_centre.y(), "footprint_center[1]");
  requireCoordinate(contact.x(), "contact[0]");
  requireCoordinate(contact.y(), "contact[1]");
  const Eigen::Vector2d half = footprint / 2.0;
  const Eigen::Vector2d c = contact - footprint_centre;  // relative to the rectangle's centre
  const double dx = std::abs(std::abs(c.x()) - half.x());
  const double dy = std::abs(std::abs(c.y()) - half.y());
  const bool inside =
      std::abs(c.x()) <= half.x() + kGeomTol && std::abs(c.y()) <= half.y() + kGeomTol;
  if (!inside || (dx > kGeomTol && dy > kGeomTol))
    throw BodyError("contact: (" + fmt(contact.x()) + ", " + fmt(contact.y()) +
                    ") is not on the footprint boundary (centre " + fmt(footprint_centre.x()) +
                    ", " + fmt(footprint_centre.y()) + ", half sizes " + fmt(half.x()) + ", " +
                    fmt(half.y()) + ")");
  if (supports.empty())
    throw BodyError("supports: at least 3 support points are needed (got none)");
  if (supports.size() < 3)
    throw BodyError("supports: at least 3 support points are needed (got " +
                    std::to_string(supports.size()) + ")");
  int with_weight = 0;
  double mu_sum = 0.0;
  for (size_t i = 0; i < supports.size(); ++i) {
    const std::string f = "supports[" + std::to_string(i) + "]";
    requireCoordinate(supports[i].position.x(), f + ".x");
    requireCoordinate(supports[i].position.y(), f + ".y");
    requireFinite(supports[i].mu, f + ".mu");
    if (supports[i].mu < 0.0)
      throw BodyError(f + ".mu: must be >= 0 (got " + fmt(supports[i].mu) + ")");
    if (supports[i].mu > kMaxFriction)
      throw BodyError(f + ".mu: must be <= " + fmt(kMaxFriction) + " (got " + fmt(supports[i].mu) +
                      ")");
    mu_sum += supports[i].mu;
    if (supports[i].weight) {
      ++with_weight;
      requireFinite(*supports[i].weight, f + ".weight");
      if (*supports[i].weight < 0.0)
        throw BodyError(f + ".weight: must be >= 0 (got " + fmt(*supports[i].weight) + ")");
      // Shares only (normalised to sum 1): a ratio of 1e12 between two is already absurd, and it
      // keeps the weights' sum and moment far from overflow.
      if (*supports[i].weight > 1e12)
        throw BodyError(f + ".weight: must be <= 1e12 (a share; got " + fmt(*supports[i].weight) +
                        ")");
    }
  }
  if (mu_sum <= 0.0)
    throw BodyError("supports: every mu is zero; the body would slide without friction");
  if (with_weight != 0 && with_weight != static_cast<int>(supports.size()))
    throw BodyError("supports: weight given for " + std::to_string(with_weight) + " of " +
                    std::to_string(supports.size()) + " supports; give it for all or none");

  const double w = mass * kGravity;
  std::vector<double> loads;
  if (with_weight == 0) {
    loads = consistentLoads(w, supports);
  } else {
    double sum = 0.0;
    Eigen::Vector2d moment = Eigen::Vector2d::Zero();
    for (const auto& s : supports) {
      sum += *s.weight;
      moment += *s.weight * s.position;
    }
    if (sum <= 0.0) throw BodyError("supports: the weights sum to zero");
    moment /= sum;
    // The weighted support centroid must be the centre of mass: 1 mm is far below any
    // measurement of a real load distribution, far above rounding.
    if (moment.norm() > 1e-3)
      throw BodyError("supports: the weights cannot balance the body: their load centre is at (" +
                      fmt(moment.x()) + ", " + fmt(moment.y()) +
                      ") m, not at the centre of mass (0, 0)");
    for (const auto& s : supports) loads.push_back(w * *s.weight / sum);
  }
  for (size_t i = 0; i < supports.size(); ++i)
    supports_.push_back(SupportPoint{supports[i].position, supports[i].mu, loads[i]});
}

std::vector<SupportSpec> Body::gridSupports(const Eigen::Vector2d& footprint, int nx, int ny,
                                            double mu, const Eigen::Vector2d& centre) {
  if (nx < 1 || ny < 1) throw BodyError("support_grid: nx and ny must be >= 1");
  std::vector<SupportSpec> out;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      SupportSpec s;
      s.position = centre + Eigen::Vector2d(footprint.x() * ((i + 0.5) / nx - 0.5),
                                            footprint.y() * ((j + 0.5) / ny - 0.5));
      s.mu = mu;
      out.push_back(s);
    }
  return out;
}

Body Body::thesisBox(const Eigen::Vector2d& centre_of_mass) {
  std::vector<SupportSpec> s;
  for (const auto& p : {Eigen::Vector2d(0.15, 0.15), Eigen::Vector2d(-0.15, 0.15),
                        Eigen::Vector2d(-0.15, -0.15), Eigen::Vector2d(0.15, -0.15)})
    s.push_back(SupportSpec{p - centre_of_mass, 0.3, std::nullopt});
  return Body(2.0, 0.03, {0.3, 0.3}, Eigen::Vector2d(-0.15, 0.0) - centre_of_mass, s,
              -centre_of_mass);
}

Body Body::withContact(const Eigen::Vector2d& contact) const {
  return Body(mass_, inertia_, footprint_, contact, specs_, footprint_centre_);
}

Body Body::withDensityScaled(double k) const {
  return Body(mass_ * k, inertia_ * k, footprint_, contact_, specs_, footprint_centre_);
}

Body Body::withInertia(double inertia) const {
  return Body(mass_, inertia, footprint_, contact_, specs_, footprint_centre_);
}

Body Body::withSupports(const std::vector<SupportSpec>& supports) const {
  return Body(mass_, inertia_, footprint_, contact_, supports, footprint_centre_);
}

Body Body::mirroredY() const {
  std::vector<SupportSpec> m = specs_;
  for (auto& s : m) s.position.y() = -s.position.y();
  return Body(mass_, inertia_, footprint_, {contact_.x(), -contact_.y()}, m,
              {footprint_centre_.x(), -footprint_centre_.y()});
}

std::string Body::canonicalDescription() const {
  std::ostringstream os;
  os.precision(17);
  // + 0.0 turns -0 into 0: equal bodies must give equal text.
  auto n = [](double v) { return v + 0.0; };
  os << "mass " << n(mass_) << " inertia " << n(inertia_) << " footprint " << n(footprint_.x())
     << ' ' << n(footprint_.y()) << " centre " << n(footprint_centre_.x()) << ' '
     << n(footprint_centre_.y()) << " contact " << n(contact_.x()) << ' ' << n(contact_.y())
     << " supports";
  for (const auto& s : supports_)
    os << " (" << n(s.position.x()) << ' ' << n(s.position.y()) << ' ' << n(s.mu) << ' '
       << n(s.normal_force) << ')';
  return os.str();
}

double Body::rotationalSymmetry() const {
  constexpr double kPi = 3.14159265358979323846;
  const double tol = 1e-9 * footprint_.maxCoeff();
  if (footprint_centre_.norm() > tol) return 2 * kPi;
  // Each support turned by `a` lands on a support with the same mu (and the spec's weight).
  auto invariant = [&](double a) {
    const double c = std::cos(a), s = std::sin(a);
    for (const SupportSpec& p : specs_) {
      const Eigen::Vector2d q(c * p.position.x() - s * p.position.y(),
                              s * p.position.x() + c * p.position.y());
      const bool found = std::any_of(specs_.begin(), specs_.end(), [&](const SupportSpec& o) {
        const bool same_weight =
            o.weight.has_value() == p.weight.has_value() &&
            (!p.weight || std::abs(*o.weight - *p.weight) <= 1e-12 * std::abs(*p.weight));
        return (o.position - q).norm() <= tol && std::abs(o.mu - p.mu) <= 1e-12 * p.mu &&
               same_weight;
      });
      if (!found) return false;
    }
    return true;
  };
  if (std::abs(footprint_.x() - footprint_.y()) <= tol && invariant(kPi / 2)) return kPi / 2;
  if (invariant(kPi)) return kPi;
  return 2 * kPi;
}

Eigen::Vector2d Body::frictionCentre() const {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double w = 0.0;
  for (const auto& s : supports_) {
    c += s.mu * s.normal_force * s.position;
    w += s.mu * s.normal_force;
  }
  return c / w;
}

std::optional<Eigen::Vector2d> Body::contactFaceNormal() const {
  const Eigen::Vector2d half = footprint_ / 2.0;
  const Eigen::Vector2d c = contact_ - footprint_centre_;
  const bool on_x = std::abs(std::abs(c.x()) - half.x()) <= kGeomTol;
  const bool on_y = std::abs(std::abs(c.y()) - half.y()) <= kGeomTol;
  if (on_x && on_y) return std::nullopt;
  if (on_x) return Eigen::Vector2d(c.x() > 0 ? -1.0 : 1.0, 0.0);
  return Eigen::Vector2d(0.0, c.y() > 0 ? -1.0 : 1.0);
}

// ---------------------------------------------------------------------------------------------
// YAML

namespace {

// The field readers are util/yaml_fields.h's (FieldError); fromYamlString turns their errors into
// BodyError with the origin in front.
Eigen::Vector2d readPair(const YAML::Node& n, const std::string& field) {
  return yamlNumbers(n, field, 2);
}

Body bodyFromNode(const YAML::Node& root) {
  if (!root.IsMap())
    throw BodyError("the document must be a mapping of fields (mass, inertia, ...)");
  yamlRejectUnknown(
      root,
      {"mass", "inertia", "footprint", "footprint_center", "contact", "supports", "support_grid"},
      "");
  const double mass = yamlNumber(root["mass"], "mass");
  const double inertia = yamlNumber(root["inertia"], "inertia");
  const Eigen::Vector2d footprint = readPair(root["footprint"], "footprint");
  const Eigen::Vector2d centre = root["footprint_center"]
                                     ? readPair(root["footprint_center"], "footprint_center")
                                     : Eigen::Vector2d::Zero();
  const Eigen::Vector2d contact = readPair(root["contact"], "contact");
  std::vector<SupportSpec> specs;
  const YAML::Node sup = root["supports"];
  const YAML::Node grid = root["support_grid"];
  if (sup && grid) throw BodyError("supports: give either supports or support_grid, not both");
  if (grid) {
    if (!grid.IsMap()) throw BodyError("support_grid: must be a mapping {nx: .., ny: .., mu: ..}");
    yamlRejectUnknown(grid, {"nx", "ny", "mu"}, "support_grid.");
    const double nx = yamlNumber(grid["nx"], "support_grid.nx");
    const double ny = yamlNumber(grid["ny"], "support_grid.ny");
    if (nx != std::floor(nx) || ny != std::floor(ny) || nx < 1 || ny < 1 || nx * ny > 10000)
      throw BodyError(
          "support_grid: nx and ny must be whole numbers >= 1 (at most 10000 supports)");
    requireRange(footprint.x(), kMinBodySize, kMaxBodySize, "footprint[0]", "m");
    requireRange(footprint.y(), kMinBodySize, kMaxBodySize, "footprint[1]", "m");
    specs = Body::gridSupports(footprint, static_cast<int>(nx), static_cast<int>(ny),
                               yamlNumber(grid["mu"], "support_grid.mu"), centre);
  } else {
    if (!sup || sup.IsNull()) throw BodyError("supports: missing (give supports or support_grid)");
    if (!sup.IsSequence()) throw BodyError("supports: must be a list of {x, y, mu[, weight]}");
    for (size_t i = 0; i < sup.size(); ++i) {
      const std::string f = "supports[" + std::to_string(i) + "]";
      if (!sup[i].IsMap()) throw BodyError(f + ": must be a mapping {x: .., y: .., mu: ..}");
      yamlRejectUnknown(sup[i], {"x", "y", "mu", "weight"}, f + ".");
      SupportSpec s;
      s.position = {yamlNumber(sup[i]["x"], f + ".x"), yamlNumber(sup[i]["y"], f + ".y")};
      s.mu = yamlNumber(sup[i]["mu"], f + ".mu");
      if (sup[i]["weight"]) s.weight = yamlNumber(sup[i]["weight"], f + ".weight");
      specs.push_back(s);
    }
  }
  return Body(mass, inertia, footprint, contact, specs, centre);
}

}  // namespace

Body Body::fromYamlString(const std::string& text, const std::string& origin) {
  try {
    const YAML::Node root = yamlLoad(text, origin);  // its errors name the origin already
    try {
      return bodyFromNode(root);
    } catch (const FieldError& e) {
      throw BodyError(origin + ": " + e.what());
    } catch (const BodyError& e) {
      throw BodyError(origin + ": " + e.what());
    } catch (const YAML::Exception& e) {
      throw BodyError(origin + ": " + e.msg);
    }
  } catch (const FieldError& e) {
    throw BodyError(e.what());
  }
}

Body Body::fromYamlFile(const std::string& path) {
  std::string text;
  try {
    text = readTextFile(path);
  } catch (const FieldError& e) {
    throw BodyError(e.what());
  }
  return fromYamlString(text, path);
}

bool Body::sameShapeAs(const Body& other) const {
  return footprint_ == other.footprint_ &&
         (contact_ - footprint_centre_ - (other.contact_ - other.footprint_centre_)).norm() <= 1e-9;
}

std::string bodyYaml(const Body& body, const std::string& comment) {
  std::ostringstream os;
  os.precision(12);
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) os << "# " << line << "\n";
  os << "mass: " << body.mass() << "  # [kg]\n";
  os << "inertia: " << body.inertia() << "  # [kg m^2]\n";
  os << "footprint: [" << body.footprint().x() << ", " << body.footprint().y() << "]  # [m]\n";
  if (body.footprintCentre() != Eigen::Vector2d::Zero())
    os << "footprint_center: [" << body.footprintCentre().x() << ", " << body.footprintCentre().y()
       << "]  # [m]\n";
  os << "contact: [" << body.contact().x() << ", " << body.contact().y() << "]  # [m]\n";
  os << "supports:  # body frame [m], mu\n";
  for (const SupportSpec& s : body.supportSpecs()) {
    os << "  - {x: " << s.position.x() << ", y: " << s.position.y() << ", mu: " << s.mu;
    if (s.weight) os << ", weight: " << *s.weight;
    os << "}\n";
  }
  return os.str();
}

}  // namespace point_push
