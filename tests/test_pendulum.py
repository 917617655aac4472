"""PendulumEnv against real MuJoCo: the observation from the hinge by name, seeded
starts, an episode that only ever ends by its time limit, the one evaluate(), and the
hand-written swing-up against doing nothing."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from common.envs import ROBOTS
from common.envs.pendulum import (
    ACT_DIM,
    EpisodeOver,
    PendulumEnv,
    env_spec,
    evaluate,
    evaluate_many,
    lowest_start,
)
from common.envs.pendulum import config as C
from common.envs.pendulum.baselines import BASELINES, baseline_summaries, make_swing_up

HELD_OUT = list(range(1000, 1012))


def hinge(env: PendulumEnv) -> tuple[float, float]:
    """The hinge's angle and rate as MuJoCo reports them, looked up by name."""
    joint = env.model.joint(C.JOINT)
    qpos = env.data.qpos[env.model.jnt_qposadr[joint.id]]
    qvel = env.data.qvel[env.model.jnt_dofadr[joint.id]]
    return float(qpos), float(qvel)


def test_observation_is_cos_sin_and_rate_of_the_hinge_in_the_spec_layout():
    env = PendulumEnv()
    env.reset(7)
    for t in range(30):
        obs, *_ = env.step(np.array([math.sin(t / 3.0)]))
        angle, rate = hinge(env)
        named = {
            b["name"]: obs[b["start"] : b["stop"]] for b in env_spec()["observation"]
        }
        assert named["angle_cos"][0] == pytest.approx(math.cos(angle), abs=1e-12)
        assert named["angle_sin"][0] == pytest.approx(math.sin(angle), abs=1e-12)
        assert named["angular_velocity"][0] == pytest.approx(rate, abs=1e-12)


def test_angle_zero_is_straight_up_and_gravity_pulls_it_down():
    """The tip of a pole started just right of up falls further right and down."""
    env = PendulumEnv()
    env.reset(0)
    env.data.qpos[:] = 0.05
    env.data.qvel[:] = 0.0
    tip = env.model.site("tip").id
    mujoco.mj_forward(env.model, env.data)
    z0 = env.data.site_xpos[tip][2]
    assert z0 == pytest.approx(math.cos(0.05), abs=1e-9)  # a 1 m pole, hinge at 0
    for _ in range(10):
        env.step(np.zeros(ACT_DIM))
    assert env.angle > 0.05 and env.data.site_xpos[tip][2] < z0


def test_starts_are_seeded_spread_over_the_circle_and_within_the_speed_bound():
    env = PendulumEnv()
    starts = [env.reset(s) for s in range(200)]
    assert np.array_equal(env.reset(11), starts[11])
    angles = np.array([math.atan2(o[1], o[0]) for o in starts])
    assert angles.min() < -2.5 and angles.max() > 2.5  # both sides, near hanging
    assert np.abs([o[2] for o in starts]).max() <= C.RESET_MAX_SPEED


def test_the_hero_rule_picks_the_start_nearest_hanging_from_the_starts_alone():
    env = PendulumEnv()
    seeds = list(range(1000, 1010))
    from_top = []
    for seed in seeds:
        env.reset(seed)
        from_top.append(abs(env.angle))
    index, rule = lowest_start(seeds)
    assert from_top[index] == max(from_top) and from_top[index] > 2.5
    assert "hanging" in rule
    assert lowest_start(seeds[::-1])[0] == len(seeds) - 1 - index


def test_an_episode_is_truncated_at_its_time_limit_and_never_terminated():
    env = PendulumEnv()
    policy = BASELINES["random"](3)
    obs = env.reset(3)
    for t in range(1, C.EPISODE_STEPS + 1):
        obs, reward, terminated, truncated, info = env.step(policy(obs, t))
        assert not terminated
        assert truncated == (t == C.EPISODE_STEPS)
        assert reward == pytest.approx(sum(info["reward_terms"].values()))
    with pytest.raises(EpisodeOver):
        env.step(np.zeros(ACT_DIM))


