"""Record one pendulum episode as data a page can replay: the state after reset and
after every control step, each step's action and reward, and the episode's summary.

The same shape as the quadruped's hero rollout (common/formats/rollout.py), with the
pendulum's own trace, the hinge `angle` per state, where the quadruped has `torso_x`
and its feet's contacts.
"""

from __future__ import annotations

import numpy as np

from ...formats.rollout import FORMAT
from .env import PendulumEnv
from .evaluate import Policy, evaluate
from .spec import env_spec


def record_rollout(policy: Policy, seed: int, env: PendulumEnv | None = None) -> dict:
    """Run `evaluate(policy, seed)` and keep every step's state, action and reward."""
    env = env or PendulumEnv()
    qpos, qvel, angle, actions, rewards = [], [], [], [], []

    def keep_state(e: PendulumEnv) -> None:
        qpos.append(e.data.qpos.tolist())
        qvel.append(e.data.qvel.tolist())
        angle.append(e.angle)

    def on_step(e: PendulumEnv, action: np.ndarray, info: dict) -> None:
        keep_state(e)
        actions.append(np.clip(action, -1.0, 1.0).tolist())
        rewards.append(sum(info["reward_terms"].values()))

    def first(obs, t):
        if t == 0:  # the state after reset, before the first action
            keep_state(env)
        return policy(obs, t)

    stats = evaluate(first, seed, env=env, on_step=on_step)
    return {
        "format": FORMAT,
        "seed": seed,
        "spec": env_spec(),
        "steps": stats.length,
        "qpos": qpos,
        "qvel": qvel,
        "angle": angle,
        "action": actions,
        "reward": rewards,
        "summary": stats.summary(),
    }
