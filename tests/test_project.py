"""The project's own promises: the README's commands are what CI runs and the exercise
checks run end to end (smoke budget)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
CHAPTER = REPO / "chapters" / "ch2.5_walk"


def readme_commands() -> list[str]:
    return re.findall(
        r"```sh\n(.+?)\n```", (REPO / "README.md").read_text(encoding="utf-8")
    )


def test_ci_runs_the_readme_test_command():
    build, test = readme_commands()[:2]
    assert "build_site build" in build and "pytest" in test
    assert test in (REPO / ".ci" / "run").read_text(encoding="utf-8").splitlines()


@pytest.mark.parametrize(
    "chapter, passed, printed",
    [
        (CHAPTER, "2 passed", ("ex1: smoke budget", "blind_velocity")),
        (REPO / "chapters" / "ch2.2_sac", "1 passed", ("tuned - fixed:",)),
        (
            REPO / "chapters" / "ch2.7_randomize",
            "1 passed",
            ("shoves - no shoves:", "on the hard shove"),
        ),
    ],
    ids=["ch2.5", "ch2.2", "ch2.7"],
)
def test_exercise_checks_run_end_to_end_on_a_smoke_budget(
    tmp_path, chapter, passed, printed
):
    env = {**os.environ, "ZERO2ROBOT_EXERCISE_SMOKE": "1"}
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            str(chapter / "exercises" / "checks.py"),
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
    assert passed in proc.stdout
    assert all(text in proc.stdout for text in printed), proc.stdout


def test_readme_baselines_table_is_what_the_command_prints():
    table = re.search(
        r"baselines` printed.*?```\n(.*?)\n```",
        (REPO / "README.md").read_text(encoding="utf-8"),
        re.S,
    )
    proc = subprocess.run(
        [sys.executable, "-m", "common.envs.quadruped.baselines"],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=True,
    )
    assert table and table.group(1) == proc.stdout.rstrip()
