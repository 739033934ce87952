// Laser box tracker: segmentation, box candidates, track (see box_tracker.h).
#include "point_push/perception/box_tracker.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

namespace point_push {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string describe(const char* name, double value, const char* why) {
  std::ostringstream s;
  s << name << " = " << value << ": " << why;
  return s.str();
}

bool validRange(const Scan& scan, float r) {
  return std::isfinite(r) && r >= scan.range_min && r <= scan.range_max;
}

// Total-least-squares line through points[b, e): centroid, unit direction (oriented from the
// first point to the last), mean squared orthogonal distance.
struct LineFit {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  double mse = 0.0;
  Eigen::Vector2d normal() const { return {-direction.y(), direction.x()}; }
  double distance(const Eigen::Vector2d& p) const { return std::abs(normal().dot(p - mean)); }
};

LineFit fitLine(const std::vector<Eigen::Vector2d>& pts, int b, int e) {
  LineFit f;
  const int n = e - b;
  for (int i = b; i < e; ++i) f.mean += pts[i];
  f.mean /= n;
  for (int i = b; i < e; ++i) {
    const Eigen::Vector2d d = pts[i] - f.mean;
    f.scatter += d * d.transpose();
  }
  // Principal axis of the 2x2 scatter in closed form.
  const double angle = 0.5 * std::atan2(2.0 * f.scatter(0, 1), f.scatter(0, 0) - f.scatter(1, 1));
  f.direction = Eigen::Vector2d(std::cos(angle), std::sin(angle));
  if (f.direction.dot(pts[e - 1] - pts[b]) < 0.0) f.direction = -f.direction;
  f.mse = f.normal().dot(f.scatter * f.normal()) / n;
  return f;
}

// The same line by OpenCV's robust fit (Huber loss, its automatic scale): a face's mean and
// scatter stay the least-squares ones (the residuals and the corner's joint fit use them), its
// point and direction are the robust line's.
LineFit fitLineHuber(const std::vector<Eigen::Vector2d>& pts, int b, int e) {
  LineFit f = fitLine(pts, b, e);
  std::vector<cv::Point2f> p;
  p.reserve(e - b);
  for (int i = b; i < e; ++i)
    p.emplace_back(static_cast<float>(pts[i].x()), static_cast<float>(pts[i].y()));
  cv::Vec4f line;
  cv::fitLine(p, line, cv::DIST_HUBER, 0.0, 1e-4, 1e-3);
  Eigen::Vector2d dir(line[0], line[1]);
  if (dir.dot(pts[e - 1] - pts[b]) < 0.0) dir = -dir;
  // The robust line through the point on it nearest the least-squares centroid.
  const Eigen::Vector2d on(line[2], line[3]);
  f.mean = on + dir * dir.dot(f.mean - on);
  f.direction = dir.normalized();
  return f;
}

double maxDistance(const std::vector<Eigen::Vector2d>& pts, int b, int e, const LineFit& f) {
  double m = 0.0;
  for (int i = b; i < e; ++i) m = std::max(m, f.distance(pts[i]));
  return m;
}

Eigen::Vector2d perp(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }

// theta wrapped into (-period/2, period/2].
double wrapSymmetric(double theta, double period) {
  double t = std::fmod(theta + 0.5 * period, period);
  if (t <= 0.0) t += period;
  return t - 0.5 * period;
}

}  // namespace

std::string validate(const Scan& scan) {
  if (!std::isfinite(scan.stamp)) return describe("stamp", scan.stamp, "not finite");
  if (!std::isfinite(scan.angle_min)) return describe("angle_min", scan.angle_min, "not finite");
  if (!std::isfinite(scan.angle_max)) return describe("angle_max", scan.angle_max, "not finite");
  if (!std::isfinite(scan.angle_increment))
    return describe("angle_increment", scan.angle_increment, "not finite");
  // Breakpoints, free ends and corner convexity assume counter-clockwise beams; a scanner
  // mounted upside down is flipped before it gets here.
  if (scan.angle_increment <= 0.0)
    return describe("angle_increment", scan.angle_increment,
                    "must be > 0 (counter-clockwise beams)");
  if (!std::isfinite(scan.range_min) || scan.range_min < 0.0)
    return describe("range_min", scan.range_min, "must be finite and >= 0");
  if (!std::isfinite(scan.range_max) || scan.range_max <= scan.range_min)
    return describe("range_max", scan.range_max, "must be finite and > range_min");
  if (!std::isfinite(scan.time_increment) || scan.time_increment < 0.0)
    return describe("time_increment", scan.time_increment, "must be finite and >= 0");
  if (!std::isfinite(scan.scan_time) || scan.scan_time < 0.0)
    return describe("scan_time", scan.scan_time, "must be finite and >= 0");
  if (!scan.sensor_velocity.allFinite()) return "sensor_velocity: not finite";
  if (scan.sensor_motion && !scan.sensor_motion->allFinite()) return "sensor_motion: not finite";
  if (scan.ranges.empty()) return "ranges: empty (no beams)";
  const double span = scan.angle_increment * static_cast<double>(scan.ranges.size() - 1);
  if (span > 2.0 * kPi + 1e-6) {
    std::ostringstream s;
    s << "ranges: " << scan.ranges.size() << " beams of angle_increment " << scan.angle_increment
      << " rad span " << span << " rad, more than one turn (mismatched fields)";
    return s.str();
  }
  // The angles imply (angle_max - angle_min) / angle_increment + 1 beams; rounded, that must be
  // the number of ranges. Half an increment is far above the float32 rounding of the message's
  // fields (about 1e-7 rad; 2e-5 increments on the empty-room bag's Hokuyos) and refuses a scan
  // whose ranges are one beam short or long (truncated, or filled by a driver that counts
  // differently from its own angle fields): which beam is which is then not known.
  const double last_error = scan.angle_min + span - scan.angle_max;
  if (std::abs(last_error) >= 0.5 * scan.angle_increment) {
    std::ostringstream s;
    s << "angle_max = " << scan.angle_max << ": not the angle of the last of the "
      << scan.ranges.size()
      << " ranges (angle_min + angle_increment (n - 1) = " << scan.angle_min + span
      << " rad; angles and ranges disagree)";
    return s.str();
  }
  if (scan.intensities != 0 && scan.intensities != scan.ranges.size()) {
    std::ostringstream s;
    s << "intensities: " << scan.intensities << " values for " << scan.ranges.size()
      << " ranges (must be none or one per range)";
    return s.str();
  }
  return {};
}

