"""The author's step: train the exercise's sweep and write the chapter's results.

    python chapters/ch2.7_randomize/exercises/record.py ex1

Runs the sweep (sweeps/ch2.7_ex1.yaml, the reader's Run command) in the author's own
folder, chapters/ch2.7_randomize/exercises/runs/, away from any reader's runs/, and
writes results/ex1.json, which the page reads: the measured numbers, and as the
exercise's time the sweep's wall clock (kept only when the sweep trained every run
itself). A reader never needs this: the check judges their own runs, writes nothing.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import measure  # noqa: E402

from tools.exercise_checks import record_main  # noqa: E402

if __name__ == "__main__":
    description = __doc__.split("\n\n")[0]
    raise SystemExit(record_main(description, tuple(measure.SWEEPS), measure))
