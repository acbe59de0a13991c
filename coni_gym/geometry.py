"""The paper's physical set-up (DESIGN.md, geometry). Metres."""

DRONE_WIDTH = 0.20
DRONE_RADIUS = 0.12  # collision sphere around the drone's centre
SKID_OFFSET = 0.04  # skids below the centre
SKID_HALF_SPAN = 0.08  # the skids' footprint reaches this far from the centre horizontally
TARGET_SIZE = (0.60, 0.40, 0.30)  # length (x), width (y), height (z) of the target body
# The N origin, the IMU and the landing pad sit at the centre of the body's top face, so the body
# occupies [-0.30, 0.30] x [-0.20, 0.20] x [-0.30, 0] in N.
PAD_SIZE = (0.40, 0.40)
RING_INNER_DIAMETER = 0.40
RING_TUBE_RADIUS = 0.02
BUBBLE_RADIUS = 10.0  # leaving this sphere around the target ends the episode
