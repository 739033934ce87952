#include "point_push/ros/static_frames_node.h"

#include <ros/console.h>
#include <tf2/LinearMath/Quaternion.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <cmath>
#include <map>

#include "point_push/ros/parameters.h"

namespace point_push {

namespace {

std::string checkFrame(const std::string& name, const std::string& frame) {
  if (frame.empty()) return name + ": must be a non-empty frame id";
  if (frame.front() == '/') return name + ": must not start with '/' (tf2 frame ids do not)";
  return "";
}

}  // namespace

std::string StaticFramesParams::validate() const {
  if (transforms.empty()) return "transforms: at least one {parent, child, pose} is required";
  std::map<std::string, std::string> parent_of;  // child -> parent
  for (size_t i = 0; i < transforms.size(); ++i) {
    const StaticFrame& f = transforms[i];
    const std::string at = "transforms[" + std::to_string(i) + "].";
    if (const std::string e =
            firstError({checkFrame(at + "parent", f.parent), checkFrame(at + "child", f.child)});
        !e.empty())
      return e;
    if (f.child == f.parent) return at + "child: must differ from the parent ('" + f.parent + "')";
    for (const double v : {f.x, f.y, f.z, f.yaw, f.pitch, f.roll})
      if (!std::isfinite(v)) return at + "pose: must be finite [x, y, z, yaw, pitch, roll]";
    // tf2 keeps one parent per frame: a second transform to the same child would replace the
    // first one silently, depending on which tf2 sees last.
    if (!parent_of.emplace(f.child, f.parent).second)
      return at + "child: '" + f.child + "' already has a parent ('" + parent_of[f.child] + "')";
  }
  // With one parent per frame, a cycle is a chain of parents that comes back to where it started;
  // tf2 would find no root for those frames.
  for (const auto& entry : parent_of) {
    std::string frame = entry.second;
    for (size_t step = 0; step < parent_of.size() && parent_of.count(frame) != 0; ++step) {
      if (frame == entry.first)
        return "transforms: the frames form a cycle through '" + frame + "'";
      frame = parent_of[frame];
    }
  }
  return "";
}

std::string readParameters(const ros::NodeHandle& private_nh, StaticFramesParams* params) {
  const XmlRpc::XmlRpcValue all = privateParameters(private_nh);
  if (const std::string e = checkKnown(all, {"transforms"}); !e.empty()) return e;
  if (!all.hasMember("transforms")) return "transforms: required, a list of {parent, child, pose}";
  XmlRpc::XmlRpcValue list = XmlRpc::XmlRpcValue(all)["transforms"];
  if (list.getType() != XmlRpc::XmlRpcValue::TypeArray)
    return "transforms: must be a list of {parent, child, pose: [x, y, z, yaw, pitch, roll]}";
  std::vector<StaticFrame> transforms;
  for (int i = 0; i < list.size(); ++i) {
    const std::string at = "transforms[" + std::to_string(i) + "].";
    const XmlRpc::XmlRpcValue entry = list[i];
    if (entry.getType() != XmlRpc::XmlRpcValue::TypeStruct)
      return "transforms[" + std::to_string(i) +
             "]: must be {parent, child, pose: [x, y, z, yaw, pitch, roll]}";
    StaticFrame f;
    std::vector<double> pose;
    const ParameterFields fields{field("parent", &f.parent), field("child", &f.child),
                                 field("pose", &pose, 6)};
    for (const ParameterField& required : fields)
      if (!entry.hasMember(required.name)) return at + required.name + ": required";
    if (const std::string e = readFields(entry, fields); !e.empty())
      return at + e + (e.rfind("pose:", 0) == 0 ? " [x, y, z, yaw, pitch, roll]" : "");
    f.x = pose[0], f.y = pose[1], f.z = pose[2];
    f.yaw = pose[3], f.pitch = pose[4], f.roll = pose[5];
    transforms.push_back(f);
  }
  params->transforms = transforms;
  return params->validate();
}

geometry_msgs::TransformStamped toTransformMsg(const StaticFrame& frame, const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = frame.parent;
  t.child_frame_id = frame.child;
  t.transform.translation.x = frame.x;
  t.transform.translation.y = frame.y;
  t.transform.translation.z = frame.z;
  tf2::Quaternion q;
  q.setRPY(frame.roll, frame.pitch, frame.yaw);
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  return t;
}

StaticFramesNode::StaticFramesNode(const ros::NodeHandle& private_nh) : private_nh_(private_nh) {}

bool StaticFramesNode::initialize() {
  if (const std::string e = readParameters(private_nh_, &params_); !e.empty()) {
    ROS_FATAL_STREAM("bad parameter " << private_nh_.getNamespace() << "/" << e);
    return false;
  }
  std::vector<geometry_msgs::TransformStamped> messages;
  // A static transform holds at every time; its stamp only says when it was published.
  const ros::Time now = ros::Time::now();
  for (const StaticFrame& f : params_.transforms) {
    messages.push_back(toTransformMsg(f, now));
    ROS_INFO_STREAM("static transform " << f.parent << " -> " << f.child << ": [" << f.x << ", "
                                        << f.y << ", " << f.z << "] m, yaw " << f.yaw << ", pitch "
                                        << f.pitch << ", roll " << f.roll << " rad");
  }
  // One message with every transform: /tf_static is latched per publisher, so the last message
  // must hold them all.
  broadcaster_.sendTransform(messages);
  return true;
}

}  // namespace point_push
