#include "point_push/mechanics/push_task.h"

#include <cmath>

#include "point_push/mechanics/pusher.h"

namespace point_push {

std::string PushTask::validate() const {
  if (!(speed > 0.0) || !std::isfinite(speed)) return "speed: must be > 0 [m/s]";
  if (!isValidMaxAngle(max_angle)) return "max_angle: must be in (0, pi/2) [rad]";
  if (segments < 1) return "segments: must be >= 1";
  return "";
}

}  // namespace point_push
