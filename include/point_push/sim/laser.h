// The simulated Hokuyo: what a scanning laser rangefinder returns for the true ranges along its
// beams. Ray casting is the world's (world.h); this is the sensor model, separate so that it is
// testable on its own:
//   - per-beam Gaussian noise, sigma = noise_sigma + noise_sigma_per_m * range (real URG bags
//     show about 3-6 mm at 1-4 m);
//   - a fixed bias per surface (each surface's reflectivity shifts the range a little);
//   - mixed pixels at depth edges: a beam whose spot straddles an edge returns a range between
//     the near and the far surface;
//   - dropouts (no echo from a surface that is there);
//   - quantisation (Hokuyos report whole millimetres);
//   - invalid returns per REP 117: +inf no return within range_max, -inf closer than range_min,
//     NaN a measurement error (a dropout).
// One seeded generator: the same seed and the same true ranges give the same scan.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "point_push/util/error.h"

namespace point_push {

struct LaserSpec {
  std::string model = "urg-04lx";  ///< name (the presets' names: urg-04lx, utm-30lx)
  int beams = 682;                 ///< beams per scan, counter-clockwise, centred on x
  double fov = 240.0 * 3.14159265358979323846 / 180.0;  ///< [rad] first to last beam
  double rate = 10.0;                                   ///< [Hz] scans per second
  double range_min = 0.02;                              ///< [m]
  double range_max = 5.6;                               ///< [m]
  double noise_sigma = 0.003;                           ///< [m] Gaussian range noise at 0 m
  double noise_sigma_per_m = 0.00075;  ///< [m/m] its growth with range (6 mm at 4 m)
  double bias_sigma = 0.002;           ///< [m] std dev of the fixed per-surface bias
  double quantization = 0.001;         ///< [m] reported resolution; 0 = none
  double dropout_probability = 0.002;  ///< [-] a beam that hits something returns NaN
  /// [m] a jump at least this large between neighbouring beams is a depth edge, where ...
  double mixed_pixel_jump = 0.05;
  double mixed_pixel_probability = 0.5;  ///< [-] ... one of the two beams is a mixed pixel
  /// The beams are taken one after the other as the mirror turns, one turn per scan (1 / rate):
  /// beam i at angleIncrement() / (2 pi rate) after beam i - 1, as a Hokuyo does (URG-04LX: 66 ms
  /// from first to last beam, a box at 1 m seen 3 cm and 1.9 deg off if the robot turns at 1 rad/s
  /// and the tracker does not de-skew). false: every beam at one instant.
  bool sweep = false;

  /// Hokuyo URG-04LX-UG01: 682 beams over 240 deg, 10 Hz, 0.02-5.6 m (the default).
  static LaserSpec urg04lx();
  /// Hokuyo UTM-30LX: 1081 beams over 270 deg, 40 Hz, 0.1-30 m, sigma about 1 cm at 10 m.
  static LaserSpec utm30lx();
  /// The preset of that name, or SimError naming the known ones.
  static LaserSpec preset(const std::string& name);

  double angleMin() const { return -0.5 * fov; }               ///< [rad] beam 0
  double angleIncrement() const { return fov / (beams - 1); }  ///< [rad]
  /// [s] between beams (LaserScan.time_increment): 0 without a sweep
  double timeIncrement() const {
    return sweep ? angleIncrement() / (2.0 * 3.14159265358979323846 * rate) : 0.0;
  }
  /// What is wrong ("laser.<field>: ..."), or empty.
  std::string validate() const;
};

class LaserNoise {
 public:
  /// Throws SimError on an invalid spec.
  LaserNoise(const LaserSpec& spec, std::uint64_t seed);

  /// The ranges the scanner reports. `true_ranges[i]` is the distance to the first surface along
  /// beam i (+inf when the ray hits nothing), `surfaces[i]` that surface's id (>= 0; any value
  /// when nothing is hit): the id selects the surface's fixed bias.
  std::vector<float> measure(const std::vector<double>& true_ranges,
                             const std::vector<int>& surfaces);

  /// The fixed bias [m] of surface `id` (drawn once per id from N(0, bias_sigma)).
  double bias(int id);
  const LaserSpec& spec() const { return spec_; }

 private:
  LaserSpec spec_;
  std::mt19937_64 rng_;
  std::uint64_t seed_;
  std::vector<double> biases_;
  std::vector<bool> has_bias_;
};

}  // namespace point_push
