"""QuadrupedEnv against real MuJoCo: observation by name, determinism, episodes' ends,
bad input.

Every observation block is checked against what MuJoCo itself reports for the same
state, looked up by joint/body name, so a mis-indexed block cannot pass.
"""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np
import pytest

from common.envs.quadruped import ACT_DIM, OBS_DIM, EpisodeOver, QuadrupedEnv, env_spec
from common.envs.quadruped import config as C
from common.envs.quadruped.baselines import make_random, make_trot

ZERO = np.zeros(ACT_DIM)


def blocks(obs: np.ndarray) -> dict[str, np.ndarray]:
    """The observation cut into the spec's named blocks (the spec is what consumers
    read)."""
    return {b["name"]: obs[b["start"] : b["stop"]] for b in env_spec()["observation"]}


def sim_state(env: QuadrupedEnv) -> dict[str, np.ndarray]:
    d = env.data
    return {
        "qpos": d.qpos.copy(),
        "qvel": d.qvel.copy(),
        "time": np.array(d.time),
        "ctrl": d.ctrl.copy(),
        "act": d.act.copy(),
    }


def run_actions(env: QuadrupedEnv, seed: int, actions) -> dict[str, np.ndarray]:
    """reset(seed), apply `actions`, and keep every observation, reward and state
    row."""
    obs = [env.reset(seed)]
    qpos, qvel, rewards = [env.data.qpos.copy()], [env.data.qvel.copy()], []
    for a in actions:
        o, r, terminated, truncated, _ = env.step(a)
        obs.append(o)
        rewards.append(r)
        qpos.append(env.data.qpos.copy())
        qvel.append(env.data.qvel.copy())
        if terminated or truncated:
            break
    return {
        "obs": np.array(obs),
        "reward": np.array(rewards),
        "qpos": np.array(qpos),
        "qvel": np.array(qvel),
    }


# -- observation layout ----------------------------------------------------------------


def test_obs_and_action_dimensions(env):
    assert QuadrupedEnv.OBS_DIM == OBS_DIM == 23
    assert QuadrupedEnv.ACT_DIM == ACT_DIM == 8
    obs = env.reset(0)
    assert obs.shape == (OBS_DIM,) and obs.dtype == np.float64
    obs, *_ = env.step(ZERO)
    assert obs.shape == (OBS_DIM,)


def test_observation_blocks_equal_mujoco_by_name(env):
    """Along a tilting, moving random episode every block equals MuJoCo's own named
    quantity."""
    m = env.model
    policy = make_random(3)
    obs = env.reset(3)
    checked = 0
    for t in range(60):
        d = copy.copy(env.data)
        mujoco.mj_forward(
            m, d
        )  # derived quantities (xmat, cvel) for exactly this qpos/qvel
        b = blocks(obs)
        np.testing.assert_array_equal(
            b["joint_angle"], [d.joint(n).qpos[0] for n in C.JOINT_NAMES]
        )
        np.testing.assert_array_equal(
            b["joint_velocity"], [d.joint(n).qvel[0] for n in C.JOINT_NAMES]
        )
        torso = d.body("torso")
        np.testing.assert_allclose(
            b["torso_height"], [torso.xpos[2]], rtol=0, atol=1e-12
        )
        np.testing.assert_allclose(
            b["torso_up"], torso.xmat.reshape(3, 3)[:, 2], rtol=0, atol=1e-12
        )
        root = d.joint("root")
        np.testing.assert_array_equal(b["torso_velocity"], root.qvel[0:3])
        vel = np.zeros(6)  # [angular, linear] at the torso origin, world orientation
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, torso.id, vel, 0)
        np.testing.assert_allclose(b["torso_velocity"], vel[3:], rtol=0, atol=1e-9)
        checked += 1
        obs, _, terminated, truncated, _ = env.step(policy(obs, t))
        if terminated or truncated:
            break
    assert checked >= 20  # the comparison saw a real, moving trajectory
    assert np.abs(blocks(obs)["torso_up"][:2]).max() > 1e-3  # and a tilted torso


def test_reset_follows_the_spec_recipe(env):
    """A second implementation (the browser's live player) rebuilds reset from the spec
    alone."""
    spec = env_spec()
    for seed in (0, 7, 12345):
        obs = env.reset(seed)
        jitter = spec["reset"]["joint_jitter"]
        expected = np.asarray(spec["default_pose"]) + np.random.default_rng(
            seed
        ).uniform(-jitter, jitter, ACT_DIM)
        np.testing.assert_array_equal(blocks(obs)["joint_angle"], expected)
        assert obs[16] == spec["reset"]["height"]
        np.testing.assert_array_equal(blocks(obs)["torso_up"], [0.0, 0.0, 1.0])
        np.testing.assert_array_equal(env.data.qvel, 0.0)
        np.testing.assert_array_equal(env.data.ctrl, spec["default_pose"])


