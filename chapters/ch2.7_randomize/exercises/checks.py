"""Checks for chapter 2.7's exercise: they judge the runs the exercise's Run made.

    python tools/sweep.py sweeps/ch2.7_ex1.yaml                       # the Run
    pytest chapters/ch2.7_randomize/exercises/checks.py -k ex1 -s     # the Check

The check reads `runs/ch2.7_ex1/` (READER_RUNS in tools/exercise_runs.py), says which
folders it read, and trains nothing: a run that is missing, unfinished or made with
other flags than the sweep file's fails the check with the command that makes it. It
never writes the course's files; recording the chapter's results is the author's step,
record.py. With ZERO2ROBOT_EXERCISE_SMOKE=1 it trains the same sweep, its first seed
only in each arm, on a tiny budget in a temporary folder and judges that
(tools/exercise_runs.py's SMOKE_FLAGS): the pipeline is proven, no science asserted.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from measure import describe, finished_runs, measure, train  # noqa: E402

WALKS_AT = 0.5
"""Metres: a run walks when its final policy's mean distance is beyond this."""

from tools.exercise_checks import SMOKE  # noqa: E402
from tools.exercise_checks import runs_to_judge as find_runs  # noqa: E402


def test_ex1_shoves_in_training(tmp_path_factory):
    """Both arms, every seed, on the nominal body and on the hard shove: every run
    must walk on the nominal body; the gap on the hard shove, with its interval, is
    to interpret."""
    records = find_runs("ex1", finished_runs, train, tmp_path_factory)
    data = measure("ex1", records)
    print(describe("ex1", data))
    assert set(data["arms"]) == {"shoves", "no_shoves"}
    assert all(len(runs) == len(records) // 2 for runs in data["arms"].values())
    if not SMOKE:
        walks = [
            r["final"]["forward_distance"]["mean"] > WALKS_AT
            for runs in data["arms"].values()
            for r in runs
        ]
        assert all(walks), f"a run does not walk past {WALKS_AT} m on the nominal body"
