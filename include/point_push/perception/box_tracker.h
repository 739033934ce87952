// The laser box tracker (thesis Sec. 2.6: the box pose from a Hokuyo scan), ROS-free: a scan as
// plain data -> range-adaptive breakpoint clusters (Borges & Aldon 2004, as used by Kodagoda et
// al.)
// -> split-and-merge line segments with total-least-squares fits -> box candidates that match a
// known rectangular footprint -> a constant-velocity Kalman track with SEARCHING / TRACKING / LOST.
//
// Frames and units: everything is in the scan frame (x forward, y left, REP 103), [m], [rad], time
// as double seconds (the scan's stamp). The box pose is its centre (x, y) and theta, the direction
// of its `length` side.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "point_push/util/error.h"

namespace point_push {

/// One laser scan, the fields of sensor_msgs/LaserScan the tracker needs. Range values follow
/// REP 117: +inf no return (nothing within range_max), -inf too close, NaN a measurement error;
/// values outside [range_min, range_max] are invalid too (Hokuyo drivers write 0 for no echo).
struct Scan {
  double stamp = 0.0;            ///< [s] time of the scan
  double angle_min = 0.0;        ///< [rad] angle of ranges[0]
  double angle_max = 0.0;        ///< [rad] angle of the last range (only checked, see validate)
  double angle_increment = 0.0;  ///< [rad] between beams, > 0 (counter-clockwise order)
  double range_min = 0.0;        ///< [m]
  double range_max = 0.0;        ///< [m]
  /// [s] time between beams, >= 0: beam i is taken at stamp + i time_increment (0: the beams are
  /// taken as simultaneous). A box's measurement is dated at its own beams' time.
  double time_increment = 0.0;
  double scan_time = 0.0;  ///< [s] time between scans, >= 0 (only checked)
  /// The sensor's own motion during the scan, in the scan frame at `stamp`: (vx [m/s], vy [m/s],
  /// omega [rad/s]), zero if unknown (not in the message: the caller fills it, e.g. from tf). With
  /// time_increment > 0 every beam's point is moved into the frame at the stamp (de-skewed): a
  /// scanner turning at 1 rad/s would otherwise see a box late in a 25 ms sweep 1.4 deg turned.
  Eigen::Vector3d sensor_velocity = Eigen::Vector3d::Zero();
  /// The sensor's pose at this scan's stamp in its frame at the previous scan's stamp (x [m],
  /// y [m], yaw [rad]; sensorMotion()), if the caller knows it (tf): the tracks are carried into
  /// this scan's frame by it, so that their filters follow the boxes' own motion. Without it, by
  /// sensor_velocity times the time since the previous scan (when that is not zero).
  std::optional<Eigen::Vector3d> sensor_motion;
  std::vector<float> ranges;  ///< [m]
  /// Number of intensities the message carried: 0 (the scanner gives none) or one per range. Only
  /// checked (the tracker does not use them): any other count is a malformed message.
  std::size_t intensities = 0;
};

/// The pose `to` in the frame of the pose `from` (x, y, yaw; both in one fixed frame):
/// Scan::sensor_motion from the sensor's poses at two stamps (tf's, the world's).
Eigen::Vector3d sensorMotion(const Eigen::Vector3d& from, const Eigen::Vector3d& to);
/// [m/s, m/s, rad/s] The constant twist that carries a sensor from the pose `from` to the pose
/// `to` in `interval` [s] (sensorMotion / interval, to first order), in the sensor's frame at
/// `from`: Scan::sensor_velocity from two of the sensor's poses. Zero for an interval <= 0.
Eigen::Vector3d sensorVelocity(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                               double interval);

/// A Scan from a sensor_msgs/LaserScan (or anything with its fields), without including ROS: the
/// ROS layer, `point_push track` and the tests share this one copy of the field mapping.
template <class LaserScan>
Scan scanFromMessage(const LaserScan& msg) {
  Scan s;
  s.stamp = msg.header.stamp.toSec();
  s.angle_min = msg.angle_min;
  s.angle_max = msg.angle_max;
  s.angle_increment = msg.angle_increment;
  s.range_min = msg.range_min;
  s.range_max = msg.range_max;
  s.time_increment = msg.time_increment;
  s.scan_time = msg.scan_time;
  s.ranges.assign(msg.ranges.begin(), msg.ranges.end());
  s.intensities = msg.intensities.size();
  return s;
}

/// The reverse: `scan`'s fields into a sensor_msgs/LaserScan (the header, intensities and
/// sensor_velocity, which the message does not carry, are left to the caller).
template <class LaserScan>
void scanToMessage(const Scan& scan, LaserScan* msg) {
  msg->angle_min = static_cast<float>(scan.angle_min);
  msg->angle_max = static_cast<float>(scan.angle_max);
  msg->angle_increment = static_cast<float>(scan.angle_increment);
  msg->time_increment = static_cast<float>(scan.time_increment);
  msg->scan_time = static_cast<float>(scan.scan_time);
  msg->range_min = static_cast<float>(scan.range_min);
  msg->range_max = static_cast<float>(scan.range_max);
  msg->ranges = scan.ranges;
}

/// Empty if the scan can be used; otherwise what is wrong with it (the first problem found): a
/// non-finite stamp or angle field, an increment <= 0, range limits not 0 <= range_min < range_max,
/// no ranges, beams spanning more than one turn, an angle_max that is not the angle of the last
/// range (angle_min + increment (n - 1), to half an increment: the angles and the number of ranges
/// disagree), intensities neither absent nor one per range, a time_increment or scan_time that
/// is not finite and >= 0, or a sensor_velocity that is not finite. Single invalid ranges are not
/// an error: a beam without a return (+-inf, NaN, outside [range_min, range_max]) is unknown,
/// neither surface nor free space.
std::string validate(const Scan& scan);

/// Tracker parameters. Defaults (here and only here) are for a 0.3 m x 0.3 m box and a Hokuyo
/// UTM-30LX / URG class scanner (sigma about 1 cm).
/// How a box hypothesis's faces are fitted to their returns: total least squares (Eigen, closed
/// form; a corner's two faces jointly, exactly perpendicular) or OpenCV's cv::fitLine with a Huber
/// loss (each face robustly on its own; a corner's two directions then averaged to perpendicular).
/// Measured against each other on the real recordings (doc/perception.md): the default won.
enum class FaceFit { kTotalLeastSquares, kHuber };

struct BoxTrackerParams {
  // --- the box
  double length = 0.3;  ///< [m] footprint side along theta (nominal, see length_tolerance)
  double width = 0.3;   ///< [m] the other side
  /// [m] the true length lies within length +- this, >= 0: 0 is a known size; above 0 each track
  /// estimates its length from the data (a prior of sigma tolerance / 2, refined scan by scan).
  double length_tolerance = 0.0;
  double width_tolerance = 0.0;  ///< [m] likewise for the width
  /// [m] radius of the footprint's rounded corners, in [0, half the shorter side): a face of a
  /// rounded box shows its flat part (side - 2 radius) and some of its two arcs, and the fit is
  /// to the rounded outline. 0: a sharp rectangle.
  double corner_radius = 0.0;
  FaceFit face_fit = FaceFit::kTotalLeastSquares;
  /// [m] a seen face may be this much longer or shorter than the side it matches, on top of the
  /// beam spacing at its ends (a face's ends lie up to one beam spacing inside the true corners).
  /// 0.03: on the empty-room bag (box_tracker_test) 0.04 doubled the single-scan false
  /// candidates on one scanner (6.5 % vs 4.4 %) while the synthetic sweep needs far less.
  double side_tolerance = 0.03;
  /// [rad] two faces form a box corner if their angle is 90 deg within this.
  double corner_angle_tolerance = 0.25;
  /// [m] every point of the candidate's cluster must lie this close to the fitted box outline
  /// (it rejects clusters that continue into other structure: walls, door frames, furniture).
  double outline_tolerance = 0.03;
  /// [m] RMS distance of the points to their face lines (or, refined, to the fitted outline) above
  /// which a candidate is refused.
  double max_fit_rms = 0.015;
  /// Of the beams that would hit the box, at least this fraction must return from it, in [0, 1]:
  /// beams without a return are unknown (a dark, shiny or grazing surface gives none; the RC car
  /// of the real recordings misses about 22 % of them), but a short fragment amid them is not a
  /// whole face. 0.5 also bounds how much of a face may hide in them at its ends.
  double min_return_fraction = 0.5;

