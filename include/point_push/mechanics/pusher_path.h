// A logged pusher motion: times and positions of the pusher tip's centre in the world, as a
// natural cubic spline (C2) so that the replayed contact forces stay finite between samples.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

#include "point_push/util/error.h"

namespace point_push {

/// What PusherPath::fromCsv did to a real log before fitting the spline.
struct PathLogReport {
  int samples = 0;     ///< data lines read
  int duplicates = 0;  ///< lines dropped: the previous line again (same time and position)
  /// Lines dropped as a zero-order-hold logger's repeats: the previous position again, at a later
  /// time, within a run shorter than kHoldTime (a run that long is a standstill, and its last
  /// sample is kept as well).
  int repeats = 0;
  double largest_gap = 0.0;       ///< [s] the longest interval between the samples kept ...
  double largest_gap_time = 0.0;  ///< [s] ... and when it began
};

/// A time-stamped numeric log (header `t,<columns>`), as read by readTimedLog.
struct TimedLog {
  std::vector<double> t;                ///< [s] strictly increasing
  std::vector<Eigen::VectorXd> values;  ///< the columns after t, one vector per sample kept
};

/// Reads a CSV log with header `t,<columns...>` and cleans it as a real logger's output needs:
/// a repeated line is dropped, and so are a zero-order-hold logger's repeats of the values (a
/// run of one value shorter than `hold_time` [s]; a longer one is a standstill, whose last
/// sample is kept too); two different samples at one time, a time before the previous line's, a
/// non-number or a non-finite value are refused (PathError naming the file and line). At least 2
/// samples.
TimedLog readTimedLog(const std::string& path, const std::vector<std::string>& columns,
                      double hold_time, PathLogReport* report = nullptr);

class PusherPath {
 public:
  /// Samples must have strictly increasing, finite times and finite positions (>= 2 samples).
  PusherPath(std::vector<double> t, std::vector<Eigen::Vector2d> p);

  /// Reads a CSV with header `t,x,y` ([s], [m], [m]); throws PathError naming the line. Real logs
  /// are cleaned first (reported in *report): a repeated line is dropped, and so are a
  /// zero-order-hold logger's repeats of a position (a spline through them would stop and jump);
  /// two different positions at one time, or a time before the previous line's, are refused.
  static PusherPath fromCsv(const std::string& path, PathLogReport* report = nullptr);
  /// [s] a run of one position that lasts this long is the pusher standing, not a logger's repeats
  static constexpr double kHoldTime = 0.1;

  /// The part of the path between t0 and t1 (inside its times, t0 < t1): the knots in between
  /// and the spline's positions at both ends (a replay window starting at t0).
  PusherPath window(double t0, double t1) const;

  double startTime() const { return t_.front(); }
  double endTime() const { return t_.back(); }

  /// Position [m], velocity [m/s] and acceleration [m/s^2] at time t (clamped to the ends).
  void evaluate(double t, Eigen::Vector2d& p, Eigen::Vector2d& v, Eigen::Vector2d& a) const;

 private:
  std::vector<double> t_;
  std::vector<Eigen::Vector2d> p_;
  std::vector<Eigen::Vector2d> m_;  // second derivatives at the knots
};

}  // namespace point_push
