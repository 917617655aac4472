"""The env spec: the pendulum task's constants exported once, as data.

The ONNX export's metadata, the page's observation table and the browser's live player
read this dict (or its JSON); none of them restates a constant.

    python -m common.envs.pendulum.spec            # print the spec as JSON
    python -m common.envs.pendulum.spec -o spec.json
"""

from __future__ import annotations

from functools import cache

import mujoco
import numpy as np

from ..robot_package import spec_head, spec_main
from . import config as C
from .env import OBS_LAYOUT


def env_spec() -> dict:
    """Everything a second implementation of the env needs, besides the MJCF bytes."""
    return {
        **spec_head("zero2robot-pendulum", C, OBS_LAYOUT),
        "joint_names": [C.JOINT],
        "actuator_names": [C.ACTUATOR],
        "action": "ctrl[torque] = clip(action, -1, 1); the gear makes 1.0 2 N m",
        "reset": {
            "max_speed": C.RESET_MAX_SPEED,
            "rng": "g = numpy.random.default_rng(seed); qpos = g.uniform(-pi, pi); "
            "qvel = g.uniform(-max_speed, max_speed)",
        },
        "upright_within": C.UPRIGHT_WITHIN,
        **torques(),
        "reward": {
            "weights": dict(C.REWARD_WEIGHTS),
            "terms": {
                "upright": "(1 + cos angle) / 2",
                "effort": "action^2",
            },
        },
    }


@cache
def torques() -> dict:
    """The two torques the task is about, read from the MJCF itself so no page or
    comment restates them: the most the motor gives (its gear times the end of its
    control range) and the most gravity exerts about the hinge (the pole's mass times g
    times the distance to its centre of mass, with the pole level)."""
    model = mujoco.MjModel.from_xml_path(str(C.MJCF_PATH))
    motor = model.actuator(C.ACTUATOR)
    pole = model.body(C.POLE_BODY)
    return {
        "motor_max_torque": float(motor.gear[0] * motor.ctrlrange[1]),
        "gravity_max_torque": float(
            pole.mass[0] * np.linalg.norm(model.opt.gravity) * np.linalg.norm(pole.ipos)
        ),
    }


def main(argv=None) -> int:
    return spec_main("pendulum", env_spec, argv)


if __name__ == "__main__":
    raise SystemExit(main())
