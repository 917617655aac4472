"""QuadrupedEnv's shove and its mid-episode snapshot, against real MuJoCo.

The shove is the player's Shove button and the robustness grid's disturbance; the
snapshot is how an interrupted training run continues bit for bit. Both were only
reached through slow end-to-end runs (robustness, walk.py's resume), so a shove one step
short, on the wrong axis, or a snapshot that forgets a pending shove went unnoticed.
"""

from __future__ import annotations

import numpy as np
import pytest

from common.envs.quadruped import ACT_DIM, QuadrupedEnv, env_spec
from common.envs.quadruped import config as C
from common.envs.quadruped.baselines import make_trot

ZERO = np.zeros(ACT_DIM)


def torso_forces(env: QuadrupedEnv, steps: int) -> list[list[float]]:
    """The external force and torque on each body during each of the next `steps`
    control steps (xfrc_applied as the step left it: what MuJoCo integrated)."""
    out = []
    for _ in range(steps):
        env.step(ZERO)
        out.append(env.data.xfrc_applied.copy())
    return out


@pytest.mark.parametrize("direction,scale", [(1, 1.0), (-1, 1.0), (1, 2.5), (-1, 0.5)])
def test_the_shove_pushes_the_torso_along_x_for_its_steps_then_stops(direction, scale):
    spec = env_spec()["shove"]
    env = QuadrupedEnv()
    env.reset(0)
    env.step(ZERO)
    env.shove(direction, scale)
    forces = torso_forces(env, C.SHOVE_CONTROL_STEPS + 2)
    torso = env.model.body(spec["body"]).id
    want = np.zeros_like(forces[0])
    want[torso, "xyz".index(spec["axis"])] = direction * scale * spec["force_n"]
    for f in forces[: C.SHOVE_CONTROL_STEPS]:
        assert np.array_equal(f, want)
    for f in forces[C.SHOVE_CONTROL_STEPS :]:
        assert not f.any()
    assert spec["force_n"] == C.SHOVE_FORCE
    assert spec["control_steps"] == C.SHOVE_CONTROL_STEPS


def test_the_shove_moves_the_torso_its_way():
    def vx_after(direction: int | None) -> float:
        env = QuadrupedEnv()
        env.reset(0)
        if direction:
            env.shove(direction)
        for _ in range(C.SHOVE_CONTROL_STEPS):
            obs, *_ = env.step(ZERO)
        return float(obs[20])

    still = vx_after(None)
    assert vx_after(1) > still + 0.1 and vx_after(-1) < still - 0.1


def test_a_new_shove_restarts_and_reset_drops_one_under_way():
    env = QuadrupedEnv()
    env.reset(0)
    env.shove(1)
    torso_forces(env, 2)
    env.shove(-1)  # a second press: its own full push, the other way
    forces = torso_forces(env, C.SHOVE_CONTROL_STEPS + 1)
    torso = env.model.body("torso").id
    assert [f[torso, 0] for f in forces] == [-C.SHOVE_FORCE] * C.SHOVE_CONTROL_STEPS + [
        0.0
    ]
    env.shove(1)
    env.reset(0)
    assert not np.concatenate(torso_forces(env, 2)).any()


@pytest.mark.parametrize(
    "direction,scale",
    [(0, 1.0), (2, 1.0), (1.0 + 1e-9, 1.0), (1, -0.1), (1, float("nan")), (-1, np.inf)],
)
def test_a_bad_shove_is_refused_and_changes_nothing(direction, scale):
    env = QuadrupedEnv()
    env.reset(0)
    with pytest.raises(ValueError, match="shove needs direction -1 or \\+1"):
        env.shove(direction, scale)
    assert not np.concatenate(torso_forces(env, 1)).any()


def test_a_shove_of_scale_zero_pushes_with_no_force():
    env = QuadrupedEnv()
    env.reset(0)
    env.shove(1, 0.0)
    assert not np.concatenate(torso_forces(env, 2)).any()


def run(env: QuadrupedEnv, actions) -> dict:
    out = {"obs": [], "reward": [], "end": [], "x": []}
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out["obs"].append(obs)
        out["reward"].append(reward)
        out["end"].append((terminated, truncated))
        out["x"].append(info["torso_x"])
    return out


def test_a_snapshot_continues_bit_for_bit_with_its_shove_and_body():
    """Snapshot mid-episode, on a heavier torso, mid-shove; restore it into a fresh env
    (nominal body, another episode): the rest of the episode is the same bits."""
    trot = make_trot()
    actions = [trot(None, t) for t in range(40)]
    env = QuadrupedEnv()
    env.set_torso_mass_scale(1.3)
    env.reset(5)
    run(env, actions[:10])
    env.shove(-1, 1.5)
    run(env, actions[10:12])
    snap = env.snapshot()
    assert snap["t"] == 12 and snap["shove"] == (-1.5 * C.SHOVE_FORCE, 3)
    assert snap["torso_mass_scale"] == pytest.approx(1.3, rel=1e-15)
    want = run(env, actions[12:])

    other = QuadrupedEnv()
    other.reset(9)
    run(other, actions[:3])
    other.restore(snap)
    assert other.torso_mass == env.torso_mass
    got = run(other, actions[12:])
    assert np.array_equal(np.array(got["obs"]), np.array(want["obs"]))
    assert got["reward"] == want["reward"] and got["x"] == want["x"]
    assert got["end"] == want["end"]


def test_a_snapshot_is_a_copy_and_keeps_the_end_of_an_episode():
    env = QuadrupedEnv()
    env.reset(0)
    env.step(ZERO)
    snap = env.snapshot()
    obs = snap["obs"].copy()
    env.step(ZERO)
    assert np.array_equal(snap["obs"], obs), "the snapshot changed with the env"
    env.restore(snap)
    snap["obs"][:] = 0.0
    assert env.snapshot()["obs"].any(), "the restored env shares the snapshot's array"
    assert env.step(ZERO)[4]["step"] == 2

    for _ in range(C.EPISODE_STEPS - 2):
        env.step(ZERO)
    ended = env.snapshot()
    assert ended["done"] and ended["t"] == C.EPISODE_STEPS
    fresh = QuadrupedEnv()
    fresh.reset(0)
    fresh.restore(ended)
    with pytest.raises(RuntimeError, match="the episode has ended"):
        fresh.step(ZERO)
