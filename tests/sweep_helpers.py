"""What the tools/sweep.py tests that run real tiny walk.py runs share: the two tiny
configurations' sweep command, starting and reading it, and comparing a run's
artifacts with its command's alone (tests/test_sweep.py locally, interrupted and
resumed; tests/test_sweep_ray.py on a local Ray instance, in a file of its own so that
pytest-xdist's --dist loadfile gives it a worker of its own)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TINY = {
    "total_steps": 600,
    "learning_starts": 200,
    "eval_every": 200,
    "hidden_dim": 32,
    "batch_size": 32,
}
"""tests/test_walk.py's TINY budget, as sweep flags (the sweep adds --threads)."""
TIME_FIELDS = {"wall_clock_s"}
"""run.json's timing fields; machine.cpu_steal_frac (run format 2) is one too."""
BOTH = ("tiny/blind_velocity=false/seed0", "tiny/blind_velocity=true/seed0")
"""The two runs' folders under the sweep's --root."""


def sweep_cli(root: Path, *extra: str) -> list[str]:
    """Two tiny configurations: full observation and --blind_velocity, seed 0."""
    flags = [f"--set={k}={v}" for k, v in TINY.items()]
    return [
        sys.executable,
        "tools/sweep.py",
        "--name",
        "tiny",
        "--root",
        str(root),
        *flags,
        "--grid",
        "blind_velocity=false,true",
        *extra,
    ]


def run_sweep(root: Path, *extra: str, timeout: int) -> subprocess.CompletedProcess:
    """The sweep of the two tiny configurations, to the end, output captured."""
    return subprocess.run(
        sweep_cli(root, *extra),
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def start_sweep_command(command: list[str]) -> subprocess.Popen:
    """A sweep command started, stdout and stderr as one text pipe (to Ctrl-C it)."""
    return subprocess.Popen(
        command, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )


def start_sweep(root: Path, *extra: str) -> subprocess.Popen:
    return start_sweep_command(sweep_cli(root, *extra))


def planned_commands(stdout: str) -> list[list[str]]:
    """The walk.py commands the sweep printed in its plan."""
    return [
        line.split()[1:]
        for line in stdout.splitlines()
        if line.startswith("  python chapters/ch2.5_walk/walk.py")
    ]


def run_alone(commands: list[list[str]]) -> None:
    """Each printed walk.py command run by itself, one after the other."""
    for argv in commands:
        subprocess.run(
            [sys.executable, *argv],
            cwd=REPO,
            capture_output=True,
            check=True,
            timeout=300,
        )


def comparable(path: Path, resumed: bool = False) -> bytes | dict | list:
    """A file's content without what legitimately records time (and, `resumed`, the
    log's line per resume that says where it resumed: tests/test_walk.py checks it)."""
    if path.name == "run.json":
        record = json.loads(path.read_text())
        for key in TIME_FIELDS:
            record.pop(key)
        record["machine"].pop("cpu_steal_frac", None)
        record["artifact_sha256"].pop("train.log")  # the log's wall-clock line
        return record
    if path.name == "train.log":
        skip = ("wall clock:", "resumed from ") if resumed else ("wall clock:",)
        return [s for s in path.read_text().splitlines() if not s.startswith(skip)]
    return path.read_bytes()


def assert_same_artifacts(a: Path, b: Path, resumed: bool = False) -> None:
    """Run folder `a` holds the files `b` does, each the same (`comparable`); `a`'s
    run was interrupted and `resumed` there."""
    files_a = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    files_b = sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    assert files_a == files_b and len(files_a) >= 5
    for rel in files_a:
        assert comparable(a / rel, resumed) == comparable(b / rel), rel
