// What the controller node does between a goal and the motors, ROS-free: the choice of the face to
// push (a symmetric box), the approach to the contact point round the box and the map's walls
// (planning/approach_planner.h), the push with the feedback law (push_controller.h, thesis
// ch. 4), backing off and re-approaching when the contact is lost, the stop at the goal — and
// every safety stop (a stale or lost box pose, contact lost too often, the box outside the table's
// domain, a cancel, a non-finite pose). One update per control tick: inputs are the robot
// and box poses in one fixed frame, the output a base command that is always finite and within
// the limits. Unit-tested without ROS, and run in the MuJoCo world with the laser tracker
// (whole_loop_test.cpp); the controller node (ros/controller_node.h) wraps it.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "point_push/control/feedback_table.h"
#include "point_push/control/push_controller.h"
#include "point_push/control/push_law.h"
#include "point_push/mechanics/body.h"
#include "point_push/planning/approach_planner.h"

namespace point_push {

enum class PushPhase {
  IDLE,      ///< no goal
  APPROACH,  ///< driving to the pre-contact pose behind the contact point, then turning to push
  CONTACT,   ///< creeping forward until the tip touches the face
  PUSH,      ///< pushing with the feedback law
  DONE,      ///< the box is at the goal: stopped
  STOPPED,   ///< a safety stop (reason says which): stopped until the next goal
  BACK_OFF,  ///< the contact was lost (or the robot stands too near the box): backing clear of it
  SEARCH,    ///< the goal came with the box out of view: turning in place until it is tracked
};
const char* phaseName(PushPhase phase);
/// A phase in which the robot drives (APPROACH, CONTACT, PUSH, BACK_OFF, SEARCH).
bool isMoving(PushPhase phase);

/// Makes the pushing law of one push (the controller's ~law): called by start() with the goal and
/// the box pose (fixed frame) and whether the box is inside the feedback table's domain for the
/// goal. Throws ControlError to refuse the goal (the message says why).
using PushLawFactory = std::function<std::unique_ptr<PushLaw>(
    const Eigen::Vector3d& goal, const Eigen::Vector3d& box, bool in_table_domain)>;

struct SupervisorParams {
  /// goal tolerances, base limits, and push.pusher_point: the centre of the
  /// robot's round pushing tip in the robot frame (mechanics/pusher.h; the thesis's "pushing
  /// implement", Sec. 3.3.2). The base moves that point with the
  /// law's contact velocity (baseCommand); a tip of small radius rolls only pusher_radius times
  /// the change of relative heading along the face, so the point-contact model holds.
  /// push.task is not read: the supervisor runs its table's task (speed and angle clamp).
  PushControllerParams push;
  double pusher_radius = kDefaultPusherRadius;  ///< [m] the tip's radius
  /// [s] a box pose older than this stops the robot. The tracker publishes a pose per 10 Hz scan
  /// while tracking; 0.25 rides out one scan it could not place (0.2 gave false stops in the
  /// simulated system under load: a pose 0.23 s old). With the controller's 40 Hz tick the base
  /// gets its zero command within 0.275 s of the last pose (issue 7: within 0.3 s).
  double box_timeout = 0.25;
  /// [rad/s] A goal given while the box is not in view (no fresh pose from the tracker): the robot
  /// turns in place at this rate until the tracker has the box, for one turn at most, then
  /// begins as start() would have; 0: such a goal is refused.
  double search_turn_rate = 0.0;
  /// [s] During the approach and the back-off the laser may lose the box (it looks ahead; the
  /// path goes round the box): the robot goes on with the last pose the tracker gave (the box
  /// stands still until it is pushed) for at most this long, and waits at the pre-contact pose
  /// until the box is tracked again before it creeps to it.
  double approach_blind_timeout = 30.0;
  /// [m] during the push, the tip this much short of the face ...
  double contact_loss_distance = 0.04;
  /// [m] ... or this far along the face from the contact point (the box knocked sideways) ...
  double contact_loss_offset = 0.06;
  /// [s] ... for this long: the contact is lost. The robot backs off and approaches the box
  /// again, up to max_recontacts times; the next loss stops it.
  double contact_loss_timeout = 0.2;
  int max_recontacts = 3;
  double back_off_speed = 0.1;    ///< [m/s] backing off (straight, away from the box)
  double back_off_timeout = 5.0;  ///< [s] not clear of the box by then: stopped
  /// The approach keeps a disc round the robot off the box and the map: the bumper's radius or
  /// the tip's reach (|pusher_point| + pusher_radius), whichever is larger, plus approach_margin
  /// (room for the path follower's corner cutting, at most about 1.5 cm, and the tracker's noise).
  double robot_radius = 0.165;    ///< [m] the base's bumper (config/world.yaml's robot.radius)
  double approach_margin = 0.05;  ///< [m]
  /// [m] a path corner counts as reached this near; the follower then turns to the next one
  double approach_corner_tolerance = 0.03;
  /// [m] While pushing, the base's heading follows the tip's path with a lag (the tip is a point
  /// ahead of the wheel axis: the heading turns towards the tip's velocity at speed /
  /// |pusher_point| per radian), so where the box turns fast (a loop) the bumper swings towards the
  /// box's face. Before it comes within this distance of the footprint (with the tip at the contact
  /// point; pushHeadingLimit()) the robot backs off and approaches again, lined up — a
  /// re-alignment, up to max_realignments times a push.
  double bumper_margin = 0.01;
  int max_realignments = 20;
  /// [rad] The heading guard: within this of pushHeadingLimit() a re-planned pushing angle
  /// (PushDecision::replanned) on the side the base has turned to is scaled down (to 0 at the
  /// limit), which turns the base back as it pushes; 0: off (re-alignments only).
  double heading_guard_band = 0.2;
  /// [m] ... while the box is farther than this from the goal: coming in to the goal the plan's
  /// angle is followed as planned (precision), and re-alignment alone guards the bumper.
  double heading_guard_distance = 0.5;
  /// The fixed obstacles the approach goes round (walls; empty: open floor), fixed frame.
  std::vector<Obstacle> map;
  ApproachPlannerParams approach_planner;
  /// A box whose footprint and supports are symmetric under a quarter or half turn
  /// (Body::rotationalSymmetry) is pushed from the face, and to the equivalent goal heading,
  /// that suits the goal best: inside the table's domain first, then the least turn and
  /// sideways offset; faces whose pre-contact pose is in a wall are not used.
  bool choose_face = true;
  double approach_standoff =
      0.12;                     ///< [m] the pre-contact pose: the tip this far behind the contact
  double approach_speed = 0.2;  ///< [m/s] driving to it
  double approach_angular_speed = 0.8;        ///< [rad/s] turning
  double approach_position_tolerance = 0.02;  ///< [m] pre-contact pose reached within this ...
  double approach_heading_tolerance = 0.03;   ///< [rad] ... and this (then CONTACT)
  double contact_speed = 0.05;                ///< [m/s] creeping to the face
  double contact_distance = 0.005;            ///< [m] the tip this close to the face: PUSH
  /// [1/s] during the push the pusher point is pulled towards the contact point at this rate
  /// (on top of the law's contact velocity), against drift along the face. While the contact
  /// sticks the pull cannot slide the tip back: it turns the push instead, by about
  /// gain * offset / speed (0.15 rad at 0.5 1/s, 3 cm, 0.1 m/s), which the laws do not know of.
  /// So it is small: in the MuJoCo world (config/world.yaml's compliant tip, whose contact sticks)
  /// 0 and 0.15 deliver every thesis case with the adaptive law, 0.5 misses from
  /// [-0.9, 0.3, 0] under the sustained disturbance (the tip 3 cm off the contact point after a
  /// minute's loop turns the push by 0.15 rad).
  double contact_gain = 0.15;
  /// [m], [rad] Pushing can only move the box on: when it crosses the goal line (the line through
  /// the goal across the goal's heading) before it is within push.goal_*_tolerance, the robot
  /// stops; DONE if the box is then within these, else STOPPED ("passed the goal").
  double final_position_tolerance = 0.05;
  double final_angle_tolerance = 0.1;
  /// A law that may bring the box back (PushDecision::may_recross) can aim for the goal
  /// tolerances: a crossing within the final tolerances but outside push.goal_*_tolerance is
  /// taken round again, up to this many times a push, before it is accepted as DONE. 0 (the
  /// default): at once, as for a law that cannot come back; another loop is a minute's push that
  /// may itself miss (1 lost the thesis's start A under a sustained +50 % disturbance: 3.2 cm
  /// off at 83 s, then a missed loop to the time limit).
  int near_miss_loops = 0;
  /// [m] A law that may bring the box back across the goal line (PushDecision::may_recross: a
  /// re-planning law with loops) is not stopped there; the push stops when the box is farther
  /// than this beyond its distance to the goal at the start (a loop gone astray). A loop at
  /// |phi| <= 0.45 turns the box on a circle of about 1 m radius.
  double loop_margin = 2.5;
  /// The table's domain: the bounding box of its samples (goal frame) grown by these margins
  /// [m, m, rad]. Inside it and outside the samples' convex hull the law uses the hull fallback
  /// (reported: inside_table = false); outside it the robot stops.
  Eigen::Vector3d domain_margin{0.1, 0.1, 0.2};
  std::string validate() const;  ///< what is wrong ("<name>: ..."), or empty
};

struct SupervisorInput {
  double time = 0.0;                                ///< [s] now
  Eigen::Vector3d robot = Eigen::Vector3d::Zero();  ///< robot pose (base frame in the fixed frame)
  bool have_box = false;                            ///< a box pose was ever received
  Eigen::Vector3d box = Eigen::Vector3d::Zero();    ///< latest box pose (body frame), fixed frame
  double box_stamp = 0.0;                           ///< [s] its stamp
  bool box_lost = false;                            ///< the tracker says LOST
};

struct SupervisorOutput {
  /// Always finite, within the limits; zero unless moving. Stops: at the goal (DONE) the base
  /// brakes within its acceleration limits; a safety stop or a cancel is zero at once (the
  /// pose it would steer by cannot be trusted, or the user wants the robot standing).
  BaseCommand command;
  PushPhase phase = PushPhase::IDLE;
  std::string reason;             ///< why it stopped (STOPPED/DONE), else empty
  double distance_to_goal = 0.0;  ///< [m] box centre to goal (0 without a goal or box)
  double angle_to_goal = 0.0;     ///< [rad] box heading to goal's
  double phi = 0.0;               ///< [rad] the law's pushing angle (PUSH)
  bool inside_table = false;      ///< the table interpolated (PUSH); false: its hull fallback
  double contact_gap = 0.0;  ///< [m] pusher point to the face along its normal (> 0: short of it)
  int recontacts = 0;        ///< re-approaches after a lost contact in this push so far
  int realignments = 0;      ///< re-approaches because the bumper swung towards the box
};

class PushSupervisor {
 public:
  /// Throws ControlError on invalid params or a body whose contact is at a corner. The push runs
  /// at the table's task (table.info().task); the caller checks the table was built for `body`
  /// (FeedbackTable::checkBuiltFor). Without a `law_factory` the supervisor pushes with the table
  /// law and only within the table's domain (the thesis's controller); with one, the factory's law
  /// decides, and the table's domain bounds neither the goals nor the push (a re-planning law
  /// delivers from beyond it).
  PushSupervisor(const Body& body, const FeedbackTable& table, const SupervisorParams& params,
                 PushLawFactory law_factory = nullptr);

