"""Tiny training runs that several test files read, trained once per pytest session.

A tiny run as a subprocess costs about 14 s, half of it importing torch, scipy and
onnx, and the same runs (same program, same flags) were trained by every file that read
them: the pendulum course's three sac.py runs by tests/test_build_pendulum_chapter.py
and both browser files over that course, the reference one again by
tests/test_sac_chapter.py. A session fixture alone would not share them: under
pytest-xdist each worker is its own process with its own session. So, as pytest-xdist
documents for session fixtures, a run lives in a folder under the base temp that all of
a session's workers share (`getbasetemp().parent`, unique to the session), made by
whichever worker asks first while a file lock holds the others back, and read by all;
without xdist it is made in the session's own base temp. A marker written last makes a
folder left half-made (a worker killed mid-run) be made again, never read.

Only runs that the tests read and whose --out path no test compares are shared: a run
records its command, --out included, so a test that checks that path keeps its own
run. A test that changes a run's files copies the folder first."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from filelock import FileLock

REPO = Path(__file__).resolve().parents[1]
DONE = "made"
"""The file written once a shared run has finished: a folder without it is remade."""


def shared_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The folder every process of this session sees: the xdist workers' common base
    temp, or the session's own base temp without xdist."""
    base = tmp_path_factory.getbasetemp()
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    # A pytest that a worker's test starts inherits the variable; only a worker's own
    # base temp (<session's>/popen-gw0) has the session's folder above it.
    under_xdist = worker is not None and base.name == f"popen-{worker}"
    return (base.parent if under_xdist else base) / "shared-runs"


def shared_run(
    tmp_path_factory: pytest.TempPathFactory, program: Path, flags: list[str]
) -> Path:
    """The --out folder of `python program *flags --out <folder>` run from the
    repository root, trained at most once per session: the same program and flags, in
    any file and on any worker, get the same folder. Read it; copy it to change it."""
    key = " ".join([program.resolve().relative_to(REPO).as_posix(), *flags])
    name = f"{program.stem}-{hashlib.sha256(key.encode()).hexdigest()[:16]}"
    root = shared_root(tmp_path_factory)
    root.mkdir(parents=True, exist_ok=True)
    folder, out = root / name, root / name / "run"
    with FileLock(str(root / f"{name}.lock")):
        if not (folder / DONE).is_file():
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir()
            subprocess.run(
                [sys.executable, str(program), *flags, "--out", str(out)],
                check=True,
                capture_output=True,
                text=True,
                timeout=300,
                cwd=REPO,
            )
            (folder / DONE).write_text(key + "\n")
    return out
