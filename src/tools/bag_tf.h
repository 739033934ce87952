// The tf history of a recorded bag, for the commands that read bags (track, identify).
#pragma once

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2/buffer_core.h>

#include <memory>
#include <string>

namespace point_push {
namespace cli {

/// A tf buffer holding every transform on the bag's /tf and /tf_static, its cache as long as
/// `span` (the messages it will be looked up for) plus 10 s, so that a message finds its
/// transform wherever it lies in the bag. Throws UsageError naming `path`: the bag has no tf
/// (`needed_for`: what needs it, as in "--frame map"), or a tf topic of another type.
std::unique_ptr<tf2::BufferCore> bagTransforms(rosbag::Bag& bag, rosbag::View& span,
                                               const std::string& path,
                                               const std::string& needed_for);

}  // namespace cli
}  // namespace point_push
