"""Each chapter's `env` region, the part of its program that differs from chapter to
chapter, held to what its docstrings and the pages say: the env the loop trains in,
how each training episode is reset (a fresh seed from TRAINING_SEEDS, never a held-out
one; chapter 2.5's torso mass; chapter 2.7's whole body, drawn and written), what the
agent sees (chapter 2.5's velocity mask), and the held-out evaluation (always on the
nominal body). Also chapter 2.7's `randomizer`: its draws are replayed here from a
copy of the run's generator, so each parameter is checked to be the right draw from
the right range, not only inside it.

Real MuJoCo and the real envs throughout; each program is loaded under its dotted
name (tests/sac_helpers.py), so `benchmarks/mutation_score.py` reaches it."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from sac_helpers import load_randomize, load_sac, load_walk_program

from common.envs.pendulum import PendulumEnv
from common.envs.pendulum.evaluate import evaluate_many as pendulum_evaluate_many
from common.envs.quadruped import QuadrupedEnv
from common.envs.quadruped.config import CONTROL_PERIOD
from common.envs.quadruped.env import OBS
from common.envs.quadruped.evaluate import evaluate_many as quadruped_evaluate_many

HELD_OUT = [0, 1]
"""Two held-out starts: seeds below 2**31, where training never resets."""


@pytest.fixture(scope="module")
def sac():
    return load_sac()


@pytest.fixture(scope="module")
def walk():
    return load_walk_program()


@pytest.fixture(scope="module")
def randomize():
    return load_randomize()


def pendulum_policy(obs: np.ndarray, t: int = 0) -> np.ndarray:
    """A batched policy with something to do: push along the angular velocity."""
    return np.clip(obs[:, 2:3], -1.0, 1.0)


def quadruped_policy(obs: np.ndarray, t: int = 0) -> np.ndarray:
    """A batched policy that moves the legs (the body's mass then shows)."""
    return np.tanh(obs[:, :8])


def replayed_seeds(rng: np.random.Generator, n: int, training_seeds) -> list[int]:
    low, high = training_seeds
    return [int(rng.integers(low, high)) for _ in range(n)]


# -- chapter 2.2: the pendulum as it is ------------------------------------------------


def test_the_pendulum_trains_in_a_plain_pendulum(sac):
    cfg, rng = sac.Config(), np.random.default_rng(0)
    state = copy.deepcopy(rng.bit_generator.state)
    env = sac.training_env(cfg, rng)
    assert type(env) is PendulumEnv
    assert rng.bit_generator.state == state  # nothing drawn: one body for every episode


def test_each_pendulum_episode_resets_from_a_fresh_training_seed(sac):
    cfg, rng = sac.Config(), np.random.default_rng(3)
    twin = copy.deepcopy(rng)
    env, fresh = sac.training_env(cfg, rng), PendulumEnv()
    low, high = sac.TRAINING_SEEDS
    assert low >= 2**31 > max(HELD_OUT)
    seeds = replayed_seeds(twin, 5, sac.TRAINING_SEEDS)
    assert len(set(seeds)) == 5
    for seed in seeds:
        obs = sac.reset_training_episode(env, cfg, rng)
        np.testing.assert_array_equal(obs, fresh.reset(seed=seed))
        assert low <= seed < high
    assert rng.bit_generator.state == twin.bit_generator.state


def test_the_pendulums_held_out_evaluation_is_evaluate_many_on_those_starts(sac):
    got = sac.evaluate_held_out(
        pendulum_policy, HELD_OUT, [PendulumEnv(), PendulumEnv()]
    )
    want = pendulum_evaluate_many(
        pendulum_policy, HELD_OUT, [PendulumEnv(), PendulumEnv()]
    )
    assert got == [s.summary() for s in want]
    assert got[0] != got[1]


# -- chapter 2.5: the quadruped as the agent sees it, its torso mass randomized --------


def test_the_mask_hides_the_torso_velocity_only_when_blind(walk):
    blind = walk.observation_mask(walk.parse_config(["--blind_velocity"]))
    want = np.ones(walk.OBS_DIM)
    np.testing.assert_array_equal(walk.observation_mask(walk.parse_config([])), want)
    want[OBS["torso_velocity"]] = 0.0
    np.testing.assert_array_equal(blind, want)


@pytest.mark.parametrize("blind", [False, True])
def test_the_agents_view_masks_reset_and_step_and_passes_the_rest_on(walk, blind):
    """What the loop gets is what the actor acts on and the buffer stores for the
    critics: the masked observation, at reset and at every step."""
    cfg = walk.parse_config(["--blind_velocity"] if blind else [])
    mask = walk.observation_mask(cfg)
    view, raw = walk.training_env(cfg, np.random.default_rng(0)), QuadrupedEnv()
    assert type(view.env) is QuadrupedEnv
    np.testing.assert_array_equal(view.obs_mask, mask)
    np.testing.assert_array_equal(view.reset(seed=5), raw.reset(5) * mask)
    for _ in range(10):
        action = np.full(walk.ACT_DIM, 0.4)
        got, want = view.step(action), raw.step(action)
        np.testing.assert_array_equal(got[0], want[0] * mask)
        assert got[1:4] == want[1:4]
        assert got[4].keys() == want[4].keys()
    velocity = got[0][OBS["torso_velocity"]]
    assert np.all(velocity == 0.0) if blind else np.any(velocity != 0.0)
    assert np.any(raw.observe()[OBS["torso_velocity"]] != 0.0)


@pytest.mark.parametrize("blind", [False, True])
def test_each_walk_episode_draws_a_torso_mass_then_a_fresh_training_seed(walk, blind):
    argv = ["--dr_mass_frac", "0.3"] + (["--blind_velocity"] if blind else [])
    cfg, rng = walk.parse_config(argv), np.random.default_rng(4)
    twin = copy.deepcopy(rng)
    view = walk.training_env(cfg, rng)
    low, high = walk.TRAINING_SEEDS
    scales = []
    for _ in range(40):
        scale = twin.uniform(1.0 - 0.3, 1.0 + 0.3)
        seed = int(twin.integers(low, high))
        obs = walk.reset_training_episode(view, cfg, rng)
        assert view.env.torso_mass == pytest.approx(scale * view.env.nominal_torso_mass)
        body = QuadrupedEnv()
        body.set_torso_mass_scale(scale)
        np.testing.assert_array_equal(obs, body.reset(seed) * view.obs_mask)
        np.testing.assert_array_equal(view.env.model.body_mass, body.model.body_mass)
        scales.append(scale)
    assert min(scales) < 0.8 and max(scales) > 1.2  # the whole range, both ends
    assert rng.bit_generator.state == twin.bit_generator.state


def test_without_domain_randomization_every_walk_episode_is_the_nominal_body(walk):
    cfg = walk.parse_config(["--no-domain-rand", "--dr_mass_frac", "0.3"])
    rng = np.random.default_rng(4)
    twin = copy.deepcopy(rng)
    view = walk.training_env(cfg, rng)
    view.env.set_torso_mass_scale(1.25)  # a body left over from elsewhere
    for seed in replayed_seeds(twin, 3, walk.TRAINING_SEEDS):  # no mass drawn
        obs = walk.reset_training_episode(view, cfg, rng)
        assert view.env.torso_mass == view.env.nominal_torso_mass
        np.testing.assert_array_equal(obs, QuadrupedEnv().reset(seed))
    assert rng.bit_generator.state == twin.bit_generator.state


def test_walks_held_out_evaluation_is_always_on_the_nominal_body(walk):
    heavy = [QuadrupedEnv(), QuadrupedEnv()]
    for env in heavy:
        env.set_torso_mass_scale(1.4)  # as a training episode may have left it
    nominal = quadruped_evaluate_many(
        quadruped_policy, HELD_OUT, [QuadrupedEnv(), QuadrupedEnv()]
    )
    on_heavy = quadruped_evaluate_many(quadruped_policy, HELD_OUT, copy.deepcopy(heavy))
    assert [s.summary() for s in on_heavy] != [s.summary() for s in nominal]
    got = walk.evaluate_held_out(quadruped_policy, HELD_OUT, heavy)
    assert got == [s.summary() for s in nominal]
    assert all(env.torso_mass == env.nominal_torso_mass for env in heavy)


# -- chapter 2.7: a new body every episode, shoved now and then ------------------------

RANGES = [
    "--friction_min", "0.3", "--friction_max", "1.7",
    "--mass_min", "0.6", "--mass_max", "1.5",
    "--strength_min", "0.5", "--strength_max", "1.1",
    "--latency_max", "3",
]  # fmt: skip
"""Ranges none of which is the default, and all different, so each draw shows which
range it came from."""


def replayed_body(randomize, cfg, rng):
    """What draw_body should give, drawn here in its order: friction, mass, strength,
    latency."""
    return randomize.Body(
        friction=rng.uniform(cfg.friction_min, cfg.friction_max),
        mass_scale=rng.uniform(cfg.mass_min, cfg.mass_max),
        strength=rng.uniform(cfg.strength_min, cfg.strength_max),
        latency=int(rng.integers(0, cfg.latency_max + 1)),
    )


def test_a_body_is_each_flags_uniform_draw_from_the_runs_generator(randomize):
    cfg, rng = randomize.parse_config(RANGES), np.random.default_rng(5)
    twin = copy.deepcopy(rng)
    bodies = [randomize.draw_body(cfg, rng) for _ in range(300)]
    assert bodies == [replayed_body(randomize, cfg, twin) for _ in range(300)]
    assert rng.bit_generator.state == twin.bit_generator.state
    assert {b.latency for b in bodies} == {0, 1, 2, 3}
    for name, low, high in (
        ("friction", 0.3, 1.7),
        ("mass_scale", 0.6, 1.5),
        ("strength", 0.5, 1.1),
    ):
        values = [getattr(b, name) for b in bodies]
        assert low <= min(values) < low + 0.05 * (high - low), name
        assert high - 0.05 * (high - low) < max(values) <= high, name


def test_the_training_env_is_shoved_with_the_runs_config_and_generator(randomize):
    cfg, rng = randomize.parse_config(RANGES), np.random.default_rng(0)
    env = randomize.training_env(cfg, rng)
    assert isinstance(env, randomize.ShovedQuadruped) and isinstance(env, QuadrupedEnv)
    assert env.cfg is cfg and env.rng is rng


def test_each_randomized_episode_writes_a_new_body_then_resets_from_a_training_seed(
    randomize,
):
    cfg, rng = randomize.parse_config(RANGES), np.random.default_rng(6)
    twin = copy.deepcopy(rng)
    env = randomize.training_env(cfg, rng)
    low, high = randomize.TRAINING_SEEDS
    for _ in range(4):
        body = replayed_body(randomize, cfg, twin)
        seed = int(twin.integers(low, high))
        obs = randomize.reset_training_episode(env, cfg, rng)
        want = QuadrupedEnv()
        want.set_floor_friction(body.friction)
        want.set_torso_mass_scale(body.mass_scale)
        want.set_motor_strength(body.strength)
        want.set_action_latency(body.latency)
        np.testing.assert_array_equal(obs, want.reset(seed))
        for field in ("geom_friction", "body_mass", "actuator_gainprm"):
            np.testing.assert_array_equal(
                getattr(env.model, field), getattr(want.model, field)
            )
        assert env.latency_steps == body.latency
    assert rng.bit_generator.state == twin.bit_generator.state


def test_each_shove_is_drawn_as_the_docstring_says_and_the_step_is_the_envs(randomize):
    """At each step: a shove with probability control_period / shove_every, then its
    direction (a fair coin) and its strength U(0, shove_max), all from the run's
    generator; then the quadruped's own step."""
    argv = ["--shove_every", "0.1", "--shove_max", "0.7"]
    cfg, rng = randomize.parse_config(argv), np.random.default_rng(8)
    twin = copy.deepcopy(rng)
    env, plain = randomize.ShovedQuadruped(cfg, rng), QuadrupedEnv()
    shoves, real_shove = [], env.shove

    def spy(direction, scale=1.0):
        shoves.append((direction, scale))
        real_shove(direction, scale)

    env.shove = spy
    env.reset(2)
    plain.reset(2)
    action, drawn = np.full(8, 0.2), []
    for _ in range(150):
        if twin.random() < CONTROL_PERIOD / 0.1:
            direction = 1 if twin.random() < 0.5 else -1
            drawn.append((direction, twin.uniform(0.0, 0.7)))
            plain.shove(*drawn[-1])
        got, stepped = env.step(action), plain.step(action)
        assert shoves == drawn
        np.testing.assert_array_equal(got[0], stepped[0])
        assert got[1:4] == stepped[1:4]
        if got[2] or got[3]:
            break
    assert rng.bit_generator.state == twin.bit_generator.state
    assert {d for d, _ in shoves} == {-1, 1} and len(shoves) > 10


def test_the_randomized_chapters_held_out_evaluation_is_evaluate_many(randomize):
    envs = [QuadrupedEnv(), QuadrupedEnv()]
    got = randomize.evaluate_held_out(quadruped_policy, HELD_OUT, envs)
    want = quadruped_evaluate_many(
        quadruped_policy, HELD_OUT, [QuadrupedEnv(), QuadrupedEnv()]
    )
    assert got == [s.summary() for s in want] and got[0] != got[1]
