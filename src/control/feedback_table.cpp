// The feedback table (thesis Sec. 4.2): CGAL's 3-D Delaunay triangulation of the sampled poses,
// linear interpolation of phi in its tetrahedra, the nearest hull point outside, and the table
// file. The only file that includes CGAL.
#include "point_push/control/feedback_table.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include "point_push/mechanics/pusher.h"
#include "point_push/util/files.h"

namespace point_push {
namespace {

// Exact predicates (the Delaunay and orientation tests are always right, so cospherical grids
// and nearly flat cells cannot corrupt the triangulation), inexact constructions (we construct
// nothing but the hull's closest points, where double precision is plenty).
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<double, K>;  // info: phi [rad]
using DelaunayCellBase = CGAL::Delaunay_triangulation_cell_base_3<K>;
using Cb =
    CGAL::Triangulation_cell_base_with_info_3<long, K, DelaunayCellBase>;  // info: index in cells
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Delaunay = CGAL::Delaunay_triangulation_3<K, Tds>;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using HullPrimitive = CGAL::AABB_triangle_primitive<K, TriangleIterator>;
using HullTree = CGAL::AABB_tree<CGAL::AABB_traits<K, HullPrimitive>>;

constexpr const char* kMagic = "POINT_PUSH_TABLE";
constexpr int kVersion = 1;
constexpr const char* kChecksumKey = "checksum fnv1a64 ";

Eigen::Vector3d toEigen(const Point& p) { return {p.x(), p.y(), p.z()}; }

// FNV-1a, 64 bit: a fixed, dependency-free checksum; it catches flipped bytes and truncation
// (what the file format needs), not deliberate tampering.
uint64_t fnv1a64(const std::string& bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string formatDouble(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Free text on one line: backslash escapes for the backslash, line breaks, tabs and other
// control bytes; everything else (UTF-8 included) as is.
std::string escape(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    switch (c) {
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\x%02x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out;
}

bool unescape(const std::string& s, std::string* out) {
  out->clear();
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '\\') {
      *out += s[i];
      continue;
    }
    if (++i >= s.size()) return false;
    switch (s[i]) {
      case '\\':
        *out += '\\';
        break;
      case 'n':
        *out += '\n';
        break;
      case 'r':
        *out += '\r';
        break;
      case 't':
        *out += '\t';
        break;
      case 'x': {
        if (i + 2 >= s.size()) return false;
        const std::string hex = s.substr(i + 1, 2);
        if (!std::isxdigit(static_cast<unsigned char>(hex[0])) ||
            !std::isxdigit(static_cast<unsigned char>(hex[1])))
          return false;
        *out += static_cast<char>(std::strtol(hex.c_str(), nullptr, 16));
        i += 2;
        break;
      }
      default:
        return false;
    }
  }
  return true;
}

// Barycentric coordinates of p in the tetrahedron v[0..3] from signed volumes (triple products
// relative to v[0]); false when the cell is too flat for double precision to resolve.
bool tetraBarycentric(const std::array<Eigen::Vector3d, 4>& v, const Eigen::Vector3d& p,
                      Eigen::Vector4d* l) {
  const Eigen::Vector3d a = v[1] - v[0], b = v[2] - v[0], c = v[3] - v[0], d = p - v[0];
  const Eigen::Vector3d bc = b.cross(c);
  const double volume = a.dot(bc);
  if (!(std::abs(volume) > 0.0) || !std::isfinite(volume)) return false;
  (*l)(1) = d.dot(bc) / volume;
  (*l)(2) = a.dot(d.cross(c)) / volume;
  (*l)(3) = a.dot(b.cross(d)) / volume;
  (*l)(0) = 1.0 - (*l)(1) - (*l)(2) - (*l)(3);
  return l->allFinite();
}

// Weights made a convex combination: rounding leaves coordinates of a point on a face a few ulp
// below zero; clamping them keeps phi within the cell's values.
Eigen::Vector4d clampWeights(Eigen::Vector4d l) {
  l = l.cwiseMax(0.0);
  const double sum = l.sum();
  return sum > 0.0 ? Eigen::Vector4d(l / sum) : Eigen::Vector4d(0.25, 0.25, 0.25, 0.25);
}

// Barycentric coordinates of a point q (on or next to) the triangle a, b, c, clamped into it
// (Ericson, Real-Time Collision Detection, 3.4); a triangle too thin to resolve gives its
// nearest vertex.
Eigen::Vector3d triangleBarycentric(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c, const Eigen::Vector3d& q) {
  const Eigen::Vector3d v0 = b - a, v1 = c - a, v2 = q - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0),
               d21 = v2.dot(v1);
  const double denom = d00 * d11 - d01 * d01;
  Eigen::Vector3d l;
  if (denom > 0.0) {
    l(1) = (d11 * d20 - d01 * d21) / denom;
    l(2) = (d00 * d21 - d01 * d20) / denom;
    l(0) = 1.0 - l(1) - l(2);
    l = l.cwiseMax(0.0);
    if (l.sum() > 0.0) return l / l.sum();
  }
  const Eigen::Vector3d dist((q - a).squaredNorm(), (q - b).squaredNorm(), (q - c).squaredNorm());
  Eigen::Index best;
  dist.minCoeff(&best);
  return Eigen::Vector3d::Unit(best);
}

std::string describeFile(const std::string& path) { return "feedback table '" + path + "'"; }

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw TableError(describeFile(path) + ": " + what);
}

}  // namespace

