#include "point_push/ros/sim_node.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/console.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/UInt64.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <sstream>

#include "point_push/campaign/campaign.h"
#include "point_push/ros/conversions.h"
#include "point_push/ros/parameters.h"
#include "point_push/util/yaml_fields.h"

namespace point_push {

namespace {

std::string got(double value) {
  std::ostringstream s;
  s << " (got " << value << ")";
  return s.str();
}

std::string checkFrame(const std::string& name, const std::string& frame) {
  if (frame.empty()) return name + ": must not be empty";
  if (frame.front() == '/') return name + ": must not start with '/' (tf2 frame ids do not)";
  return "";
}

geometry_msgs::TransformStamped transform(const std::string& parent, const std::string& child,
                                          const ros::Time& stamp, double x, double y, double z,
                                          double yaw) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = x;
  t.transform.translation.y = y;
  t.transform.translation.z = z;
  t.transform.rotation = yawToQuaternion(yaw);
  return t;
}

}  // namespace

std::string SimNodeParams::validate() const {
  if (episode_seed < -1) return "episode_seed: must be >= 0 (-1: off)";
  if (episode < 0 || episode > 100000) return "episode: must be in [0, 100000]";
  if (world_file.empty()) return "world_file: required (the world YAML, e.g. config/world.yaml)";
  if (body_file.empty()) return "body_file: required (the body YAML, e.g. config/box.yaml)";
  if (!(rate_factor >= 0.0 && std::isfinite(rate_factor)))
    return "rate_factor: must be >= 0 (0: unpaced)" + got(rate_factor);
  if (!(odom_rate > 0.0 && odom_rate <= 1000.0))
    return "odom_rate: must be in (0, 1000] Hz" + got(odom_rate);
  if (!(clock_rate > 0.0 && clock_rate <= 1000.0))
    return "clock_rate: must be in (0, 1000] Hz" + got(clock_rate);
  if (!(cmd_vel_timeout > 0.0 && std::isfinite(cmd_vel_timeout)))
    return "cmd_vel_timeout: must be finite and > 0 s" + got(cmd_vel_timeout);
  for (size_t i = 0; i < disturbances.size(); ++i) {
    const FrictionDisturbance& d = disturbances[i];
    // The support index against the body is checked once the body is loaded (initialize()).
    if (d.support < 0 || !(d.scale >= 0.0) || !std::isfinite(d.scale) ||
        !std::isfinite(d.t_start) || !std::isfinite(d.t_end) || d.t_end < d.t_start)
      return "friction_disturbance[" + std::to_string(i) +
             "]: needs a support index >= 0, scale >= 0, t_end >= t_start";
  }
  if ((robot_start && !robot_start->allFinite()) || (box_start && !box_start->allFinite()))
    return "robot_start, box_start: must be finite [x, y, theta]";
  if (!(duration >= 0.0 && std::isfinite(duration)))
    return "duration: must be >= 0 s (0: forever)" + got(duration);
  for (size_t i = 0; i < script.size(); ++i)
    if (!script[i].allFinite() || script[i](0) <= 0.0)
      return "script[" + std::to_string(i) + "]: must be [duration > 0, v, omega], finite";
  for (const auto& [name, frame] : {std::pair<std::string, std::string>{"odom_frame", odom_frame},
                                    {"base_frame", base_frame},
                                    {"laser_frame", laser_frame},
                                    {"tip_frame", tip_frame}})
    if (const std::string e = checkFrame(name, frame); !e.empty()) return e;
  return "";
}

