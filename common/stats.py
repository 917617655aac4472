"""The one summary of an evaluation: K episodes from K held-out starts as an Aggregate.

Every evaluation the course reports (each curve point, the final policy, each baseline)
is summarised here, so the page, the run record and the tests agree on what "IQM" and
its interval mean. The IQM is the mean of the middle half (scipy's trim_mean, 25% cut at
each end), robust to one start that falls early; its 95% interval is a percentile
bootstrap with a fixed random state, so the same episodes always give the same bytes.
"""

from __future__ import annotations

import numpy as np
from scipy import stats

TRIM = 0.25
"""Fraction cut from each end for the interquartile mean."""
CONFIDENCE = 0.95
RESAMPLES = 2000
BOOTSTRAP_SEED = 0
"""Fixed, so an Aggregate is a pure function of its episodes."""
MEASURES = ("forward_distance", "episode_return")


def iqm(values) -> float:
    return float(iqm_along(np.asarray(values, dtype=float)))


def iqm_along(values: np.ndarray, axis: int = -1) -> np.ndarray:
    """The IQM of each slice along `axis`: the bootstrap hands it all its resamples in
    one array: one call instead of one per resample, the same numbers far sooner."""
    return stats.trim_mean(values, TRIM, axis=axis)


def describe(values) -> dict:
    """mean, sd (sample, ddof=1; 0 for one value), median, iqm with its interval, min,
    max."""
    v = np.asarray(values, dtype=float)
    if len(v) > 1 and np.ptp(v) > 0:
        ci = stats.bootstrap(
            (v,),
            iqm_along,
            confidence_level=CONFIDENCE,
            n_resamples=RESAMPLES,
            method="percentile",
            vectorized=True,
            rng=np.random.default_rng(BOOTSTRAP_SEED),
        )
        low, high = (
            float(ci.confidence_interval.low),
            float(ci.confidence_interval.high),
        )
    else:  # every resample is the same sample: the interval is the point
        low = high = iqm(v)
    return {
        "mean": float(v.mean()),
        "sd": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
        "median": float(np.median(v)),
        "iqm": iqm(v),
        "iqm_low": low,
        "iqm_high": high,
        "min": float(v.min()),
        "max": float(v.max()),
    }


def aggregate(summaries: list[dict], measures: tuple[str, ...] = MEASURES) -> dict:
    """docs/artifacts.md's Aggregate of EpisodeStats.summary() dicts, one per held-out
    start, describing each of `measures` (an Outcome's; the quadruped's by default)."""
    if not summaries:
        raise ValueError("an Aggregate needs at least one episode")
    # An episode ends by termination (a fall) or at its env's time limit, so one that
    # did not terminate reached that limit, whatever its env's episode length.
    stays_up = sum(1 for s in summaries if not s["terminated"])
    out = {
        "episodes": len(summaries),
        "stays_up": stays_up,
        "stays_up_frac": stays_up / len(summaries),
        "length_mean": float(np.mean([s["length"] for s in summaries])),
    }
    for key in measures:
        out[key] = describe([s[key] for s in summaries])
    out["per_start"] = [dict(s) for s in summaries]
    return out


def rank_of(value: float, values: list[float]) -> int:
    """1-based rank of `value` among `values`, largest first (ties share the better
    rank)."""
    return 1 + sum(v > value for v in values)
