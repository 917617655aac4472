"""A chapter's exercise checks run whole in smoke mode (ZERO2ROBOT_EXERCISE_SMOKE=1:
each trains its sweep's first seed of each arm on a tiny budget and judges it), as CI
runs them. Each chapter's run is a file of its own (tests/test_exercise_smoke_ch2_*.py):
each trains a sweep of several runs, and pytest-xdist's --dist loadfile can only spread
files over workers."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def run_exercise_checks(chapter: str, tmp_path: Path) -> str:
    """chapters/<chapter>/exercises/checks.py under pytest, smoke mode: its stdout,
    once it passed."""
    env = {**os.environ, "ZERO2ROBOT_EXERCISE_SMOKE": "1"}
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            str(REPO / "chapters" / chapter / "exercises" / "checks.py"),
            "-q",
            "-s",
            "-p",
            "no:cacheprovider",
            "--basetemp",
            str(tmp_path),
        ],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout
