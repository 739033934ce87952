# A box like config/box.yaml whose load and friction the controller does not know: its centre of
# mass 5 cm toward the (+x, +y) corner (the body frame is at the centre of mass, so the footprint's
# centre is at (-0.04, -0.03) in it) and unequal mu. For `point_push world-push --world-body` (the
# world simulates it, the controller pushes it as config/box.yaml) and for trying
# `point_push identify` on its pushes (doc/mechanics.md, "Identifying a body from a push").
mass: 2.0
inertia: 0.0332        # [kg m^2] 0.03 + m |offset|^2
footprint: [0.3, 0.3]
footprint_center: [-0.04, -0.03]
contact: [-0.19, -0.03]  # the middle of the -x face, as config/box.yaml's
supports:
  - {x: 0.11, y: 0.12, mu: 0.36}
  - {x: -0.19, y: 0.12, mu: 0.27}
  - {x: -0.19, y: -0.18, mu: 0.31}
  - {x: 0.11, y: -0.18, mu: 0.24}
