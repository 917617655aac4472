"""Every constant of the quadruped task, in one place.

The env, the env spec (and through it the ONNX metadata, the page's observation table
and the browser's live player) all read these names; nothing else restates them.
"""

from __future__ import annotations

from pathlib import Path

MJCF_PATH = Path(__file__).with_name("quadruped.xml")

JOINT_NAMES = (
    "FL_hip",
    "FL_knee",
    "FR_hip",
    "FR_knee",
    "HL_hip",
    "HL_knee",
    "HR_hip",
    "HR_knee",
)
"""The 8 hinges in observation and action order; actuators carry the same names."""
FEET = ("FL", "FR", "HL", "HR")
"""Leg names; each foot's touch sensor is `<leg>_touch`."""

OBS_DIM = 23
ACT_DIM = 8

# The crouch every action is a residual around (radians, JOINT_NAMES order). Front
# thighs swing forward and their knees fold back; hind legs mirror them, so each foot
# sits under its hip and the support polygon is the torso's own footprint.
DEFAULT_POSE = (-0.5, 1.0, -0.5, 1.0, 0.5, -1.0, 0.5, -1.0)
ACTION_SCALE = 0.5
"""Radians of servo-target offset per unit of action: action in [-1, 1] moves a target
by ±0.5 rad."""

CONTROL_PERIOD = 0.02
"""Seconds per control step (50 Hz)."""
SUBSTEPS = 4
"""Physics steps per control step; the MJCF's timestep (0.005 s) times this is
CONTROL_PERIOD."""
EPISODE_STEPS = 500
"""Control steps per episode (10 s); reaching it truncates, it does not terminate."""
RESET_JITTER = 0.02
"""Half-width (radians) of the seeded uniform jitter added to each joint angle at
reset."""

# A fall, defined once: the torso is too low, or tilted too far from upright.
FALL_MIN_HEIGHT = 0.15
"""Metres: torso origin below this height is a fall (the crouch rides at about
0.31 m)."""
FALL_MIN_UPRIGHT = 0.5
"""The torso up-vector's world z below this (a tilt past 60 degrees) is a fall."""

UNSTABLE_WARNINGS = ("mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADQACC")
"""MuJoCo warnings that mean the physics blew up (MuJoCo then silently resets the data):
any of them, or a non-finite observation, ends the episode as unstable."""

RIDE_HEIGHT = 0.31
"""Metres: the torso height the ride-height term rewards (the crouch's own height)."""
RIDE_HEIGHT_WIDTH = 0.05
"""Metres: the ride-height term is exp(-((z - RIDE_HEIGHT) / RIDE_HEIGHT_WIDTH)^2)."""

REWARD_WEIGHTS = {
    # per m/s of torso forward velocity (world x): the only term that pays for travel
    "forward": 2.0,
    "upright": 0.25,  # times the torso up-vector's z (1 when level)
    "height": 0.25,  # times the ride-height bell, 1 at RIDE_HEIGHT
    "alive": 0.25,  # per control step that does not end in a fall
    # times the mean squared action: thrashing costs, holding the crouch is free
    "action": -0.1,
}
"""The five reward terms and their weights; the reward is the sum of weight * term."""

RESET_HEIGHT = 0.33
"""Metres: the torso starts just above the ride height and settles onto its feet."""

SHOVE_FORCE = 60.0
"""Newtons along world x on the torso while a shove lasts (the player's Shove
button)."""
SHOVE_CONTROL_STEPS = 5
"""Control steps a shove lasts (0.1 s): an impulse of 6 N s at scale 1."""
MAX_LATENCY_STEPS = 4
"""The longest action latency the body can be given, in control steps (80 ms): the
servos keep this many control periods of past targets (the MJCF's `nsample` is
MAX_LATENCY_STEPS * SUBSTEPS physics steps of history)."""
