"""The project's own promises: the README's commands are what CI runs. (The exercise
checks run end to end on a smoke budget: tests/test_exercise_smoke_ch2_*.py, a file per
chapter, so that pytest-xdist's --dist loadfile can spread them over its workers.)"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def readme_commands() -> list[str]:
    return re.findall(
        r"```sh\n(.+?)\n```", (REPO / "README.md").read_text(encoding="utf-8")
    )


def test_ci_runs_the_readme_test_command():
    build, test = readme_commands()[:2]
    assert "build_site build" in build and "pytest" in test
    assert test in (REPO / ".ci" / "run").read_text(encoding="utf-8").splitlines()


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
