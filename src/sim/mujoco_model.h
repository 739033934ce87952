// Helpers shared by the MuJoCo models of src/sim/ (internal header: MuJoCo types stay out of the
// public headers).
#pragma once

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "point_push/sim/pin_push_harness.h"  // SimError

namespace point_push {
namespace mujoco_model {

/// Compiles MJCF text through MuJoCo's virtual file system (no temporary file). Throws SimError
/// "<what>: ..." with MuJoCo's own message when it refuses the model.
inline mjModel* load(const std::string& xml, const std::string& what) {
  const std::string name = "model.xml";
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(xml.size())) != 0)
    throw SimError(what + ": cannot build MuJoCo's virtual file");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name.c_str())], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* model = mj_loadXML(name.c_str(), vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!model) throw SimError(what + ": MuJoCo refused the model: " + error);
  return model;
}

/// Heading (rotation about z) of a free joint's quaternion (w, x, y, z).
inline double yaw(const mjtNum* q) {
  return std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
}

}  // namespace mujoco_model
}  // namespace point_push
