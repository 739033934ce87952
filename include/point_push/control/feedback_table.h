// The online half of the feedback law (thesis ch. 4, Sec. 4.2): optimal pushing angles sampled
// along many near time-optimal plans (table_builder.h), interpolated linearly over a 3-D Delaunay
// triangulation of the box pose (x, y, s * theta) relative to the goal. The triangulation is CGAL's
// (exact predicates, inexact constructions) behind this interface; no CGAL type appears here.
//
// The table file is versioned and checksummed (FeedbackTable::save documents the format); a file
// that is corrupted, truncated, of another version or malformed is refused with a TableError that
// names the file and what is wrong, never half-loaded.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "point_push/mechanics/body.h"
#include "point_push/mechanics/push_task.h"
#include "point_push/util/error.h"

namespace point_push {

/// One sample of the feedback law: at this pose of the box relative to the goal, this angle.
struct TableSample {
  Eigen::Vector3d pose =
      Eigen::Vector3d::Zero();  ///< (x [m], y [m], theta [rad]) in the goal frame
  double phi = 0.0;             ///< [rad] the optimal pushing angle there
};

/// What a table was built for and how; stored in the file. The body and the task define the
/// control problem: a table is run only on the body it was built for (checkBuiltFor), and at its
/// own task's speed and angle limit (the laws and the controller read them from here). The others
/// only describe the build.
struct TableInfo {
  std::string body_description;  ///< the body's canonicalDescription() (in memory: any text)
  PushTask task;  ///< the plans' speed, max_angle and segments (file lines of those names)
  std::string grid_description;  ///< the grid of start poses (TableGrid::describe())
  int plans_solved = 0;
  int plans_failed = 0;
};

/// Default of the scale s [m/rad] that makes theta commensurable with x and y in the
/// triangulation, chosen by measurement (feedback_table_test.cpp,
/// ThetaScale.DefaultIsMeasuredBest): tables of 600 trajectory-shaped plans x 40 samples
/// (feedback_table_synthetic.h), phi fields of the shape tanh(a y + b theta + c x y), RMS
/// interpolation error on 60 held-out trajectories. For the reference field (a, b, c) = (1.5, 1,
/// 0.5) [rad]: s = 0.05: 2.6e-3, 0.1: 1.2e-3, 0.2: 8.0e-4, 0.3: 6.0e-4, 0.5: 4.3e-4,
/// 0.7: 3.9e-4, 1.0: 3.8e-4, 1.5: 3.7e-4, 2.0: 4.0e-4; a theta-dominated field (b = 2.5) prefers s
/// >= 1.5, a y-dominated one (a = 3, b = 0.5) s = 0.2. 0.7 is within 6 % of the best on the
/// reference field, 35 % and 22 % on the others (the smallest worst case; 0.3 is 2.8 times worse on
/// the theta-dominated field). It is also near the spacing ratio of the thesis's grid of starts,
/// 0.1 m / (pi/28 rad) = 0.89 m/rad.
constexpr double kDefaultThetaScale = 0.7;

/// What a table file may hold (FeedbackTable::load refuses anything else, naming the field; the
/// ranges are far wider than any table built here, narrow enough that nothing downstream
/// overflows: a speed or theta_scale of 1e300 made every pose non-finite).
constexpr std::size_t kMaxTableFileBytes = std::size_t{64}
                                           << 20;  ///< [bytes] 75 times config/default.table
constexpr double kMinTableSpeed = 1e-3;            ///< [m/s]
constexpr double kMaxTableSpeed = 10.0;            ///< [m/s]
constexpr int kMaxTableSegments = 200;             ///< the planner's kMaxPlanSegments
constexpr double kMinThetaScale = 1e-3;            ///< [m/rad]
constexpr double kMaxThetaScale = 1e3;             ///< [m/rad]
constexpr double kMaxTableCoordinate = 1e3;        ///< [m] |x|, |y| of every sample
constexpr double kMaxTableHeading = 2 * 3.14159265358979323846;  ///< [rad] |theta| of every sample
/// [rad] by which a sample's |phi| may exceed max_angle: Ipopt relaxes bounds by 1e-8 relative;
/// this forgives that and rounding, and nothing that matters for an angle.
constexpr double kTableAngleSlack = 1e-6;
/// [m] Lookups of a pose with |x|, |y| or |theta_scale * theta| beyond this are refused (NaN): a
/// million metres from the goal no table value means anything, and far enough beyond it the
/// exact predicates' squared distances overflow (GMP then stops the process with SIGFPE).
constexpr double kMaxLookupCoordinate = 1e6;

/// Piecewise-linear interpolant of phi over the Delaunay tetrahedra of the samples.
/// Move-only (the triangulation is not copied; a moved-from table may only be assigned to or
/// destroyed). Lookups are const and safe from many threads at once, each with its own Cursor.
class FeedbackTable {
 public:
  /// Where the previous lookup ended: the walk to the next pose starts from there, which along a
  /// trajectory is a few cells away instead of a walk across the table. Keep one per caller
  /// (thread); a cursor is only a hint, any value (default, from another table) gives the same
  /// answer, only slower.
  class Cursor {
   public:
    Cursor() = default;
    /// Lookups answered in the cursor's own cell, without a walk (tests and benchmarks).
    long reuses() const { return reuses_; }

