"""Every constant of the pendulum task, in one place.

The env and the env spec (and through it the ONNX metadata and the page) read these
names; nothing else restates them.
"""

from __future__ import annotations

from pathlib import Path

MJCF_PATH = Path(__file__).with_name("pendulum.xml")

JOINT = "hinge"
"""The one joint; its angle is 0 with the pole straight up."""
ACTUATOR = "torque"
"""The motor on the hinge: action 1.0 is its gear, 2 N m (pendulum.xml)."""
POLE_BODY = "pole"

OBS_DIM = 3
"""cos(angle), sin(angle), angular velocity: no wrap-around at +-pi."""
ACT_DIM = 1

CONTROL_PERIOD = 0.05
"""Seconds per control step (20 Hz)."""
SUBSTEPS = 5
"""Physics steps of pendulum.xml's 0.01 s per control step."""
EPISODE_STEPS = 200
"""Control steps per episode: 10 s. The pendulum cannot fall, so every episode ends
here, truncated, never terminated."""

RESET_MAX_SPEED = 1.0
"""rad/s: a start's angular velocity is uniform in +-this; its angle is uniform on the
circle."""

UPRIGHT_WITHIN = 0.25
"""Radians (about 14 degrees) from straight up: the pole counts as balanced there."""

REWARD_WEIGHTS = {
    "upright": 1.0,  # (1 + cos angle) / 2: 1 straight up, 0 hanging
    "effort": -0.01,  # action^2: a small price on torque, so the balance is calm
}
"""Each term's weight; the env returns the weighted terms, the reward their sum."""
