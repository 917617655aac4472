"""A training run's output folder: claimed before any work, filled through a stage, and
swapped in as one set at the end.

A run writes its snapshots and final artifacts into `.unfinished/` and moves them into
the folder together, so the folder never holds one run's actor beside another run's
record. It only ever writes into a folder it made: an empty or new folder gets a marker
file, and a non-empty folder without one (the reader's own files) is refused, so that
`--out` pointed at the wrong place deletes nothing.
"""

from __future__ import annotations

import os
import shutil
import signal
from dataclasses import dataclass
from pathlib import Path

from common.atomic import atomic_write_text
from common.formats import run_record

MARKER = ".zero2robot-run"
MARKER_TEXT = (
    "Made by a zero2robot training script; a new run replaces its artifacts.\n"
)
CHECKPOINT = "checkpoint.pt"
STAGE = ".unfinished"


class RunFolderError(ValueError):
    """--out cannot take this run; the message says why and what to do, in one line."""


@dataclass
class RunFolder:
    out: Path
    checkpoint: Path
    stage: Path
    """Where snapshots and the final artifacts are written, until all of them exist and
    are swapped into `out` together."""


def shown(path: Path, root: Path) -> str:
    """`path` relative to the repository when it lies inside, as messages print it."""
    return str(path.relative_to(root) if path.is_relative_to(root) else path)


def out_path(out: str, root: Path) -> Path:
    """--out as an absolute path; relative ones are relative to the repository."""
    if not out.strip():
        raise RunFolderError("--out is empty: name a folder for the run's artifacts")
    path = Path(out).expanduser()
    return (path if path.is_absolute() else root / path).resolve()


def claim(out: Path, root: Path, resume: bool, fresh: bool) -> RunFolder:
    """Make `out` this run's folder, or say why it cannot be: not writable, someone
    else's files, an unfinished run a fresh start would destroy, no checkpoint to
    resume. Nothing is written until every check has passed."""
    run = RunFolder(out=out, checkpoint=out / CHECKPOINT, stage=out / STAGE)
    where = shown(out, root)
    if out.exists() and not out.is_dir():
        raise RunFolderError(f"--out {where} is a file, not a folder")
    if out.is_dir() and any(out.iterdir()) and not (out / MARKER).is_file():
        raise RunFolderError(
            f"--out {where} holds files that no training run wrote (no {MARKER}); "
            "refusing to write into it: choose a new or empty folder"
        )
    if resume and not run.checkpoint.is_file():
        raise RunFolderError(
            f"--resume, but there is no checkpoint at {shown(run.checkpoint, root)}"
        )
    if not resume and run.checkpoint.exists() and not fresh:
        raise RunFolderError(
            f"{shown(run.checkpoint, root)} holds an unfinished run; continue it with "
            "the same flags plus --resume, or discard it with --fresh"
        )
    try:
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / MARKER, MARKER_TEXT)
    except OSError as e:
        raise RunFolderError(
            f"--out {where} is not writable: {e.strerror or e}"
        ) from None
    if not resume:
        run.checkpoint.unlink(missing_ok=True)
        shutil.rmtree(run.stage, ignore_errors=True)
        run.stage.mkdir()
    return run


def swap_in(run: RunFolder, artifacts: tuple[str, ...]) -> None:
    """Move the staged set (the snapshots, `artifacts`, then the run record) into --out
    with Ctrl-C held off; the checkpoint goes last, so an interruption before it
    resumes straight into the swap."""
    held = {
        s: signal.signal(s, signal.SIG_IGN) for s in (signal.SIGINT, signal.SIGTERM)
    }
    try:
        snapshots, old = run_record.SNAPSHOTS_DIR, run.out / ".snapshots-old"
        shutil.rmtree(old, ignore_errors=True)
        if (run.out / snapshots).exists():
            os.replace(run.out / snapshots, old)
        if (run.stage / snapshots).exists():  # a run shorter than eval_every has none
            os.replace(run.stage / snapshots, run.out / snapshots)
        for name in (*artifacts, run_record.FILE):
            os.replace(run.stage / name, run.out / name)
        shutil.rmtree(old, ignore_errors=True)
        run.stage.rmdir()
        run.checkpoint.unlink(missing_ok=True)
    finally:
        for s, h in held.items():
            signal.signal(s, h)
