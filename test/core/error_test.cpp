// The error vocabulary (util/error.h): every area throws its own type, and every type is a
// point_push::Error, which is what main() and the nodes catch once.
#include "point_push/util/error.h"

#include <gtest/gtest.h>

#include <type_traits>

#include "point_push/control/adaptive_law.h"
#include "point_push/control/feedback_table.h"
#include "point_push/identify/friction_identification.h"
#include "point_push/mechanics/body.h"
#include "point_push/mechanics/fence_stability.h"
#include "point_push/perception/box_tracker.h"
#include "point_push/planning/dubins.h"
#include "point_push/planning/push_planner.h"
#include "point_push/sim/laser.h"
#include "point_push/util/yaml_fields.h"

namespace point_push {
namespace {

static_assert(std::is_base_of_v<std::runtime_error, Error>);
static_assert(std::is_base_of_v<Error, FieldError> && std::is_base_of_v<Error, FileError> &&
              std::is_base_of_v<Error, BodyError> && std::is_base_of_v<Error, PathError> &&
              std::is_base_of_v<Error, NoSteadyStateError> &&
              std::is_base_of_v<Error, PlanningError> && std::is_base_of_v<Error, TableError> &&
              std::is_base_of_v<Error, ControlError> && std::is_base_of_v<Error, PerceptionError> &&
              std::is_base_of_v<Error, SimError> && std::is_base_of_v<Error, IdentifyError>);

// One bad input per area, each thrown as its area's type (and so as an Error). These were
// std::invalid_argument (planning, perception, sim, the supervisor) or BodyError (the laws, the
// estimator, the table builder's pipes) before.
TEST(Errors, EachAreaThrowsItsOwnType) {
  const Body box = Body::thesisBox();
  EXPECT_THROW(Body::fromYamlString("mass: -1"), BodyError);
  EXPECT_THROW(yamlNumber(YAML::Load("x"), "field"), FieldError);
  EXPECT_THROW(FeedbackTable::load("/nonexistent.table"), TableError);
  PlannerOptions bad;
  bad.linear_solver = "nope";
  EXPECT_THROW(PushPlanner(box, bad), PlanningError);
  EXPECT_THROW(shortestDubinsPath(Eigen::Vector3d::Zero(), Eigen::Vector3d(1.0, 0.0, 0.0), -1.0),
               PlanningError);
  PushControllerParams p;
  const PushPlanner planner(box);
  EXPECT_THROW(ReplanningLaw(planner, p, Eigen::Vector3d::Zero(), 0, 0.25), ControlError);
  BoxTrackerParams tracker;
  tracker.length = -1.0;
  EXPECT_THROW(BoxTracker{tracker}, PerceptionError);
  EXPECT_THROW(LaserSpec::preset("no-such-scanner"), SimError);
  IdentifyParams identify;
  identify.window = -1.0;
  const PushRecording push{PusherPath({0.0, 1.0}, {{-0.2, 0.0}, {-0.1, 0.0}}),
                           PoseLog({0.0, 1.0}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()})};
  EXPECT_THROW(identifyFriction(box, {push}, identify), IdentifyError);
  // And all of them as the base, the way main() catches them.
  EXPECT_THROW(LaserSpec::preset("no-such-scanner"), Error);
  EXPECT_THROW(ReplanningLaw(planner, p, Eigen::Vector3d::Zero(), 0, 0.25), Error);
}

}  // namespace
}  // namespace point_push