  // --- segmentation
  /// [rad] Borges-Aldon breakpoint angle lambda: consecutive points further apart than
  /// r sin(dphi) / sin(lambda - dphi) + 3 sigma start a new cluster, i.e. a surface seen at less
  /// than lambda incidence is not followed. 10 deg as in Borges & Aldon.
  double breakpoint_lambda = 10.0 * 3.14159265358979323846 / 180.0;
  double range_sigma = 0.01;  ///< [m] range noise sigma of the scanner (breakpoints use 3 sigma)
  /// [m] split-and-merge: a point further than this from its segment's line splits it (3 sigma).
  double split_distance = 0.03;
  int min_segment_points = 4;  ///< a line segment needs at least this many points

  // --- search region (box centre, scan frame): new tracks start only inside it; a confirmed
  // track follows its box out of it
  double search_x_min = 0.2;   ///< [m]
  double search_x_max = 3.0;   ///< [m]
  double search_y_min = -1.5;  ///< [m]
  double search_y_max = 1.5;   ///< [m]

  // --- track
  /// [m] a candidate further than this plus 3 predicted position sigmas from the prediction is
  /// not the box (the sigmas: a fast or long-unseen track's gate is wider).
  double gate_distance = 0.15;
  double gate_angle =
      0.35;  ///< [rad] nor one whose theta (mod the symmetry) differs more (+ 3 sigma)
  double lost_timeout = 0.3;  ///< [s] without a match: the track is LOST, then SEARCHING again
  /// Consecutive gated detections before a new track is reported (track initiation: one odd
  /// segment in one scan is not a box). 4 (100 ms at 40 Hz, 0.3 s at 12.6 Hz): the gates that
  /// follow targets up to 3 m/s also let static box-like clutter, moving past a moving scanner,
  /// be associated; on the empty-room bag 3 then reported a box in 0.7-1.8 % of the scans per
  /// scanner, 4 in none (box_tracker_test).
  int confirm_detections = 4;
  double accel_sigma = 1.0;               ///< [m/s^2] white-acceleration process noise (x, y)
  double angular_accel_sigma = 3.0;       ///< [rad/s^2] likewise for theta
  double measurement_sigma_xy = 0.01;     ///< [m] std dev of a fitted centre
  double measurement_sigma_theta = 0.02;  ///< [rad] std dev of a fitted theta
  /// [innovation sigmas] a heading measurement further than this from the prediction is weighed
  /// as a Huber loss would weigh it, by this many sigmas over its distance (0: every measurement
  /// in full). 3: a real car seen at close range gives one-face fits 10-36 deg off for a few scans
  /// (its shell is not a rectangle); taken in full they drive the turn rate to 1.5-3 rad/s, on
  /// which the scans without a match coast (doc/perception.md, "Where the heading's tail comes
  /// from").
  double heading_huber = 3.0;
  /// [m/s] velocity std dev of a new track. 1.5: targets up to 3 m/s (2 sigma) are gated from
  /// their second scan on (the gate grows with the predicted covariance, see gate_distance).
  double initial_speed_sigma = 1.5;
  double initial_angular_speed_sigma = 1.0;  ///< [rad/s] likewise for theta

