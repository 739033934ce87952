// The feedback table (thesis Sec. 4.2): linear interpolation over the Delaunay triangulation of the
// sampled poses, the cursor hint, the hull fallback, the table file and its refusals, and the
// measurement behind the default theta scale.
#include "point_push/control/feedback_table.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "feedback_table_synthetic.h"
#include "point_push/control/table_builder.h"
#include "table_file_edit.h"

using namespace point_push;

namespace {

TableInfo someInfo() {
  TableInfo info;
  info.body_description = "mass 2 kg\ninertia 0.03\tkg m^2 \\ supports 4";  // escapes round-trip
  info.task.speed = 0.1;
  info.task.max_angle = 1.0;  // >= every phi of the tables below (load refuses |phi| > max_angle)
  info.task.segments = 6;
  info.grid_description = "x -1 m, 20 x 0.1 m, 15 orientations to 1.5708 rad, mirrored, 0.25 s";
  info.plans_solved = 580;
  info.plans_failed = 0;
  return info;
}

// Random poses in [-1, 1]^3 (fixed seed) with phi from f.
template <class F>
std::vector<TableSample> randomSamples(int n, unsigned seed, const F& f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<TableSample> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    out.push_back({p, f(p)});
  }
  return out;
}

// The 3 x 3 x 3 grid on the cube [0, 1]^3 (cospherical points: CGAL's exact predicates and
// symbolic perturbation must cope), phi linear.
double cubeField(const Eigen::Vector3d& p) { return 0.3 * p.x() - 0.2 * p.y() + 0.5 * p.z() + 0.1; }
std::vector<TableSample> cubeSamples() {
  std::vector<TableSample> out;
  for (int i = 0; i <= 2; ++i)
    for (int j = 0; j <= 2; ++j)
      for (int k = 0; k <= 2; ++k) {
        const Eigen::Vector3d p(0.5 * i, 0.5 * j, 0.5 * k);
        out.push_back({p, cubeField(p)});
      }
  return out;
}

// A scratch file in the test's temporary directory, removed at the end of the test.
class TempFile {
 public:
  explicit TempFile(const std::string& name)
      : path_(std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") + "/pp_table_" +
              std::to_string(getpid()) + "_" + name) {}
  ~TempFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }
  std::string read() const {
    std::ifstream f(path_, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
  }
  void write(const std::string& bytes) const {
    std::ofstream f(path_, std::ios::binary | std::ios::trunc);
    f << bytes;
  }

 private:
  std::string path_;
};