std::string BoxTrackerParams::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(length)) return describe("length", length, "must be finite and > 0 [m]");
  if (!positive(width)) return describe("width", width, "must be finite and > 0 [m]");
  if (!std::isfinite(length_tolerance) || length_tolerance < 0.0 ||
      length_tolerance >= 0.5 * length)
    return describe("length_tolerance", length_tolerance, "must be >= 0 and < half the length [m]");
  if (!std::isfinite(width_tolerance) || width_tolerance < 0.0 || width_tolerance >= 0.5 * width)
    return describe("width_tolerance", width_tolerance, "must be >= 0 and < half the width [m]");
  if (!std::isfinite(corner_radius) || corner_radius < 0.0 ||
      corner_radius >= 0.5 * (std::min(length - length_tolerance, width - width_tolerance)))
    return describe("corner_radius", corner_radius,
                    "must be >= 0 and < half the shorter side (less its tolerance) [m]");
  if (!positive(side_tolerance) || side_tolerance >= 0.5 * std::min(length, width))
    return describe("side_tolerance", side_tolerance,
                    "must be > 0 and < half the shorter side [m]");
  if (!positive(corner_angle_tolerance) || corner_angle_tolerance >= kPi / 4)
    return describe("corner_angle_tolerance", corner_angle_tolerance, "must be in (0, pi/4) [rad]");
  if (!positive(outline_tolerance))
    return describe("outline_tolerance", outline_tolerance, "must be > 0 [m]");
  if (!positive(max_fit_rms)) return describe("max_fit_rms", max_fit_rms, "must be > 0 [m]");
  if (!std::isfinite(min_return_fraction) || min_return_fraction < 0.0 || min_return_fraction > 1.0)
    return describe("min_return_fraction", min_return_fraction, "must be in [0, 1]");
  if (!positive(breakpoint_lambda) || breakpoint_lambda >= kPi / 2)
    return describe("breakpoint_lambda", breakpoint_lambda, "must be in (0, pi/2) [rad]");
  if (!std::isfinite(range_sigma) || range_sigma < 0.0)
    return describe("range_sigma", range_sigma, "must be finite and >= 0 [m]");
  if (!positive(split_distance))
    return describe("split_distance", split_distance, "must be > 0 [m]");
  if (min_segment_points < 2)
    return describe("min_segment_points", min_segment_points, "must be >= 2");
  if (!std::isfinite(search_x_min) || !std::isfinite(search_x_max) || search_x_min >= search_x_max)
    return describe("search_x_min", search_x_min, "must be finite and < search_x_max [m]");
  if (!std::isfinite(search_y_min) || !std::isfinite(search_y_max) || search_y_min >= search_y_max)
    return describe("search_y_min", search_y_min, "must be finite and < search_y_max [m]");
  if (!positive(gate_distance)) return describe("gate_distance", gate_distance, "must be > 0 [m]");
  if (!positive(gate_angle)) return describe("gate_angle", gate_angle, "must be > 0 [rad]");
  if (!positive(lost_timeout)) return describe("lost_timeout", lost_timeout, "must be > 0 [s]");
  if (confirm_detections < 1)
    return describe("confirm_detections", confirm_detections, "must be >= 1");
  if (!positive(accel_sigma)) return describe("accel_sigma", accel_sigma, "must be > 0 [m/s^2]");
  if (!positive(angular_accel_sigma))
    return describe("angular_accel_sigma", angular_accel_sigma, "must be > 0 [rad/s^2]");
  if (!positive(measurement_sigma_xy))
    return describe("measurement_sigma_xy", measurement_sigma_xy, "must be > 0 [m]");
  if (!positive(measurement_sigma_theta))
    return describe("measurement_sigma_theta", measurement_sigma_theta, "must be > 0 [rad]");
  if (!(heading_huber >= 0.0 && std::isfinite(heading_huber)))
    return describe("heading_huber", heading_huber, "must be >= 0 [sigmas] (0: off)");
  if (!positive(initial_speed_sigma))
    return describe("initial_speed_sigma", initial_speed_sigma, "must be > 0 [m/s]");
  if (!positive(initial_angular_speed_sigma))
    return describe("initial_angular_speed_sigma", initial_angular_speed_sigma,
                    "must be > 0 [rad/s]");
  return {};
}

const char* toString(TrackStatus status) {
  switch (status) {
    case TrackStatus::SEARCHING:
      return "SEARCHING";
    case TrackStatus::TRACKING:
      return "TRACKING";
    case TrackStatus::LOST:
      return "LOST";
  }
  return "?";
}

Eigen::Vector3d sensorMotion(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const double c = std::cos(from.z()), s = std::sin(from.z());
  const Eigen::Vector2d d = to.head<2>() - from.head<2>();
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y(),
          std::remainder(to.z() - from.z(), 2.0 * kPi)};
}

Eigen::Vector3d sensorVelocity(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                               double interval) {
  if (!(interval > 0.0)) return Eigen::Vector3d::Zero();
  return sensorMotion(from, to) / interval;
}

// --------------------------------------------------------------------------------------
// Segmentation: returns to points, points to clusters (breakpoints), each cluster to line
// segments (split, merge, share the cut points, fit).
// --------------------------------------------------------------------------------------
namespace {

// The valid returns as points and their beams. Each point is in the sensor's frame at its own
// beam's time: the sweep's skew is taken out per box (accept()), so that the checks along the
// beams (free space, occlusion) see the rays as they were cast.
void scanPoints(const Scan& scan, Segmentation& out) {
  const int n = static_cast<int>(scan.ranges.size());
  out.points.reserve(n);
  out.beams.reserve(n);
  // The beams' directions by rotating the first by the increment (two products per beam instead
  // of a sine and a cosine, most of the segmentation's time on 1081 beams); renewed every 64 beams
  // so that rounding cannot add up.
  const double cd = std::cos(scan.angle_increment), sd = std::sin(scan.angle_increment);
  double c = 0.0, sn = 0.0;
  for (int i = 0; i < n; ++i) {
    if (i % 64 == 0) {
      const double a = scan.angle_min + i * scan.angle_increment;
      c = std::cos(a);
      sn = std::sin(a);
    } else {
      const double c_next = c * cd - sn * sd;
      sn = sn * cd + c * sd;
      c = c_next;
    }
    const float r = scan.ranges[i];
    if (!validRange(scan, r)) continue;
    out.points.emplace_back(r * c, r * sn);
    out.beams.push_back(i);
  }
}

// A scan of the whole turn has no edge: an object across its first and last beams is one
// cluster. Start at the widest gap between consecutive returns instead (a breakpoint whatever
// the threshold).
void startAtWidestGap(const Scan& scan, Segmentation& out) {
  const int n = static_cast<int>(scan.ranges.size());
  auto& pts = out.points;
  const int m = static_cast<int>(pts.size());
  const bool full_turn = n * scan.angle_increment >= 2.0 * kPi - 0.5 * scan.angle_increment;
  if (!full_turn || m <= 1) return;
  int seam = 0;
  double widest = (pts[0] - pts[m - 1]).norm();
  for (int j = 1; j < m; ++j) {
    const double d = (pts[j] - pts[j - 1]).norm();
    if (d > widest) widest = d, seam = j;
  }
  std::rotate(pts.begin(), pts.begin() + seam, pts.end());
  std::rotate(out.beams.begin(), out.beams.begin() + seam, out.beams.end());
}

// Breakpoints (Borges & Aldon 2004): consecutive points are one surface unless further apart
// than the distance a surface at incidence lambda would put between them,
// r sin(dphi) / sin(lambda - dphi), plus 3 sigma of range noise. Across k beams without a
// return, k times the one-beam distance: the formula for dphi = k increments grows without
// bound as dphi nears lambda, and would join a box to whatever lies a few dropouts beyond it.
void clusterAtBreakpoints(const Scan& scan, const BoxTrackerParams& params, Segmentation& out) {
  const int n = static_cast<int>(scan.ranges.size());
  const auto& pts = out.points;
  const int m = static_cast<int>(pts.size());
  const double sin_inc = std::sin(scan.angle_increment);
  const double sin_lambda_inc = std::sin(params.breakpoint_lambda - scan.angle_increment);
  int start = 0;
  for (int j = 1; j <= m; ++j) {
    bool brk = (j == m);
    if (!brk) {
      const int steps =
          (out.beams[j] - out.beams[j - 1] + n) % n;  // (across the seam of a full turn)
      const double dphi = steps * scan.angle_increment;
      if (dphi >= params.breakpoint_lambda) {
        brk = true;
      } else {
        const double r = std::min(scan.ranges[out.beams[j]], scan.ranges[out.beams[j - 1]]);
        const double dmax = steps * r * sin_inc / sin_lambda_inc + 3.0 * params.range_sigma;
        brk = (pts[j] - pts[j - 1]).norm() > dmax;
      }
    }
    if (brk) {
      out.clusters.emplace_back(start, j);
      start = j;
    }
  }
}

// Split (iterative end-point fit) of the points [cb, ce): cut at the point furthest from the
// chord while it is further than split_distance. The inclusive piece ends: piece k is
// [cuts[k], cuts[k+1]].
std::vector<int> splitAtFurthest(const std::vector<Eigen::Vector2d>& pts, int cb, int ce,
                                 double split_distance) {
  std::vector<int> cuts{cb};
  std::vector<int> stack{cb, ce - 1};  // pending [b, e] inclusive ranges (as pairs)
  std::vector<int> ends;
  while (!stack.empty()) {
    const int e = stack.back();
    stack.pop_back();
    const int b = stack.back();
    stack.pop_back();
    int k = -1;
    double best = split_distance;
    if (e - b >= 2) {
      const Eigen::Vector2d chord = pts[e] - pts[b];
      const double len = chord.norm();
      for (int i = b + 1; i < e; ++i) {
        const Eigen::Vector2d d = pts[i] - pts[b];
        const double dist =
            len > 0 ? std::abs(chord.x() * d.y() - chord.y() * d.x()) / len : d.norm();
        if (dist > best) {
          best = dist;
          k = i;
        }
      }
    }
    if (k < 0) {
      ends.push_back(e);
    } else {  // right half first on the stack, so the left is done first
      stack.insert(stack.end(), {k, e, b, k});
    }
  }
  std::sort(ends.begin(), ends.end());
  cuts.insert(cuts.end(), ends.begin(), ends.end());
  return cuts;
}

// Merge neighbours whose union is still one line within split_distance (the split may cut a
// straight run at a noisy point).
void mergeCollinear(const std::vector<Eigen::Vector2d>& pts, double split_distance,
                    std::vector<int>& cuts) {
  for (bool merged = true; merged && cuts.size() > 2;) {
    merged = false;
    for (size_t k = 1; k + 1 < cuts.size(); ++k) {
      const LineFit f = fitLine(pts, cuts[k - 1], cuts[k + 1] + 1);
      if (maxDistance(pts, cuts[k - 1], cuts[k + 1] + 1, f) < split_distance) {
        cuts.erase(cuts.begin() + k);
        merged = true;
        break;
      }
    }
  }
}

// The pieces [b, e) between the cuts. Pieces share their cut point; give it to the piece whose
// line it fits better (a corner point counted in both faces would bias both fits).
std::vector<std::pair<int, int>> piecesBetween(const std::vector<Eigen::Vector2d>& pts,
                                               const std::vector<int>& cuts) {
  std::vector<std::pair<int, int>> pieces;  // [b, e)
  for (size_t k = 0; k + 1 < cuts.size(); ++k) pieces.emplace_back(cuts[k], cuts[k + 1] + 1);
  for (size_t k = 0; k + 1 < pieces.size(); ++k) {
    auto& left = pieces[k];
    auto& right = pieces[k + 1];
    const int shared = left.second - 1;
    if (left.second - left.first < 3 || right.second - right.first < 3) {
      ++right.first;  // too short to fit without it: keep it on the left
      continue;
    }
    const LineFit fl = fitLine(pts, left.first, left.second - 1);
    const LineFit fr = fitLine(pts, right.first + 1, right.second);
    if (fl.distance(pts[shared]) <= fr.distance(pts[shared]))
      ++right.first;
    else
      --left.second;
  }
  return pieces;
}

// The line segment of the points [piece.first, piece.second) of cluster `cluster`.
LineSegment fitSegment(const std::vector<Eigen::Vector2d>& pts, const std::pair<int, int>& piece,
                       int cluster) {
  const LineFit f = fitLine(pts, piece.first, piece.second);
  LineSegment s;
  s.direction = f.direction;
  double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
  for (int i = piece.first; i < piece.second; ++i) {
    const double t = f.direction.dot(pts[i] - f.mean);
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
  }
  s.first = f.mean + tmin * f.direction;
  s.last = f.mean + tmax * f.direction;
  s.length = tmax - tmin;
  s.rms = std::sqrt(std::max(f.mse, 0.0));
  s.begin = piece.first;
  s.end = piece.second;
  s.cluster = cluster;
  return s;
}

}  // namespace