# -- determinism -----------------------------------------------------------------------


def test_same_seed_same_actions_is_bit_identical():
    actions = np.random.default_rng(1).uniform(-1, 1, (200, ACT_DIM))
    a = run_actions(QuadrupedEnv(), 5, actions)
    reused = QuadrupedEnv()
    run_actions(
        reused, 99, actions[::-1]
    )  # an unrelated episode first: reset must wipe it
    b = run_actions(reused, 5, actions)
    for key in a:
        assert a[key].shape == b[key].shape
        assert np.array_equal(a[key], b[key]), key


def test_different_seeds_differ():
    trot = make_trot()
    actions = [trot(None, t) for t in range(100)]
    a, b = (
        run_actions(QuadrupedEnv(), 0, actions),
        run_actions(QuadrupedEnv(), 1, actions),
    )
    assert not np.array_equal(a["obs"][0], b["obs"][0])
    assert not np.array_equal(a["qpos"][-1], b["qpos"][-1])


# -- how episodes end ------------------------------------------------------------------


def test_action_zero_stands_and_truncates_at_exactly_500_steps(env):
    env.reset(0)
    start = env.data.qpos[0:2].copy()
    for t in range(1, C.EPISODE_STEPS + 1):
        obs, _, terminated, truncated, info = env.step(ZERO)
        assert not terminated, f"stand fell at step {t}"
        assert info["step"] == t
        assert truncated == (t == C.EPISODE_STEPS), f"truncated={truncated} at step {t}"
        assert info["reward_terms"]["alive"] == 0.25  # the documented alive bonus
    assert C.EPISODE_STEPS == 500
    assert np.linalg.norm(env.data.qpos[0:2] - start) < 0.05
    assert (
        obs[19] > 0.99 and abs(obs[16] - C.RIDE_HEIGHT) < 0.03
    )  # level, at the ride height
    assert all(info["foot_contact"].values())


@pytest.mark.parametrize("push", ["roll_kick", "pitch_kick", "quat_90deg_roll"])
def test_pushed_over_torso_terminates(env, push):
    env.reset(0)
    for _ in range(10):
        env.step(ZERO)
    root = env.data.joint("root")
    if push == "roll_kick":
        root.qvel[3] = 40.0  # rad/s about x
    elif push == "pitch_kick":
        root.qvel[4] = 40.0  # rad/s about y
    else:
        root.qpos[3:7] = [math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0]
    for _ in range(1, 51):
        obs, _, terminated, truncated, info = env.step(ZERO)
        if terminated:
            break
    assert terminated and not truncated, f"{push}: not terminated within 50 steps"
    assert not info["physics_unstable"]
    assert (
        obs[16] < C.FALL_MIN_HEIGHT or obs[19] < C.FALL_MIN_UPRIGHT
    )  # the spec's fall rule held
    assert info["reward_terms"]["alive"] == 0.0
    with pytest.raises(EpisodeOver):
        env.step(ZERO)


def test_fall_rule_is_what_terminates():
    """Terminated exactly on the first step whose observation breaks the fall rule."""
    env = QuadrupedEnv()
    obs = env.reset(0)
    policy = make_random(2)
    for t in range(C.EPISODE_STEPS):
        obs, _, terminated, truncated, info = env.step(policy(obs, t))
        assert terminated == (
            obs[16] < C.FALL_MIN_HEIGHT or obs[19] < C.FALL_MIN_UPRIGHT
        ), t
        if terminated or truncated:
            break
    assert terminated  # random falls from this seed: the rule was exercised both ways


def test_step_before_reset_and_after_the_end_raises_until_reset(env):
    with pytest.raises(EpisodeOver, match="reset"):
        env.step(ZERO)
    env.reset(0)
    for _ in range(C.EPISODE_STEPS):
        env.step(ZERO)
    for _ in range(2):
        with pytest.raises(EpisodeOver, match="reset"):
            env.step(ZERO)
    env.reset(1)
    _, _, terminated, truncated, info = env.step(ZERO)
    assert info["step"] == 1 and not terminated and not truncated


