#include "bag_tf.h"

#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <vector>

#include "cli.h"

namespace point_push {
namespace cli {

std::unique_ptr<tf2::BufferCore> bagTransforms(rosbag::Bag& bag, rosbag::View& span,
                                               const std::string& path,
                                               const std::string& needed_for) {
  auto tf = std::make_unique<tf2::BufferCore>(
      ros::Duration(std::max(1.0, (span.getEndTime() - span.getBeginTime()).toSec() + 10.0)));
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf", "/tf_static"}));
  if (view.size() == 0)
    throw UsageError(path + ": " + needed_for + ": no /tf or /tf_static in the bag");
  for (const rosbag::MessageInstance& m : view) {
    const tf2_msgs::TFMessage::ConstPtr msg = m.instantiate<tf2_msgs::TFMessage>();
    if (!msg) throw UsageError(path + ": " + m.getTopic() + " does not hold tf2_msgs/TFMessage");
    for (const auto& transform : msg->transforms)
      tf->setTransform(transform, "bag", m.getTopic() == "/tf_static");
  }
  return tf;
}

}  // namespace cli
}  // namespace point_push