  /// Empty if valid; otherwise names the first bad parameter and why.
  std::string validate() const;
};

/// A straight piece of the scan: total-least-squares line through consecutive points.
struct LineSegment {
  Eigen::Vector2d first = Eigen::Vector2d::Zero();       ///< [m] first point projected on the line
  Eigen::Vector2d last = Eigen::Vector2d::Zero();        ///< [m] last point projected on the line
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  ///< unit, from first to last
  double length = 0.0;  ///< [m] extent of the points along the line
  double rms = 0.0;     ///< [m] RMS orthogonal distance of the points to the line
  int begin = 0;        ///< index of the first point in Segmentation::points
  int end = 0;          ///< one past the last
  int cluster = 0;      ///< index into Segmentation::clusters
};

/// The scan cut into clusters (breakpoints) and line segments (split-and-merge).
struct Segmentation {
  /// [m] valid returns, in beam order (a scan of the whole turn from its widest gap between
  /// returns on: an object across the first and last beams is one cluster)
  std::vector<Eigen::Vector2d> points;
  std::vector<int> beams;  ///< beam index of each point
  /// [begin, end) ranges of points, one per cluster.
  std::vector<std::pair<int, int>> clusters;
  std::vector<LineSegment> segments;  ///< in beam order, with at least min_segment_points each
};

/// Breakpoint clustering and split-and-merge of a scan (which must pass validate()).
Segmentation segmentScan(const Scan& scan, const BoxTrackerParams& params);

/// A box seen in one scan.
struct BoxCandidate {
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();  ///< centre x [m], y [m], theta [rad]
  double residual = 0.0;  ///< [m] RMS distance of the points to the face lines, or to the outline
  int faces = 0;          ///< faces seen: 1 (depth from the size) or 2 (a corner)
  double length = 0.0;    ///< [m] fitted length (the prior's when the data say nothing)
  double width = 0.0;     ///< [m] fitted width
  /// Covariance of (x, y, theta, length, width) from the fit [m^2, rad^2]; the size rows are the
  /// prior's when the size is known (tolerance 0: zero).
  Eigen::Matrix<double, 5, 5> covariance = Eigen::Matrix<double, 5, 5>::Zero();
  double time = 0.0;  ///< [s] when its beams were taken (stamp + time_increment x beam)
  int cluster = -1;   ///< index into Segmentation::clusters
  int points = 0;     ///< returns from it (its cluster's points)
  /// Of the beams that would hit it, the fraction that return from it (the others: no return).
  double return_fraction = 0.0;
};

/// Every box the segmentation supports, whatever the search region (theta in (-pi/2, pi/2], or
/// (-pi/4, pi/4] for a square). Hypotheses from one face or a corner; with a corner radius or a
/// size tolerance each is refined by a robust fit of the rounded outline to the cluster's points,
/// the size free within its tolerance (a sharp box of known size keeps its faces' fit). Strict:
/// each used face matches a side (allowing the corner arcs and the beam spacing at its ends), a
/// corner is convex towards the sensor and near 90 deg, all points of the cluster lie on the
/// outline, the cluster's ends are free (the next return beyond, past beams without a return,
/// is further away: not occluded, not the scan's edge, not continuing along the face's line),
/// and no beam returns from behind the box. Beams without a return are unknown: they neither
/// support nor contradict a box.
std::vector<BoxCandidate> findBoxes(const Scan& scan, const Segmentation& segmentation,
                                    const BoxTrackerParams& params);

enum class TrackStatus { SEARCHING, TRACKING, LOST };
const char* toString(TrackStatus status);

/// What the tracker says after a scan.
struct TrackEstimate {
  double stamp = 0.0;  ///< [s] the scan's stamp
  TrackStatus status = TrackStatus::SEARCHING;
  /// A pose is reported (status TRACKING): measured in this scan, or predicted through a brief
  /// occlusion (matched = false).
  bool has_pose = false;
  bool matched = false;                                  ///< a candidate was matched in this scan
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();        ///< x [m], y [m], theta [rad] (unwrapped)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();    ///< [m/s, m/s, rad/s]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< of pose [m^2, rad^2]
  /// [m] the track's size: estimated (filtered over the scans) when the footprint has a
  /// tolerance, else the footprint's; the pose is the centre of this rectangle.
  double length = 0.0;
  double width = 0.0;
  double length_sigma = 0.0;  ///< [m] their std devs (0: known)
  double width_sigma = 0.0;
  double residual = 0.0;  ///< [m] of the matched candidate
  int faces = 0;          ///< of the matched candidate, 0 if none
  std::string error;      ///< validate(scan)'s message for a refused scan (then no pose)
};

/// Scan-driven tracker of one box. Several hypotheses are tracked at once (the box and box-like
/// clutter); the one reported is the confirmed track with the most support (returns matched
/// over the recent scans), so a piece of clutter that started a track first does not hide the
/// box. Not thread-safe (one per scan stream).
class BoxTracker {
 public:
  /// Throws PerceptionError with params.validate()'s message on bad parameters.
  explicit BoxTracker(const BoxTrackerParams& params);