// The message of the TableError that f throws ("" if it throws none).
template <class F>
std::string errorOf(const F& f) {
  try {
    f();
  } catch (const TableError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// At the samples the interpolant is the sample's value to 1e-12 (the barycentric weights of a
// vertex are 1 and 0 up to a few ulp; phi is O(1)).
TEST(FeedbackTable, ExactAtTheSamples) {
  const auto f = [](const Eigen::Vector3d& p) { return std::sin(2 * p.x()) + p.y() * p.z(); };
  const std::vector<TableSample> samples = randomSamples(500, 3, f);
  const FeedbackTable table(samples, someInfo(), 0.5);
  EXPECT_EQ(table.vertexCount(), 500);
  for (const TableSample& s : samples) {
    const FeedbackTable::Lookup l = table.lookup(s.pose);
    EXPECT_TRUE(l.inside);
    EXPECT_NEAR(l.phi, s.phi, 1e-12);
  }
}

// A linear field phi = a . (x, y, theta) + b is reproduced everywhere inside the hull to 1e-9
// (linear interpolation is exact for it; what remains is rounding in the weights, ~1e-15, grown
// by the thinnest cells' conditioning). Queries are random points inside the cube, which is the
// hull of the cube grid; on a random cloud, queries are kept where the table says inside.
TEST(FeedbackTable, ReproducesALinearFieldInside) {
  const Eigen::Vector3d a(0.7, -1.3, 0.4);
  const auto f = [&](const Eigen::Vector3d& p) { return a.dot(p) + 0.2; };
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  for (double scale : {0.1, 0.7, 2.0}) {
    SCOPED_TRACE(scale);
    const FeedbackTable table(randomSamples(2000, 5, f), someInfo(), scale);
    int inside = 0;
    for (int i = 0; i < 5000; ++i) {
      const Eigen::Vector3d q(u(rng), u(rng), u(rng));
      const FeedbackTable::Lookup l = table.lookup(q);
      if (!l.inside) continue;
      ++inside;
      EXPECT_NEAR(l.phi, f(q), 1e-9);
    }
    EXPECT_GT(inside, 4000);  // the hull of 2000 random points fills most of the cube
  }
  const FeedbackTable cube(cubeSamples(), someInfo(), 1.0);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d q(unit(rng), unit(rng), unit(rng));
    const FeedbackTable::Lookup l = cube.lookup(q);
    EXPECT_TRUE(l.inside);
    EXPECT_NEAR(l.phi, cubeField(q), 1e-9);
  }
}

// With a cursor the answers are those without, to 1e-12 (the cursor's cell and CGAL's located one
// may differ for a query on a shared face, where the two cells' linear pieces agree up to
// rounding), and the cursor is used: along a trajectory most lookups stay in the previous cell.
TEST(FeedbackTable, CursorGivesTheSameAnswersAndIsUsed) {
  const FeedbackTable table(synthetic::planSamples(200, 40, 1), someInfo());
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> y(-0.9, 0.9), theta(-1.4, 1.4);
  FeedbackTable::Cursor cursor;
  int lookups = 0, outside = 0;
  for (int plan = 0; plan < 20; ++plan) {
    // 400 poses 2.5 mm apart along a held-out trajectory: a controller's queries.
    for (const Eigen::Vector3d& pose : synthetic::trajectory(y(rng), theta(rng), 400)) {
      const FeedbackTable::Lookup hinted = table.lookup(pose, &cursor);
      const FeedbackTable::Lookup plain = table.lookup(pose);
      EXPECT_EQ(hinted.inside, plain.inside);
      EXPECT_NEAR(hinted.phi, plain.phi, 1e-12);
      ++lookups;
      outside += !plain.inside;
    }
  }
  EXPECT_LT(outside, lookups / 20);
  EXPECT_GT(cursor.reuses(), lookups / 4) << "lookups answered in the cursor's cell";
  // A cursor is only a hint: one from another table (an out-of-range cell) still gives the answer.
  const FeedbackTable small(cubeSamples(), someInfo(), 1.0);
  const Eigen::Vector3d q(0.3, 0.2, 0.6);
  EXPECT_NEAR(small.lookup(q, &cursor).phi, cubeField(q), 1e-12);
}

// Outside the hull: inside == false and phi is the value at the nearest hull point, to 1e-12. On
// the cube [0, 1]^3 (scale 1, so scaled = unscaled coordinates) the nearest point is the query
// clamped into the cube, and phi there is the linear field's value.
TEST(FeedbackTable, OutsideTheHullTakesTheNearestHullPoint) {
  const FeedbackTable table(cubeSamples(), someInfo(), 1.0);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 2.0);
  FeedbackTable::Cursor cursor;
  int outside = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d q(u(rng), u(rng), u(rng));
    const Eigen::Vector3d nearest = q.cwiseMax(0.0).cwiseMin(1.0);
    if (nearest == q) continue;
    ++outside;
    for (FeedbackTable::Cursor* c : {static_cast<FeedbackTable::Cursor*>(nullptr), &cursor}) {
      const FeedbackTable::Lookup l = table.lookup(q, c);
      EXPECT_FALSE(l.inside) << q.transpose();
      EXPECT_NEAR(l.phi, cubeField(nearest), 1e-12) << q.transpose();
    }
  }
  EXPECT_GT(outside, 1500);
  // A pose just outside a face: the value on the face, continuous with the inside.
  const FeedbackTable::Lookup l = table.lookup({0.4, 0.3, 1.0 + 1e-9});
  EXPECT_FALSE(l.inside);
  EXPECT_NEAR(l.phi, cubeField({0.4, 0.3, 1.0}), 1e-12);
  // The scale applies to the distance: theta beyond the hull by 1 rad at s = 0.5 is 0.5 away.
  const FeedbackTable scaled(cubeSamples(), someInfo(), 0.5);
  EXPECT_FALSE(scaled.lookup({0.5, 0.5, 3.0}).inside);
  EXPECT_NEAR(scaled.lookup({0.5, 0.5, 3.0}).phi, cubeField({0.5, 0.5, 1.0}), 1e-12);
}

