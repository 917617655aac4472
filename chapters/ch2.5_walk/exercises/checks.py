"""Checks for chapter 2.5's exercises: they judge the runs the exercise's Run made.

    python tools/sweep.py sweeps/ex1.yaml                     # the Run: runs/ex1/
    pytest chapters/ch2.5_walk/exercises/checks.py -k ex1 -s  # the Check: judges them

The check reads `runs/<id>/` (READER_RUNS in tools/exercise_runs.py), says which
folders it read, and trains nothing: a run that is missing, unfinished or made with
other flags than the sweep file's fails the check with the command that makes it. It
never writes the course's files; recording the chapter's results/<id>.json is the
author's step, record.py.

The normal test suite never collects these (its testpaths are tests/). With
ZERO2ROBOT_EXERCISE_SMOKE=1 they train the same sweep, its first seed only in each arm,
on a tiny budget in a temporary folder and judge that (tools/exercise_runs.py's
SMOKE_FLAGS): the pipeline is proven end to end but no science is asserted (CI runs that
mode).
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from measure import describe, finished_runs, measure, train, walks  # noqa: E402

from tools.exercise_checks import SMOKE  # noqa: E402
from tools.exercise_checks import runs_to_judge as find_runs  # noqa: E402


def runs_to_judge(name: str, tmp_path_factory) -> list[dict]:
    """The reader's runs of exercise `name` (smoke mode: a tiny sweep trained now)."""
    return find_runs(name, finished_runs, train, tmp_path_factory)


def test_ex1_multi_seed_emergence(tmp_path_factory):
    """Does every seed's final policy walk, on average over its held-out starts?"""
    data = measure("ex1", runs_to_judge("ex1", tmp_path_factory))
    print(describe("ex1", data))
    runs = data["arms"]["full"]
    if not SMOKE:
        assert data["seeds_walking"] == len(runs), (
            f"only {data['seeds_walking']} of {len(runs)} seeds walk past 0.5 m"
        )


def test_ex2_observation_design(tmp_path_factory):
    """Full observation against --blind_velocity, over every start of every seed: the
    full arm must walk; the gap, with its interval, is to interpret."""
    data = measure("ex2", runs_to_judge("ex2", tmp_path_factory))
    print(describe("ex2", data))
    if not SMOKE:
        assert all(walks(r) for r in data["arms"]["full"])
