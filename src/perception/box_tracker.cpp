// Laser box tracker: segmentation, box candidates, track (see box_tracker.h).
#include "point_push/perception/box_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

// Distance from p to the outline of the rectangle (centre c, direction theta, half sides a, b).
double outlineDistance(const Eigen::Vector2d& p, const Eigen::Vector3d& pose, double a, double b) {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  const Eigen::Vector2d d = p - pose.head<2>();
  const double qx = std::abs(c * d.x() + s * d.y()), qy = std::abs(-s * d.x() + c * d.y());
  if (qx <= a && qy <= b) return std::min(a - qx, b - qy);
  return std::hypot(std::max(qx - a, 0.0), std::max(qy - b, 0.0));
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
    return describe("angle_increment", scan.angle_increment, "must be > 0 (counter-clockwise beams)");
  if (!std::isfinite(scan.range_min) || scan.range_min < 0.0)
    return describe("range_min", scan.range_min, "must be finite and >= 0");
  if (!std::isfinite(scan.range_max) || scan.range_max <= scan.range_min)
    return describe("range_max", scan.range_max, "must be finite and > range_min");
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
      << scan.ranges.size() << " ranges (angle_min + angle_increment (n - 1) = "
      << scan.angle_min + span << " rad; angles and ranges disagree)";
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
  if (!positive(side_tolerance) || side_tolerance >= 0.5 * std::min(length, width))
    return describe("side_tolerance", side_tolerance, "must be > 0 and < half the shorter side [m]");
  if (!positive(corner_angle_tolerance) || corner_angle_tolerance >= kPi / 4)
    return describe("corner_angle_tolerance", corner_angle_tolerance, "must be in (0, pi/4) [rad]");
  if (!positive(outline_tolerance)) return describe("outline_tolerance", outline_tolerance, "must be > 0 [m]");
  if (!positive(max_fit_rms)) return describe("max_fit_rms", max_fit_rms, "must be > 0 [m]");
  if (!positive(breakpoint_lambda) || breakpoint_lambda >= kPi / 2)
    return describe("breakpoint_lambda", breakpoint_lambda, "must be in (0, pi/2) [rad]");
  if (!std::isfinite(range_sigma) || range_sigma < 0.0)
    return describe("range_sigma", range_sigma, "must be finite and >= 0 [m]");
  if (!positive(split_distance)) return describe("split_distance", split_distance, "must be > 0 [m]");
  if (min_segment_points < 2)
    return describe("min_segment_points", min_segment_points, "must be >= 2");
  if (!std::isfinite(search_x_min) || !std::isfinite(search_x_max) || search_x_min >= search_x_max)
    return describe("search_x_min", search_x_min, "must be finite and < search_x_max [m]");
  if (!std::isfinite(search_y_min) || !std::isfinite(search_y_max) || search_y_min >= search_y_max)
    return describe("search_y_min", search_y_min, "must be finite and < search_y_max [m]");
  if (!positive(gate_distance)) return describe("gate_distance", gate_distance, "must be > 0 [m]");
  if (!positive(gate_angle)) return describe("gate_angle", gate_angle, "must be > 0 [rad]");
  if (!positive(lost_timeout)) return describe("lost_timeout", lost_timeout, "must be > 0 [s]");
  if (confirm_detections < 1) return describe("confirm_detections", confirm_detections, "must be >= 1");
  if (!positive(accel_sigma)) return describe("accel_sigma", accel_sigma, "must be > 0 [m/s^2]");
  if (!positive(angular_accel_sigma))
    return describe("angular_accel_sigma", angular_accel_sigma, "must be > 0 [rad/s^2]");
  if (!positive(measurement_sigma_xy))
    return describe("measurement_sigma_xy", measurement_sigma_xy, "must be > 0 [m]");
  if (!positive(measurement_sigma_theta))
    return describe("measurement_sigma_theta", measurement_sigma_theta, "must be > 0 [rad]");
  if (!positive(initial_speed_sigma))
    return describe("initial_speed_sigma", initial_speed_sigma, "must be > 0 [m/s]");
  if (!positive(initial_angular_speed_sigma))
    return describe("initial_angular_speed_sigma", initial_angular_speed_sigma, "must be > 0 [rad/s]");
  return {};
}

