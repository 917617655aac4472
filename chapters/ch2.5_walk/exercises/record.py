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

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import measure  # noqa: E402

from tools.exercise_checks import record_main  # noqa: E402

if __name__ == "__main__":
    description = __doc__.split("\n\n")[0]
    raise SystemExit(record_main(description, ("ex1", "ex2"), measure))
