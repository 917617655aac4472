"""Record one pendulum episode as data a page can replay: the state after reset and
after every control step, each step's action and reward, and the episode's summary.

The same shape as the quadruped's hero rollout (common/formats/rollout.py), with the
pendulum's own trace, the hinge `angle` per state, where the quadruped has `torso_x`
and its feet's contacts.
"""

from __future__ import annotations

from ..robot_package import record_episode
from .env import PendulumEnv
from .evaluate import Policy, evaluate
from .spec import env_spec


def record_rollout(policy: Policy, seed: int, env: PendulumEnv | None = None) -> dict:
    """Run `evaluate(policy, seed)` and keep every step's state, action and reward,
    and the hinge angle at every state."""
    env = env or PendulumEnv()
    state_traces = {"angle": lambda e: e.angle}
    return record_episode(evaluate, policy, seed, env, env_spec(), state_traces)