const char* toString(TrackStatus status) {
  switch (status) {
    case TrackStatus::SEARCHING: return "SEARCHING";
    case TrackStatus::TRACKING: return "TRACKING";
    case TrackStatus::LOST: return "LOST";
  }
  return "?";
}

// --------------------------------------------------------------------------------------
// Segmentation
// --------------------------------------------------------------------------------------
Segmentation segmentScan(const Scan& scan, const BoxTrackerParams& params) {
  Segmentation out;
  const int n = static_cast<int>(scan.ranges.size());
  out.points.reserve(n);
  out.beams.reserve(n);
  for (int i = 0; i < n; ++i) {
    const float r = scan.ranges[i];
    if (!validRange(scan, r)) continue;
    const double a = scan.angle_min + i * scan.angle_increment;
    out.points.emplace_back(r * std::cos(a), r * std::sin(a));
    out.beams.push_back(i);
  }
  const auto& pts = out.points;
  const int m = static_cast<int>(pts.size());

  // Breakpoints (Borges & Aldon 2004): consecutive points are one surface unless further apart
  // than the distance a surface at incidence lambda would put between them,
  // r sin(dphi) / sin(lambda - dphi), plus 3 sigma of range noise. dphi spans skipped beams.
  int start = 0;
  for (int j = 1; j <= m; ++j) {
    bool brk = (j == m);
    if (!brk) {
      const double dphi = (out.beams[j] - out.beams[j - 1]) * scan.angle_increment;
      if (dphi >= params.breakpoint_lambda) {
        brk = true;
      } else {
        const double r = std::min(scan.ranges[out.beams[j]], scan.ranges[out.beams[j - 1]]);
        const double dmax = r * std::sin(dphi) / std::sin(params.breakpoint_lambda - dphi) +
                            3.0 * params.range_sigma;
        brk = (pts[j] - pts[j - 1]).norm() > dmax;
      }
    }
    if (brk) {
      out.clusters.emplace_back(start, j);
      start = j;
    }
  }

  const int min_pts = params.min_segment_points;
  std::vector<int> cuts;   // inclusive piece ends: piece k is [cuts[k], cuts[k+1]]
  std::vector<int> stack;  // pending [b, e] inclusive ranges (as pairs)
  for (int c = 0; c < static_cast<int>(out.clusters.size()); ++c) {
    const int cb = out.clusters[c].first, ce = out.clusters[c].second;
    if (ce - cb < min_pts) continue;
    // Split (iterative end-point fit): cut at the point furthest from the chord while it is
    // further than split_distance.
    cuts.assign({cb});
    stack.assign({cb, ce - 1});
    std::vector<int> ends;
    while (!stack.empty()) {
      const int e = stack.back();
      stack.pop_back();
      const int b = stack.back();
      stack.pop_back();
      int k = -1;
      double best = params.split_distance;
      if (e - b >= 2) {
        const Eigen::Vector2d chord = pts[e] - pts[b];
        const double len = chord.norm();
        for (int i = b + 1; i < e; ++i) {
          const Eigen::Vector2d d = pts[i] - pts[b];
          const double dist = len > 0 ? std::abs(chord.x() * d.y() - chord.y() * d.x()) / len : d.norm();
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
    // Merge neighbours whose union is still one line within split_distance (the split may cut
    // a straight run at a noisy point).
    for (bool merged = true; merged && cuts.size() > 2;) {
      merged = false;
      for (size_t k = 1; k + 1 < cuts.size(); ++k) {
        const LineFit f = fitLine(pts, cuts[k - 1], cuts[k + 1] + 1);
        if (maxDistance(pts, cuts[k - 1], cuts[k + 1] + 1, f) < params.split_distance) {
          cuts.erase(cuts.begin() + k);
          merged = true;
          break;
        }
      }
    }
    // Pieces share their cut point; give it to the piece whose line it fits better (a corner
    // point counted in both faces would bias both fits).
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
    for (const auto& pc : pieces) {
      if (pc.second - pc.first < min_pts) continue;
      const LineFit f = fitLine(pts, pc.first, pc.second);
      LineSegment s;
      s.direction = f.direction;
      double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
      for (int i = pc.first; i < pc.second; ++i) {
        const double t = f.direction.dot(pts[i] - f.mean);
        tmin = std::min(tmin, t);
        tmax = std::max(tmax, t);
      }
      s.first = f.mean + tmin * f.direction;
      s.last = f.mean + tmax * f.direction;
      s.length = tmax - tmin;
      s.rms = std::sqrt(std::max(f.mse, 0.0));
      s.begin = pc.first;
      s.end = pc.second;
      s.cluster = c;
      out.segments.push_back(s);
    }
  }
  return out;
}

// --------------------------------------------------------------------------------------
// Box candidates
// --------------------------------------------------------------------------------------
namespace {

struct Context {
  const Scan& scan;
  const Segmentation& seg;
  const BoxTrackerParams& p;
};

// Does a seen face of this length match a side? Its end points lie up to one beam spacing
// (measured between its two outermost points at each end) inside the true corners.
bool lengthMatches(const Context& cx, const LineSegment& s, double side) {
  const auto& pts = cx.seg.points;
  const double gaps = (pts[s.begin + 1] - pts[s.begin]).norm() + (pts[s.end - 1] - pts[s.end - 2]).norm();
  const double shortfall = cx.p.side_tolerance + std::min(gaps, 0.5 * side);
  return s.length >= side - shortfall && s.length <= side + cx.p.side_tolerance;
}

// Is the cluster's end free: the next beam beyond it has a return further away than the end
// point, or none within range_max (+inf), and that return does not lie on one of the box's face lines (a wall going on
// behind a gap)? The scan's edge is not free (the box may go on outside the view).
bool freeEnd(const Context& cx, int point, int step, const std::vector<LineFit>& faces) {
  const auto& scan = cx.scan;
  const int n = static_cast<int>(scan.ranges.size());
  const double r0 = scan.ranges[cx.seg.beams[point]];
  // The very next beam: an unknown reading (NaN, zero, below range_min) might be the face
  // going on, dark or at a grazing angle.
  const int j = cx.seg.beams[point] + step;
  if (j < 0 || j >= n) return false;
  const float v = scan.ranges[j];
  if (v == std::numeric_limits<float>::infinity() || (std::isfinite(v) && v > scan.range_max)) return true;
  if (!validRange(scan, v)) return false;
  if (v <= r0) return false;  // occluded by something nearer
  const double a = scan.angle_min + j * scan.angle_increment;
  const Eigen::Vector2d q(v * std::cos(a), v * std::sin(a));
  for (const auto& f : faces)
    if (f.distance(q) < cx.p.outline_tolerance) return false;
  return true;
}

// Range along the ray at angle `angle` to the rectangle (pose, half sides a, b), +inf if missed.
double castBox(double angle, const Eigen::Vector3d& pose, double a, double b) {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
  // Slab test in the box frame: origin o, direction v.
  const Eigen::Vector2d o(-(c * pose.x() + s * pose.y()), -(-s * pose.x() + c * pose.y()));
  const Eigen::Vector2d v(c * u.x() + s * u.y(), -s * u.x() + c * u.y());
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

// The scan the box would give: no beam may pass through it (a return behind it, or none), and
// most beams that hit it must have a return there (not unknown, not something in front). The
// prediction uses the box shrunk by outline_tolerance, so fit errors at its edges do not count.
// This refuses a wall piece seen obliquely and taken for one face: the side face that the box
// would then show is absent (the beams there reach the background).
bool scanAgrees(const Context& cx, const BoxCandidate& cand) {
  const auto& scan = cx.scan;
  const double tol = cx.p.outline_tolerance;
  const double a = 0.5 * cx.p.length - tol, b = 0.5 * cx.p.width - tol;
  // Angular span of the box (it does not contain the sensor: the fit puts it beyond the faces).
  const double bearing = std::atan2(cand.pose.y(), cand.pose.x());
  const double dist = cand.pose.head<2>().norm();
  const double radius = std::hypot(a, b);
  if (dist <= radius) return false;
  const double half_span = std::asin(radius / dist);
  const int n = static_cast<int>(scan.ranges.size());
  const int lo = std::max(0, static_cast<int>(std::floor((bearing - half_span - scan.angle_min) / scan.angle_increment)));
  const int hi = std::min(n - 1, static_cast<int>(std::ceil((bearing + half_span - scan.angle_min) / scan.angle_increment)));
  int hits = 0, seen = 0;
  for (int i = lo; i <= hi; ++i) {
    const double pred = castBox(scan.angle_min + i * scan.angle_increment, cand.pose, a, b);
    if (!std::isfinite(pred)) continue;
    ++hits;
    const float r = scan.ranges[i];
    if (r == std::numeric_limits<float>::infinity() || (std::isfinite(r) && r > scan.range_max)) return false;
    if (!validRange(scan, r)) continue;         // unknown
    if (r > pred + tol) return false;            // through the box
    if (r >= pred - 4.0 * tol) ++seen;           // on the box (not something in front of it)
  }
  return hits > 0 && seen >= 0.8 * hits;
}

// The strict tests common to one- and two-face candidates.
bool acceptable(const Context& cx, int cluster, const BoxCandidate& cand, const std::vector<LineFit>& faces) {
  if (cand.residual > cx.p.max_fit_rms) return false;
  const auto [cb, ce] = cx.seg.clusters[cluster];
  const double a = 0.5 * cx.p.length, b = 0.5 * cx.p.width;
  for (int i = cb; i < ce; ++i)
    if (outlineDistance(cx.seg.points[i], cand.pose, a, b) > cx.p.outline_tolerance) return false;
  return freeEnd(cx, cb, -1, faces) && freeEnd(cx, ce - 1, +1, faces) && scanAgrees(cx, cand);
}

}  // namespace

std::vector<BoxCandidate> findBoxes(const Scan& scan, const Segmentation& seg, const BoxTrackerParams& p) {
  std::vector<BoxCandidate> out;
  std::vector<int> cluster_of;  // of each candidate in out
  const Context cx{scan, seg, p};
  const double period = std::abs(p.length - p.width) < 1e-9 ? kPi / 2 : kPi;
  const bool square = period < kPi;
  const auto& pts = seg.points;
  const int ns = static_cast<int>(seg.segments.size());

  for (int k = 0; k < ns; ++k) {
    const LineSegment& s = seg.segments[k];
    // One face: the centre lies half the other side behind it, away from the sensor.
    for (int option = 0; option < (square ? 1 : 2); ++option) {
      const double side = option == 0 ? p.length : p.width;
      const double depth = option == 0 ? p.width : p.length;
      if (!lengthMatches(cx, s, side)) continue;
      const LineFit f = fitLine(pts, s.begin, s.end);
      Eigen::Vector2d nrm = f.normal();
      if (nrm.dot(f.mean) < 0.0) nrm = -nrm;
      // Along the face: the middle of the cluster's extent (points of a grazing second face, too
      // short for a segment, mark their corner).
      const auto [cb, ce] = seg.clusters[s.cluster];
      double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
      for (int i = cb; i < ce; ++i) {
        const double t = f.direction.dot(pts[i]);
        tmin = std::min(tmin, t);
        tmax = std::max(tmax, t);
      }
      const Eigen::Vector2d c = nrm * (nrm.dot(f.mean) + 0.5 * depth) + f.direction * (0.5 * (tmin + tmax));
      const double dir = std::atan2(f.direction.y(), f.direction.x()) + (option == 0 ? 0.0 : kPi / 2);
      BoxCandidate cand;
      cand.pose = Eigen::Vector3d(c.x(), c.y(), wrapSymmetric(dir, period));
      cand.residual = s.rms;
      cand.faces = 1;
      if (acceptable(cx, s.cluster, cand, {f})) {
        out.push_back(cand);
        cluster_of.push_back(s.cluster);
      }
    }
    // Two faces: this segment and the next one of the same cluster, at a convex ~90 deg corner.
    if (k + 1 >= ns || seg.segments[k + 1].cluster != s.cluster) continue;
    const LineSegment& t = seg.segments[k + 1];
    if (std::abs(s.direction.dot(t.direction)) > std::sin(p.corner_angle_tolerance)) continue;
    // Joint total least squares with the faces exactly perpendicular: normal n of face s,
    // perp(n) of face t, minimising n' S_s n + perp(n)' S_t perp(n) = n' (S_s + R' S_t R) n.
    const LineFit fs = fitLine(pts, s.begin, s.end), ft = fitLine(pts, t.begin, t.end);
    Eigen::Matrix2d rot;
    rot << 0, -1, 1, 0;
    const Eigen::Matrix2d m = fs.scatter + rot.transpose() * ft.scatter * rot;
    // Its minimiser is the minor axis of the symmetric 2x2 m (closed form).
    const double major = 0.5 * std::atan2(2.0 * m(0, 1), m(0, 0) - m(1, 1));
    const Eigen::Vector2d n_s(-std::sin(major), std::cos(major)), n_t = rot * n_s;
    const double min_eigenvalue = n_s.dot(m * n_s);
    const double cs = n_s.dot(fs.mean), ct = n_t.dot(ft.mean);
    // The corner: n_s . x = cs, n_t . x = ct, with n_t = rot n_s (orthonormal rows: x = N' c).
    const Eigen::Vector2d corner = cs * n_s + ct * n_t;
    // Directions from the corner along each face, signs from the points.
    Eigen::Vector2d ds = perp(n_s), dt = perp(n_t);
    if (ds.dot(fs.mean - corner) < 0.0) ds = -ds;
    if (dt.dot(ft.mean - corner) < 0.0) dt = -dt;
    // Convex towards the sensor: the sensor is outside both faces (a room corner seen from
    // inside is concave and fails).
    if (corner.dot(ds) <= 0.0 || corner.dot(dt) <= 0.0) continue;
    const double residual =
        std::sqrt(std::max(min_eigenvalue, 0.0) / static_cast<double>(s.end - s.begin + t.end - t.begin));
    for (int option = 0; option < (square ? 1 : 2); ++option) {
      const double side_s = option == 0 ? p.length : p.width;
      const double side_t = option == 0 ? p.width : p.length;
      if (!lengthMatches(cx, s, side_s) || !lengthMatches(cx, t, side_t)) continue;
      const Eigen::Vector2d c = corner + 0.5 * side_s * ds + 0.5 * side_t * dt;
      const Eigen::Vector2d len_dir = option == 0 ? ds : dt;
      BoxCandidate cand;
      cand.pose = Eigen::Vector3d(c.x(), c.y(), wrapSymmetric(std::atan2(len_dir.y(), len_dir.x()), period));
      cand.residual = residual;
      cand.faces = 2;
      LineFit ls = fs, lt = ft;  // the jointly fitted lines, for the free-end test
      ls.mean = corner;
      ls.direction = ds;
      lt.mean = corner;
      lt.direction = dt;
      if (acceptable(cx, s.cluster, cand, {ls, lt})) {
        out.push_back(cand);
        cluster_of.push_back(s.cluster);
      }
    }
  }
  // One box per cluster: the one- and two-face readings of one corner (or a face matching both
  // sides) are the same box; two faces fix the pose better, then the smaller residual.
  std::vector<BoxCandidate> best;
  std::vector<int> best_cluster;
  for (size_t i = 0; i < out.size(); ++i) {
    const auto it = std::find(best_cluster.begin(), best_cluster.end(), cluster_of[i]);
    if (it == best_cluster.end()) {
      best.push_back(out[i]);
      best_cluster.push_back(cluster_of[i]);
      continue;
    }
    BoxCandidate& b = best[it - best_cluster.begin()];
    if (out[i].faces > b.faces || (out[i].faces == b.faces && out[i].residual < b.residual)) b = out[i];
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
  confirmations_ = 0;
}

void BoxTracker::predict(double dt) {
  const double q[3] = {params_.accel_sigma, params_.accel_sigma, params_.angular_accel_sigma};
  Eigen::Matrix2d f;
  f << 1, dt, 0, 1;
  for (int i = 0; i < 3; ++i) {
    Eigen::Matrix2d qm;
    qm << dt * dt * dt * dt / 4, dt * dt * dt / 2, dt * dt * dt / 2, dt * dt;
    f_[i].x = f * f_[i].x;
    f_[i].p = f * f_[i].p * f.transpose() + q[i] * q[i] * qm;
  }
}

void BoxTracker::correct(const Eigen::Vector3d& z) {
  const double r[3] = {params_.measurement_sigma_xy, params_.measurement_sigma_xy,
                       params_.measurement_sigma_theta};
  for (int i = 0; i < 3; ++i) {
    const double s = f_[i].p(0, 0) + r[i] * r[i];
    const Eigen::Vector2d k = f_[i].p.col(0) / s;
    f_[i].x += k * (z(i) - f_[i].x(0));
    f_[i].p -= k * f_[i].p.row(0);
  }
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
  const double dt = have_time_ ? scan.stamp - last_stamp_ : 0.0;
  have_time_ = true;
  last_stamp_ = scan.stamp;

  const Segmentation seg = segmentScan(scan, params_);
  std::vector<BoxCandidate> cands = findBoxes(scan, seg, params_);
  cands.erase(std::remove_if(cands.begin(), cands.end(),
                             [&](const BoxCandidate& c) {
                               return c.pose.x() < params_.search_x_min || c.pose.x() > params_.search_x_max ||
                                      c.pose.y() < params_.search_y_min || c.pose.y() > params_.search_y_max;
                             }),
              cands.end());

  if (status_ == TrackStatus::LOST) status_ = TrackStatus::SEARCHING;  // LOST is said once

  const BoxCandidate* match = nullptr;
  Eigen::Vector3d z;
  if (confirmations_ > 0) {  // a track (confirmed or tentative): predict, gate
    predict(dt);
    const Eigen::Vector3d pred = pose();
    double best = std::numeric_limits<double>::infinity();
    for (const auto& c : cands) {
      // theta: the symmetric equivalent nearest the prediction
      Eigen::Vector3d zc = c.pose;
      zc.z() = pred.z() + wrapSymmetric(c.pose.z() - pred.z(), symmetry_);
      const double dpos = (zc.head<2>() - pred.head<2>()).norm();
      const double dang = std::abs(zc.z() - pred.z());
      if (dpos > params_.gate_distance || dang > params_.gate_angle) continue;
      const double score = dpos / params_.gate_distance + dang / params_.gate_angle;
      if (score < best) {
        best = score;
        match = &c;
        z = zc;
      }
    }
    if (match) {
      correct(z);
      last_match_ = scan.stamp;
      ++confirmations_;
      if (confirmations_ >= params_.confirm_detections) status_ = TrackStatus::TRACKING;
    } else if (status_ == TrackStatus::TRACKING) {
      // (1 ns: stamps 0.3 s apart may differ by a rounding error less)
      if (scan.stamp - last_match_ >= params_.lost_timeout - 1e-9) {
        status_ = TrackStatus::LOST;
        confirmations_ = 0;
      }
    } else {
      confirmations_ = 0;  // a tentative track must be confirmed in consecutive scans
    }
  }
  if (confirmations_ == 0 && status_ == TrackStatus::SEARCHING && !cands.empty()) {
    // A new (tentative) track from the best fitting candidate; two faces fix the pose better.
    match = &*std::min_element(cands.begin(), cands.end(), [](const BoxCandidate& l, const BoxCandidate& r) {
      return (l.faces != r.faces) ? l.faces > r.faces : l.residual < r.residual;
    });
    z = match->pose;
    const double sx = params_.measurement_sigma_xy, st = params_.measurement_sigma_theta;
    const double v[3] = {params_.initial_speed_sigma, params_.initial_speed_sigma,
                         params_.initial_angular_speed_sigma};
    const double s[3] = {sx, sx, st};
    for (int i = 0; i < 3; ++i) {
      f_[i].x = Eigen::Vector2d(z(i), 0.0);
      f_[i].p = Eigen::Vector2d(s[i] * s[i], v[i] * v[i]).asDiagonal();
    }
    last_match_ = scan.stamp;
    confirmations_ = 1;
    if (confirmations_ >= params_.confirm_detections) status_ = TrackStatus::TRACKING;
  }

  est.status = status_;
  est.matched = match != nullptr;
  if (match) {
    est.residual = match->residual;
    est.faces = match->faces;
  }
  est.has_pose = status_ == TrackStatus::TRACKING;
  if (est.has_pose) {
    est.pose = pose();
    est.velocity = Eigen::Vector3d(f_[0].x(1), f_[1].x(1), f_[2].x(1));
    for (int i = 0; i < 3; ++i) est.covariance(i, i) = f_[i].p(0, 0);
  }
  return est;
}

}  // namespace point_push
