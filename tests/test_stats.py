"""common/stats.py against numbers worked out by hand, against scipy's bootstrap
called once per resample, and against the Aggregates the committed run records
hold."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from common.envs import robot_for_dir
from common.stats import (
    BOOTSTRAP_SEED,
    CONFIDENCE,
    RESAMPLES,
    aggregate,
    describe,
    iqm,
    rank_of,
)

REPO = Path(__file__).resolve().parents[1]


def _episode(seed, distance, length=500, terminated=False):
    return {
        "seed": seed,
        "forward_distance": distance,
        "mean_forward_velocity": distance / 10,
        "episode_return": 10 * distance,
        "length": length,
        "terminated": terminated,
    }


def test_the_aggregate_of_four_starts():
    # distances 4, 1, 2, 3 (one fall): the IQM drops the lowest and highest (25% of 4
    # each), (2 + 3) / 2 = 2.5; sd = sqrt(((1.5)^2 + (0.5)^2) * 2 / 3) = sqrt(5/3).
    starts = [
        _episode(0, 4.0),
        _episode(1, 1.0, 120, True),
        _episode(2, 2.0),
        _episode(3, 3.0),
    ]
    a = aggregate(starts)
    assert (a["episodes"], a["stays_up"], a["stays_up_frac"]) == (4, 3, 0.75)
    assert a["length_mean"] == (3 * 500 + 120) / 4
    fd = a["forward_distance"]
    assert (fd["mean"], fd["median"], fd["iqm"], fd["min"], fd["max"]) == (
        2.5,
        2.5,
        2.5,
        1,
        4,
    )
    assert fd["sd"] == pytest.approx((5 / 3) ** 0.5)
    assert 1.0 <= fd["iqm_low"] < 2.5 < fd["iqm_high"] <= 4.0
    assert a["episode_return"]["iqm"] == 25.0
    assert a["per_start"] == starts and a["per_start"][0] is not starts[0]
    assert aggregate(starts) == a  # the bootstrap's random state is fixed


def test_one_start_and_equal_starts_have_a_point_interval():
    one = aggregate([_episode(0, 1.5)])["forward_distance"]
    assert (one["sd"], one["iqm_low"], one["iqm"], one["iqm_high"]) == (
        0.0,
        1.5,
        1.5,
        1.5,
    )
    same = aggregate([_episode(i, 2.0) for i in range(3)])["forward_distance"]
    assert same["iqm_low"] == same["iqm_high"] == 2.0


def test_a_fall_on_the_last_step_does_not_stay_up():
    """Staying up is lasting the whole episode and not falling: a fall on the last step
    ends the episode at full length, terminated."""
    a = aggregate([_episode(0, 1.0), _episode(1, 1.0, 500, True)])
    assert (a["stays_up"], a["stays_up_frac"]) == (1, 0.5)


def test_two_starts_have_a_sample_sd_and_an_interval():
    # 1 and 3: sd = sqrt((1 + 1) / (2 - 1)); the IQM of two keeps both (25% of 2 rounds
    # to none cut), 2.0; the resamples' IQMs are 1, 2 or 3, so the interval spans 2
    d = describe([1.0, 3.0])
    assert d["sd"] == 2**0.5 and d["iqm"] == 2.0
    assert 1.0 <= d["iqm_low"] < 2.0 < d["iqm_high"] <= 3.0


def test_rank_is_largest_first_and_ties_share_the_better_rank():
    distances = [1.0, 3.0, 2.0, 3.0]
    assert [rank_of(d, distances) for d in distances] == [4, 1, 3, 1]
    assert rank_of(0.5, distances) == 5 and rank_of(9.0, distances) == 1


def test_no_starts_is_refused():
    with pytest.raises(ValueError, match="at least one episode"):
        aggregate([])


def test_the_batched_bootstrap_gives_the_one_by_one_interval():
    """describe() hands the bootstrap every resample at once; scipy's one call per
    resample, with the plain IQM, must give the same interval to the last bit."""
    rng = np.random.default_rng(3)
    for n in (3, 10, 20, 60):
        v = rng.normal(size=n) * 4.0
        one_by_one = stats.bootstrap(
            (v,),
            iqm,
            confidence_level=CONFIDENCE,
            n_resamples=RESAMPLES,
            method="percentile",
            vectorized=False,
            rng=np.random.default_rng(BOOTSTRAP_SEED),
        ).confidence_interval
        d = describe(v)
        assert (d["iqm_low"], d["iqm_high"]) == (one_by_one.low, one_by_one.high)


def aggregates_in(value):
    if isinstance(value, dict):
        if "per_start" in value and "episodes" in value:
            yield value
        for v in value.values():
            yield from aggregates_in(v)
    elif isinstance(value, list):
        for v in value:
            yield from aggregates_in(v)


def test_every_committed_aggregate_re_derives_from_its_starts():
    """The run records' Aggregates are what common/stats.py makes of their per-start
    results today: a change to the statistics shows here, not as a stale page."""
    records = sorted((REPO / "policies").rglob("run.json"))
    found = []
    for path in records:
        record = json.loads(path.read_text())
        measures = robot_of(record).outcome.measures
        found += [(a, measures) for a in aggregates_in(record)]
    assert len(records) >= 6 and len(found) >= 3 * len(records)
    for a, measures in found:
        assert aggregate(a["per_start"], measures) == a


def robot_of(record: dict):
    """The robot a run record's run trained: the env folder its hashes name."""
    hashed = [Path(p) for p in record["sha256"] if p.startswith("common/envs/")]
    envs = {Path(*p.parts[:3]) for p in hashed}
    assert len(envs) == 1, envs
    return robot_for_dir(envs.pop())