std::string readParameters(const ros::NodeHandle& private_nh, SimNodeParams* p) {
  const XmlRpc::XmlRpcValue all = privateParameters(private_nh);
  std::vector<double> robot_start, box_start;
  std::vector<std::vector<double>> disturbances, script, knocks;
  const auto rows = [](const std::string& name, int width, const std::string& shape,
                       std::vector<std::vector<double>>* value) {
    return ParameterField{name, [=](const XmlRpc::XmlRpcValue& all) {
                            return readDoubleRows(all, name, width, shape, value);
                          }};
  };
  const std::string error = readFields(
      all, {field("world_file", &p->world_file),
            field("body_file", &p->body_file),
            field("world_body_file", &p->world_body_file),
            field("rate_factor", &p->rate_factor),
            field("odom_rate", &p->odom_rate),
            field("clock_rate", &p->clock_rate),
            field("cmd_vel_timeout", &p->cmd_vel_timeout),
            field("duration", &p->duration),
            field("wait_for_subscribers", &p->wait_for_subscribers),
            field("odom_frame", &p->odom_frame),
            field("base_frame", &p->base_frame),
            field("laser_frame", &p->laser_frame),
            field("tip_frame", &p->tip_frame),
            field("robot_start", &robot_start, 3),
            field("box_start", &box_start, 3),
            rows("friction_disturbance", 4, "[support, scale, t_start, t_end]", &disturbances),
            rows("script", 3, "[duration, v, omega]", &script),
            rows("box_knocks", 4, "[after, dx, dy, turn]", &knocks),
            field("episode_seed", &p->episode_seed),
            field("episode", &p->episode)});
  if (!error.empty()) return error;
  if (!robot_start.empty())
    p->robot_start = Eigen::Vector3d(robot_start[0], robot_start[1], robot_start[2]);
  if (!box_start.empty()) p->box_start = Eigen::Vector3d(box_start[0], box_start[1], box_start[2]);
  if (all.hasMember("friction_disturbance")) {
    p->disturbances.clear();
    for (size_t i = 0; i < disturbances.size(); ++i) {
      const std::vector<double>& d = disturbances[i];
      if (!std::isfinite(d[0]) || d[0] != std::floor(d[0]) || d[0] < 0.0 || d[0] > 1e6)
        return "friction_disturbance[" + std::to_string(i) +
               "]: needs a support index >= 0, scale >= 0, t_end >= t_start";
      p->disturbances.push_back({static_cast<int>(d[0]), d[1], d[2], d[3]});
    }
  }
  for (size_t i = 0; i < knocks.size(); ++i) {
    const BoxKnock k{knocks[i][0], {knocks[i][1], knocks[i][2]}, knocks[i][3]};
    if (const std::string e = k.validate(); !e.empty())
      return "box_knocks[" + std::to_string(i) + "]: " + e;
    p->knocks.push_back(k);
  }
  if (all.hasMember("script")) {
    p->script.clear();
    for (const auto& d : script) p->script.emplace_back(d[0], d[1], d[2]);
  }
  return p->validate();
}

SimNode::SimNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
    : nh_(nh), private_nh_(private_nh) {}

bool SimNode::initialize() {
  const std::string ns = private_nh_.getNamespace();
  if (const std::string e = readParameters(private_nh_, &params_); !e.empty()) {
    ROS_FATAL_STREAM("bad parameter " << ns << "/" << e);
    return false;
  }
  std::optional<Body> body = loadBodyParameter(private_nh_, params_.body_file);
  if (!body) return false;
  body_ = std::make_unique<Body>(std::move(*body));
  try {
    WorldConfig config = WorldConfig::fromYamlFile(params_.world_file);
    if (params_.robot_start) config.robot_start = *params_.robot_start;
    if (params_.box_start) config.box_start = *params_.box_start;
    const Body* simulated = body_.get();
    if (!params_.world_body_file.empty()) {
      if (params_.episode_seed >= 0)
        throw SimError(
            "world_body_file: does not go with episode_seed (the episode draws its own)");
      std::optional<Body> hidden =
          loadBodyParameter(private_nh_, params_.world_body_file, "world_body_file");
      if (!hidden) return false;
      if (!hidden->sameShapeAs(*body_))
        throw SimError("world_body_file: " + params_.world_body_file +
                       ": must have body_file's footprint and contact (about the footprint's "
                       "centre)");
      world_body_ = std::make_unique<Body>(std::move(*hidden));
      simulated = world_body_.get();
    }
    if (params_.episode_seed >= 0) {
      CampaignParams campaign;
      campaign.seed = static_cast<std::uint64_t>(params_.episode_seed);
      const EpisodeDraw d = drawEpisode(campaign, params_.episode, *body_);
      config.box_start = d.spec.box_start;
      config.robot_start = d.spec.robot_start;
      world_body_ = std::make_unique<Body>(*d.spec.world_body);
      simulated = world_body_.get();
      touch_disturbances_ = d.spec.disturbances;
      params_.disturbances.clear();
      ROS_INFO_STREAM("campaign episode "
                      << params_.episode << " of seed " << params_.episode_seed << ": box "
                      << d.spec.box_start.transpose() << ", goal " << d.spec.goal.transpose()
                      << ", robot " << d.spec.robot_start.transpose() << ", mass x" << d.mass_scale
                      << ", " << d.spec.disturbances.size() << " disturbed supports");
    }
    world_ = std::make_unique<World>(*simulated, config);
    knock_script_ = std::make_unique<KnockScript>(params_.knocks);
    for (size_t i = 0; i < params_.disturbances.size(); ++i)
      if (const std::string e = params_.disturbances[i].validate(body_->supports().size());
          !e.empty())
        throw SimError("friction_disturbance[" + std::to_string(i) + "]: " + e);
  } catch (const FieldError& e) {
    ROS_FATAL_STREAM("bad parameter " << ns << "/world_file: " << e.what());
    return false;
  } catch (const SimError& e) {
    ROS_FATAL_STREAM("the simulated world could not be built: " << e.what());
    return false;
  }
  clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 10);
  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 10);
  truth_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("ground_truth/box_pose", 10);
  bumper_pub_ = nh_.advertise<std_msgs::UInt64>("ground_truth/bumper_steps", 10);
  marker_pub_ = private_nh_.advertise<visualization_msgs::MarkerArray>("markers", 1);
  cmd_sub_ = nh_.subscribe("cmd_vel", 10, &SimNode::commandCallback, this);
  const LaserMount& l = world_->config().laser;
  static_tf_.sendTransform(transform(params_.base_frame, params_.laser_frame, ros::Time(0),
                                     l.position.x(), l.position.y(), l.position.z(), l.yaw));
  ROS_INFO_STREAM("simulated world: body "
                  << (params_.world_body_file.empty() ? params_.body_file : params_.world_body_file)
                  << ", world " << params_.world_file << ", laser " << l.spec.model << " at "
                  << l.spec.rate << " Hz, rate factor " << params_.rate_factor
                  << (params_.script.empty() ? "" : ", scripted"));
  return true;
}

