// Logged pusher paths: the spline reproduces what it should, and malformed files name their line.
#include "point_push/mechanics/pusher_path.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

using namespace point_push;

namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

void expectError(const std::string& text, const std::string& needle) {
  const std::string file = writeTemp("path_bad.csv", text);
  try {
    PusherPath::fromCsv(file);
    ADD_FAILURE() << "no error for " << text;
  } catch (const PathError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

// A natural cubic spline through samples of a straight line at constant speed is that line:
// velocity constant, acceleration zero (1e-12: the tridiagonal solve's rounding).
TEST(PusherPath, StraightLineIsExact) {
  const PusherPath p = PusherPath::fromCsv(
      writeTemp("path_line.csv", "t,x,y\n0,0,0\n1,0.2,0.1\n2,0.4,0.2\n4,0.8,0.4\n"));
  for (double t : {0.0, 0.3, 1.7, 3.9}) {
    Eigen::Vector2d x, v, a;
    p.evaluate(t, x, v, a);
    EXPECT_NEAR(x.x(), 0.2 * t, 1e-12);
    EXPECT_NEAR(v.y(), 0.1, 1e-12);
    EXPECT_NEAR(a.norm(), 0.0, 1e-12);
  }
}

// Interpolates the samples exactly and is smooth: on a circle sampled at 20 Hz it stays within
// 1e-5 m of the circle between samples (cubic interpolation error ~ h^4 |x''''| / 384).
TEST(PusherPath, InterpolatesSmoothly) {
  std::vector<double> t;
  std::vector<Eigen::Vector2d> x;
  for (int k = 0; k <= 100; ++k) {
    t.push_back(0.05 * k);
    x.emplace_back(std::cos(0.05 * k), std::sin(0.05 * k));
  }
  const PusherPath p(t, x);
  for (double tt = 1.0; tt < 4.0; tt += 0.0123) {
    Eigen::Vector2d q, v, a;
    p.evaluate(tt, q, v, a);
    EXPECT_NEAR(q.norm(), 1.0, 1e-5);
    EXPECT_NEAR(v.norm(), 1.0, 1e-3);
  }
}

TEST(PusherPath, MalformedFilesNameTheLine) {
  expectError("t,x,y\n0,0,0\n1,0.1,0\n0.5,0.2,0\n", ":4:");
  expectError("t,x,y\n0,0,0\n1,0.1,0\n0.5,0.2,0\n", "out of time order");
  expectError("time,x,y\n0,0,0\n1,1,1\n", "header");
  expectError("t,x,y\n0,0,0\n1,nan,0\n", ":3:");
  expectError("t,x,y\n0,0,0\n1,abc,0\n", "not a number");
  expectError("t,x,y\n0,0\n1,1,1\n", ":2:");
  expectError("t,x,y\n0,0,0\n", "at least 2");
  expectError("", "empty");
  EXPECT_THROW(PusherPath::fromCsv("/nonexistent.csv"), PathError);
  expectError("t,x,y\n0,0,0\n1,0.1,0\n1,0.2,0\n", "a second sample at time");
  expectError("t,x,y\n0,0,0\n1,0.1,0\n1,0.2,0\n", "line 3 has another");
}

// A real log as motion capture writes it: a line written twice, and a zero-order-hold logger that
// repeats the last position until a new one arrives. The repeats are dropped (a spline through
// them would stop and jump); a run of one position for at least kHoldTime is the pusher standing,
// and its end is kept. The path then is the one through the positions at the times they were
// first logged, to the last line's time.
TEST(PusherPath, RepeatedSamplesOfARealLogAreDropped) {
  PathLogReport r;
  const PusherPath zoh = PusherPath::fromCsv(
      writeTemp("path_zoh.csv",
                "t,x,y\n0,0,0\n0.01,0,0\n0.02,0.002,0\n0.02,0.002,0\n0.03,0.002,0\n"
                "0.04,0.004,0\n0.05,0.004,0\n0.06,0.006,0\n"),
      &r);
  EXPECT_EQ(r.samples, 8);
  EXPECT_EQ(r.duplicates, 1);  // 0.02 twice
  EXPECT_EQ(r.repeats, 3);     // 0.01, 0.03, 0.05
  EXPECT_NEAR(r.largest_gap, 0.02, 1e-12);
  const PusherPath clean({0.0, 0.02, 0.04, 0.06},
                         {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.002, 0),
                          Eigen::Vector2d(0.004, 0), Eigen::Vector2d(0.006, 0)});
  for (double t = 0.0; t <= 0.06; t += 0.005) {
    Eigen::Vector2d p, v, a, q, w, b;
    zoh.evaluate(t, p, v, a);
    clean.evaluate(t, q, w, b);
    EXPECT_EQ(p, q) << t;  // the same knots: the same spline, bit for bit
  }
  // Standing for 0.2 s (>= kHoldTime): the stand is kept, start and end; and a log that ends
  // standing lasts to its last line.
  const PusherPath stand = PusherPath::fromCsv(
      writeTemp("path_stand.csv", "t,x,y\n0,0,0\n0.1,0,0\n0.2,0,0\n0.3,0.01,0\n0.4,0.01,0\n"), &r);
  EXPECT_EQ(r.repeats, 1);  // 0.1; 0.2 ends the stand, 0.4 ends the log
  EXPECT_DOUBLE_EQ(stand.endTime(), 0.4);
  Eigen::Vector2d p, v, a;
  stand.evaluate(0.2, p, v, a);
  EXPECT_NEAR(p.x(), 0.0, 1e-15);
}