// Duplicate poses are merged (phi averaged), not a crash; coplanar, collinear or too few poses
// are refused at build with a message saying "degenerate"; non-finite numbers and a bad scale
// are refused too.
TEST(FeedbackTable, DuplicatesMergedDegenerateInputRefused) {
  std::vector<TableSample> samples = cubeSamples();
  samples.push_back({Eigen::Vector3d(0.5, 0.5, 0.5), cubeField({0.5, 0.5, 0.5}) + 0.2});
  samples.push_back({Eigen::Vector3d(0.5, 0.5, 0.5), cubeField({0.5, 0.5, 0.5}) - 0.2});
  samples.push_back(samples.front());
  const FeedbackTable table(samples, someInfo(), 1.0);
  EXPECT_EQ(table.vertexCount(), 27);
  EXPECT_NEAR(table.lookup({0.5, 0.5, 0.5}).phi, cubeField({0.5, 0.5, 0.5}), 1e-12);
  EXPECT_EQ(table.samples().size(), samples.size());  // kept as given, for save()

  std::vector<TableSample> plane;  // theta = 0 everywhere: every pose in one plane
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) plane.push_back({Eigen::Vector3d(0.1 * i, 0.1 * j, 0.0), 0.1});
  EXPECT_NE(errorOf([&] { (void)FeedbackTable(plane, someInfo()); }).find("degenerate"),
            std::string::npos);
  std::vector<TableSample> line;
  for (int i = 0; i < 5; ++i) line.push_back({Eigen::Vector3d(0.1 * i, 0.2 * i, 0.3 * i), 0.1});
  EXPECT_NE(errorOf([&] { (void)FeedbackTable(line, someInfo()); }).find("degenerate"),
            std::string::npos);
  const std::vector<TableSample> same(10, TableSample{Eigen::Vector3d(1, 2, 3), 0.1});
  EXPECT_NE(errorOf([&] { (void)FeedbackTable(same, someInfo()); }).find("degenerate"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { (void)FeedbackTable({}, someInfo()); }).find("no samples"),
            std::string::npos);

  std::vector<TableSample> nan = cubeSamples();
  nan[3].phi = std::nan("");
  EXPECT_NE(errorOf([&] { (void)FeedbackTable(nan, someInfo()); }).find("non-finite"),
            std::string::npos);
  EXPECT_NE(
      errorOf([&] { (void)FeedbackTable(cubeSamples(), someInfo(), 0.0); }).find("theta_scale"),
      std::string::npos);
  // A NaN pose looks nothing up.
  EXPECT_TRUE(std::isnan(table.lookup({std::nan(""), 0.0, 0.0}).phi));
}