struct FeedbackTable::Impl {
  TableInfo info;
  double theta_scale = kDefaultThetaScale;
  std::vector<TableSample> samples;
  std::string source;

  Delaunay dt;
  std::vector<Delaunay::Cell_handle>
      cells;  // all cells (finite and infinite), cell->info() = index
  // The hull's boundary: one triangle per infinite cell (its finite facet), with the phi of its
  // corners, and an AABB tree over them for the exact nearest hull point.
  std::vector<Triangle> hull;
  std::vector<Eigen::Vector3d> hull_phi;
  HullTree hull_tree;

  Point scaled(const Eigen::Vector3d& pose) const {
    return Point(pose.x(), pose.y(), theta_scale * pose.z());
  }

  void build();
  bool interpolateInCell(Delaunay::Cell_handle c, const Eigen::Vector3d& p, bool require_inside,
                         double* phi) const;
  double hullFallback(const Point& p) const;
};

void FeedbackTable::Impl::build() {
  const std::string what = source.empty() ? std::string("feedback table") : describeFile(source);
  if (samples.empty()) throw TableError(what + ": no samples");
  if (!(std::isfinite(theta_scale) && theta_scale >= kMinThetaScale &&
        theta_scale <= kMaxThetaScale))
    throw TableError(what + ": theta_scale must be in [" + formatDouble(kMinThetaScale) + ", " +
                     formatDouble(kMaxThetaScale) + "] m/rad, got " + formatDouble(theta_scale));
  if (!std::isfinite(info.task.speed)) throw TableError(what + ": speed is not finite");
  if (!std::isfinite(info.task.max_angle)) throw TableError(what + ": max_angle is not finite");
  if (info.task.segments < 0 || info.plans_solved < 0 || info.plans_failed < 0)
    throw TableError(what + ": segments, plans_solved and plans_failed must be >= 0");
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i].pose.allFinite() || !std::isfinite(samples[i].phi))
      throw TableError(what + ": sample " + std::to_string(i) + " has a non-finite value");
    // Far beyond any table, and what keeps the hull's squared distances far from overflow.
    if (std::abs(samples[i].pose.x()) > kMaxTableCoordinate ||
        std::abs(samples[i].pose.y()) > kMaxTableCoordinate)
      throw TableError(what + ": sample " + std::to_string(i) + ": x and y must be within +-" +
                       formatDouble(kMaxTableCoordinate) + " m, got (" +
                       formatDouble(samples[i].pose.x()) + ", " +
                       formatDouble(samples[i].pose.y()) + ")");
  }

  // Exact duplicates of the scaled pose merged, phi averaged (plans from different starts all end
  // at the goal; CGAL would keep one of the values, unspecified which).
  std::vector<std::pair<Point, double>> points;
  {
    std::vector<std::pair<std::array<double, 3>, double>> keyed;
    keyed.reserve(samples.size());
    for (const TableSample& s : samples) {
      const Point p = scaled(s.pose);
      keyed.push_back({{p.x(), p.y(), p.z()}, s.phi});
    }
    std::sort(keyed.begin(), keyed.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    points.reserve(keyed.size());
    for (size_t i = 0; i < keyed.size();) {
      size_t j = i;
      double sum = 0.0;
      for (; j < keyed.size() && keyed[j].first == keyed[i].first; ++j) sum += keyed[j].second;
      const auto& k = keyed[i].first;
      points.push_back({Point(k[0], k[1], k[2]), sum / static_cast<double>(j - i)});
      i = j;
    }
  }
  dt.insert(points.begin(), points.end());  // spatially sorted range insertion
  if (dt.dimension() < 3) {
    throw TableError(what + ": degenerate samples: the " + std::to_string(points.size()) +
                     " distinct poses (x, y, s*theta) span only " +
                     std::to_string(std::max(dt.dimension(), 0)) +
                     " dimension(s); a table needs at least four poses not in one plane");
  }

  cells.clear();
  cells.reserve(dt.number_of_cells() + dt.number_of_facets());
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c) {
    c->info() = static_cast<long>(cells.size());
    cells.push_back(c);
  }
  hull.clear();
  hull_phi.clear();
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c) {
    if (!dt.is_infinite(c)) continue;
    const int inf = c->index(dt.infinite_vertex());
    const auto v0 = c->vertex((inf + 1) & 3), v1 = c->vertex((inf + 2) & 3),
               v2 = c->vertex((inf + 3) & 3);
    hull.emplace_back(v0->point(), v1->point(), v2->point());
    hull_phi.emplace_back(v0->info(), v1->info(), v2->info());
  }
  hull_tree.rebuild(hull.begin(), hull.end());
  // Built now, not lazily inside the first (const, possibly concurrent) query.
  hull_tree.accelerate_distance_queries();
}

