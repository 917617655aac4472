"""Checks for chapter 2.2's exercise: it judges the runs the exercise's Run made.

    python tools/sweep.py sweeps/ch2.2_ex1.yaml                 # the Run
    pytest chapters/ch2.2_sac/exercises/checks.py -k ex1 -s     # the Check

The check reads the Run's folders under `runs/`, says which it read, and trains
nothing; it never writes the course's files (recording results/ex1.json is the
author's step, record.py). With ZERO2ROBOT_EXERCISE_SMOKE=1 it trains the same sweep on
a tiny budget in a temporary folder and judges that: the pipeline is proven, no science
is asserted.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from measure import balances, describe, finished_runs, measure, train  # noqa: E402

from common.exercise_runs import NoRuns, shown  # noqa: E402

SMOKE = os.environ.get("ZERO2ROBOT_EXERCISE_SMOKE") == "1"


def runs_to_judge(name: str, tmp_path_factory) -> list[dict]:
    """The reader's runs of exercise `name` (smoke mode: a tiny sweep trained now)."""
    if SMOKE:
        records, _ = train(name, tmp_path_factory.mktemp(f"{name}-smoke"), smoke=True)
    else:
        try:
            records, missing = finished_runs(name), None
        except NoRuns as e:
            missing = str(e)
        if missing:  # failed outside the except block: one message, no traceback
            pytest.fail(f"{name}: cannot judge the runs:\n{missing}", pytrace=False)
    folders = ", ".join(shown(r["out_dir"]) for r in records)
    print(f"\n{name}: judging the runs in {folders}")
    return records


def test_ex1_tuned_against_fixed_temperature(tmp_path_factory):
    """Both arms must balance on every seed; the gap, with its interval, is to
    interpret."""
    data = measure("ex1", runs_to_judge("ex1", tmp_path_factory))
    print(describe(data))
    if not SMOKE:
        for arm, runs in data["arms"].items():
            assert all(balances(r) for r in runs), f"a {arm} seed does not balance"