// save then load gives the same samples, info and scale bit for bit (%.17g round-trips doubles),
// hence the same lookups exactly; the loaded table knows its file.
TEST(FeedbackTable, SaveLoadRoundTripIsExact) {
  const TempFile file("roundtrip.table");
  std::vector<TableSample> samples = synthetic::planSamples(50, 40, 3);
  samples[7].phi = 1.0 / 3.0;  // a double with no short decimal form
  samples[8].pose.x() = -1e-300;
  const FeedbackTable table(samples, someInfo(), 0.37);
  table.save(file.path());
  const FeedbackTable loaded = FeedbackTable::load(file.path());
  EXPECT_EQ(loaded.source(), file.path());
  EXPECT_EQ(loaded.thetaScale(), 0.37);
  const TableInfo a = table.info(), b = loaded.info();
  EXPECT_EQ(b.body_description, a.body_description);
  EXPECT_EQ(b.task.speed, a.task.speed);
  EXPECT_EQ(b.task.max_angle, a.task.max_angle);
  EXPECT_EQ(b.task.segments, a.task.segments);
  EXPECT_EQ(b.grid_description, a.grid_description);
  EXPECT_EQ(b.plans_solved, a.plans_solved);
  EXPECT_EQ(b.plans_failed, a.plans_failed);
  ASSERT_EQ(loaded.samples().size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(loaded.samples()[i].pose, samples[i].pose);
    EXPECT_EQ(loaded.samples()[i].phi, samples[i].phi);
  }
  for (const TableSample& s : synthetic::planSamples(10, 40, 4, 0.5)) {
    EXPECT_EQ(loaded.lookup(s.pose).phi, table.lookup(s.pose).phi);
  }
  // Saving the loaded table writes the same bytes.
  const TempFile again("roundtrip2.table");
  loaded.save(again.path());
  EXPECT_EQ(again.read(), file.read());
}

// Every damaged file is refused with a TableError naming the file and a telling word, and nothing
// is returned.
TEST(FeedbackTable, DamagedFilesAreRefused) {
  const TempFile good("good.table"), bad("bad.table");
  FeedbackTable(cubeSamples(), someInfo(), 1.0).save(good.path());
  const std::string bytes = good.read();
  const auto refusal = [&](const std::string& content) {
    bad.write(content);
    const std::string e = errorOf([&] { FeedbackTable::load(bad.path()); });
    EXPECT_NE(e.find(bad.path()), std::string::npos) << e;
    return e;
  };
  const auto contains = [](const std::string& text, const std::string& word) {
    return text.find(word) != std::string::npos;
  };

  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x01;  // a sample digit
  EXPECT_PRED2(contains, refusal(flipped), "checksum");
  EXPECT_PRED2(contains, refusal(bytes.substr(0, bytes.size() / 2)), "truncated");
  EXPECT_PRED2(contains, refusal(bytes.substr(0, bytes.size() - 1)), "truncated");
  EXPECT_PRED2(contains, refusal("NOT_A_TABLE 1\n" + bytes.substr(bytes.find('\n') + 1)), "magic");
  EXPECT_PRED2(contains, refusal("POINT_PUSH_TABLE 2\n" + bytes.substr(bytes.find('\n') + 1)),
               "version");
  EXPECT_PRED2(contains, refusal(""), "empty");
  EXPECT_PRED2(contains, refusal("\x89PNG\r\n\x1a\n"), "magic");

  // Malformed but correctly checksummed (a writer's bug, not corruption): named by line.
  const auto resum = [](const std::string& body) {
    uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a 64, as the format says
    for (unsigned char c : body) h = (h ^ c) * 0x100000001b3ULL;
    char sum[20];
    std::snprintf(sum, sizeof sum, "%016llx", static_cast<unsigned long long>(h));
    return body + "checksum fnv1a64 " + sum + "\n";
  };
  const std::string body = bytes.substr(0, bytes.rfind("checksum"));
  std::string wrong_number = body;
  wrong_number.replace(wrong_number.find("speed 0.1"), 9, "speed abc");
  EXPECT_PRED2(contains, refusal(resum(wrong_number)), "malformed at line 3");
  std::string short_count = body;
  short_count.replace(short_count.find("samples 27"), 10, "samples 28");
  EXPECT_PRED2(contains, refusal(resum(short_count)), "expected sample 27");
  std::string degenerate =
      body.substr(0, body.find("samples 27\n") + 11);  // a valid file, a flat table
  for (int i = 0; i < 27; ++i)
    degenerate += std::to_string(i % 3) + " " + std::to_string(i / 3) + " 0 0.1\n";
  EXPECT_PRED2(contains, refusal(resum(degenerate)), "degenerate");

  const std::string missing = good.path() + ".missing";
  const std::string e = errorOf([&] { FeedbackTable::load(missing); });
  EXPECT_PRED2(contains, e, "cannot be read");
  EXPECT_PRED2(contains, e, missing);
}