bool FeedbackTable::Impl::interpolateInCell(Delaunay::Cell_handle c, const Eigen::Vector3d& p,
                                            bool require_inside, double* phi) const {
  std::array<Eigen::Vector3d, 4> v;
  for (int i = 0; i < 4; ++i) v[i] = toEigen(c->vertex(i)->point());
  Eigen::Vector4d l;
  if (!tetraBarycentric(v, p, &l)) {
    if (require_inside) return false;
    // A cell too flat for double precision (exact predicates still call it positive): its
    // nearest corner.
    int best = 0;
    for (int i = 1; i < 4; ++i)
      if ((v[i] - p).squaredNorm() < (v[best] - p).squaredNorm()) best = i;
    *phi = c->vertex(best)->info();
    return true;
  }
  if (require_inside && l.minCoeff() < 0.0) return false;
  l = clampWeights(l);
  *phi = 0.0;
  for (int i = 0; i < 4; ++i) *phi += l(i) * c->vertex(i)->info();
  return true;
}

double FeedbackTable::Impl::hullFallback(const Point& p) const {
  const auto closest = hull_tree.closest_point_and_primitive(p);
  const size_t t = static_cast<size_t>(closest.second - hull.begin());
  const Triangle& tri = hull[t];
  const Eigen::Vector3d l = triangleBarycentric(toEigen(tri.vertex(0)), toEigen(tri.vertex(1)),
                                                toEigen(tri.vertex(2)), toEigen(closest.first));
  return l.dot(hull_phi[t]);
}

FeedbackTable::FeedbackTable(std::vector<TableSample> samples, TableInfo info, double theta_scale)
    : impl_(std::make_unique<Impl>()) {
  impl_->samples = std::move(samples);
  impl_->info = std::move(info);
  impl_->theta_scale = theta_scale;
  impl_->build();
}

