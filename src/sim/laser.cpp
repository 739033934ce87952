#include "point_push/sim/laser.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace point_push {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
}  // namespace

LaserSpec LaserSpec::urg04lx() { return LaserSpec{}; }

LaserSpec LaserSpec::utm30lx() {
  LaserSpec s;
  s.model = "utm-30lx";
  s.beams = 1081;
  s.fov = 270.0 * kPi / 180.0;
  s.rate = 40.0;
  s.range_min = 0.1;
  s.range_max = 30.0;
  // Datasheet: +-30 mm at 0.1-10 m (about 3 sigma); sigma 3 mm near, about 1 cm at 10 m.
  s.noise_sigma = 0.003;
  s.noise_sigma_per_m = 0.0007;
  return s;
}

LaserSpec LaserSpec::preset(const std::string& name) {
  if (name == "urg-04lx") return urg04lx();
  if (name == "utm-30lx") return utm30lx();
  throw SimError("laser.model: unknown scanner '" + name + "' (known: urg-04lx, utm-30lx)");
}

std::string LaserSpec::validate() const {
  std::ostringstream e;
  auto bad = [&](const char* field, const char* what, double got) {
    e << "laser." << field << ": " << what << " (got " << got << ")";
    return e.str();
  };
  if (beams < 2 || beams > 100000) return bad("beams", "must be in 2..100000", beams);
  if (!(fov > 0.0 && fov <= 2.0 * kPi)) return bad("fov", "must be in (0, 2 pi] rad", fov);
  if (!(rate > 0.0 && rate <= 1000.0)) return bad("rate", "must be in (0, 1000] Hz", rate);
  if (!(range_min >= 0.0)) return bad("range_min", "must be >= 0 m", range_min);
  if (!(range_max > range_min && std::isfinite(range_max)))
    return bad("range_max", "must be finite and > range_min", range_max);
  if (!(noise_sigma >= 0.0 && noise_sigma < 1.0))
    return bad("noise_sigma", "must be in [0, 1) m", noise_sigma);
  if (!(noise_sigma_per_m >= 0.0 && noise_sigma_per_m < 1.0))
    return bad("noise_sigma_per_m", "must be in [0, 1)", noise_sigma_per_m);
  if (!(bias_sigma >= 0.0 && bias_sigma < 1.0))
    return bad("bias_sigma", "must be in [0, 1) m", bias_sigma);
  if (!(quantization >= 0.0 && quantization < 1.0))
    return bad("quantization", "must be in [0, 1) m", quantization);
  if (!(dropout_probability >= 0.0 && dropout_probability <= 1.0))
    return bad("dropout_probability", "must be in [0, 1]", dropout_probability);
  if (!(mixed_pixel_jump > 0.0 && std::isfinite(mixed_pixel_jump)))
    return bad("mixed_pixel_jump", "must be finite and > 0 m", mixed_pixel_jump);
  if (!(mixed_pixel_probability >= 0.0 && mixed_pixel_probability <= 1.0))
    return bad("mixed_pixel_probability", "must be in [0, 1]", mixed_pixel_probability);
  return "";
}

LaserNoise::LaserNoise(const LaserSpec& spec, std::uint64_t seed)
    : spec_(spec), rng_(seed), seed_(seed) {
  if (const std::string bad = spec.validate(); !bad.empty()) throw SimError(bad);
}

double LaserNoise::bias(int id) {
  if (id < 0) return 0.0;
  const size_t i = static_cast<size_t>(id);
  if (i >= biases_.size()) biases_.resize(i + 1, 0.0), has_bias_.resize(i + 1, false);
  if (!has_bias_[i]) {
    // From its own generator, seeded by (seed, id): a surface's bias does not depend on when it
    // was first seen.
    std::mt19937_64 g(seed_ ^ (0x9E3779B97F4A7C15ULL * (i + 1)));
    biases_[i] = std::normal_distribution<double>(0.0, spec_.bias_sigma)(g);
    has_bias_[i] = true;
  }
  return biases_[i];
}

std::vector<float> LaserNoise::measure(const std::vector<double>& true_ranges,
                                       const std::vector<int>& surfaces) {
  if (true_ranges.size() != surfaces.size())
    throw SimError("LaserNoise::measure: ranges and surfaces differ in length");
  const size_t n = true_ranges.size();
  std::vector<double> r(true_ranges);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  // Mixed pixels first (they are a property of the beam's footprint, before the range noise):
  // at a depth edge between beams i and i + 1 one of them may see both surfaces and report a
  // range in between.
  for (size_t i = 0; i + 1 < n; ++i) {
    const double a = true_ranges[i], b = true_ranges[i + 1];
    if (!std::isfinite(a) || !std::isfinite(b) || std::abs(a - b) < spec_.mixed_pixel_jump)
      continue;
    if (uniform(rng_) >= spec_.mixed_pixel_probability) continue;
    const size_t k = uniform(rng_) < 0.5 ? i : i + 1;
    r[k] = a + uniform(rng_) * (b - a);
  }
  std::vector<float> out(n);
  for (size_t i = 0; i < n; ++i) {
    double d = r[i];
    if (!std::isfinite(d) || d > spec_.range_max) {
      out[i] = kInf;  // REP 117: no return within range
      continue;
    }
    if (uniform(rng_) < spec_.dropout_probability) {
      out[i] = kNan;  // REP 117: an erroneous measurement
      continue;
    }
    d += bias(surfaces[i]) + (spec_.noise_sigma + spec_.noise_sigma_per_m * d) * normal(rng_);
    if (spec_.quantization > 0.0) d = std::round(d / spec_.quantization) * spec_.quantization;
    if (d < spec_.range_min) {
      out[i] = -kInf;  // REP 117: too close to measure
    } else if (d > spec_.range_max) {
      out[i] = kInf;
    } else {
      out[i] = static_cast<float>(d);
    }
  }
  return out;
}

}  // namespace point_push