// A directory, a device and a file beyond kMaxTableFileBytes are refused before anything is read
// (a directory used to be "empty file"; /dev/zero was read until memory ran out).
TEST(FeedbackTable, NonFilesAndHugeFilesAreRefused) {
  const auto contains = [](const std::string& text, const std::string& word) {
    return text.find(word) != std::string::npos;
  };
  const std::string dir = ::testing::TempDir();
  EXPECT_PRED2(contains, errorOf([&] { FeedbackTable::load(dir); }), "is a directory");
  EXPECT_PRED2(contains, errorOf([&] { FeedbackTable::load("/dev/zero"); }), "not a regular file");
  // A sparse file one byte over the limit: no disk space, refused by its size alone.
  const TempFile huge("huge.table");
  huge.write("POINT_PUSH_TABLE 1\n");
  ASSERT_EQ(::truncate(huge.path().c_str(), static_cast<off_t>(kMaxTableFileBytes) + 1), 0);
  EXPECT_PRED2(contains, errorOf([&] { FeedbackTable::load(huge.path()); }),
               "larger than the limit");
}

// Behind a valid checksum the content is checked too, each refusal naming the field (a table with
// speed 1e300 or theta_scale 1e300 used to load and then stop `push` with SIGFPE; speed -1,
// max_angle 10, segments 0 and phi = 100 were accepted).
TEST(FeedbackTable, ContentBehindAValidChecksumIsChecked) {
  using table_file_edit::withField;
  using table_file_edit::withSample;
  const TempFile good("content.table"), bad("content_bad.table");
  FeedbackTable(cubeSamples(), someInfo(), 1.0).save(good.path());
  const std::string text = good.read();
  ASSERT_NO_THROW(FeedbackTable::load(good.path()));
  bad.write(withField(text, "speed", "0.1"));  // the edit itself keeps a valid file valid
  ASSERT_NO_THROW(FeedbackTable::load(bad.path()));
  const struct {
    std::string content, field;
  } cases[] = {
      {withField(text, "speed", "-1"), "speed"},
      {withField(text, "speed", "0"), "speed"},
      {withField(text, "speed", "1e300"), "speed"},
      {withField(text, "max_angle", "10"), "max_angle"},
      {withField(text, "max_angle", "0"), "max_angle"},
      {withField(text, "max_angle", "-0.45"), "max_angle"},
      {withField(text, "segments", "0"), "segments"},
      {withField(text, "segments", "201"), "segments"},
      {withField(text, "plans_solved", "0"), "plans_solved"},
      {withField(text, "theta_scale", "1e300"), "theta_scale"},
      {withField(text, "theta_scale", "1e-300"), "theta_scale"},
      {withSample(text, 5, "0.5 0.5 0.5 100"), "phi"},
      {withSample(text, 5, "1e300 0.5 0.5 0.1"), "x and y"},
      {withSample(text, 5, "0.5 -2000 0.5 0.1"), "x and y"},
      {withSample(text, 5, "0.5 0.5 100 0.1"), "theta"},
  };
  for (const auto& c : cases) {
    bad.write(c.content);
    const std::string e = errorOf([&] { FeedbackTable::load(bad.path()); });
    EXPECT_NE(e.find(c.field), std::string::npos) << "field " << c.field << ": " << e;
    EXPECT_EQ(e.find("checksum"), std::string::npos) << e;
  }
  // phi at max_angle + 1e-7 (Ipopt's bound relaxation) is accepted: kTableAngleSlack.
  bad.write(withSample(text, 5, "0.5 0.5 0.5 1.0000001"));
  EXPECT_NO_THROW(FeedbackTable::load(bad.path()));
}

