"""The yardsticks a learned swing-up is measured against: do nothing, act at random, or
the controller a person could write.

    python -m common.envs.pendulum.baselines          # the baselines table, seed 0
    python -m common.envs.pendulum.baselines --json   # the same, as JSON

The hand-written controller pumps energy until the pole has just enough to coast to
the top, then catches it there with a PD loop. Energy E = I w^2 / 2 + m g c (cos q - 1)
is 0 for the pole at rest straight up (q the angle from up, w its rate, c the distance
from the hinge to the centre of mass); torque along w adds energy at the rate u w, so
`u = sign(w) * k (0 - E)` drives E to 0, and near the top the PD loop holds it.
"""

from __future__ import annotations

import math

import numpy as np

from .. import robot_package
from . import config as C
from .env import PendulumEnv
from .evaluate import EpisodeStats, Policy, evaluate

PUMP_GAIN = 1.0
"""Action per joule of missing energy while swinging up."""
CATCH_WITHIN = 0.5
"""Radians from up where the PD loop takes over from the pump."""
CATCH_KP, CATCH_KD = 20.0, 4.0
"""N m per radian and N m per rad/s of the PD catch (gravity pulls with m g c = 4.9 N m
per radian near the top, so KP must exceed that)."""


def zero(obs: np.ndarray, t: int) -> np.ndarray:
    """No torque: the pole swings and settles hanging."""
    return np.zeros(C.ACT_DIM)


def make_random(seed: int) -> Policy:
    """Uniform actions in [-1, 1] from a generator seeded once per episode."""
    rng = np.random.default_rng(seed)
    return lambda obs, t: rng.uniform(-1.0, 1.0, C.ACT_DIM)


def make_swing_up(env: PendulumEnv | None = None) -> Policy:
    """Energy pumping, then a PD catch at the top; the pole's mass, centre of mass and
    inertia about the hinge are read from the MJCF, and the motor's gear converts
    torque to action."""
    model = (env or PendulumEnv()).model
    pole = model.body(C.POLE_BODY).id
    mass, com = float(model.body_mass[pole]), float(model.body_ipos[pole][2])
    inertia = float(model.body_inertia[pole][1]) + mass * com**2  # parallel axes
    gravity = -float(model.opt.gravity[2])
    gear = float(model.actuator(C.ACTUATOR).gear[0])

    def swing_up(obs: np.ndarray, t: int) -> np.ndarray:
        cos, sin, rate = obs
        angle = math.atan2(sin, cos)
        if abs(angle) < CATCH_WITHIN:
            torque = -(CATCH_KP * angle + CATCH_KD * rate)
            return np.clip([torque / gear], -1.0, 1.0)
        energy = 0.5 * inertia * rate**2 + mass * gravity * com * (cos - 1.0)
        direction = 1.0 if rate >= 0.0 else -1.0  # at rest, push either way
        return np.clip([direction * PUMP_GAIN * -energy], -1.0, 1.0)

    return swing_up


BASELINES = {
    "zero": lambda seed: zero,
    "random": make_random,
    "swing_up": lambda seed: make_swing_up(),
}
"""Name -> factory(seed) -> policy, in the order tables show them."""


def run_baselines(seed: int = 0) -> dict[str, EpisodeStats]:
    """Every baseline, one episode each from reset(seed)."""
    return {name: evaluate(factory(seed), seed) for name, factory in BASELINES.items()}


def baseline_summaries(seeds: list[int]) -> dict[str, list[dict]]:
    """Every baseline from each of `seeds` (one env, reset for each): name -> one
    EpisodeStats.summary() per seed."""
    return robot_package.baseline_summaries(BASELINES, evaluate, seeds, PendulumEnv())


def format_table(results: dict[str, EpisodeStats]) -> str:
    lines = [f"{'policy':<9} {'upright':>8} {'final':>8} {'return':>8} {'len':>4}"]
    lines.append("-" * len(lines[0]))
    for name, s in results.items():
        lines.append(
            f"{name:<9} {s.upright_time:>7.2f}s {s.final_angle:>+7.2f}r "
            f"{s.episode_return:>8.1f} {s.length:>4}"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    return robot_package.baselines_main("pendulum", run_baselines, format_table, argv)


if __name__ == "__main__":
    raise SystemExit(main())