  /// Processes one scan. A refused scan (validate) gives error set and no pose and leaves the
  /// track untouched. A scan older than the previous one (a bag replayed from the start) resets
  /// the track first.
  TrackEstimate update(const Scan& scan);
  void reset();
  TrackStatus status() const { return status_; }
  const BoxTrackerParams& params() const { return params_; }

 private:
  struct Filter1d {  // constant-velocity Kalman filter of one coordinate
    Eigen::Vector2d x = Eigen::Vector2d::Zero();
    Eigen::Matrix2d p = Eigen::Matrix2d::Zero();
  };
  struct Track {
    Filter1d f[3];
    double time = 0.0;                ///< [s] the time f refers to (its last measurement's beams)
    double size[2] = {0.0, 0.0};      ///< estimated length, width [m]
    double size_var[2] = {0.0, 0.0};  ///< their variances [m^2]
    double last_match = 0.0;          ///< [s] scan stamp of the last match
    int confirmations = 0;            ///< gated detections (confirmed at confirm_detections)
    double support = 0.0;             ///< matched returns, decaying by half every scan unmatched
    bool confirmed = false;
    int id = 0;
    int matched = -1;  ///< index of this scan's candidate, -1 if none
  };
  void predict(Track& t, double dt) const;
  void correct(Track& t, const Eigen::Vector3d& z) const;
  void start(Track& t, const BoxCandidate& c, double stamp) const;

  BoxTrackerParams params_;
  double symmetry_;  ///< [rad] pi/2 for a square footprint, pi otherwise
  TrackStatus status_ = TrackStatus::SEARCHING;
  std::vector<Track> tracks_;
  int reported_ = -1;  ///< id of the track reported last, -1 if none
  int next_id_ = 0;
  bool have_time_ = false;
  double last_stamp_ = 0.0;
};

}  // namespace point_push
