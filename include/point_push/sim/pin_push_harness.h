// An independent check of the planar pushing model: MuJoCo 2.2 simulates the body of the body YAML
// in 3-D — a free rigid body with small spheres at its support points, each with its own floor
// friction — pushed by a stiff spring-damper pin at the contact point that moves at speed v in
// the body-fixed direction phi (doc/design.md, "Physics notes": a PD pin, not a mocap body, whose
// velocity MuJoCo treats as zero). It shares no model code with point_contact_model.h; MuJoCo
// types stay in the .cpp.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "point_push/mechanics/body.h"
#include "point_push/util/error.h"

namespace point_push {

struct PinHarnessParams {
  double timestep = 5e-4;  ///< [s] MuJoCo step
  /// [m] height of the centre of mass above the support contacts. The planar model has none: the
  /// floor friction then tilts no load between the supports. 1 cm keeps that load transfer (mu h /
  /// half the support spacing, 2 %) below the tolerance of the comparison.
  double com_height = 0.01;
  double support_radius = 0.005;  ///< [m] spheres standing for the support points
  double pin_stiffness = 2e5;     ///< [N/m] pin spring; damping is critical for the body's mass
  double settle_time = 1.0;       ///< [s] the body settles onto its supports before the push
  std::string validate() const;   ///< what is wrong, or empty
};

class PinPushHarness {
 public:
  /// Builds the MuJoCo model of `body`; throws SimError if MuJoCo refuses it.
  PinPushHarness(const Body& body, const PinHarnessParams& params = {});
  ~PinPushHarness();
  PinPushHarness(const PinPushHarness&) = delete;
  PinPushHarness& operator=(const PinPushHarness&) = delete;

  /// Pushes from rest-on-the-supports, the body already moving with the contact at speed v
  /// [m/s] in direction phi [rad] (omega = 0), for `duration` [s]; returns the mean angular
  /// velocity [rad/s] over its last `average` [s] (the steady state of Sec. 2.4.1).
  double steadyOmega(double v, double phi, double duration, double average) const;

  /// The generated MJCF (for inspection).
  const std::string& mjcf() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace point_push
