"""The env spec: the task's constants exported once, as data.

The ONNX export's metadata, the page's observation table and the browser's live player
all read this dict (or its JSON); none of them restates a constant.

    python -m common.envs.quadruped.spec            # print the spec as JSON
    python -m common.envs.quadruped.spec -o spec.json
"""

from __future__ import annotations

from ..robot_package import spec_head, spec_main
from . import config as C
from .env import OBS_LAYOUT


def env_spec() -> dict:
    """Everything a second implementation of the env needs, besides the MJCF bytes."""
    return {
        **spec_head("zero2robot-quadruped", C, OBS_LAYOUT),
        "joint_names": list(C.JOINT_NAMES),
        "actuator_names": list(C.JOINT_NAMES),
        "root_joint": "root",
        "torso_body": "torso",
        "feet": list(C.FEET),
        "foot_touch_sensors": [f"{f}_touch" for f in C.FEET],
        "default_pose": list(C.DEFAULT_POSE),
        "action_scale": C.ACTION_SCALE,
        "reset": {
            "height": C.RESET_HEIGHT,
            "joint_jitter": C.RESET_JITTER,
            "rng": "numpy.random.default_rng(seed).uniform(-jitter, jitter, act_dim)",
        },
        "fall": {
            "min_height": C.FALL_MIN_HEIGHT,
            "min_upright": C.FALL_MIN_UPRIGHT,
            "rule": "torso_height < min_height or torso_up_z < min_upright",
        },
        "unstable": {
            "warnings": list(C.UNSTABLE_WARNINGS),
            "rule": "any of these MuJoCo warnings, or a non-finite observation",
        },
        "shove": {
            "force_n": C.SHOVE_FORCE,
            "control_steps": C.SHOVE_CONTROL_STEPS,
            "axis": "x",
            "body": "torso",
            "rule": "xfrc_applied[torso].x = direction * scale * force_n during each "
            "of the next control_steps control steps, then 0",
        },
        "body_changes": {
            "mass": "body_mass[torso_body] and body_inertia[torso_body] = scale * "
            "nominal; then mj_setConst, keeping qpos",
            "floor_geom": "floor",
            "friction": "geom_friction[floor_geom][0] = mu (the floor has contact "
            "priority, so mu alone rules each foot's contact)",
            "motor_strength": "actuator_gainprm[i][0] = scale * kp, "
            "actuator_biasprm[i][1] = -scale * kp, for every servo",
            "max_latency_steps": C.MAX_LATENCY_STEPS,
            "latency": "actuator_delay[i] = steps * control_period - timestep / 2 "
            "(0 for none), zero-order hold; at reset every servo's past targets are "
            "its default_pose entry (mj_initCtrlHistory)",
        },
        "reward": {
            "weights": dict(C.REWARD_WEIGHTS),
            "ride_height": C.RIDE_HEIGHT,
            "ride_height_width": C.RIDE_HEIGHT_WIDTH,
        },
    }


def main(argv=None) -> int:
    return spec_main("quadruped", env_spec, argv)


if __name__ == "__main__":
    raise SystemExit(main())
