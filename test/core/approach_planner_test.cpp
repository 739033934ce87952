// The approach planner (planning/approach_planner.h): exact distances, paths that keep the disc
// clear of the box and the walls, reproducible plans, and clear refusals.
#include "point_push/planning/approach_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "point_push/util/error.h"

namespace point_push {
namespace {

// A 6 m x 6 m room of 0.1 m walls, as config/world.yaml's.
std::vector<Obstacle> room() {
  return {{{0.0, 3.05}, {6.2, 0.1}, 0.0},
          {{0.0, -3.05}, {6.2, 0.1}, 0.0},
          {{3.05, 0.0}, {0.1, 6.2}, 0.0},
          {{-3.05, 0.0}, {0.1, 6.2}, 0.0}};
}

// The smallest distance from the path's segments to every obstacle.
double pathClearance(const ApproachPath& p, const std::vector<Obstacle>& obstacles) {
  double d = INFINITY;
  for (size_t i = 1; i < p.points.size(); ++i)
    for (const Obstacle& o : obstacles)
      d = std::min(d, distanceToObstacle(p.points[i - 1], p.points[i], o));
  return d;
}

TEST(ApproachPlanner, DistancesAreExact) {
  const Obstacle box{{1.0, 0.0}, {0.4, 0.2}, M_PI / 2};  // 0.2 wide along x, 0.4 along y
  EXPECT_NEAR(distanceToObstacle(Eigen::Vector2d(0.0, 0.0), box), 0.9, 1e-12);
  EXPECT_NEAR(distanceToObstacle(Eigen::Vector2d(1.0, 0.5), box), 0.3, 1e-12);
  EXPECT_EQ(distanceToObstacle(Eigen::Vector2d(1.05, 0.1), box), 0.0);
  // A segment leaving the box at 45 degrees: its end (1.4, 0) is the nearest, 0.3 m off the face.
  EXPECT_NEAR(distanceToObstacle(Eigen::Vector2d(1.4, 0.0), Eigen::Vector2d(1.7, 0.3), box), 0.3,
              1e-12);
  EXPECT_NEAR(distanceToObstacle(Eigen::Vector2d(0.0, 0.6), Eigen::Vector2d(2.0, 0.6), box), 0.4,
              1e-12);
  EXPECT_EQ(distanceToObstacle(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(2.0, 0.1), box), 0.0);
  // Against sampled points: the segment distance is the minimum over the segment (to 1e-3 m,
  // the sampling's resolution on a 2 m segment with 2000 samples).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 3.0);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector2d a(u(rng), u(rng)), b(u(rng), u(rng));
    double sampled = INFINITY;
    for (int i = 0; i <= 2000; ++i)
      sampled =
          std::min(sampled, distanceToObstacle(Eigen::Vector2d(a + (b - a) * i / 2000.0), box));
    const double exact = distanceToObstacle(a, b, box);
    EXPECT_LE(exact, sampled + 1e-12);
    EXPECT_GE(exact, sampled - 2e-3 * (b - a).norm());
  }
}

TEST(ApproachPlanner, GoesAroundTheBoxAndStaysClear) {
  // The robot in front of the box, the pre-contact point behind it: the straight line crosses it.
  const ApproachPlanner planner(room());
  const std::vector<Obstacle> box{{{0.0, 0.0}, {0.3, 0.3}, 0.3}};
  const double clearance = 0.275;
  const ApproachPath p = planner.plan({1.2, 0.1}, {-0.6, -0.05}, box, clearance, clearance);
  ASSERT_TRUE(p.found) << p.message;
  EXPECT_GE(p.points.size(), 3u);  // it bends
  EXPECT_EQ(p.points.front(), Eigen::Vector2d(1.2, 0.1));
  EXPECT_EQ(p.points.back(), Eigen::Vector2d(-0.6, -0.05));
  // Exact checks: no segment comes nearer than the clearance to the box or a wall.
  EXPECT_GE(pathClearance(p, box), clearance - 1e-9);
  EXPECT_GE(pathClearance(p, room()), clearance - 1e-9);
  // Shortcut: not much longer than going round the inflated box's corners (the straight line is
  // 1.8 m; round the 0.3 m box grown by 0.275 m, about 2.3 m).
  EXPECT_LT(p.length(), 2.6);
  // Reproducible: the same inputs give the same path.
  const ApproachPath again = planner.plan({1.2, 0.1}, {-0.6, -0.05}, box, clearance, clearance);
  ASSERT_EQ(again.points.size(), p.points.size());
  for (size_t i = 0; i < p.points.size(); ++i) EXPECT_EQ(again.points[i], p.points[i]);
}

TEST(ApproachPlanner, AStraightLineWhenNothingIsInTheWay) {
  const ApproachPlanner planner(room());
  const ApproachPath p =
      planner.plan({-2.0, -2.0}, {2.0, 2.0}, {{{0.0, 2.0}, {0.3, 0.3}, 0.0}}, 0.275, 0.275);
  ASSERT_TRUE(p.found) << p.message;
  EXPECT_EQ(p.points.size(), 2u);
}

TEST(ApproachPlanner, RefusesEndsThatAreNotClear) {
  const ApproachPlanner planner(room());
  const std::vector<Obstacle> box{{{0.0, 0.0}, {0.3, 0.3}, 0.0}};
  ApproachPath p = planner.plan({2.9, 0.0}, {-1.0, 0.0}, box, 0.275, 0.275);
  EXPECT_FALSE(p.found);
  EXPECT_NE(p.message.find("start"), std::string::npos) << p.message;
  EXPECT_NE(p.message.find("map obstacle 2"), std::string::npos) << p.message;
  p = planner.plan({1.0, 1.0}, {0.3, 0.0}, box, 0.275, 0.275);
  EXPECT_FALSE(p.found);
  EXPECT_NE(p.message.find("goal"), std::string::npos) << p.message;
  EXPECT_NE(p.message.find("the box"), std::string::npos) << p.message;
  // A smaller clearance from the box admits the same goal.
  p = planner.plan({1.0, 1.0}, {0.3, 0.0}, box, 0.275, 0.1);
  EXPECT_TRUE(p.found) << p.message;
}

TEST(ApproachPlanner, NoPathThroughAClosedWall) {
  // The goal walled in: a ring of four walls round it.
  std::vector<Obstacle> map = room();
  for (const Obstacle& w : std::vector<Obstacle>{{{1.5, 0.6}, {1.3, 0.1}, 0.0},
                                                 {{1.5, -0.6}, {1.3, 0.1}, 0.0},
                                                 {{0.9, 0.0}, {0.1, 1.3}, 0.0},
                                                 {{2.1, 0.0}, {0.1, 1.3}, 0.0}})
    map.push_back(w);
  const ApproachPlanner planner(map, ApproachPlannerParams{0.02});
  const ApproachPath p = planner.plan({-1.5, 0.0}, {1.5, 0.0}, {}, 0.275, 0.275);
  EXPECT_FALSE(p.found);
  EXPECT_NE(p.message.find("no path"), std::string::npos) << p.message;
}

TEST(ApproachPlanner, RejectsBadInput) {
  EXPECT_THROW(ApproachPlanner({{{0.0, 0.0}, {0.0, 1.0}, 0.0}}), PlanningError);
  EXPECT_THROW(ApproachPlanner({{{NAN, 0.0}, {1.0, 1.0}, 0.0}}), PlanningError);
  ApproachPlannerParams bad;
  bad.max_solve_time = 0.0;
  EXPECT_THROW(ApproachPlanner({}, bad), PlanningError);
  const ApproachPlanner planner({});
  EXPECT_FALSE(planner.plan({NAN, 0.0}, {1.0, 0.0}, {}, 0.2, 0.2).found);
}

}  // namespace
}  // namespace point_push