  /// Starts pushing to `goal` (box pose, fixed frame). Returns "" or why it is refused: a non-
  /// finite goal, no box pose yet or a stale one (with search_turn_rate > 0: accepted, SEARCH), the
  /// box outside the table's domain for this goal, or no face whose pre-contact pose is clear of
  /// the map. On refusal the state is unchanged. With a symmetric body (choose_face) goal() is the
  /// equivalent goal pushed to.
  std::string start(const Eigen::Vector3d& goal, const SupervisorInput& now);
  /// Stops at once (STOPPED with `reason`; the next command is zero, even while braking at the
  /// goal).
  void cancel(const std::string& reason = "cancelled");
  SupervisorOutput update(const SupervisorInput& in);
  /// A pose the tracker measured (matched in a scan) at `stamp` [s, the inputs' clock], passed to
  /// the law (PushLaw::observe) while it pushes; ignored before the law's first decision and at or
  /// before the previous stamp (a repeated or reordered message).
  void observe(double stamp, const Eigen::Vector3d& box);

  PushPhase phase() const { return phase_; }
  /// The law of the current push (null: none started, or the table law of a supervisor without a
  /// factory).
  const PushLaw* law() const { return law_.get(); }
  const Eigen::Vector3d& goal() const { return goal_; }
  /// The approach's current path (fixed frame; empty outside APPROACH or before the first plan).
  const std::vector<Eigen::Vector2d>& approachPath() const { return path_.points; }
  /// [rad] the largest heading of the base off the face's normal at which the bumper stays
  /// bumper_margin off the footprint with the tip at the contact point (either side).
  double pushHeadingLimit() const { return push_heading_limit_; }
  /// [m] the disc the approach keeps off the map (and, where the pre-contact pose allows, the box).
  double approachClearance() const;
  /// The box pose as the supervisor reads it: the heading turned by the body's symmetry to the
  /// face chosen at start() (unchanged for a body without symmetry).
  Eigen::Vector3d canonicalBox(const Eigen::Vector3d& box) const;
  /// The pushing tip's point facing the box's contact face (where it touches the face it pushes),
  /// the contact point, the pre-contact robot pose; all in the fixed frame.
  Eigen::Vector2d pusherPoint(const Eigen::Vector3d& robot, const Eigen::Vector3d& box) const;
  Eigen::Vector2d contactPoint(const Eigen::Vector3d& box) const;
  Eigen::Vector3d preContactPose(const Eigen::Vector3d& box) const;

