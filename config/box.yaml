# The sliding body: the thesis's default box (Behrens 2013, Table 2.2).
# Read by `point_push simulate|steady --body`, and by the nodes of later issues.
# Frames: body frame at the centre of mass, x along the footprint length, y along its width.
# Every field is required unless marked optional; unknown fields are an error (typos are caught).

# Ranges (refused outside, so the dynamics stay well scaled): mass 1e-3..1e4 kg, inertia
# 1e-12..1e5 kg m^2 and at most mass * (length^2 + width^2), footprint sides 1e-3..100 m, every
# coordinate within +-100 m, mu 0..100.
# One YAML document, each key once.
mass: 2.0              # [kg] > 0
inertia: 0.03          # [kg m^2] > 0, about the centre of mass, vertical axis
footprint: [0.3, 0.3]  # [m] rectangle (length along x, width along y)
# footprint_center: [0.0, 0.0]  # [m] optional: the rectangle's centre in the body frame, when the
                                #     centre of mass (the body frame's origin) is off-centre
contact: [-0.15, 0.0]  # [m] pushing contact point in the body frame; must lie on the footprint
                       #     boundary (a face, or a corner for the fixed-contact model only)

# Support points the body slides on, body frame [m]; mu = Coulomb friction coefficient with the
# floor (>= 0). At least 3, not all on one line. Normal loads are statically consistent (they carry
# m*g with no moment about the centre of mass): without weights, the consistent loads nearest to
# equal shares (equal for a layout symmetric about the centre of mass, as here); with the optional
# `weight` (share of the normal load, given for all supports or none, normalised to sum 1) they
# must balance the body, or the file is refused.
supports:
  - {x: 0.15, y: 0.15, mu: 0.3}
  - {x: -0.15, y: 0.15, mu: 0.3}
  - {x: -0.15, y: -0.15, mu: 0.3}
  - {x: 0.15, y: -0.15, mu: 0.3}

# Alternative to `supports` for a flat-bottomed object (uniform pressure): an nx-by-ny grid of
# supports at the cell centres of the footprint, all with friction coefficient mu.
# support_grid: {nx: 10, ny: 10, mu: 0.3}