// A non-finite or absurd pose gets NaN (never a table value, never a crash) before CGAL sees it:
// 1e300 reached the AABB tree's exact fallback, where GMP stops the process with SIGFPE. Within
// kMaxLookupCoordinate the hull fallback answers as always (1e5 m: the value of the nearest hull
// point, the face x = 1 of the cube at y, theta clamped into it).
TEST(FeedbackTable, AbsurdPosesAreRefusedBeforeTheGeometry) {
  const FeedbackTable table(cubeSamples(), someInfo(), 1.0);
  FeedbackTable::Cursor cursor;
  for (const Eigen::Vector3d& q :
       {Eigen::Vector3d(1e300, 0, 0), Eigen::Vector3d(0, -1e300, 0), Eigen::Vector3d(0, 0, 1e300),
        Eigen::Vector3d(1e7, 0.5, 0.5), Eigen::Vector3d(1e300, 1e300, 1e300),
        Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Vector3d(HUGE_VAL, 0, 0)}) {
    for (FeedbackTable::Cursor* c : {static_cast<FeedbackTable::Cursor*>(nullptr), &cursor}) {
      const FeedbackTable::Lookup l = table.lookup(q, c);
      EXPECT_TRUE(std::isnan(l.phi)) << q.transpose();
      EXPECT_FALSE(l.inside);
    }
  }
  // theta is scaled first: theta_scale 1 here, so theta = 2e6 rad is beyond the bound too.
  EXPECT_TRUE(std::isnan(table.lookup({0.5, 0.5, 2e6}).phi));
  const FeedbackTable::Lookup far = table.lookup({1e5, 0.25, 0.75}, &cursor);
  EXPECT_FALSE(far.inside);
  EXPECT_NEAR(far.phi, cubeField({1.0, 0.25, 0.75}), 1e-9);
  // After refusals the cursor still works.
  EXPECT_NEAR(table.lookup({0.25, 0.25, 0.25}, &cursor).phi, cubeField({0.25, 0.25, 0.25}), 1e-12);
}

// A table is run only on the body it was built for: another body is refused with the field, both
// descriptions and the file named. Its task needs no check, the caller takes it from the table.
TEST(FeedbackTable, TablesForAnotherBodyAreRefused) {
  const TempFile file("compat.table");
  TableInfo info = someInfo();
  info.body_description = Body::thesisBox().canonicalDescription();
  FeedbackTable(cubeSamples(), info, 1.0).save(file.path());
  const FeedbackTable table = FeedbackTable::load(file.path());
  EXPECT_NO_THROW(table.checkBuiltFor(Body::thesisBox()));
  const Body heavier = Body::thesisBox().withDensityScaled(1.5);
  const std::string e = errorOf([&] { table.checkBuiltFor(heavier); });
  EXPECT_NE(e.find("another body (field body_description)"), std::string::npos) << e;
  EXPECT_NE(e.find(file.path()), std::string::npos) << e;
  EXPECT_NE(e.find(heavier.canonicalDescription().substr(0, 40)), std::string::npos) << e;
  // A table in memory names itself.
  EXPECT_NE(errorOf([&] {
              FeedbackTable(cubeSamples(), someInfo(), 1.0).checkBuiltFor(heavier);
            }).find("feedback table"),
            std::string::npos);
}