Segmentation segmentScan(const Scan& scan, const BoxTrackerParams& params) {
  Segmentation out;
  scanPoints(scan, out);
  startAtWidestGap(scan, out);
  clusterAtBreakpoints(scan, params, out);
  const int min_pts = params.min_segment_points;
  for (int c = 0; c < static_cast<int>(out.clusters.size()); ++c) {
    const int cb = out.clusters[c].first, ce = out.clusters[c].second;
    if (ce - cb < min_pts) continue;
    std::vector<int> cuts = splitAtFurthest(out.points, cb, ce, params.split_distance);
    mergeCollinear(out.points, params.split_distance, cuts);
    for (const auto& piece : piecesBetween(out.points, cuts))
      if (piece.second - piece.first >= min_pts)
        out.segments.push_back(fitSegment(out.points, piece, c));
  }
  return out;
}

// --------------------------------------------------------------------------------------
// Box candidates
// --------------------------------------------------------------------------------------
namespace {

using Vector5d = Eigen::Matrix<double, 5, 1>;
using Matrix5d = Eigen::Matrix<double, 5, 5>;

struct Context {
  const Scan& scan;
  const Segmentation& seg;
  const BoxTrackerParams& p;
  int n = 0;               // beams
  bool full_turn = false;  // the beams go round: the one after the last is the first
};

// The beam `step` beams from i: wrapped in a full-turn scan, -1 past the scan's edge otherwise.
int stepBeam(const Context& cx, int i, int step) {
  const int j = i + step;
  if (j >= 0 && j < cx.n) return j;
  if (!cx.full_turn) return -1;
  return (j % cx.n + cx.n) % cx.n;
}

Eigen::Vector2d beamDirection(const Scan& scan, int i) {
  const double a = scan.angle_min + i * scan.angle_increment;
  return {std::cos(a), std::sin(a)};
}

// Signed distance from u (box frame) to the outline of the rounded rectangle of half sides a, b
// and corner radius r (negative inside), with its gradient in u and its derivatives in a and b.
struct Sdf {
  double d = 0.0;
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  double da = 0.0, db = 0.0;
};

Sdf roundedSdf(const Eigen::Vector2d& u, double a, double b, double r) {
  const double sx = u.x() < 0.0 ? -1.0 : 1.0, sy = u.y() < 0.0 ? -1.0 : 1.0;
  const double qx = std::abs(u.x()) - (a - r), qy = std::abs(u.y()) - (b - r);
  Sdf s;
  if (qx > 0.0 || qy > 0.0) {  // beside a flat part or off a corner (the arcs)
    const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0), n = std::hypot(ox, oy);
    s.d = n - r;
    s.g = Eigen::Vector2d(sx * ox / n, sy * oy / n);
    s.da = -ox / n;
    s.db = -oy / n;
  } else if (qx > qy) {  // inside, nearest the end face
    s.d = qx - r;
    s.g = Eigen::Vector2d(sx, 0.0);
    s.da = -1.0;
  } else {
    s.d = qy - r;
    s.g = Eigen::Vector2d(0.0, sy);
    s.db = -1.0;
  }
  return s;
}

