"""The chapter 2.2 pendulum: MJCF body, env, spec, baselines and the one evaluate()."""

from .config import ACT_DIM, OBS_DIM
from .env import EpisodeOver, PendulumEnv
from .evaluate import EpisodeStats, evaluate, evaluate_many, lowest_start
from .spec import env_spec

__all__ = [
    "ACT_DIM",
    "OBS_DIM",
    "EpisodeOver",
    "EpisodeStats",
    "PendulumEnv",
    "env_spec",
    "evaluate",
    "evaluate_many",
    "lowest_start",
]
