"""The author's step: train chapter 2.2's exercise sweep and write its results.

    python chapters/ch2.2_sac/exercises/record.py ex1

Runs the sweep in chapters/ch2.2_sac/exercises/runs/, away from any reader's runs/, and
writes results/ex1.json, which the page reads, with the sweep's wall clock as the
exercise's time (kept only when it trained every run itself).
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