FeedbackTable::FeedbackTable(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FeedbackTable::FeedbackTable(FeedbackTable&&) noexcept = default;
FeedbackTable& FeedbackTable::operator=(FeedbackTable&&) noexcept = default;
FeedbackTable::~FeedbackTable() = default;

FeedbackTable::Lookup FeedbackTable::lookup(const Eigen::Vector3d& pose, Cursor* cursor) const {
  const Impl& m = *impl_;
  const Point p = m.scaled(pose);
  const Eigen::Vector3d pe = toEigen(p);
  Lookup out;
  if (!pe.allFinite() || pe.cwiseAbs().maxCoeff() > kMaxLookupCoordinate) {
    // NaN in, NaN out: a caller must not mistake a bad pose for a table value. An absurd finite
    // pose likewise, before CGAL sees it (its exact fallback stops the process on an overflow).
    out.phi = std::numeric_limits<double>::quiet_NaN();
    return out;
  }

  Delaunay::Cell_handle hint;
  if (cursor && cursor->cell_ >= 0 && cursor->cell_ < static_cast<long>(m.cells.size())) {
    hint = m.cells[static_cast<size_t>(cursor->cell_)];
    // Along a trajectory the next pose is most often in the same cell: answer there without a walk.
    if (!m.dt.is_infinite(hint) && m.interpolateInCell(hint, pe, true, &out.phi)) {
      out.inside = true;
      ++cursor->reuses_;
      return out;
    }
  }

  Delaunay::Locate_type lt;
  int li, lj;
  const Delaunay::Cell_handle c = m.dt.locate(p, lt, li, lj, hint);
  if (cursor) cursor->cell_ = c->info();
  if (lt == Delaunay::OUTSIDE_CONVEX_HULL || lt == Delaunay::OUTSIDE_AFFINE_HULL ||
      m.dt.is_infinite(c)) {
    out.phi = m.hullFallback(p);
    out.inside = false;
    return out;
  }
  m.interpolateInCell(c, pe, false, &out.phi);
  out.inside = true;
  return out;
}

void FeedbackTable::save(const std::string& path) const {
  const Impl& m = *impl_;
  std::string body;
  body.reserve(100 * m.samples.size() + 512);
  body += std::string(kMagic) + " " + std::to_string(kVersion) + "\n";
  body += "body_description " + escape(m.info.body_description) + "\n";
  body += "speed " + formatDouble(m.info.task.speed) + "\n";
  body += "max_angle " + formatDouble(m.info.task.max_angle) + "\n";
  body += "segments " + std::to_string(m.info.task.segments) + "\n";
  body += "grid_description " + escape(m.info.grid_description) + "\n";
  body += "plans_solved " + std::to_string(m.info.plans_solved) + "\n";
  body += "plans_failed " + std::to_string(m.info.plans_failed) + "\n";
  body += "theta_scale " + formatDouble(m.theta_scale) + "\n";
  body += "samples " + std::to_string(m.samples.size()) + "\n";
  for (const TableSample& s : m.samples) {
    body += formatDouble(s.pose.x()) + " " + formatDouble(s.pose.y()) + " " +
            formatDouble(s.pose.z()) + " " + formatDouble(s.phi) + "\n";
  }
  char sum[40];
  std::snprintf(sum, sizeof sum, "%016" PRIx64, fnv1a64(body));
  body += std::string(kChecksumKey) + sum + "\n";

  // Written to a temporary beside the target and renamed: a reader never sees half a table.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) fail(path, std::string("cannot write ") + tmp + ": " + std::strerror(errno));
    f.write(body.data(), static_cast<std::streamsize>(body.size()));
    f.close();
    if (!f) {
      std::remove(tmp.c_str());
      fail(path, "write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    fail(path, "cannot rename " + tmp + ": " + why);
  }
}

namespace {

// The lines of a table file after the checks of the whole file; each parse step names its line.
class TableReader {
 public:
  TableReader(std::string path, std::string text)
      : path_(std::move(path)), text_(std::move(text)) {}

  bool next(std::string* line) {
    if (pos_ >= end_) return false;
    const size_t nl = text_.find('\n', pos_);
    const size_t stop = (nl == std::string::npos || nl > end_) ? end_ : nl;
    *line = text_.substr(pos_, stop - pos_);
    pos_ = stop + 1;
    ++line_no_;
    return true;
  }
  void limit(size_t end) { end_ = end; }
  int lineNo() const { return line_no_; }

  [[noreturn]] void malformed(const std::string& what) const {
    fail(path_, "malformed at line " + std::to_string(line_no_) + ": " + what);
  }

  std::string field(const std::string& key) {
    std::string line;
    if (!next(&line)) malformed("expected '" + key + "', found the end of the data");
    const std::string prefix = key + " ";
    if (line.compare(0, prefix.size(), prefix) != 0 && line != key)
      malformed("expected field '" + key + "', found '" + line.substr(0, 40) + "'");
    return line.size() > prefix.size() ? line.substr(prefix.size()) : std::string();
  }
  std::string text(const std::string& key) {
    std::string out;
    if (!unescape(field(key), &out)) malformed("bad escape sequence in '" + key + "'");
    return out;
  }
  double number(const std::string& key) {
    const std::string v = field(key);
    double d;
    if (!parseDouble(v, &d)) malformed("'" + key + "' is not a finite number: '" + v + "'");
    return d;
  }
  long integer(const std::string& key, long lo, long hi) {
    const std::string v = field(key);
    errno = 0;
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || errno != 0 || n < lo || n > hi)
      malformed("'" + key + "' is not an integer in [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "]: '" + v + "'");
    return n;
  }
  TableSample sample(long index) {
    std::string line;
    if (!next(&line))
      malformed("expected sample " + std::to_string(index) + ", found the end of the data");
    std::istringstream in(line);
    std::string tok[4], extra;
    double v[4];
    for (int i = 0; i < 4; ++i) {
      if (!(in >> tok[i]) || !parseDouble(tok[i], &v[i]))
        malformed("sample " + std::to_string(index) + " needs four finite numbers x y theta phi");
    }
    if (in >> extra) malformed("sample " + std::to_string(index) + " has more than four numbers");
    TableSample s;
    s.pose = Eigen::Vector3d(v[0], v[1], v[2]);
    s.phi = v[3];
    return s;
  }

 private:
  static bool parseDouble(const std::string& s, double* out) {
    if (s.empty() || std::isspace(static_cast<unsigned char>(s[0]))) return false;
    errno = 0;
    char* end = nullptr;
    *out = std::strtod(s.c_str(), &end);
    return *end == '\0' && errno != ERANGE && std::isfinite(*out);
  }

  std::string path_;
  std::string text_;
  size_t pos_ = 0;
  size_t end_ = std::string::npos;
  int line_no_ = 0;
};

// A valid checksum only says the file is as written; what was written is checked here, each range
// of the header's documentation (FeedbackTable::load), naming the field.
std::string checkContent(const TableInfo& info, double theta_scale,
                         const std::vector<TableSample>& samples) {
  const auto range = [](const char* field, double v, double lo, double hi, const char* unit) {
    return std::string(field) + " must be in [" + formatDouble(lo) + ", " + formatDouble(hi) +
           "] " + unit + ", got " + formatDouble(v);
  };
  if (!(info.task.speed >= kMinTableSpeed && info.task.speed <= kMaxTableSpeed))
    return range("speed", info.task.speed, kMinTableSpeed, kMaxTableSpeed, "m/s");
  if (!isValidMaxAngle(info.task.max_angle))
    return "max_angle must be in (0, pi/2) rad, got " + formatDouble(info.task.max_angle);
  if (info.task.segments < 1 || info.task.segments > kMaxTableSegments)
    return "segments must be in 1.." + std::to_string(kMaxTableSegments) + ", got " +
           std::to_string(info.task.segments);
  if (info.plans_solved < 1)
    return "plans_solved must be >= 1 (the samples come from solved plans), got 0";
  if (!(theta_scale >= kMinThetaScale && theta_scale <= kMaxThetaScale))
    return range("theta_scale", theta_scale, kMinThetaScale, kMaxThetaScale, "m/rad");
  for (size_t i = 0; i < samples.size(); ++i) {
    const TableSample& s = samples[i];
    const std::string at = "sample " + std::to_string(i) + ": ";
    if (std::abs(s.pose.x()) > kMaxTableCoordinate || std::abs(s.pose.y()) > kMaxTableCoordinate)
      return at + "x and y must be within +-" + formatDouble(kMaxTableCoordinate) + " m, got (" +
             formatDouble(s.pose.x()) + ", " + formatDouble(s.pose.y()) + ")";
    if (std::abs(s.pose.z()) > kMaxTableHeading)
      return at + "theta must be within +-2 pi rad, got " + formatDouble(s.pose.z());
    if (std::abs(s.phi) > info.task.max_angle + kTableAngleSlack)
      return at + "phi " + formatDouble(s.phi) + " rad is beyond the table's max_angle " +
             formatDouble(info.task.max_angle) + " rad";
  }
  return "";
}

}  // namespace

FeedbackTable FeedbackTable::load(const std::string& path) {
  std::string text;
  try {
    text = readFileBounded(path, kMaxTableFileBytes);
  } catch (const FileError& e) {
    // FileError's text starts with the path, describeFile names it already.
    const std::string why = e.what();
    fail(path,
         why.compare(0, path.size() + 2, path + ": ") == 0 ? why.substr(path.size() + 2) : why);
  }
  if (text.empty()) fail(path, "empty file");

  // Magic and version first: a file of another kind or version deserves that message, not
  // "checksum mismatch".
  const size_t first_nl = text.find('\n');
  const std::string first =
      text.substr(0, first_nl == std::string::npos ? std::min<size_t>(text.size(), 64) : first_nl);
  {
    std::istringstream in(first);
    std::string magic, version, extra;
    in >> magic >> version;
    if (magic != kMagic)
      fail(path, "not a feedback table (wrong magic: expected '" + std::string(kMagic) +
                     "', found '" + first.substr(0, 40) + "')");
    if (version != std::to_string(kVersion) || (in >> extra))
      fail(path, "unsupported version '" + version + "' (this build reads version " +
                     std::to_string(kVersion) + ")");
  }

  // The checksum line closes the file; without it the file was cut short.
  if (text.back() != '\n') fail(path, "truncated (no final checksum line)");
  const size_t last_start = text.rfind('\n', text.size() - 2);
  const size_t checksum_at = last_start == std::string::npos ? 0 : last_start + 1;
  const std::string last = text.substr(checksum_at, text.size() - 1 - checksum_at);
  if (last.compare(0, std::strlen(kChecksumKey), kChecksumKey) != 0)
    fail(path, "truncated (no final checksum line)");
  const std::string stored = last.substr(std::strlen(kChecksumKey));
  char computed[40];
  std::snprintf(computed, sizeof computed, "%016" PRIx64, fnv1a64(text.substr(0, checksum_at)));
  if (stored != computed)
    fail(path, "checksum mismatch (file corrupted): stored " + stored + ", computed " + computed);

  TableReader r(path, text);
  r.limit(checksum_at);
  std::string line;
  r.next(&line);  // magic and version, checked above
  TableInfo info;
  info.body_description = r.text("body_description");
  info.task.speed = r.number("speed");
  info.task.max_angle = r.number("max_angle");
  info.task.segments = static_cast<int>(r.integer("segments", 0, 1000000));
  info.grid_description = r.text("grid_description");
  info.plans_solved = static_cast<int>(r.integer("plans_solved", 0, 1000000000));
  info.plans_failed = static_cast<int>(r.integer("plans_failed", 0, 1000000000));
  const double theta_scale = r.number("theta_scale");
  const long count = r.integer("samples", 1, 100000000);
  std::vector<TableSample> samples;
  samples.reserve(static_cast<size_t>(std::min<long>(count, 10000000)));
  for (long i = 0; i < count; ++i) samples.push_back(r.sample(i));
  if (r.next(&line))
    r.malformed("more lines than the " + std::to_string(count) + " samples announced");
  if (const std::string bad = checkContent(info, theta_scale, samples); !bad.empty())
    fail(path, bad);

  // Built completely before a table exists: one that fails to build (degenerate samples) is
  // never returned.
  auto impl = std::make_unique<Impl>();
  impl->samples = std::move(samples);
  impl->info = std::move(info);
  impl->theta_scale = theta_scale;
  impl->source = path;
  impl->build();
  return FeedbackTable(std::move(impl));
}

void FeedbackTable::checkBuiltFor(const Body& body) const {
  const Impl& m = *impl_;
  const std::string what =
      m.source.empty() ? std::string("feedback table") : describeFile(m.source);
  const std::string expected = body.canonicalDescription();
  if (m.info.body_description != expected) {
    throw TableError(what + " was built for another body (field body_description): table '" +
                     m.info.body_description.substr(0, 200) + "', expected '" +
                     expected.substr(0, 200) + "'");
  }
}

const TableInfo& FeedbackTable::info() const { return impl_->info; }
double FeedbackTable::thetaScale() const { return impl_->theta_scale; }
const std::vector<TableSample>& FeedbackTable::samples() const { return impl_->samples; }
int FeedbackTable::vertexCount() const { return static_cast<int>(impl_->dt.number_of_vertices()); }
const std::string& FeedbackTable::source() const { return impl_->source; }

}  // namespace point_push