   private:
    friend class FeedbackTable;
    long cell_ = -1;  ///< index into the table's cell list, -1: none
    long reuses_ = 0;
  };

  struct Lookup {
    double phi = 0.0;     ///< [rad] interpolated pushing angle; NaN for a refused pose (see lookup)
    bool inside = false;  ///< pose inside the samples' convex hull; false: phi is the hull fallback
  };

  /// Builds the triangulation over (x, y, theta_scale * theta). Exact duplicate poses are merged
  /// (their phi averaged). Throws TableError on: no samples, a non-finite number, theta_scale
  /// outside [kMinThetaScale, kMaxThetaScale], a sample with |x| or |y| > kMaxTableCoordinate,
  /// negative plan counts, or fewer than four distinct poses not all in one plane (a degenerate
  /// table cannot interpolate in 3-D). The other ranges (task, phi) are
  /// load()'s: a table in memory may carry any field for tests.
  FeedbackTable(std::vector<TableSample> samples, TableInfo info,
                double theta_scale = kDefaultThetaScale);
  FeedbackTable(FeedbackTable&&) noexcept;
  FeedbackTable& operator=(FeedbackTable&&) noexcept;
  FeedbackTable(const FeedbackTable&) = delete;
  FeedbackTable& operator=(const FeedbackTable&) = delete;
  ~FeedbackTable();

  /// phi at pose (x [m], y [m], theta [rad] relative to the goal; theta is used as given, not
  /// wrapped: express it in the range of the samples). Inside the convex hull: barycentric
  /// (linear) interpolation in the containing tetrahedron, exact at the samples. Outside: the
  /// value at the nearest point of the hull's boundary (in the scaled coordinates), interpolated
  /// linearly on that hull triangle, with inside = false. A pose that is not finite, or has |x|,
  /// |y| or |theta_scale * theta| > kMaxLookupCoordinate, is refused before any geometry: phi =
  /// NaN, inside = false (never thrown: a controller turns the NaN into a stop, see
  /// push_supervisor). cursor (optional) is read as the start of the walk and updated.
  Lookup lookup(const Eigen::Vector3d& pose, Cursor* cursor = nullptr) const;

  /// Writes the table, atomically (a temporary file renamed into place). Text, one item a line:
  ///   POINT_PUSH_TABLE 1
  ///   body_description <text>      (escaped: \\ \n \r \t and \xHH for other control bytes)
  ///   speed <%.17g>
  ///   max_angle <%.17g>
  ///   segments <int>
  ///   grid_description <text>
  ///   plans_solved <int>
  ///   plans_failed <int>
  ///   theta_scale <%.17g>
  ///   samples <count>
  ///   <x> <y> <theta> <phi>        (count lines, %.17g: doubles round-trip exactly)
  ///   checksum fnv1a64 <16 hex digits>   (FNV-1a 64 of every byte before this line)
  /// Throws TableError if the file cannot be written.
  void save(const std::string& path) const;
  /// Reads a file written by save() and rebuilds the triangulation. Throws TableError naming the
  /// file and the problem: missing/unreadable, a directory or not a regular file, larger than
  /// kMaxTableFileBytes, empty, wrong magic, unsupported version, truncated (no checksum line),
  /// checksum mismatch (corrupted), malformed line, or invalid content behind a valid checksum,
  /// naming the field: speed outside [kMinTableSpeed, kMaxTableSpeed], max_angle outside
  /// (0, pi/2), segments outside 1..kMaxTableSegments, theta_scale outside [kMinThetaScale,
  /// kMaxThetaScale], plans_solved < 1, a sample with |x| or |y| > kMaxTableCoordinate, |theta|
  /// > kMaxTableHeading or |phi| > max_angle + kTableAngleSlack.
  static FeedbackTable load(const std::string& path);

  /// Refuses (TableError naming the field body_description, both descriptions and the file) a
  /// table built for another body than `body`: its interpolated angles are another body's optimal
  /// pushes. The task needs no check: whoever runs the table takes its task from info().
  void checkBuiltFor(const Body& body) const;

  const TableInfo& info() const;
  double thetaScale() const;
  /// The samples as given (duplicates included), in order; what save() writes.
  const std::vector<TableSample>& samples() const;
  /// Distinct poses in the triangulation.
  int vertexCount() const;
  /// The file the table was loaded from, empty for a table built in memory.
  const std::string& source() const;

 private:
  struct Impl;
  explicit FeedbackTable(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace point_push