 private:
  /// An immediate stop: zero command now (the safety stops and cancel; see update()).
  SupervisorOutput stop(SupervisorOutput out, PushPhase phase, const std::string& reason);
  /// A normal end (the goal reached): the command ramps to zero within the acceleration limits,
  /// over the following updates too.
  SupervisorOutput brake(SupervisorOutput out, PushPhase phase, const std::string& reason,
                         const BaseLimits& lim, double dt);
  /// The previous command one acceleration-limited step closer to zero.
  BaseCommand rampToZero(const BaseLimits& lim, double dt) const;
  /// One phase's part of update(): true when `out` is final (a stop); else *cmd is the phase's
  /// command, or the phase has handed over to the next (phase_ changed, *cmd untouched).
  /// start() once the box is in view.
  std::string begin(const Eigen::Vector3d& goal, const SupervisorInput& now);
  bool approachStep(const SupervisorInput& in, SupervisorOutput& out, double dt, BaseCommand* cmd);
  bool contactStep(const SupervisorInput& in, SupervisorOutput& out, double dt, BaseCommand* cmd);
  bool pushStep(const SupervisorInput& in, SupervisorOutput& out, double dt, BaseCommand* cmd);
  /// Enters BACK_OFF at `time`: from the push (a lost contact, a re-alignment) or from the
  /// approach (too near the box to plan from).
  void backOff(double time, bool from_push);
  bool backOffStep(const SupervisorInput& in, SupervisorOutput& out, double dt, BaseCommand* cmd);
  /// The box's footprint as an obstacle; the clearance kept from it (the approach clearance, or
  /// less where the pre-contact pose is nearer the box); whether the robot's disc is clear.
  Obstacle boxObstacle(const Eigen::Vector3d& box) const;
  double boxClearance(const Eigen::Vector3d& box) const;
  bool robotClear(const Eigen::Vector2d& position, const Eigen::Vector3d& box) const;
  /// The face (box heading + k symmetry) and goal heading (+ j symmetry) start() pushes with.
  std::string chooseFace(const Eigen::Vector3d& box, const Eigen::Vector3d& goal,
                         Eigen::Vector3d* chosen_box, Eigen::Vector3d* chosen_goal) const;
  /// A unicycle command (v, omega) as a base command within the acceleration limits.
  BaseCommand unicycle(double v, double omega, const Eigen::Vector3d& robot, double dt) const;
  double gap(const Eigen::Vector3d& robot, const Eigen::Vector3d& box) const;
  /// The base command that moves the pushing tip with `velocity` (fixed frame).
  BaseCommand movePusher(const Eigen::Vector2d& velocity, const Eigen::Vector3d& robot,
                         const Eigen::Vector3d& box, double dt) const;

