"""The yardsticks a learned gait is measured against: stand still, thrash randomly, or
trot.

    python -m common.envs.quadruped.baselines          # the baselines table, seed 0
    python -m common.envs.quadruped.baselines --json   # the same, as JSON

The trot is the hand-written controller: diagonal pairs (FL+HR, FR+HL) sweep their hips
fore and aft in anti-phase, and each knee folds while its leg swings forward.
"""

from __future__ import annotations

import math

import numpy as np

from .. import robot_package
from . import config as C
from .evaluate import EpisodeStats, Policy, evaluate

TROT_FREQUENCY = 2.0
"""Hz: gait cycles per second (one stride of each diagonal pair per cycle)."""
TROT_HIP_AMPLITUDE = 0.25
"""Radians: each hip sweeps ±this around the crouch."""
TROT_KNEE_LIFT = 0.2
"""Radians: extra knee fold at the middle of a leg's forward swing (0 in stance)."""

_LEG_PHASE = {"FL": 0.0, "HR": 0.0, "FR": math.pi, "HL": math.pi}
"""Diagonal pairs share a phase; the two pairs are half a cycle apart."""


def stand(obs: np.ndarray, t: int) -> np.ndarray:
    """Action 0: hold the crouch."""
    return np.zeros(C.ACT_DIM)


def make_random(seed: int) -> Policy:
    """Uniform actions in [-1, 1] from a generator seeded once per episode."""
    rng = np.random.default_rng(seed)
    return lambda obs, t: rng.uniform(-1.0, 1.0, C.ACT_DIM)


def make_trot(
    frequency: float = TROT_FREQUENCY,
    hip_amplitude: float = TROT_HIP_AMPLITUDE,
    knee_lift: float = TROT_KNEE_LIFT,
) -> Policy:
    """An open-loop sinusoidal trot, returned as actions (offsets / ACTION_SCALE).

    A negative hip angle swings a thigh forward, so the hip offset is -A sin(phase) and
    a leg swings forward while cos(phase) > 0; its knee then folds further in its own
    bending direction (the sign of its crouch angle) by knee_lift * cos(phase)."""
    phase0 = np.array([_LEG_PHASE[n.split("_")[0]] for n in C.JOINT_NAMES])
    is_hip = np.array([n.endswith("_hip") for n in C.JOINT_NAMES], dtype=float)
    knee_sign = np.sign(C.DEFAULT_POSE) * (1.0 - is_hip)

    def trot(obs: np.ndarray, t: int) -> np.ndarray:
        phase = 2.0 * math.pi * frequency * t * C.CONTROL_PERIOD + phase0
        offset = (
            -hip_amplitude * np.sin(phase) * is_hip
            + knee_lift * np.maximum(0.0, np.cos(phase)) * knee_sign
        )
        return np.clip(offset / C.ACTION_SCALE, -1.0, 1.0)

    return trot


BASELINES = {
    "stand": lambda seed: stand,
    "random": make_random,
    "trot": lambda seed: make_trot(),
}
"""Name -> factory(seed) -> policy, in the order tables show them."""


def run_baselines(seed: int = 0) -> dict[str, EpisodeStats]:
    """Every baseline, one episode each from reset(seed), on the nominal body."""
    return {name: evaluate(factory(seed), seed) for name, factory in BASELINES.items()}


def baseline_summaries(seeds: list[int]) -> dict[str, list[dict]]:
    """Every baseline from each of `seeds` (a fresh env for each episode): name -> one
    EpisodeStats.summary() per seed."""
    return robot_package.baseline_summaries(BASELINES, evaluate, seeds, None)


def format_table(results: dict[str, EpisodeStats]) -> str:
    lines = [
        f"{'policy':<8} {'fwd_dist':>9} {'fwd_vel':>10} {'return':>8} {'len':>4}  fell",
        "-" * 50,
    ]
    for name, s in results.items():
        lines.append(
            f"{name:<8} {s.forward_distance:>+8.3f}m "
            f"{s.mean_forward_velocity:>+7.3f}m/s "
            f"{s.episode_return:>8.1f} {s.length:>4}  {'yes' if s.terminated else 'no'}"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    return robot_package.baselines_main("quadruped", run_baselines, format_table, argv)


if __name__ == "__main__":
    raise SystemExit(main())
