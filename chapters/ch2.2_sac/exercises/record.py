"""The author's step: train chapter 2.2's exercise sweep and write its results.

    python chapters/ch2.2_sac/exercises/record.py ex1

Runs the sweep in chapters/ch2.2_sac/exercises/runs/, away from any reader's runs/, and
writes results/ex1.json, which the page reads, with the sweep's wall clock as the
exercise's time (kept only when it trained every run itself).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from measure import (  # noqa: E402
    AUTHOR_RUNS,
    SWEEPS,
    describe,
    measure,
    train,
    write_results,
)

from common.exercise_runs import shown  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("exercises", nargs="+", choices=sorted(SWEEPS))
    args = p.parse_args(argv)
    for name in args.exercises:
        records, cost = train(name, AUTHOR_RUNS)
        data = measure(name, records)
        print(f"{name}:\n{describe(data)}")
        print(f"wrote {shown(write_results(name, data, cost))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
