"""One evaluation routine for every pendulum controller: baselines, SAC evals, the hero
rollout, the tests.

A policy is any callable `policy(obs, t) -> action` (t is the control step, 0-based),
so the hand-written swing-up and a learned actor are measured the same way.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from common.lockstep import BatchPolicy, run_lockstep

from .config import REWARD_WEIGHTS
from .env import PendulumEnv

Policy = Callable[[np.ndarray, int], np.ndarray]


@dataclass
class EpisodeStats:
    """What one episode measured. Times in seconds."""

    seed: int
    upright_time: float
    """Seconds the pole spent within UPRIGHT_WITHIN of straight up."""
    final_angle: float
    """Radians from straight up at the end, in [-pi, pi)."""
    episode_return: float
    length: int
    """Control steps taken: always EPISODE_STEPS, as nothing ends it early."""
    terminated: bool
    """Always False: the pendulum has no failure that ends the task."""
    term_returns: dict[str, float]
    """Each reward term's weighted sum over the episode."""

    def summary(self) -> dict:
        """The scalar fields, for tables, CSV rows and JSON records."""
        return {
            "seed": self.seed,
            "upright_time": self.upright_time,
            "final_angle": self.final_angle,
            "episode_return": self.episode_return,
            "length": self.length,
            "terminated": self.terminated,
            **{f"return_{k}": v for k, v in self.term_returns.items()},
        }


class EpisodeTally:
    """Sums one episode's reward, its terms and its upright steps as it runs."""

    def __init__(self, env: PendulumEnv, seed: int):
        self.env, self.seed, self.obs = env, seed, env.reset(seed)
        self.terms = dict.fromkeys(REWARD_WEIGHTS, 0.0)
        self.total, self.t, self.upright_steps = 0.0, 0, 0
        self.done = self.terminated = False
        self.angle = env.angle

    def step(self, action: np.ndarray) -> dict:
        self.obs, reward, terminated, truncated, info = self.env.step(action)
        self.total += reward
        for k, v in info["reward_terms"].items():
            self.terms[k] += v
        self.upright_steps += info["upright"]
        self.angle = info["angle"]
        self.t += 1
        self.terminated = bool(terminated)
        self.done = terminated or truncated
        return info

    def stats(self) -> EpisodeStats:
        return EpisodeStats(
            seed=self.seed,
            upright_time=self.upright_steps * self.env.control_period,
            final_angle=self.angle,
            episode_return=self.total,
            length=self.t,
            terminated=self.terminated,
            term_returns={k: float(v) for k, v in self.terms.items()},
        )


def evaluate(
    policy: Policy,
    seed: int,
    env: PendulumEnv | None = None,
    on_step: Callable[[PendulumEnv, np.ndarray, dict], None] | None = None,
) -> EpisodeStats:
    """Run one full episode of `policy` from `reset(seed)`. `on_step(env, action,
    info)`, when given, sees every step (the hero recorder uses it)."""
    episode = EpisodeTally(env or PendulumEnv(), seed)
    while not episode.done:
        action = np.asarray(policy(episode.obs, episode.t), dtype=np.float64)
        info = episode.step(action)
        if on_step is not None:
            on_step(episode.env, action, info)
    return episode.stats()


def evaluate_many(
    policy: BatchPolicy, seeds: list[int], envs: list[PendulumEnv]
) -> list[EpisodeStats]:
    """One episode per seed, in lockstep (one batched policy call per control step);
    each is exactly what `evaluate(policy, seed)` gives."""
    if len(envs) < len(seeds):
        raise ValueError(
            f"evaluate_many needs an env per seed: {len(envs)} envs, {len(seeds)} seeds"
        )
    return run_lockstep(policy, [EpisodeTally(e, s) for e, s in zip(envs, seeds)])


def lowest_start(seeds: list[int]) -> tuple[int, str]:
    """The hero rule of a pendulum run: of the held-out starts, the one that begins
    nearest to hanging straight down, read from the starts alone before any training.
    The first start may begin near the top, where a replay shows a pole standing still;
    the lowest one shows the whole task, the swings that pump energy in, the catch and
    the balance."""
    env = PendulumEnv()
    distances = []
    for seed in seeds:
        env.reset(seed)
        distances.append(abs(env.angle))
    return int(np.argmax(distances)), "the held-out start nearest hanging straight down"