  const Body& body_;
  const FeedbackTable& table_;
  SupervisorParams p_;
  bool inDomain(const Eigen::Vector3d& box, const Eigen::Vector3d& goal) const;

  Eigen::Vector2d normal_;                   ///< inward normal of the contact face, body frame
  Eigen::Vector3d domain_min_, domain_max_;  ///< goal frame
  PushPhase phase_ = PushPhase::IDLE;
  std::string reason_;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  BaseCommand previous_;
  double previous_time_ = 0.0;
  bool have_previous_time_ = false;
  FeedbackTable::Cursor cursor_;
  PushLawFactory law_factory_;
  std::unique_ptr<PushLaw> law_;  ///< the factory's law of this push
  double law_t0_ = 0.0;           ///< [s] when the law's push began (its first decision)
  bool law_started_ = false;
  double last_observed_ = -std::numeric_limits<double>::infinity();  ///< [s] law time
  bool may_recross_ = false;      ///< the law's last decision (PushDecision::may_recross)
  bool before_goal_line_ = true;  ///< the box was short of the goal line at the last update
  double start_distance_ = 0.0;   ///< [m] box to goal when the push was started
  double symmetry_ = 0.0;         ///< [rad] body_.rotationalSymmetry() (2 pi: none, or not used)
  double heading_ref_ = 0.0;      ///< [rad] the canonical box heading at the last update
  ApproachPlanner planner_;
  ApproachPath path_;       ///< the approach's path, from the robot to the pre-contact pose
  size_t path_corner_ = 1;  ///< the path corner being driven to
  bool arrived_ = false;    ///< at the pre-contact position: turning to the face
  int recontacts_ = 0;
  int realignments_ = 0;
  int near_misses_ = 0;  ///< crossings within the final tolerances taken round again
  double push_heading_limit_ = 0.0;
  double loss_since_ = std::numeric_limits<double>::quiet_NaN();  ///< [s] contact short since
  double back_off_start_ = 0.0;                                   ///< [s]
  Eigen::Vector3d search_goal_ = Eigen::Vector3d::Zero();  ///< the goal given while searching
  double search_start_ = 0.0;                              ///< [s]
  bool back_off_to_standoff_ = false;  ///< backing off a lost contact (to the standoff)
  bool paused_ = false;     ///< the push was left for a back-off: the law resumes at the next PUSH
  bool box_fresh_ = false;  ///< this update's box pose is the tracker's, fresh
  Eigen::Vector3d seen_box_ = Eigen::Vector3d::Zero();  ///< the last fresh box pose (canonical)
  double seen_time_ = -std::numeric_limits<double>::infinity();  ///< [s] its update's time
};

}  // namespace point_push
