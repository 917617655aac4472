"""The env spec: the pendulum task's constants exported once, as data.

The ONNX export's metadata, the page's observation table and the browser's live player
read this dict (or its JSON); none of them restates a constant.

    python -m common.envs.pendulum.spec            # print the spec as JSON
    python -m common.envs.pendulum.spec -o spec.json
"""

from __future__ import annotations

import argparse
import json
import sys
from functools import cache

import mujoco
import numpy as np

from ...atomic import atomic_write_text
from . import config as C
from .env import OBS_LAYOUT

SPEC_VERSION = 1


def env_spec() -> dict:
    """Everything a second implementation of the env needs, besides the MJCF bytes."""
    return {
        "spec_version": SPEC_VERSION,
        "name": "zero2robot-pendulum",
        "mjcf": C.MJCF_PATH.name,
        "obs_dim": C.OBS_DIM,
        "act_dim": C.ACT_DIM,
        "observation": [
            {"name": name, "start": start, "stop": stop, "unit": unit, "meaning": text}
            for name, start, stop, unit, text in OBS_LAYOUT
        ],
        "joint_names": [C.JOINT],
        "actuator_names": [C.ACTUATOR],
        "action_low": -1.0,
        "action_high": 1.0,
        "action": "ctrl[torque] = clip(action, -1, 1); the gear makes 1.0 2 N m",
        "control_period": C.CONTROL_PERIOD,
        "substeps": C.SUBSTEPS,
        "episode_steps": C.EPISODE_STEPS,
        "reset": {
            "max_speed": C.RESET_MAX_SPEED,
            "rng": "g = numpy.random.default_rng(seed); qpos = g.uniform(-pi, pi); "
            "qvel = g.uniform(-max_speed, max_speed)",
        },
        "terminates": False,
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
    p = argparse.ArgumentParser(description="Print or write the pendulum env spec.")
    p.add_argument("-o", "--out", help="write to this file instead of standard output")
    args = p.parse_args(argv)
    text = json.dumps(env_spec(), indent=2) + "\n"
    if args.out:
        atomic_write_text(args.out, text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