// The measurement behind kDefaultThetaScale (documented there): tables of 600 trajectory-shaped
// plans x 40 samples, RMS error of phi on 60 held-out trajectories (poses midway between the
// table's sample times), over the scales, for three field shapes. The default must be within 10 %
// of the best scale on the reference field and within 50 % on the other two (the measured
// ratios are 1.06, 1.35 and 1.22): if the interpolant changes so that another scale wins clearly,
// this fails and the default must be re-measured.
TEST(ThetaScale, DefaultIsMeasuredBest) {
  using Field = double (*)(const Eigen::Vector3d&);
  const Field fields[] = {
      synthetic::phiField,
      [](const Eigen::Vector3d& p) {
        return 0.45 * std::tanh(1.5 * p.y() + 2.5 * p.z() + 0.5 * p.x() * p.y());
      },
      [](const Eigen::Vector3d& p) { return 0.45 * std::tanh(3.0 * p.y() + 0.5 * p.z()); },
  };
  const double limits[] = {1.10, 1.50, 1.50};
  const double scales[] = {0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0};
  for (int k = 0; k < 3; ++k) {
    std::vector<TableSample> table_samples = synthetic::planSamples(600, 40, 1);
    std::vector<TableSample> held_out = synthetic::planSamples(60, 40, 2, 0.5);
    for (auto* set : {&table_samples, &held_out})
      for (TableSample& s : *set) s.phi = fields[k](s.pose);
    const auto rms = [&](double scale) {
      const FeedbackTable table(table_samples, someInfo(), scale);
      FeedbackTable::Cursor cursor;
      double sum = 0.0;
      int n = 0;
      for (const TableSample& s : held_out) {
        const FeedbackTable::Lookup l = table.lookup(s.pose, &cursor);
        if (!l.inside) continue;
        sum += (l.phi - s.phi) * (l.phi - s.phi);
        ++n;
      }
      return std::sqrt(sum / n);
    };
    double best = INFINITY;
    std::string line = "field " + std::to_string(k) + ": rms [rad]";
    for (double s : scales) {
      const double e = rms(s);
      best = std::min(best, e);
      char buf[48];
      std::snprintf(buf, sizeof buf, "  s=%.2f %.2e", s, e);
      line += buf;
    }
    const double at_default = rms(kDefaultThetaScale);
    std::printf("%s  | default %.2f: %.2e (%.2f x best)\n", line.c_str(), kDefaultThetaScale,
                at_default, at_default / best);
    EXPECT_LE(at_default, limits[k] * best) << line;
  }
}

// The start grid: the thesis's 580 distinct starts (the theta = 0 row is its own mirror), every
// further line the same again at its x, named in the description; a non-finite line refused.
TEST(TableGrid, ThesisGridAndFurtherLines) {
  TableGrid g;
  EXPECT_EQ(g.starts().size(), 580u);
  EXPECT_EQ(g.validate(), "");
  g.more_x = {-0.7, -0.4};
  const std::vector<Eigen::Vector3d> s = g.starts();
  ASSERT_EQ(s.size(), 3 * 580u);
  for (int line = 0; line < 3; ++line)
    for (size_t k = 0; k < 580; ++k)
      EXPECT_EQ(s[line * 580 + k].x(), std::vector<double>({-1.0, -0.7, -0.4})[line]);
  EXPECT_NE(g.describe().find("x -1, -0.7, -0.4 m"), std::string::npos) << g.describe();
  g.more_x.push_back(std::nan(""));
  EXPECT_NE(g.validate(), "");
  // Starts beyond what a table file may hold (kMaxTableCoordinate) are refused before planning.
  g.more_x.back() = 1e300;
  EXPECT_NE(g.validate().find("within"), std::string::npos) << g.validate();
  g.more_x.pop_back();
  EXPECT_EQ(g.validate(), "");
  g.spacing = 1e3;
  EXPECT_NE(g.validate().find("within"), std::string::npos) << g.validate();
}
