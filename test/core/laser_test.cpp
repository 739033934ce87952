// The simulated Hokuyo's sensor model (sim/laser.h), on synthetic true ranges.
#include "point_push/sim/laser.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace point_push {
namespace {

// Bitwise (NaN dropouts compare equal to themselves).
bool sameRanges(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(LaserSpec, Presets) {
  const LaserSpec urg = LaserSpec::preset("urg-04lx"), utm = LaserSpec::preset("utm-30lx");
  EXPECT_EQ(urg.beams, 682);
  EXPECT_NEAR(urg.fov, 240.0 * M_PI / 180.0, 1e-12);
  EXPECT_EQ(urg.rate, 10.0);
  EXPECT_EQ(urg.range_min, 0.02);
  EXPECT_EQ(urg.range_max, 5.6);
  EXPECT_EQ(utm.beams, 1081);
  EXPECT_NEAR(utm.angleIncrement(), 0.25 * M_PI / 180.0, 1e-12);  // 270 deg / 1080
  EXPECT_EQ(utm.rate, 40.0);
  EXPECT_EQ(utm.range_max, 30.0);
  EXPECT_THROW(LaserSpec::preset("sick"), SimError);
  LaserSpec bad;
  bad.range_max = 0.01;
  EXPECT_NE(bad.validate().find("laser.range_max"), std::string::npos);
}

LaserSpec noiseOnly(double sigma) {
  LaserSpec s;
  s.noise_sigma = sigma;
  s.noise_sigma_per_m = 0.0;
  s.bias_sigma = 0.0;
  s.quantization = 0.0;
  s.dropout_probability = 0.0;
  s.mixed_pixel_probability = 0.0;
  return s;
}

// Gaussian noise of the stated sigma (200k samples: the sample sigma within 1 %, the mean within
// 5 standard errors), growing with range as sigma0 + k r.
TEST(LaserNoise, GaussianNoiseOfTheStatedSigma) {
  LaserSpec s = noiseOnly(0.003);
  s.noise_sigma_per_m = 0.00075;
  s.beams = 1000;
  LaserNoise noise(s, 7);
  for (const double r : {1.0, 4.0}) {
    double sum = 0, sum2 = 0;
    const int n = 200;
    for (int k = 0; k < n; ++k) {
      const std::vector<float> m =
          noise.measure(std::vector<double>(1000, r), std::vector<int>(1000, 0));
      for (float x : m) sum += x - r, sum2 += (x - r) * (x - r);
    }
    const double count = n * 1000.0, mean = sum / count,
                 sigma = std::sqrt(sum2 / count - mean * mean);
    const double expected = 0.003 + 0.00075 * r;
    EXPECT_NEAR(sigma, expected, 0.01 * expected) << "r = " << r;
    EXPECT_NEAR(mean, 0.0, 5 * expected / std::sqrt(count)) << "r = " << r;
  }
}

TEST(LaserNoise, QuantisedToMillimetres) {
  LaserSpec s = noiseOnly(0.003);
  s.quantization = 0.001;
  LaserNoise noise(s, 1);
  for (float x : noise.measure(std::vector<double>(682, 1.2345), std::vector<int>(682, 0))) {
    const double mm = x * 1000.0;
    EXPECT_NEAR(mm, std::round(mm), 1e-3);  // float rounding of a whole millimetre
  }
}

// REP 117: +inf for no return or beyond range_max, -inf closer than range_min, NaN for a dropout.
TEST(LaserNoise, InvalidReturnsAsRep117Says) {
  LaserSpec s = noiseOnly(0.0);
  s.beams = 4;
  LaserNoise noise(s, 1);
  const std::vector<float> m = noise.measure({kInf, 6.0, 0.01, 1.0}, {0, 0, 0, 0});
  EXPECT_TRUE(std::isinf(m[0]) && m[0] > 0);
  EXPECT_TRUE(std::isinf(m[1]) && m[1] > 0);
  EXPECT_TRUE(std::isinf(m[2]) && m[2] < 0);
  EXPECT_FLOAT_EQ(m[3], 1.0f);

  s.dropout_probability = 0.1;
  LaserNoise dropping(s, 3);
  int nan = 0;
  const int n = 100000;
  for (float x : dropping.measure(std::vector<double>(n, 1.0), std::vector<int>(n, 0)))
    nan += std::isnan(x);
  // Binomial(1e5, 0.1): sd 95; 5 sd.
  EXPECT_NEAR(nan, 10000, 475);
}

// One bias per surface, fixed for the run, the same for a surface whenever it is first seen.
TEST(LaserNoise, FixedBiasPerSurface) {
  LaserSpec s = noiseOnly(0.0);
  s.bias_sigma = 0.002;
  LaserNoise a(s, 5), b(s, 5);
  const double b0 = a.bias(0), b1 = a.bias(1);
  EXPECT_NE(b0, b1);
  EXPECT_EQ(b.bias(1), b1);  // asked in another order
  EXPECT_EQ(b.bias(0), b0);
  const std::vector<float> m = a.measure({1.0, 1.0, 2.0}, {0, 1, 1});
  EXPECT_NEAR(m[0], 1.0 + b0, 1e-6);
  EXPECT_NEAR(m[1], 1.0 + b1, 1e-6);
  EXPECT_NEAR(m[2], 2.0 + b1, 1e-6);
}

// Mixed pixels: only at depth edges, and between the two surfaces.
TEST(LaserNoise, MixedPixelsOnlyAtDepthEdges) {
  LaserSpec s = noiseOnly(0.0);
  s.mixed_pixel_probability = 1.0;
  std::vector<double> truth(100, 1.0);
  for (size_t i = 50; i < 100; ++i) truth[i] = 3.0;  // one edge, between beams 49 and 50
  LaserNoise noise(s, 11);
  int mixed = 0;
  for (int k = 0; k < 200; ++k) {
    const std::vector<float> m = noise.measure(truth, std::vector<int>(100, 0));
    for (size_t i = 0; i < 100; ++i) {
      if (i == 49 || i == 50) {
        EXPECT_GE(m[i], 1.0f);
        EXPECT_LE(m[i], 3.0f);
        mixed += std::abs(m[i] - truth[i]) > 1e-6;
      } else {
        EXPECT_FLOAT_EQ(m[i], static_cast<float>(truth[i])) << i;
      }
    }
  }
  EXPECT_GT(mixed, 150);  // one of the two beams every time (up to an exact endpoint draw)
}

TEST(LaserNoise, SameSeedSameScan) {
  LaserSpec s;
  std::vector<double> truth(682, 2.0);
  for (size_t i = 300; i < 400; ++i) truth[i] = 1.0;
  LaserNoise a(s, 42), b(s, 42), c(s, 43);
  const std::vector<int> ids(682, 0);
  const auto ma = a.measure(truth, ids);
  EXPECT_TRUE(sameRanges(ma, b.measure(truth, ids)));
  EXPECT_FALSE(sameRanges(ma, c.measure(truth, ids)));
}

}  // namespace
}  // namespace point_push
