"""The chapter 2.5 quadruped: MJCF body, env, spec, baselines and the one evaluate()."""

from .config import ACT_DIM, OBS_DIM
from .env import EpisodeOver, QuadrupedEnv
from .evaluate import EpisodeStats, evaluate
from .spec import env_spec

__all__ = [
    "ACT_DIM",
    "OBS_DIM",
    "EpisodeOver",
    "EpisodeStats",
    "QuadrupedEnv",
    "env_spec",
    "evaluate",
]