def test_reward_terms_are_the_spec_weights_times_uprightness_and_effort():
    env = PendulumEnv()
    env.reset(5)
    obs, reward, _, _, info = env.step(np.array([0.6]))
    up = (1.0 + obs[0]) / 2.0
    assert info["reward_terms"]["upright"] == pytest.approx(
        C.REWARD_WEIGHTS["upright"] * up
    )
    assert info["reward_terms"]["effort"] == pytest.approx(
        C.REWARD_WEIGHTS["effort"] * 0.36
    )
    _, _, _, _, clipped = env.step(np.array([7.0]))  # clipped to 1 before it acts
    assert clipped["reward_terms"]["effort"] == pytest.approx(
        C.REWARD_WEIGHTS["effort"]
    )


@pytest.mark.parametrize(
    "action, message",
    [(np.zeros(2), "shape"), (np.array([np.nan]), "finite")],
)
def test_bad_actions_are_refused_by_name(action, message):
    env = PendulumEnv()
    env.reset(0)
    with pytest.raises(ValueError, match=message):
        env.step(action)


@pytest.mark.parametrize("seed", [-1, 1.5, True])
def test_bad_seeds_are_refused(seed):
    with pytest.raises((TypeError, ValueError), match="seed must be an integer"):
        PendulumEnv().reset(seed)


def test_snapshot_and_restore_continue_bit_for_bit():
    env = PendulumEnv()
    env.reset(9)
    for t in range(40):
        env.step(np.array([math.cos(t)]))
    snap = env.snapshot()
    ahead = [env.step(np.array([0.3]))[0] for _ in range(20)]
    other = PendulumEnv()
    other.reset(1)
    other.restore(snap)
    again = [other.step(np.array([0.3]))[0] for _ in range(20)]
    assert np.array_equal(np.array(ahead), np.array(again))


def test_lockstep_evaluation_gives_each_episode_as_alone():
    swing_up = make_swing_up()
    alone = [evaluate(swing_up, s).summary() for s in HELD_OUT]
    batch = evaluate_many(
        lambda obs, t: np.stack([swing_up(o, t) for o in obs]),
        HELD_OUT,
        [PendulumEnv() for _ in HELD_OUT],
    )
    assert [s.summary() for s in batch] == alone


def test_the_hand_written_swing_up_balances_where_doing_nothing_never_does():
    """Over a dozen held-out starts: the energy pump and PD catch hold the pole up for
    most of every episode and end upright; zero and random torque never get it up."""
    runs = baseline_summaries(HELD_OUT)
    swing = runs["swing_up"]
    assert min(s["upright_time"] for s in swing) > 5.0
    assert all(abs(s["final_angle"]) < C.UPRIGHT_WITHIN for s in swing)
    for name in ("zero", "random"):
        assert max(s["upright_time"] for s in runs[name]) < 1.0, name
        assert np.mean([s["episode_return"] for s in runs[name]]) < np.mean(
            [s["episode_return"] for s in swing]
        )


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.package)
def test_a_robots_outcome_and_live_rules_agree_on_whether_episodes_end_early(robot):
    assert robot.outcome.terminates == (robot.page.live.ending != "truncation")


def test_the_specs_torques_are_what_mujoco_applies():
    """motor_max_torque is the hinge torque of full control, gravity_max_torque the
    torque of gravity on the level pole: the numbers the page states, from the MJCF."""
    spec, env = env_spec(), PendulumEnv()
    model, data = env.model, env.data
    hinge = model.joint(C.JOINT).dofadr[0]
    data.qpos[:], data.qvel[:], data.ctrl[:] = math.pi / 2, 0.0, 1.0  # level, full on
    mujoco.mj_forward(model, data)
    assert data.qfrc_actuator[hinge] == pytest.approx(spec["motor_max_torque"])
    assert abs(data.qfrc_bias[hinge]) == pytest.approx(spec["gravity_max_torque"])
    assert spec["motor_max_torque"] < spec["gravity_max_torque"]