Eigen::Vector2d toBox(const Eigen::Vector2d& p, const Eigen::Vector3d& pose) {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  const Eigen::Vector2d d = p - pose.head<2>();
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

// Does a seen face match a side? The flat part of a rounded side is side - 2 radius; the segment
// also takes the points of the corner arcs near its line, so it shows between that and the whole
// side. Each end lies up to one beam spacing on the face inside the true end: r dphi / sin(angle
// between the ray and the face), that angle no less than the breakpoint angle (a face seen more
// obliquely is not followed); more when beams without a return follow the end (the face may go
// on through them, dark or shiny), but at most what min_return_fraction leaves of the side: the
// scan test then refuses a box that would have to hide more of itself in them.
double endAllowance(const Context& cx, int point, int step, const Eigen::Vector2d& direction,
                    double side) {
  const auto& scan = cx.scan;
  const int beam = cx.seg.beams[point];
  const double r0 = scan.ranges[beam];
  const Eigen::Vector2d ray = cx.seg.points[point].normalized();
  const double sin_incidence = std::max(std::abs(ray.x() * direction.y() - ray.y() * direction.x()),
                                        std::sin(cx.p.breakpoint_lambda));
  const double spacing = r0 * scan.angle_increment / sin_incidence;
  const double hidden_max = (1.0 - cx.p.min_return_fraction) * side;
  int k = 0;
  for (int j = stepBeam(cx, beam, step);
       j >= 0 && k * spacing < hidden_max && !validRange(scan, scan.ranges[j]);
       j = stepBeam(cx, j, step))
    ++k;
  return std::min(spacing + std::min(k * spacing, hidden_max), 0.5 * side + hidden_max);
}

bool lengthMatches(const Context& cx, const LineSegment& s, double side, double side_tolerance) {
  const double allowance = endAllowance(cx, s.begin, -1, s.direction, side) +
                           endAllowance(cx, s.end - 1, +1, s.direction, side);
  const double shortfall =
      cx.p.side_tolerance + side_tolerance + 2.0 * cx.p.corner_radius + allowance;
  return s.length >= side - shortfall && s.length <= side + cx.p.side_tolerance + side_tolerance;
}

// Is the cluster's end free: the next return beyond it is further away than the end point, and
// does not lie on one of the box's face lines (a wall going on behind a gap), or there is none
// within range_max (+inf, REP 117)? Unknown readings (NaN, -inf, below range_min: an error or
// no echo) are looked past, but only as many as the face could hide within side_tolerance: the
// face's end is then known as well as the length test needs it. The scan's edge is not free (the
// box may go on outside the view). *limit: the direction of the free return (its ray passes the
// box), zero for +inf.
bool freeEnd(const Context& cx, int point, int step, const std::vector<LineFit>& faces,
             Eigen::Vector2d* limit) {
  const auto& scan = cx.scan;
  limit->setZero();
  const int beam = cx.seg.beams[point];
  const double r0 = scan.ranges[beam];
  // The beam spacing on the face that ends here (the face line nearest the end point).
  const LineFit* face = &faces.front();
  for (const auto& f : faces)
    if (f.distance(cx.seg.points[point]) < face->distance(cx.seg.points[point])) face = &f;
  const Eigen::Vector2d ray = cx.seg.points[point].normalized();
  const double sin_incidence =
      std::max(std::abs(ray.x() * face->direction.y() - ray.y() * face->direction.x()),
               std::sin(cx.p.breakpoint_lambda));
  const double spacing = r0 * scan.angle_increment / sin_incidence;
  const int skip = static_cast<int>(std::floor(cx.p.side_tolerance / spacing));
  int j = beam;
  for (int k = 0; k <= skip; ++k) {
    j = stepBeam(cx, j, step);
    if (j < 0) return false;
    const float v = scan.ranges[j];
    if (v == std::numeric_limits<float>::infinity() || (std::isfinite(v) && v > scan.range_max))
      return true;
    if (!validRange(scan, v)) continue;
    if (v <= r0) return false;  // occluded by something nearer
    const Eigen::Vector2d u = beamDirection(scan, j);
    const Eigen::Vector2d q = static_cast<double>(v) * u;
    for (const auto& f : faces)
      if (f.distance(q) < cx.p.outline_tolerance) return false;
    *limit = u;
    return true;
  }
  return false;  // unknown beyond: nothing says the face ends there
}

// Entry distance of the ray o + t v (t >= 0) into the rectangle |x| <= a, |y| <= b; +inf if missed.
double slab(const Eigen::Vector2d& o, const Eigen::Vector2d& v, double a, double b) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  const double half[2] = {a, b};
  for (int k = 0; k < 2; ++k) {
    if (std::abs(v(k)) < 1e-12) {
      if (std::abs(o(k)) > half[k]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (-half[k] - o(k)) / v(k), tb = (half[k] - o(k)) / v(k);
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

// Range along the ray at `angle` to the rounded rectangle (pose, half sides a, b, radius r), +inf
// if missed: the first entry into the union of its two cross rectangles and four corner discs.
// In the box frame: the sensor at o, the ray's direction v.
double castBox(const Eigen::Vector2d& o, const Eigen::Vector2d& v, double a, double b, double r) {
  if (r <= 0.0) return slab(o, v, a, b);
  double t = std::min(slab(o, v, a, b - r), slab(o, v, a - r, b));
  for (const double cx : {a - r, r - a})
    for (const double cy : {b - r, r - b}) {
      const Eigen::Vector2d w = o - Eigen::Vector2d(cx, cy);
      const double bq = w.dot(v), disc = bq * bq - (w.squaredNorm() - r * r);
      if (disc < 0.0) continue;
      const double t_in = -bq - std::sqrt(disc);
      if (t_in >= 0.0)
        t = std::min(t, t_in);
      else if (-bq + std::sqrt(disc) >= 0.0)
        t = 0.0;
    }
  return t;
}

// The scan the box would give: no beam may pass through it and return from behind, and most
// beams that hit it and have a return must return there (not from something in front). A beam
// without a return is unknown (a dark or shiny surface gives none): it neither supports nor
// contradicts. The prediction uses the box shrunk by outline_tolerance, so fit errors at its
// edges do not count. This refuses a wall piece seen obliquely and taken for one face: the side
// face that the box would then show is absent (the beams there reach the background).
bool scanAgrees(const Context& cx, BoxCandidate& cand) {
  const auto& scan = cx.scan;
  const double tol = cx.p.outline_tolerance;
  const double a = 0.5 * cand.length - tol, b = 0.5 * cand.width - tol;
  const double r = std::max(cx.p.corner_radius - tol, 0.0);
  if (a <= 0.0 || b <= 0.0) return false;
  // Angular span of the box (it does not contain the sensor: the fit puts it beyond the faces).
  const double bearing = std::atan2(cand.pose.y(), cand.pose.x());
  const double dist = cand.pose.head<2>().norm();
  const double radius = std::hypot(a, b);
  if (dist <= radius) return false;
  const double half_span = std::asin(radius / dist);
  const int first =
      static_cast<int>(std::floor((bearing - half_span - scan.angle_min) / scan.angle_increment));
  const int last =
      static_cast<int>(std::ceil((bearing + half_span - scan.angle_min) / scan.angle_increment));
  int hits = 0, seen = 0, unknown = 0;
  // In the box frame: the sensor, and the first beam's direction, turned by the increment per beam.
  const double c = std::cos(cand.pose.z()), s = std::sin(cand.pose.z());
  const Eigen::Vector2d o(-(c * cand.pose.x() + s * cand.pose.y()),
                          -(-s * cand.pose.x() + c * cand.pose.y()));
  const double a0 = scan.angle_min + first * scan.angle_increment - cand.pose.z();
  Eigen::Vector2d v(std::cos(a0), std::sin(a0));
  const double cd = std::cos(scan.angle_increment), sd = std::sin(scan.angle_increment);
  for (int k = first; k <= last;
       ++k, v = Eigen::Vector2d(v.x() * cd - v.y() * sd, v.y() * cd + v.x() * sd)) {
    int i = k;
    if (i < 0 || i >= cx.n) {
      if (!cx.full_turn) continue;
      i = (i % cx.n + cx.n) % cx.n;
    }
    const double pred = castBox(o, v, a, b, r);
    if (!std::isfinite(pred)) continue;
    const float range = scan.ranges[i];
    if (!validRange(scan, range)) {
      ++unknown;
      continue;
    }
    ++hits;
    if (range > pred + tol) return false;  // through the box
    // On the box, not something in front of it: against the whole box (where the shrunk one is
    // entered far behind a grazing face, its return is still on the box).
    if (range >= pred - 4.0 * tol ||
        range >= castBox(o, v, a + tol, b + tol, cx.p.corner_radius) - 4.0 * tol)
      ++seen;
  }
  // Most of the beams that return must return from the box (else something stands in front), and
  // the box must return at least min_return_fraction of the beams that would hit it: a short
  // fragment amid beams without a return is not a whole face.
  cand.return_fraction = hits > 0 ? static_cast<double>(seen) / (hits + unknown) : 0.0;
  return hits > 0 && seen >= 0.8 * hits && cand.return_fraction >= cx.p.min_return_fraction;
}

// Robust Gauss-Newton fit of the rounded outline to the cluster's points: centre, theta, and the
// size when it has a tolerance (a prior of sigma tolerance / 2 about the nominal size; a known
// size is held by an overwhelming prior). The rays of the free returns beyond the cluster's ends
// passed the box: a box that would cover one is pushed back (one-sided), which bounds the box
// along a face whose ends show no corner arc. Huber weights: a stray point does not drag the fit
// (the outline test refuses clusters with points off the box anyway).
struct OutlineFit {
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();
  double length = 0.0, width = 0.0;
  Matrix5d covariance = Matrix5d::Zero();
  double rms = 0.0;  ///< [m] of the points' distances to the outline
};

OutlineFit fitOutline(const Context& cx, int cb, int ce, const Eigen::Vector3d& start,
                      const std::array<Eigen::Vector2d, 2>& limits) {
  const auto& pts = cx.seg.points;
  const auto& p = cx.p;
  const double sigma = std::max(p.range_sigma, 1e-3);
  const double huber = 2.0 * sigma;
  // Prior information of the size (relative to the points' 1 / sigma^2).
  const double known = 1e12;
  const double info_l =
      p.length_tolerance > 0.0 ? 4.0 / (p.length_tolerance * p.length_tolerance) : known;
  const double info_w =
      p.width_tolerance > 0.0 ? 4.0 / (p.width_tolerance * p.width_tolerance) : known;
  const double min_side = 2.0 * p.corner_radius + 1e-3;
  Vector5d x;
  x << start, p.length, p.width;
  Matrix5d h;
  Vector5d g;
  // Normal equations (h, g) and the robust cost at x.
  auto linearise = [&](const Vector5d& at, bool with_jacobian) {
    double cost = 0.5 * (info_l * (at(3) - p.length) * (at(3) - p.length) +
                         info_w * (at(4) - p.width) * (at(4) - p.width));
    if (with_jacobian) {
      h.setZero();
      g.setZero();
      // Weak priors keep unobservable directions (a sharp box's one face along itself) where the
      // hypothesis put them.
      h.diagonal() << 1e-4, 1e-4, 1e-4, info_l, info_w;
      g(3) = info_l * (at(3) - p.length);
      g(4) = info_w * (at(4) - p.width);
    }
    const Eigen::Vector3d pose = at.head<3>();
    const double c = std::cos(pose.z()), s = std::sin(pose.z());
    const double a = 0.5 * at(3), b = 0.5 * at(4);
    auto add = [&](const Sdf& f, const Eigen::Vector2d& u, const Eigen::Vector2d& grad_c,
                   double weight) {
      Vector5d j;
      j << grad_c, f.g.x() * u.y() - f.g.y() * u.x(), 0.5 * f.da, 0.5 * f.db;
      j /= sigma;
      const double res = f.d / sigma;
      h.noalias() += weight * j * j.transpose();
      g.noalias() += weight * res * j;
    };
    for (int i = cb; i < ce; ++i) {
      const Eigen::Vector2d u = toBox(pts[i], pose);
      const Sdf f = roundedSdf(u, a, b, p.corner_radius);
      const double ad = std::abs(f.d);
      // Huber: quadratic within `huber`, linear beyond.
      cost += ad <= huber ? 0.5 * f.d * f.d / (sigma * sigma)
                          : (huber * ad - 0.5 * huber * huber) / (sigma * sigma);
      if (!with_jacobian) continue;
      const double w = ad <= huber ? 1.0 : huber / ad;
      // d/dc of u = R^T (p - c) is -R^T: the gradient in the world frame, negated.
      const Eigen::Vector2d grad_c(-(c * f.g.x() - s * f.g.y()), -(s * f.g.x() + c * f.g.y()));
      add(f, u, grad_c, w);
    }
    for (const auto& ray : limits) {
      if (ray.isZero()) continue;
      // The ray's point nearest the centre: inside the box, the ray crosses it.
      const double t = ray.dot(pose.head<2>());
      if (t <= 0.0) continue;
      const Eigen::Vector2d u = toBox(t * ray, pose);
      const Sdf f = roundedSdf(u, a, b, p.corner_radius);
      if (f.d >= 0.0) continue;
      cost += 0.5 * f.d * f.d / (sigma * sigma);
      if (!with_jacobian) continue;
      // u = R^T (q(c) - c), q = ray ray^T c: du/dc = R^T (ray ray^T - I).
      const Eigen::Vector2d gw(c * f.g.x() - s * f.g.y(), s * f.g.x() + c * f.g.y());
      add(f, u, ray * ray.dot(gw) - gw, 1.0);
    }
    return cost;
  };
  // Levenberg-Marquardt: a step is taken only if it lowers the cost (the distance function's
  // pieces change under a long step).
  double cost = linearise(x, true);
  double lambda = 1e-3;
  for (int iter = 0; iter < 12; ++iter) {
    Matrix5d damped = h;
    damped.diagonal() *= 1.0 + lambda;
    Vector5d step = -damped.ldlt().solve(g);
    if (!step.allFinite()) break;
    // Converged: a step this small changes nothing that matters (0.01 mm, 1e-5 rad).
    if (step.head<2>().norm() < 1e-5 && std::abs(step(2)) < 1e-5 && step.tail<2>().norm() < 1e-5)
      break;
    Vector5d next = x + step;
    next(3) = std::max(next(3), min_side);
    next(4) = std::max(next(4), min_side);
    const double next_cost = linearise(next, false);
    if (next_cost < cost) {
      x = next;
      const bool done = cost - next_cost < 1e-6 * cost;
      cost = linearise(x, true);
      lambda = std::max(lambda / 4.0, 1e-6);
      if (done) break;
    } else {
      lambda *= 8.0;
      if (lambda > 1e6) break;
    }
  }
  OutlineFit out;
  out.pose = x.head<3>();
  out.length = x(3);
  out.width = x(4);
  double sum = 0.0;
  for (int i = cb; i < ce; ++i) {
    const double d =
        roundedSdf(toBox(pts[i], out.pose), 0.5 * out.length, 0.5 * out.width, p.corner_radius).d;
    sum += d * d;
  }
  out.rms = std::sqrt(sum / std::max(ce - cb, 1));
  out.covariance = h.inverse();
  // The points' scatter about the outline may exceed the range sigma (a rough surface, a model
  // error): the covariance is scaled up, never down.
  out.covariance.topLeftCorner<3, 3>() *= std::max(1.0, out.rms * out.rms / (sigma * sigma));
  if (p.length_tolerance <= 0.0) out.covariance.row(3).setZero(), out.covariance.col(3).setZero();
  if (p.width_tolerance <= 0.0) out.covariance.row(4).setZero(), out.covariance.col(4).setZero();
  return out;
}

// The strict tests, and the fit, common to one- and two-face hypotheses. On success cand holds the
// fitted box.
bool accept(const Context& cx, int cluster, const std::vector<LineFit>& faces, BoxCandidate* cand) {
  const auto [cb, ce] = cx.seg.clusters[cluster];
  std::array<Eigen::Vector2d, 2> limits;
  if (!freeEnd(cx, cb, -1, faces, &limits[0]) || !freeEnd(cx, ce - 1, +1, faces, &limits[1]))
    return false;
  // The outline fit where the faces' line fits are biased or incomplete: a rounded outline (the
  // arcs' points pull the lines inwards) or a size to estimate. For a sharp box of known size the
  // faces' (joint) total least squares is the pose already, and its residual the test; a fit of
  // the whole cluster would also turn the box to take in stray points near its outline.
  const bool refine =
      cx.p.corner_radius > 0.0 || cx.p.length_tolerance > 0.0 || cx.p.width_tolerance > 0.0;
  OutlineFit fit;
  if (refine) {
    // Cheap refusals first: a cluster longer than the largest box's diagonal, or with a point
    // far off the hypothesis' outline (a wall, a cluster going on into other structure), is no
    // box whatever the fit does.
    const double diagonal =
        std::hypot(cx.p.length + cx.p.length_tolerance, cx.p.width + cx.p.width_tolerance);
    if ((cx.seg.points[ce - 1] - cx.seg.points[cb]).norm() >
        diagonal + 2.0 * cx.p.outline_tolerance)
      return false;
    const double a0 = 0.5 * cx.p.length, b0 = 0.5 * cx.p.width;
    for (int i = cb; i < ce; ++i) {
      const Sdf f = roundedSdf(toBox(cx.seg.points[i], cand->pose), a0, b0, cx.p.corner_radius);
      if (std::abs(f.d) >
          3.0 * cx.p.outline_tolerance + cx.p.length_tolerance + cx.p.width_tolerance)
        return false;
    }
    fit = fitOutline(cx, cb, ce, cand->pose, limits);
  } else {
    fit.pose = cand->pose;
    fit.length = cx.p.length;
    fit.width = cx.p.width;
    fit.rms = cand->residual;
  }
  if (fit.rms > cx.p.max_fit_rms) return false;
  const double a = 0.5 * fit.length, b = 0.5 * fit.width;
  for (int i = cb; i < ce; ++i) {
    const Sdf f = roundedSdf(toBox(cx.seg.points[i], fit.pose), a, b, cx.p.corner_radius);
    if (std::abs(f.d) > cx.p.outline_tolerance) return false;
  }
  cand->pose = fit.pose;
  cand->length = fit.length;
  cand->width = fit.width;
  cand->covariance = fit.covariance;
  cand->residual = fit.rms;
  cand->cluster = cluster;
  cand->points = ce - cb;
  double beams = 0.0;  // the cluster's mean beam (counted on from its first, across a seam)
  for (int i = cb; i < ce; ++i) beams += (cx.seg.beams[i] - cx.seg.beams[cb] + cx.n) % cx.n;
  cand->time = cx.scan.stamp + cx.scan.time_increment * (cx.seg.beams[cb] + beams / (ce - cb));
  if (!scanAgrees(cx, *cand)) return false;
  // De-skew: the box was seen from where the sensor was at its beams' time, tau after the stamp:
  // at (v tau, omega tau) in the stamp's frame for a constant twist (first order in omega tau;
  // the box's own beams span a few ms, whose shear is left).
  const Eigen::Vector3d& w = cx.scan.sensor_velocity;
  if (cx.scan.time_increment > 0.0 && !w.isZero()) {
    const double tau = cand->time - cx.scan.stamp, turn = w.z() * tau;
    const double c = std::cos(turn), s = std::sin(turn);
    const Eigen::Vector2d q = cand->pose.head<2>();
    cand->pose.head<2>() =
        Eigen::Vector2d(c * q.x() - s * q.y(), s * q.x() + c * q.y()) + w.head<2>() * tau;
    cand->pose.z() += turn;
  }
  return true;
}

}  // namespace

std::vector<BoxCandidate> findBoxes(const Scan& scan, const Segmentation& seg,
                                    const BoxTrackerParams& p) {
  std::vector<BoxCandidate> out;
  Context cx{scan, seg, p};
  cx.n = static_cast<int>(scan.ranges.size());
  cx.full_turn = cx.n * scan.angle_increment >= 2.0 * kPi - 0.5 * scan.angle_increment;
  const double period = std::abs(p.length - p.width) < 1e-9 ? kPi / 2 : kPi;
  const bool square = period < kPi;
  const auto& pts = seg.points;
  auto faceFit = [&p](const std::vector<Eigen::Vector2d>& q, int b, int e) {
    return p.face_fit == FaceFit::kHuber ? fitLineHuber(q, b, e) : fitLine(q, b, e);
  };
  const int ns = static_cast<int>(seg.segments.size());

  for (int k = 0; k < ns; ++k) {
    const LineSegment& s = seg.segments[k];
    // One face: the centre lies half the other side behind it, away from the sensor.
    for (int option = 0; option < (square ? 1 : 2); ++option) {
      const double side = option == 0 ? p.length : p.width;
      const double side_tol = option == 0 ? p.length_tolerance : p.width_tolerance;
      const double depth = option == 0 ? p.width : p.length;
      if (!lengthMatches(cx, s, side, side_tol)) continue;
      const LineFit f = faceFit(pts, s.begin, s.end);
      Eigen::Vector2d nrm = f.normal();
      if (nrm.dot(f.mean) < 0.0) nrm = -nrm;
      // Along the face: the middle of the cluster's extent (points of a grazing second face, too
      // short for a segment, mark their corner); the fit then moves it to the corner arcs seen.
      const auto [cb, ce] = seg.clusters[s.cluster];
      double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
      for (int i = cb; i < ce; ++i) {
        const double t = f.direction.dot(pts[i]);
        tmin = std::min(tmin, t);
        tmax = std::max(tmax, t);
      }
      const Eigen::Vector2d c =
          nrm * (nrm.dot(f.mean) + 0.5 * depth) + f.direction * (0.5 * (tmin + tmax));
      const double dir =
          std::atan2(f.direction.y(), f.direction.x()) + (option == 0 ? 0.0 : kPi / 2);
      BoxCandidate cand;
      cand.pose = Eigen::Vector3d(c.x(), c.y(), dir);
      cand.faces = 1;
      cand.residual = s.rms;
      if (accept(cx, s.cluster, {f}, &cand)) out.push_back(cand);
    }
    // Two faces: this segment and the next one of the same cluster, at a convex ~90 deg corner.
    if (k + 1 >= ns || seg.segments[k + 1].cluster != s.cluster) continue;
    const LineSegment& t = seg.segments[k + 1];
    if (std::abs(s.direction.dot(t.direction)) > std::sin(p.corner_angle_tolerance)) continue;
    // Joint total least squares with the faces exactly perpendicular: normal n of face s,
    // perp(n) of face t, minimising n' S_s n + perp(n)' S_t perp(n) = n' (S_s + R' S_t R) n.
    const LineFit fs = faceFit(pts, s.begin, s.end), ft = faceFit(pts, t.begin, t.end);
    Eigen::Matrix2d rot;
    rot << 0, -1, 1, 0;
    const Eigen::Matrix2d m = fs.scatter + rot.transpose() * ft.scatter * rot;
    // Its minimiser is the minor axis of the symmetric 2x2 m (closed form). With the Huber fit:
    // the two robust directions averaged, t's turned back by a quarter turn, modulo pi.
    double major = 0.5 * std::atan2(2.0 * m(0, 1), m(0, 0) - m(1, 1));
    if (p.face_fit == FaceFit::kHuber) {
      const double as = std::atan2(fs.direction.y(), fs.direction.x());
      const double at = std::atan2(ft.direction.y(), ft.direction.x()) - kPi / 2;
      major = as + 0.5 * std::remainder(at - as, kPi);
    }
    const Eigen::Vector2d n_s(-std::sin(major), std::cos(major)), n_t = rot * n_s;
    const double cs = n_s.dot(fs.mean), ct = n_t.dot(ft.mean);
    const double residual = std::sqrt(std::max(n_s.dot(m * n_s), 0.0) /
                                      static_cast<double>(s.end - s.begin + t.end - t.begin));
    // The corner of the two face lines (of a rounded box: where its arc's tangents meet):
    // n_s . x = cs, n_t . x = ct, with n_t = rot n_s (orthonormal rows: x = N' c).
    const Eigen::Vector2d corner = cs * n_s + ct * n_t;
    // Directions from the corner along each face, signs from the points.
    Eigen::Vector2d ds = perp(n_s), dt = perp(n_t);
    if (ds.dot(fs.mean - corner) < 0.0) ds = -ds;
    if (dt.dot(ft.mean - corner) < 0.0) dt = -dt;
    // Convex towards the sensor: the sensor is outside both faces (a room corner seen from
    // inside is concave and fails).
    if (corner.dot(ds) <= 0.0 || corner.dot(dt) <= 0.0) continue;
    for (int option = 0; option < (square ? 1 : 2); ++option) {
      const double side_s = option == 0 ? p.length : p.width;
      const double side_t = option == 0 ? p.width : p.length;
      if (!lengthMatches(cx, s, side_s, option == 0 ? p.length_tolerance : p.width_tolerance) ||
          !lengthMatches(cx, t, side_t, option == 0 ? p.width_tolerance : p.length_tolerance))
        continue;
      const Eigen::Vector2d c = corner + 0.5 * side_s * ds + 0.5 * side_t * dt;
      const Eigen::Vector2d len_dir = option == 0 ? ds : dt;
      BoxCandidate cand;
      cand.pose = Eigen::Vector3d(c.x(), c.y(), std::atan2(len_dir.y(), len_dir.x()));
      cand.faces = 2;
      cand.residual = residual;
      LineFit ls = fs, lt = ft;  // the jointly fitted lines, for the free-end test
      ls.mean = corner;
      ls.direction = ds;
      lt.mean = corner;
      lt.direction = dt;
      if (accept(cx, s.cluster, {ls, lt}, &cand)) out.push_back(cand);
    }
  }
  for (auto& c : out) c.pose.z() = wrapSymmetric(c.pose.z(), period);
  // One box per cluster: the one- and two-face readings of one corner (or a face matching both
  // sides) are the same box; two faces fix the pose better, then the reading that leaves fewer of
  // its beams without a return (a face matching the short side is not the long one with half of
  // it unseen), then the smaller residual.
  std::vector<BoxCandidate> best;
  for (const auto& c : out) {
    const auto it = std::find_if(best.begin(), best.end(),
                                 [&](const BoxCandidate& b) { return b.cluster == c.cluster; });
    if (it == best.end()) {
      best.push_back(c);
    } else if (c.faces != it->faces ? c.faces > it->faces
                                    : (std::abs(c.return_fraction - it->return_fraction) > 0.05
                                           ? c.return_fraction > it->return_fraction
                                           : c.residual < it->residual)) {
      *it = c;
    }
  }
  return best;
}

// --------------------------------------------------------------------------------------
// Tracker
// --------------------------------------------------------------------------------------
BoxTracker::BoxTracker(const BoxTrackerParams& params) : params_(params) {
  const std::string problem = params_.validate();
  if (!problem.empty()) throw PerceptionError("BoxTrackerParams: " + problem);
  symmetry_ = std::abs(params_.length - params_.width) < 1e-9 ? kPi / 2 : kPi;
}

void BoxTracker::reset() {
  status_ = TrackStatus::SEARCHING;
  have_time_ = false;
  tracks_.clear();
  reported_ = -1;
}

namespace {

// Tracks held at once: the box and the box-like clutter around it.
constexpr std::size_t kMaxTracks = 8;

// White-acceleration prediction of a constant-velocity filter over dt (either sign).
void predictFilter(Eigen::Vector2d* x, Eigen::Matrix2d* p, double dt, double q) {
  Eigen::Matrix2d f;
  f << 1, dt, 0, 1;
  const double a = std::abs(dt);
  Eigen::Matrix2d qm;
  qm << a * a * a * a / 4, a * a * a / 2, a * a * a / 2, a * a;
  *x = f * *x;
  *p = f * *p * f.transpose() + q * q * qm;
}

}  // namespace

void BoxTracker::predict(Track& t, double dt) const {
  const double q[3] = {params_.accel_sigma, params_.accel_sigma, params_.angular_accel_sigma};
  for (int i = 0; i < 3; ++i) predictFilter(&t.f[i].x, &t.f[i].p, dt, q[i]);
}

void BoxTracker::correct(Track& t, const Eigen::Vector3d& z) const {
  const double r[3] = {params_.measurement_sigma_xy, params_.measurement_sigma_xy,
                       params_.measurement_sigma_theta};
  for (int i = 0; i < 3; ++i) {
    double s = t.f[i].p(0, 0) + r[i] * r[i];
    // The heading's Huber weight w = k sqrt(S) / |nu| beyond k innovation sigmas: the update of a
    // measurement with its variance S / w in place of S (an M-estimator's Kalman step).
    const double nu = std::abs(z(i) - t.f[i].x(0)), bound = params_.heading_huber * std::sqrt(s);
    if (i == 2 && params_.heading_huber > 0.0 && nu > bound) s *= nu / bound;
    const Eigen::Vector2d k = t.f[i].p.col(0) / s;
    t.f[i].x += k * (z(i) - t.f[i].x(0));
    t.f[i].p -= k * t.f[i].p.row(0);
  }
}

void BoxTracker::start(Track& t, const BoxCandidate& c, double stamp) const {
  const double sx = params_.measurement_sigma_xy, st = params_.measurement_sigma_theta;
  const double v[3] = {params_.initial_speed_sigma, params_.initial_speed_sigma,
                       params_.initial_angular_speed_sigma};
  const double s[3] = {sx, sx, st};
  for (int i = 0; i < 3; ++i) {
    t.f[i].x = Eigen::Vector2d(c.pose(i), 0.0);
    t.f[i].p = Eigen::Vector2d(s[i] * s[i], v[i] * v[i]).asDiagonal();
  }
  t.time = c.time;
  const double nominal[2] = {params_.length, params_.width};
  const double tol[2] = {params_.length_tolerance, params_.width_tolerance};
  const double fitted[2] = {c.length, c.width};
  for (int i = 0; i < 2; ++i) {
    t.size[i] = tol[i] > 0.0 ? fitted[i] : nominal[i];
    t.size_var[i] =
        tol[i] > 0.0 ? std::clamp(c.covariance(3 + i, 3 + i), 1e-6, 0.25 * tol[i] * tol[i]) : 0.0;
  }
  t.last_match = stamp;
  t.confirmations = 1;
  t.support = c.points;
  t.confirmed = t.confirmations >= params_.confirm_detections;
}

TrackEstimate BoxTracker::update(const Scan& scan) {
  TrackEstimate est;
  est.stamp = scan.stamp;
  est.error = validate(scan);
  if (!est.error.empty()) {
    est.status = status_;
    return est;
  }
  if (have_time_ && scan.stamp < last_stamp_) reset();
  // The sensor's own motion since the last scan (its twist, taken as constant since then): the
  // tracks are carried into this scan's frame, so that their filters follow the boxes' own motion,
  // not the sensor's (a laser turning at 1 rad/s makes a box 1 m away move at 1 m/s in its frame,
  // and a filter that had to follow that lags by centimetres where the turn reverses).
  const Eigen::Vector3d& w = scan.sensor_velocity;
  if (have_time_ && (scan.sensor_motion || !w.isZero())) {
    const Eigen::Vector3d m =
        scan.sensor_motion ? *scan.sensor_motion : Eigen::Vector3d(w * (scan.stamp - last_stamp_));
    const double ct = std::cos(m.z()), st = std::sin(m.z());
    for (Track& t : tracks_) {
      const Eigen::Vector2d pos = Eigen::Vector2d(t.f[0].x(0), t.f[1].x(0)) - m.head<2>();
      const Eigen::Vector2d vel(t.f[0].x(1), t.f[1].x(1));
      t.f[0].x << ct * pos.x() + st * pos.y(), ct * vel.x() + st * vel.y();
      t.f[1].x << -st * pos.x() + ct * pos.y(), -st * vel.x() + ct * vel.y();
      t.f[2].x(0) -= m.z();
    }
  }
  have_time_ = true;
  last_stamp_ = scan.stamp;

  const Segmentation seg = segmentScan(scan, params_);
  std::vector<BoxCandidate> cands = findBoxes(scan, seg, params_);
  // The search region bounds where a box is looked for: new tracks start only inside it. A
  // confirmed track follows its box out of it (a robot driving round the box it pushes has it
  // beside the laser, less than search_x_min ahead).
  std::vector<bool> outside(cands.size());
  for (std::size_t k = 0; k < cands.size(); ++k) {
    const Eigen::Vector3d& p = cands[k].pose;
    outside[k] = p.x() < params_.search_x_min || p.x() > params_.search_x_max ||
                 p.y() < params_.search_y_min || p.y() > params_.search_y_max;
  }

  // Association: the confirmed and best supported tracks choose first, each its nearest gated
  // candidate (a candidate serves one track).
  std::sort(tracks_.begin(), tracks_.end(), [](const Track& l, const Track& r) {
    return l.confirmed != r.confirmed ? l.confirmed : l.support > r.support;
  });
  std::vector<bool> used(cands.size(), false);
  const double q[3] = {params_.accel_sigma, params_.accel_sigma, params_.angular_accel_sigma};
  const double nominal[2] = {params_.length, params_.width};
  const double tol[2] = {params_.length_tolerance, params_.width_tolerance};
  for (Track& t : tracks_) {
    t.matched = -1;
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d z;
    for (std::size_t k = 0; k < cands.size(); ++k) {
      if (used[k] || (outside[k] && !t.confirmed)) continue;
      const BoxCandidate& c = cands[k];
      Eigen::Vector3d pred;
      double var[3];
      for (int i = 0; i < 3; ++i) {
        Eigen::Vector2d x = t.f[i].x;
        Eigen::Matrix2d p = t.f[i].p;
        predictFilter(&x, &p, c.time - t.time, q[i]);
        pred(i) = x(0);
        var[i] = p(0, 0);
      }
      // theta: the symmetric equivalent nearest the prediction
      Eigen::Vector3d zc = c.pose;
      zc.z() = pred.z() + wrapSymmetric(c.pose.z() - pred.z(), symmetry_);
      const double dpos = (zc.head<2>() - pred.head<2>()).norm();
      const double dang = std::abs(zc.z() - pred.z());
      // The gates widen with the prediction's uncertainty: a fast target (its speed is uncertain
      // at first) or one unseen for a few scans.
      const double gate_pos = params_.gate_distance + 3.0 * std::sqrt(var[0] + var[1]);
      const double gate_ang = params_.gate_angle + 3.0 * std::sqrt(var[2]);
      if (dpos > gate_pos || dang > gate_ang) continue;
      const double score = dpos / gate_pos + dang / gate_ang;
      if (score < best) {
        best = score;
        t.matched = static_cast<int>(k);
        z = zc;
      }
    }
    if (t.matched < 0) {
      t.support *= 0.5;
      continue;
    }
    used[t.matched] = true;
    const BoxCandidate& c = cands[t.matched];
    predict(t, c.time - t.time);
    t.time = c.time;
    correct(t, z);
    // The size: the fit's posterior with its prior (the nominal size) taken out is one scan's
    // measurement, fused into the track's estimate (information form).
    const double fitted[2] = {c.length, c.width};
    for (int i = 0; i < 2; ++i) {
      if (tol[i] <= 0.0) continue;
      const double prior_info = 4.0 / (tol[i] * tol[i]);
      const double info = 1.0 / std::max(c.covariance(3 + i, 3 + i), 1e-12) - prior_info;
      if (info <= 1e-3 * prior_info) continue;  // the data said nothing about it
      const double z_size = (fitted[i] * (info + prior_info) - nominal[i] * prior_info) / info;
      const double fused = 1.0 / t.size_var[i] + info;
      t.size[i] = (t.size[i] / t.size_var[i] + z_size * info) / fused;
      // (1 mm)^2 floor: the scans' errors are not independent (the same surface, the same bias)
      t.size_var[i] = std::max(1.0 / fused, 1e-6);
      t.size[i] = std::clamp(t.size[i], nominal[i] - tol[i], nominal[i] + tol[i]);
    }
    t.last_match = scan.stamp;
    t.support = 0.5 * t.support + c.points;
    if (++t.confirmations >= params_.confirm_detections) t.confirmed = true;
  }
  // Unmatched: a tentative track must be confirmed in consecutive scans; a confirmed one is kept
  // (predicted) until lost_timeout after its last match (1 ns: stamps 0.3 s apart may differ by a
  // rounding error less).
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& t) {
                                 return t.matched < 0 &&
                                        (!t.confirmed ||
                                         scan.stamp - t.last_match >= params_.lost_timeout - 1e-9);
                               }),
                tracks_.end());
  // Candidates no track took start tentative tracks, the best supported first.
  std::vector<std::size_t> fresh;
  for (std::size_t k = 0; k < cands.size(); ++k)
    if (!used[k] && !outside[k]) fresh.push_back(k);
  std::sort(fresh.begin(), fresh.end(), [&](std::size_t l, std::size_t r) {
    return cands[l].points != cands[r].points ? cands[l].points > cands[r].points
                                              : cands[l].residual < cands[r].residual;
  });
  for (const std::size_t k : fresh) {
    if (tracks_.size() >= kMaxTracks) break;
    Track t;
    start(t, cands[k], scan.stamp);
    t.id = next_id_++;
    t.matched = static_cast<int>(k);
    tracks_.push_back(t);
  }

  // The reported track: the confirmed one with the most support; the one reported so far keeps
  // its place unless another has twice its support (no flicker between two near equals).
  const Track* shown = nullptr;
  for (const Track& t : tracks_) {
    if (!t.confirmed) continue;
    if (!shown || t.support > shown->support) shown = &t;
  }
  for (const Track& t : tracks_)
    if (t.confirmed && t.id == reported_ && shown && 2.0 * t.support >= shown->support) shown = &t;

  if (shown) {
    status_ = TrackStatus::TRACKING;
  } else {
    // LOST is said once, at the scan the reported track is given up; then SEARCHING.
    status_ = status_ == TrackStatus::TRACKING ? TrackStatus::LOST : TrackStatus::SEARCHING;
  }
  reported_ = shown ? shown->id : -1;
  est.status = status_;
  // matched: the reported track's candidate, or without one the best supported tentative track's.
  const Track* told = shown;
  if (!told)
    for (const Track& t : tracks_)
      if (t.matched >= 0 && (!told || t.support > told->support)) told = &t;
  est.matched = told && told->matched >= 0;
  if (est.matched) {
    est.residual = cands[told->matched].residual;
    est.faces = cands[told->matched].faces;
  }
  est.has_pose = shown != nullptr;
  if (shown) {
    // The filter is at its last measurement's time (the box's beams); the pose is reported at
    // the scan's stamp.
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector2d x = shown->f[i].x;
      Eigen::Matrix2d p = shown->f[i].p;
      predictFilter(&x, &p, scan.stamp - shown->time, q[i]);
      est.pose(i) = x(0);
      est.velocity(i) = x(1);
      est.covariance(i, i) = p(0, 0);
    }
    est.length = shown->size[0];
    est.width = shown->size[1];
    est.length_sigma = std::sqrt(shown->size_var[0]);
    est.width_sigma = std::sqrt(shown->size_var[1]);
  }
  return est;
}

}  // namespace point_push