# -- bad input -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "action, message",
    [
        (np.zeros(7), r"shape \(8,\).*\(7,\)"),
        (np.zeros(9), r"shape \(8,\).*\(9,\)"),
        (np.zeros((8, 1)), r"shape \(8,\).*\(8, 1\)"),
        (np.zeros((1, 8)), r"shape \(8,\).*\(1, 8\)"),
        (0.0, r"shape \(8,\).*\(\)"),
        ([], r"shape \(8,\).*\(0,\)"),
        ([0, 0, 0, np.nan, 0, 0, 0, 0], r"finite.*NaN or inf at indices \[3\]"),
        (
            [np.inf, 0, 0, 0, 0, 0, 0, -np.inf],
            r"finite.*NaN or inf at indices \[0, 7\]",
        ),
        ([np.nan] * 8, r"finite.*indices \[0, 1, 2, 3, 4, 5, 6, 7\]"),
    ],
)
def test_bad_action_raises_and_leaves_state_untouched(env, action, message):
    env.reset(0)
    for _ in range(5):
        env.step(np.full(ACT_DIM, 0.3))
    before = sim_state(env)
    with pytest.raises(ValueError, match=message):
        env.step(action)
    after = sim_state(env)
    for key in before:
        assert np.array_equal(before[key], after[key]), (
            f"{key} changed by a rejected action"
        )
    _, _, _, _, info = env.step(ZERO)  # the episode goes on where it was
    assert info["step"] == 6


@pytest.mark.parametrize(
    "seed,error,message",
    [
        (-1, ValueError, "reset: seed must be an integer >= 0, got -1"),
        (1.5, TypeError, r"reset: seed must be an integer >= 0, got 1\.5 \(float\)"),
        ("3", TypeError, r"reset: seed must be an integer >= 0, got '3' \(str\)"),
        (True, TypeError, r"reset: seed must be an integer >= 0, got True \(bool\)"),
    ],
)
def test_a_bad_reset_seed_is_named_with_its_valid_range(env, seed, error, message):
    with pytest.raises(error, match=f"^{message}$"):
        env.reset(seed)


def test_a_large_or_numpy_integer_seed_still_resets(env):
    assert np.array_equal(env.reset(np.int64(7)), QuadrupedEnv().reset(7))
    assert np.all(np.isfinite(env.reset(2**80)))


def test_actions_outside_the_box_are_clipped():
    big = np.array([5.0, -3.0, 1.0, -1.0, 2.0, -9.0, 0.5, 100.0])
    a = run_actions(QuadrupedEnv(), 0, [big] * 20)
    b = run_actions(QuadrupedEnv(), 0, [np.clip(big, -1, 1)] * 20)
    assert np.array_equal(a["qpos"], b["qpos"])


# -- unstable physics ------------------------------------------------------------------


def _nan_qvel(env):
    env.data.qvel[3] = np.nan


def _inf_qpos(env):
    env.data.joint("FL_knee").qpos[0] = np.inf


def _huge_qvel(env):
    env.data.qvel[:] = 1e11  # beyond MuJoCo's mjMAXVAL (1e10)


def _large_qvel(env):
    env.data.qvel[:] = 1e6


def _crazy_mass(env):
    env.model.body_mass[env.model.body("torso").id] = 1e9


@pytest.mark.parametrize(
    "break_physics",
    [_nan_qvel, _inf_qpos, _huge_qvel, _large_qvel, _crazy_mass],
    ids=lambda f: f.__name__.lstrip("_"),
)
def test_unstable_physics_terminates_with_flag_and_finite_obs(
    break_physics, tmp_path, monkeypatch
):
    """MuJoCo answers a bad state by warning and silently resetting the data to qpos0;
    the env must notice (any of the bad-qpos / bad-qvel / bad-qacc warnings) instead of
    carrying on."""
    monkeypatch.chdir(tmp_path)  # MuJoCo appends its warnings to ./MUJOCO_LOG.TXT
    env = QuadrupedEnv()
    env.reset(0)
    for _ in range(10):
        last_obs, *_ = env.step(ZERO)
    break_physics(env)
    obs, reward, terminated, truncated, info = env.step(ZERO)
    assert info["physics_unstable"] is True
    assert terminated and not truncated
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    np.testing.assert_array_equal(
        obs, last_obs
    )  # the last finite observation, not a teleported one
    with pytest.raises(EpisodeOver):
        env.step(ZERO)
    assert np.all(np.isfinite(env.reset(0)))


def test_stable_episode_never_flags_unstable(env):
    obs = env.reset(0)
    policy = make_trot()
    for t in range(100):
        obs, _, _, _, info = env.step(policy(obs, t))
        assert info["physics_unstable"] is False


# -- reward and info -------------------------------------------------------------------

DOCUMENTED_REWARD = {
    "forward": 2.0,
    "upright": 0.25,
    "height": 0.25,
    "alive": 0.25,
    "action": -0.1,
}
"""The task's reward as designed (config.py's table, written out here independently): a
changed weight must fail this test, not be read back from the constant under test."""


