"""Many episodes of one policy in lockstep, for any env with the course's API.

A learned actor evaluated from K held-out starts pays one batched forward pass per
control step instead of K. What an episode measures is the env's business: it hands in
a tally (`step(action) -> info`, `done`, `obs`, `stats()`), and this loop only keeps
the K of them in step. Each episode is exactly what running it alone would give, as long
as the policy's rows do not depend on one another.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

BatchPolicy = Callable[[np.ndarray, int], np.ndarray]
"""`policy(obs [n, obs_dim], t) -> actions [n, act_dim]` for the n episodes still
running at control step t."""


def run_lockstep(policy: BatchPolicy, tallies: Sequence) -> list:
    """Step every tally until it is done, one batched policy call per control step;
    returns each tally's stats(), in order."""
    t = 0
    while running := [e for e in tallies if not e.done]:
        actions = np.asarray(
            policy(np.stack([e.obs for e in running]), t), dtype=np.float64
        )
        for episode, action in zip(running, actions):
            episode.step(action)
        t += 1
    return [e.stats() for e in tallies]
