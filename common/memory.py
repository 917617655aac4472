"""Refuse a run that cannot fit in memory before it starts, saying how much it needs.

A replay buffer of 10^11 transitions, a network 2*10^9 wide or 10^5 evaluation envs fail
only after minutes, or take the whole machine down with them; an estimate from the flags
costs nothing and turns that into one line at the start.
"""

from __future__ import annotations

from common.flags import FlagError

ENV_BYTES = 700 * 1024
"""One MuJoCo env of the quadruped (model, data, buffers): 640 KiB measured, rounded
up."""
FLOAT = 4


def available_bytes() -> int | None:
    """MemAvailable from /proc/meminfo, or None where there is none (not Linux)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def needed_bytes(
    obs_dim: int,
    act_dim: int,
    hidden: int,
    batch: int,
    replay_rows: int,
    eval_envs: int,
) -> dict[str, int]:
    """A lower bound on what each part of a SAC run holds, in bytes."""
    actor = (obs_dim + 1) * hidden + (hidden + 1) * hidden + (hidden + 1) * 2 * act_dim
    critic = 2 * ((obs_dim + act_dim + 1) * hidden + (hidden + 1) * hidden + hidden + 1)
    # weights, gradients and Adam's two moments; the target critics hold weights only
    weights = 4 * (actor + critic) + critic
    return {
        "replay buffer": replay_rows * (2 * obs_dim + act_dim + 2) * FLOAT,
        "networks": weights * FLOAT + 16 * batch * hidden * FLOAT,
        "evaluation envs": eval_envs * ENV_BYTES,
    }


def check_fits(**sizes: int) -> None:
    """FlagError when the run needs more than the memory available now."""
    have = available_bytes()
    need = needed_bytes(**sizes)
    if have is not None and sum(need.values()) > have:
        parts = ", ".join(f"{name} {gib(n)}" for name, n in need.items())
        raise FlagError(
            f"these flags need at least {gib(sum(need.values()))} of memory ({parts}), "
            f"and {gib(have)} is available"
        )


def gib(n: int) -> str:
    return f"{n / 2**30:.1f} GiB"
