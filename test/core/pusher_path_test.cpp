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
}
