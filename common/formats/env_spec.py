"""The env spec (`spec_version` 1): the data a robot's env exports about itself, read by
the ONNX export, the browser's Live player and the page (the observation table, values
such as `{{ spec.obs_dim }}`). Each robot writes its own (the quadruped's is
common/envs/quadruped/spec.py); the hero rollout carries the one it ran under
(common/formats/rollout.py). Here: the kind of each of its numbers.
"""

from . import kinds as k

KINDS = {
    "spec_version": k.ID,
    "obs_dim": k.COUNT,
    "act_dim": k.COUNT,
    "observation": [{"start": k.ID, "stop": k.ID}],
    "default_pose": [k.RADIANS],
    "action_scale": k.RADIANS,
    "action_low": k.NUMBER,
    "action_high": k.NUMBER,
    "control_period": k.SECONDS,
    "substeps": k.COUNT,
    "episode_steps": k.STEPS,
    "upright_within": k.RADIANS,
    "motor_max_torque": k.NEWTON_METRES,
    "gravity_max_torque": k.NEWTON_METRES,
    "reset": {"height": k.METRES, "joint_jitter": k.RADIANS},
    "fall": {"min_height": k.METRES, "min_upright": k.NUMBER},
    "shove": {"force_n": k.NEWTONS, "control_steps": k.STEPS},
    "reward": {
        "weights": {k.ANY_KEY: k.NUMBER},
        "ride_height": k.METRES,
        "ride_height_width": k.METRES,
    },
}
"""The kind of every number a spec holds (common/formats/kinds.py); a robot whose spec
adds a number the page shows declares it here."""
