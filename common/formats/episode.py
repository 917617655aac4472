"""The two shapes of a measured result: one episode's summary, and an Aggregate of
several.

An episode summary is `EpisodeStats.summary()` (common/envs/quadruped/evaluate.py); an
Aggregate is what common/stats.py makes of K of them (docs/artifacts.md). Run records
and rollouts embed both, so their checks live here once.
"""

from __future__ import annotations

import math

from . import kinds as k

SUMMARY_KEYS = ("seed", "length", "terminated")
"""Every env's summary has these; each of its other fields is a finite number."""
STAT_KEYS = ("mean", "sd", "median", "iqm", "iqm_low", "iqm_high", "min", "max")
MEASURES = ("forward_distance", "episode_return")
"""The quadruped's Outcome measures (common/envs/__init__.py), the default below until
every caller names its env's."""
AGGREGATE_KEYS = ("episodes", "stays_up", "stays_up_frac", "length_mean", "per_start")


SUMMARY_KINDS = {
    "seed": k.ID,
    "forward_distance": k.METRES,
    "mean_forward_velocity": k.METRES_PER_SECOND,
    "upright_time": k.DURATION,
    "final_angle": k.RADIANS,
    "episode_return": k.RETURN,
    "length": k.LENGTH,
}
"""The kind of each number of an episode summary (`terminated` is a yes/no), for every
robot's summary (common/envs/: the quadruped's distance and velocity, the pendulum's
time upright and final angle): a field's name means one thing in any env."""
AGGREGATE_KINDS = {
    "episodes": k.COUNT,
    "stays_up": k.COUNT,
    "stays_up_frac": k.SHARE,
    "length_mean": k.LENGTH,
    "forward_distance": k.statistics(k.METRES),
    "upright_time": k.statistics(k.DURATION),
    "episode_return": k.statistics(k.RETURN),
    "per_start": [SUMMARY_KINDS],
}
"""The kind of each number of an Aggregate (common/formats/kinds.py)."""


def is_number(v) -> bool:
    """A finite int or float (not a bool, not NaN, not inf)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def summary_problems(where: str, s, measures: tuple[str, ...] = MEASURES) -> list[str]:
    """An episode summary's shape: the common keys, the `measures` its Aggregates
    describe, and a finite number in every other field."""
    if not isinstance(s, dict):
        return [f"{where} must be an episode summary object"]
    missing = [k for k in (*SUMMARY_KEYS, *measures) if k not in s]
    if missing:
        return [f"{where} lacks {', '.join(missing)}"]
    out = [
        f"{where}.{k} must be a finite number, got {v!r}"
        for k, v in s.items()
        if k not in SUMMARY_KEYS and not is_number(v)
    ]
    if not (is_int(s["length"]) and s["length"] > 0):
        out.append(f"{where}.length must be a positive integer, got {s['length']!r}")
    if not isinstance(s["terminated"], bool):
        out.append(f"{where}.terminated must be true or false, got {s['terminated']!r}")
    return out


def aggregate_problems(
    where: str, a, episodes: int | None = None, measures: tuple[str, ...] = MEASURES
) -> list[str]:
    """An Aggregate's shape; `episodes`, when given, is the count it must hold."""
    keys = (*AGGREGATE_KEYS[:-1], *measures, AGGREGATE_KEYS[-1])
    if not isinstance(a, dict):
        return [f"{where} must be an Aggregate object ({', '.join(keys)})"]
    missing = [k for k in keys if k not in a]
    if missing:
        return [f"{where} lacks {', '.join(missing)}"]
    n = a["episodes"]
    if not (is_int(n) and n > 0):
        return [f"{where}.episodes must be a positive integer, got {n!r}"]
    out = []
    if episodes is not None and n != episodes:
        out.append(f"{where}.episodes is {n}, but the evaluation has {episodes} starts")
    if not (is_int(a["stays_up"]) and 0 <= a["stays_up"] <= n):
        out.append(
            f"{where}.stays_up must be an integer from 0 to {n}, got {a['stays_up']!r}"
        )
    elif not (
        is_number(a["stays_up_frac"])
        and math.isclose(a["stays_up_frac"], a["stays_up"] / n)
    ):
        out.append(
            f"{where}.stays_up_frac must be stays_up / episodes, "
            f"got {a['stays_up_frac']!r}"
        )
    if not is_number(a["length_mean"]):
        out.append(
            f"{where}.length_mean must be a finite number, got {a['length_mean']!r}"
        )
    for m in measures:
        stats = a[m]
        if not isinstance(stats, dict):
            out.append(f"{where}.{m} must map {', '.join(STAT_KEYS)} to numbers")
            continue
        out += [
            f"{where}.{m}.{k} must be a finite number, got {stats.get(k)!r}"
            for k in STAT_KEYS
            if not is_number(stats.get(k))
        ]
    starts = a["per_start"]
    if not isinstance(starts, list) or len(starts) != n:
        got = len(starts) if isinstance(starts, list) else type(starts).__name__
        out.append(f"{where}.per_start must list {n} episode summaries, has {got}")
    else:
        for i, s in enumerate(starts):
            out += summary_problems(f"{where}.per_start[{i}]", s, measures)
    return out
