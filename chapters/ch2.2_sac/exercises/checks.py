"""Checks for chapter 2.2's exercise: it judges the runs the exercise's Run made.

    python tools/sweep.py sweeps/ch2.2_ex1.yaml                 # the Run
    pytest chapters/ch2.2_sac/exercises/checks.py -k ex1 -s     # the Check

The check reads the Run's folders under `runs/`, says which it read, and trains
nothing; it never writes the course's files (recording results/ex1.json is the
author's step, record.py). With ZERO2ROBOT_EXERCISE_SMOKE=1 it trains the same sweep,
its first seed only in each arm, on a tiny budget in a temporary folder and judges that
(tools/exercise_runs.py's SMOKE_FLAGS): the pipeline is proven, no science is
asserted.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from measure import balances, describe, finished_runs, measure, train  # noqa: E402

from tools.exercise_checks import SMOKE  # noqa: E402
from tools.exercise_checks import runs_to_judge as find_runs  # noqa: E402


def runs_to_judge(name: str, tmp_path_factory) -> list[dict]:
    """The reader's runs of exercise `name` (smoke mode: a tiny sweep trained now)."""
    return find_runs(name, finished_runs, train, tmp_path_factory)


def test_ex1_tuned_against_fixed_temperature(tmp_path_factory):
    """Both arms must balance on every seed; the gap, with its interval, is to
    interpret."""
    data = measure("ex1", runs_to_judge("ex1", tmp_path_factory))
    print(describe("ex1", data))
    if not SMOKE:
        for arm, runs in data["arms"].items():
            assert all(balances(r) for r in runs), f"a {arm} seed does not balance"
