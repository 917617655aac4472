"""What every chapter's exercise check and recording step share around its own measure.

A chapter's `exercises/measure.py` knows what its exercises measure; this module knows
how they are run. The check (`runs_to_judge`) finds the runs the reader's Run made, or
in smoke mode trains the sweep's first seed of each arm on a tiny budget, and says which
it read. The author's step (`record_main`) trains each sweep and writes its results
file. Imported only by those scripts, which run under pytest or by hand, never by the
trainers or the builder.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable

from tools.exercise_runs import NoRuns, shown

SMOKE = os.environ.get("ZERO2ROBOT_EXERCISE_SMOKE") == "1"
"""ZERO2ROBOT_EXERCISE_SMOKE=1: train a tiny sweep now (the first seed of each arm, on
tools/exercise_runs.py's SMOKE_FLAGS) and judge that (CI proves the pipeline end to end;
no science is asserted)."""


def runs_to_judge(
    name: str, finished_runs: Callable, train: Callable, tmp_path_factory
) -> list[dict]:
    """The reader's runs of exercise `name`, or in smoke mode a tiny sweep trained now.
    Missing, unfinished or mismatched runs fail the check in one message naming the
    command that makes them."""
    import pytest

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
    budget = (
        "smoke budget" if SMOKE else f"{records[0]['total_steps']} env steps per run"
    )
    print(f"\n{name}: {budget}; judging the runs in {folders}")
    return records


def record_main(
    description: str,
    exercises: tuple[str, ...],
    measures,
    argv: list[str] | None = None,
) -> int:
    """The author's step for a chapter whose `measures` module (its measure.py) has
    AUTHOR_RUNS, train, measure, describe(name, data) and write_results: train each
    named exercise's sweep there, measure it, print what it measured, write its
    results."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument("exercises", nargs="+", choices=exercises, help="which to record")
    args = p.parse_args(argv)
    for name in args.exercises:
        records, cost = measures.train(name, measures.AUTHOR_RUNS)
        data = measures.measure(name, records)
        print(f"{name}:\n{measures.describe(name, data)}")
        print(f"wrote {shown(measures.write_results(name, data, cost))}")
    return 0
