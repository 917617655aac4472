"""The author's step: train an exercise's sweep and write the chapter's results.

    python chapters/ch2.5_walk/exercises/record.py ex1 [ex2]

Runs the exercise's sweep (sweeps/<id>.yaml, the reader's Run command) in the author's
own folder, chapters/ch2.5_walk/exercises/runs/, away from any reader's runs/, and
writes results/<id>.json, which the page reads: the measured numbers, and as the
exercise's time the sweep's wall clock, the time the reader's Run takes (kept only when
the sweep trained every run itself; reused runs record none). A reader never needs
this: their check (checks.py) judges their own runs and writes nothing.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from measure import AUTHOR_RUNS, describe, measure, train, write_results  # noqa: E402

from common.exercise_runs import shown  # noqa: E402

EXERCISES = ("ex1", "ex2")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("exercises", nargs="+", choices=EXERCISES, help="which to record")
    args = p.parse_args(argv)
    for name in args.exercises:
        records, cost = train(name, AUTHOR_RUNS)
        data = measure(name, records)
        print(f"{name}:\n{describe(name, data)}")
        print(f"wrote {shown(write_results(name, data, cost))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
