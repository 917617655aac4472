"""Record one episode as data the page can replay: per control step the full state and
more.

The hero rollout file is what the site's poster and recorded playback are drawn from,
and what the tests replay the shipped ONNX actor against. Its format, field by field,
and its one validator live in common/formats/rollout.py; this module records and saves
it.
"""

from __future__ import annotations

from ..robot_package import load_rollout, record_episode, save_rollout
from .config import FEET
from .env import QuadrupedEnv
from .evaluate import Policy, evaluate
from .spec import env_spec

__all__ = ["load_rollout", "record_rollout", "save_rollout"]


def record_rollout(policy: Policy, seed: int, env: QuadrupedEnv | None = None) -> dict:
    """Run `evaluate(policy, seed)` and keep every step's state, action, contacts and
    reward, and the torso's x at every state."""
    env = env or QuadrupedEnv()
    return record_episode(
        evaluate,
        policy,
        seed,
        env,
        env_spec(),
        state_traces={"torso_x": lambda e: float(e.data.qpos[0])},
        step_traces={
            "foot_contact": lambda info: [info["foot_contact"][f] for f in FEET]
        },
    )