void SimNode::commandCallback(const geometry_msgs::Twist& msg) {
  last_command_ = world_->time();
  have_command_ = true;
  if (!world_->command(msg.linear.x, msg.angular.z)) {
    ROS_WARN_STREAM_THROTTLE(1.0, "cmd_vel: non-finite command (" << msg.linear.x << ", "
                                                                  << msg.angular.z
                                                                  << ") refused: the robot stops");
  }
}

void SimNode::publishState(const ros::Time& stamp) {
  const Eigen::Vector3d r = world_->robotPose();
  const Eigen::Vector2d v = world_->robotVelocity();
  const Eigen::Vector2d tip = world_->pusherTip() - r.head<2>();
  const double c = std::cos(r.z()), s = std::sin(r.z());
  tf_.sendTransform(std::vector<geometry_msgs::TransformStamped>{
      transform(params_.odom_frame, params_.base_frame, stamp, r.x(), r.y(), 0.0, r.z()),
      transform(params_.base_frame, params_.tip_frame, stamp, c * tip.x() + s * tip.y(),
                -s * tip.x() + c * tip.y(), 0.0, 0.0)});
  nav_msgs::Odometry odom;
  odom.header.stamp = stamp;
  odom.header.frame_id = params_.odom_frame;
  odom.child_frame_id = params_.base_frame;
  odom.pose.pose.position.x = r.x();
  odom.pose.pose.position.y = r.y();
  odom.pose.pose.orientation = yawToQuaternion(r.z());
  odom.twist.twist.linear.x = v(0);
  odom.twist.twist.angular.z = v(1);
  // Perfect odometry (the world frame is odom): small variances for x, y, yaw and their rates,
  // z, roll and pitch held fixed.
  for (const int i : {0, 7, 35}) odom.pose.covariance[i] = odom.twist.covariance[i] = 1e-6;
  for (const int i : {14, 21, 28}) odom.pose.covariance[i] = odom.twist.covariance[i] = 1e-9;
  odom_pub_.publish(odom);
  geometry_msgs::PoseStamped truth;
  truth.header = odom.header;
  const Eigen::Vector3d b = world_->boxPose();
  truth.pose.position.x = b.x();
  truth.pose.position.y = b.y();
  truth.pose.orientation = yawToQuaternion(b.z());
  truth_pub_.publish(truth);
  std_msgs::UInt64 bumper;
  bumper.data = bumper_steps_;
  bumper_pub_.publish(bumper);
}

void SimNode::publishScan(const ros::Time& stamp) {
  const Scan s = world_->scan();
  sensor_msgs::LaserScan msg;
  // With laser.sweep the scan ends now and is stamped with its first beam's time.
  msg.header.stamp = stamp - ros::Duration(world_->time() - s.stamp);
  msg.header.frame_id = params_.laser_frame;
  scanToMessage(s, &msg);
  scan_pub_.publish(msg);
}

