"""QuadrupedEnv.step's details that whole episodes do not pin down, against real MuJoCo:
the servo targets it sets, what counts as a foot contact, the reward of an unstable
step, and the fall rule's edges (each found by benchmarks/mutation_score.py, a change
the rest of the suite let through)."""

from __future__ import annotations

import numpy as np
import pytest

from common.envs.quadruped import ACT_DIM, QuadrupedEnv, env_spec
from common.envs.quadruped import config as C
from common.envs.quadruped.env import is_fall


def test_step_sets_the_servo_targets_default_pose_plus_scaled_action():
    env = QuadrupedEnv()
    env.reset(0)
    spec = env_spec()
    action = np.linspace(-1.5, 1.5, ACT_DIM)
    env.step(action)
    want = np.array(spec["default_pose"]) + spec["action_scale"] * np.clip(
        action, -1, 1
    )
    ids = [env.model.actuator(n).id for n in spec["actuator_names"]]
    assert np.array_equal(env.data.ctrl[ids], want)


def test_a_foot_touching_lightly_is_a_contact():
    """Contact is a touch reading above zero, however light: on a hundredth of gravity
    the feet press with well under a newton and still count."""
    env = QuadrupedEnv()
    env.model.opt.gravity[:] = 0.01 * env.model.opt.gravity
    env.reset(0)
    adr = [env.model.sensor_adr[env.model.sensor(f"{f}_touch").id] for f in C.FEET]
    light = 0
    for _ in range(50):
        *_, info = env.step(np.zeros(ACT_DIM))
        touch = env.data.sensordata[adr]
        assert [info["foot_contact"][f] for f in C.FEET] == (touch > 0).tolist()
        light += int(((touch > 0) & (touch < 1)).sum())
    assert light, "no light touch happened: the test would not tell > 0 from > 1"


def test_an_unstable_step_earns_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo appends its warnings to ./MUJOCO_LOG.TXT
    env = QuadrupedEnv()
    env.reset(0)
    env.step(np.zeros(ACT_DIM))
    env.data.qvel[:] = 1e40
    _, reward, terminated, _, info = env.step(np.zeros(ACT_DIM))
    assert info["physics_unstable"] and terminated
    assert reward == 0.0 and set(info["reward_terms"].values()) == {0.0}


@pytest.mark.parametrize(
    "height,upright,fell",
    [
        (C.FALL_MIN_HEIGHT, 1.0, False),
        (float(np.nextafter(C.FALL_MIN_HEIGHT, 0)), 1.0, True),
        (0.3, C.FALL_MIN_UPRIGHT, False),
        (0.3, float(np.nextafter(C.FALL_MIN_UPRIGHT, 0)), True),
    ],
)
def test_the_fall_rule_is_strictly_below_its_thresholds(height, upright, fell):
    """The spec's rule, `torso_height < min_height or torso_up_z < min_upright`, which
    the browser applies too: at a threshold exactly, the robot is still up."""
    assert is_fall(height, upright) is fell
    assert env_spec()["fall"]["rule"] == (
        "torso_height < min_height or torso_up_z < min_upright"
    )