def test_reward_is_the_sum_of_five_named_weighted_terms(env):
    obs = env.reset(0)
    policy = make_random(2)
    w = DOCUMENTED_REWARD
    for t in range(30):
        action = policy(obs, t)
        obs, reward, terminated, truncated, info = env.step(action)
        terms = info["reward_terms"]
        assert list(terms) == ["forward", "upright", "height", "alive", "action"]
        assert reward == pytest.approx(sum(terms.values()), abs=1e-12)
        assert terms["forward"] == pytest.approx(w["forward"] * obs[20], abs=1e-12)
        assert terms["upright"] == pytest.approx(w["upright"] * obs[19], abs=1e-12)
        bell = math.exp(
            -(((obs[16] - 0.31) / 0.05) ** 2)
        )  # ride height 0.31 m, width 0.05
        assert terms["height"] == pytest.approx(w["height"] * bell, abs=1e-12)
        assert terms["alive"] == (0.0 if terminated else w["alive"])
        penalty = np.mean(np.clip(action, -1, 1) ** 2)
        assert terms["action"] == pytest.approx(w["action"] * penalty, abs=1e-12)
        assert info["torso_x"] == env.data.joint("root").qpos[0]
        if terminated or truncated:
            break
    assert env_spec()["reward"] == {
        "weights": DOCUMENTED_REWARD,
        "ride_height": 0.31,
        "ride_height_width": 0.05,
    }


def test_foot_contacts_follow_the_feet(env):
    env.reset(0)
    for _ in range(25):
        _, _, _, _, info = env.step(ZERO)
    assert list(info["foot_contact"]) == ["FL", "FR", "HL", "HR"]
    assert info["foot_contact"] == {"FL": True, "FR": True, "HL": True, "HR": True}
    env.data.joint("root").qpos[2] = 1.0  # lift the whole body clear of the floor
    env.data.qvel[:] = 0.0
    _, _, _, _, info = env.step(ZERO)
    assert info["foot_contact"] == {"FL": False, "FR": False, "HL": False, "HR": False}


# -- the body: torso mass for domain randomization -------------------------------------


def test_torso_mass_scale_changes_mass_survives_reset_and_1_restores_exactly():
    env = QuadrupedEnv()
    torso = env.model.body("torso").id
    mass0, inertia0 = env.model.body_mass.copy(), env.model.body_inertia.copy()
    others = np.arange(env.model.nbody) != torso
    for scale in (1.3, 0.8, 1.2, 0.7, 1.5):
        env.set_torso_mass_scale(scale)
        assert env.torso_mass == pytest.approx(scale * mass0[torso], rel=1e-12)
        np.testing.assert_allclose(
            env.model.body_inertia[torso], scale * inertia0[torso], rtol=1e-12
        )
        assert np.array_equal(env.model.body_mass[others], mass0[others])
        env.reset(0)
        assert env.torso_mass == pytest.approx(scale * mass0[torso], rel=1e-12)
        env.set_torso_mass_scale(1.0)
        assert env.torso_mass == env.nominal_torso_mass == mass0[torso]
        assert np.array_equal(env.model.body_mass, mass0)
        drift = env.model.body_inertia[torso] - inertia0[torso]
        assert np.array_equal(env.model.body_inertia, inertia0), (
            f"torso inertia off by {drift} after {scale} then 1.0"
        )


def test_torso_mass_scale_changes_the_physics():
    trot = make_trot()
    actions = [trot(None, t) for t in range(100)]
    nominal = run_actions(QuadrupedEnv(), 0, actions)
    heavy_env = QuadrupedEnv()
    heavy_env.set_torso_mass_scale(1.5)
    heavy = run_actions(heavy_env, 0, actions)
    assert not np.array_equal(nominal["qpos"][-1], heavy["qpos"][-1])
    heavy_env.set_torso_mass_scale(1.0)
    restored = run_actions(heavy_env, 0, actions)
    assert np.array_equal(nominal["qpos"], restored["qpos"])


@pytest.mark.parametrize("scale", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_torso_mass_scale_raises(env, scale):
    mass0 = env.torso_mass
    with pytest.raises(ValueError, match="torso mass scale"):
        env.set_torso_mass_scale(scale)
    assert env.torso_mass == mass0


@pytest.mark.parametrize("scale", [True, "2"], ids=["EQ17c-bool", "EQ17d-string"])
def test_a_torso_mass_scale_that_is_not_a_number_is_a_type_error(env, scale):
    """Issue 38's EQ17c and EQ17d: True once scaled the torso by 1.0 and '2' failed
    inside numpy; both are refused by name, before the model changes."""
    mass0 = env.torso_mass
    with pytest.raises(TypeError, match="torso mass scale must be a number"):
        env.set_torso_mass_scale(scale)
    assert env.torso_mass == mass0