void SimNode::publishMarkers(const ros::Time& stamp) {
  visualization_msgs::MarkerArray markers;
  visualization_msgs::Marker m;
  m.header.stamp = stamp;
  m.header.frame_id = params_.odom_frame;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  // The true box footprint (green) and the robot (grey cylinder).
  m.ns = "true_box";
  m.id = 0;
  m.type = visualization_msgs::Marker::LINE_STRIP;
  m.scale.x = 0.01;
  m.color.g = 0.8, m.color.a = 1.0;
  m.points = footprintOutline(*body_, world_->boxPose());
  markers.markers.push_back(m);
  m.points.clear();
  m.ns = "robot";
  m.type = visualization_msgs::Marker::CYLINDER;
  const Eigen::Vector3d r = world_->robotPose();
  const double radius = world_->config().robot.radius;
  m.pose.position.x = r.x(), m.pose.position.y = r.y(), m.pose.position.z = 0.05;
  m.pose.orientation = yawToQuaternion(r.z());
  m.scale.x = m.scale.y = 2 * radius, m.scale.z = 0.1;
  m.color.r = m.color.g = m.color.b = 0.5, m.color.a = 0.6;
  markers.markers.push_back(m);
  m.ns = "walls";
  m.type = visualization_msgs::Marker::CUBE;
  m.color.r = m.color.g = m.color.b = 0.3, m.color.a = 0.8;
  const auto& walls = world_->config().walls;
  for (size_t i = 0; i < walls.size(); ++i) {
    m.id = static_cast<int>(i);
    m.pose.position.x = walls[i].center.x(), m.pose.position.y = walls[i].center.y();
    m.pose.position.z = walls[i].height / 2;
    m.pose.orientation = yawToQuaternion(walls[i].yaw);
    m.scale.x = walls[i].size.x(), m.scale.y = walls[i].size.y(), m.scale.z = walls[i].height;
    markers.markers.push_back(m);
  }
  marker_pub_.publish(markers);
}

void SimNode::run() {
  const double dt = world_->timestep();
  auto every = [dt](double rate) { return std::max<long>(1, std::lround(1.0 / (rate * dt))); };
  const long clock_every = every(params_.clock_rate), odom_every = every(params_.odom_rate);
  const long scan_every = every(world_->config().laser.spec.rate), marker_every = every(10.0);
  // The script's segments as end steps.
  std::vector<long> script_end;
  long end = 0;
  for (const Eigen::Vector3d& s : params_.script)
    script_end.push_back(end += std::lround(s(0) / dt));
  size_t segment = 0;
  if (params_.wait_for_subscribers) {
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
    while (ros::ok() && scan_pub_.getNumSubscribers() == 0 && ros::WallTime::now() < give_up)
      ros::WallDuration(0.05).sleep();
    if (scan_pub_.getNumSubscribers() == 0)
      ROS_WARN("wait_for_subscribers: nobody subscribed to scan in 30 s: starting");
    ros::WallDuration(0.5).sleep();  // the other topics' subscriptions connect too
  }
  rosgraph_msgs::Clock clock;
  clock_pub_.publish(clock);  // t = 0
  const ros::WallTime start = ros::WallTime::now();
  for (long k = 1; ros::ok(); ++k) {
    const double t_before = (k - 1) * dt;
    if (segment < script_end.size()) {
      while (segment < script_end.size() && k > script_end[segment]) ++segment;
      if (segment < script_end.size()) {
        world_->command(params_.script[segment](1), params_.script[segment](2));
      } else {
        world_->command(0.0, 0.0);  // the script ended: stop until a cmd_vel comes
        ROS_INFO("script finished: cmd_vel drives the robot from now on");
      }
    } else if (have_command_ && t_before - last_command_ > params_.cmd_vel_timeout) {
      world_->command(0.0, 0.0);
      have_command_ = false;
      ROS_WARN_STREAM("cmd_vel: none for " << params_.cmd_vel_timeout << " s: the robot stops");
    }
    if (!params_.disturbances.empty()) {
      // Every support's friction from all the disturbances on it at once (composed, as the model
      // runner does): entry by entry, an inactive entry after an active one reset the support.
      world_->applyFrictionDisturbances(params_.disturbances, k * dt);
    }
    if (!touch_disturbances_.empty()) {
      if (first_touch_ < 0.0 && world_->pusherTouchesBox()) first_touch_ = t_before;
      if (first_touch_ >= 0.0)
        world_->applyFrictionDisturbances(touch_disturbances_, k * dt - first_touch_);
    }
    world_->step();
    bumper_steps_ += world_->bumperTouchesBox();
    if (knock_script_->update(*world_))
      ROS_INFO_STREAM("box knock " << knock_script_->done() << " of " << params_.knocks.size()
                                   << ": the box is now at " << world_->boxPose().transpose());
    const ros::Time stamp(k * dt);
    if (k % odom_every == 0 || k % scan_every == 0) publishState(stamp);
    if (k % scan_every == 0) publishScan(stamp);
    if (k % marker_every == 0) publishMarkers(stamp);
    if (k % clock_every == 0) {
      clock.clock = stamp;
      clock_pub_.publish(clock);
      ros::spinOnce();
      if (params_.rate_factor > 0.0) {
        const ros::WallTime due = start + ros::WallDuration(k * dt / params_.rate_factor);
        const ros::WallDuration wait = due - ros::WallTime::now();
        if (wait > ros::WallDuration(0)) wait.sleep();
      }
    }
    if (params_.duration > 0.0 && k * dt >= params_.duration - 0.5 * dt) {
      ROS_INFO_STREAM("simulated " << params_.duration << " s: done");
      break;
    }
  }
}

}  // namespace point_push
