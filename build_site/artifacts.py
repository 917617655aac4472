"""What training left in `policies/<chapter>/`: read, checked against its format, and
dated.

The build never trains. It reads the run record, the final actor and its hero rollout,
each curve point's snapshot pair, the two CSVs and the log (formats in common/formats/),
refuses them when they are missing, malformed or not of one run (a file whose sha256 is
not the one run.json records: a run interrupted while writing), re-runs every actor on
its rollout's first observations, checks that meta.yaml's `reference_run` says what
run.json says, and warns when the code that made them (walk.py, the env) has changed
since.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import mujoco

from common.diagnostics import Diagnostics
from common.envs import Robot, robot_for_dir, robot_for_spec
from common.formats import actor_onnx
from common.formats import rollout as rollout_format
from common.formats import run_record as R
from common.formats.episode import SUMMARY_KEYS

from .sources import escapes, read_text

RUN, ROLLOUT = R.FILE, rollout_format.FILE
CURVE, EVALS, LOG = R.CURVE_FILE, R.EVALS_FILE, R.LOG_FILE
FILES = (RUN, ROLLOUT, CURVE, EVALS, LOG)
"""A run folder's files besides its actor, which the run record names (`actor`)."""
MIXED_HELP = (
    "the files of one run do not belong together (a run interrupted while writing "
    "its artifacts, or a file copied from another run): rerun the training command, "
    "or restore the folder from git"
)


@dataclass
class Artifacts:
    folder: Path
    run: dict
    rollout: dict
    curve: list[dict]
    evals: list[dict]
    log: str
    mjcf: Path
    inputs: dict[str, bytes] = field(repr=False, default_factory=dict)
    """File name -> bytes, for the figure cache's keys."""

    @property
    def spec(self) -> dict:
        return self.rollout["spec"]

    @property
    def robot(self) -> Robot:
        """The robot the run trained (its env spec's name): what its episodes are
        measured by, its baselines, what its page shows."""
        return robot_for_spec(self.spec)

    def path(self, name: str) -> Path:
        return self.folder / name


def load_artifacts(
    root: Path, folder: Path, diags: Diagnostics
) -> tuple[Artifacts | None, dict | None]:
    """(all artifacts, or None after reporting each problem; run.json when it alone is
    usable).

    The run record comes back on its own when another artifact is bad, so meta.yaml can
    still be checked against it in the same run."""
    found: dict[str, bytes] = {}

    def read(name: str) -> None:
        p = folder / name
        if escapes(root, p):
            diags.error(
                p,
                1,
                "path-escapes",
                f"{name} links to {p.resolve()}, outside the course",
            )
        elif not p.is_file():
            diags.error(
                p,
                1,
                "artifact-missing",
                f"{name} is missing from {diags.rel(folder)}: "
                f"run the chapter's training command to produce it",
            )
        else:
            found[name] = p.read_bytes()

    for name in FILES:
        read(name)
    before = len(diags.errors())
    run = _json(folder / RUN, found[RUN], diags) if RUN in found else None
    actor = R.actor_file(run)  # when None, validating the record says why
    if actor is not None:
        read(actor)
    files = (*FILES, actor)
    rollout = (
        _json(folder / ROLLOUT, found[ROLLOUT], diags) if ROLLOUT in found else None
    )
    robot = _robot(folder, run, rollout, diags)
    if run is not None and robot is not None:
        baselines = tuple(b.name for b in robot.page.baselines)
        _report(folder / RUN, R.validate(run, robot.outcome.measures, baselines), diags)
    run_ok = run is not None and robot is not None and len(diags.errors()) == before
    mjcf = _mjcf(root, folder, run, rollout, diags) if run_ok else None
    model = _model(mjcf, diags) if mjcf else None
    if run_ok:
        _check_hashes(folder, run, found, files, diags)
    if rollout is not None and model is not None:
        if _check_pair(
            robot, folder, actor, rollout, found.get(actor), model, None, diags
        ):
            for snap in run["snapshots"]:
                _check_snapshot(robot, folder, snap, model, diags)
    measure = robot.outcome.measure if robot else None
    curve = (
        _csv(folder / CURVE, R.curve_columns(measure), diags, R.CURVE_KEY)
        if CURVE in found and robot
        else None
    )
    summary = (  # the record's own summary fields, else those every record has
        run["hero"]["summary"]
        if run_ok
        else (*SUMMARY_KEYS, *(robot.outcome.measures if robot else ()))
    )
    evals = (
        _csv(folder / EVALS, R.evals_columns(summary), diags, None)
        if EVALS in found and robot
        else None
    )
    log = read_text(folder / LOG, diags) if LOG in found else None
    if len(found) < len(files) or model is None or len(diags.errors()) > before:
        return None, run if run_ok else None
    return Artifacts(folder, run, rollout, curve, evals, log, mjcf, found), run


def _robot(folder: Path, run, rollout, diags: Diagnostics) -> Robot | None:
    """The robot the run trained: the one whose env spec the hero rollout carries,
    else (that file unreadable) the one whose env folder run.json hashed; None after
    saying why neither names one."""
    spec = rollout.get("spec") if isinstance(rollout, dict) else None
    if isinstance(spec, dict):
        try:
            return robot_for_spec(spec)
        except ValueError as e:
            diags.error(folder / ROLLOUT, 1, "artifact-malformed", f"spec: {e}")
            return None
    hashed = run.get("sha256") if isinstance(run, dict) else None
    for rel in hashed if isinstance(hashed, dict) else ():
        parts = Path(rel).parts
        if parts[:2] == ("common", "envs") and len(parts) > 3:
            try:
                return robot_for_dir(Path(*parts[:3]))
            except ValueError:
                continue
    if run is not None:
        diags.error(
            folder / RUN,
            1,
            "artifact-malformed",
            "sha256 names no robot's env folder (common/envs/<robot>/)",
        )
    return None


def _report(path: Path, problems: list[str], diags: Diagnostics) -> bool:
    for message in problems:
        diags.error(path, 1, "artifact-malformed", message)
    return not problems


def _json(path: Path, data: bytes, diags: Diagnostics):
    try:
        return json.loads(data.decode("utf-8"))
    except UnicodeDecodeError as e:
        diags.error(path, data.count(b"\n", 0, e.start) + 1, "encoding", "not UTF-8")
    except json.JSONDecodeError as e:
        diags.error(
            path,
            e.lineno,
            "artifact-malformed",
            f"invalid JSON: {e.msg} (column {e.colno})",
        )
    return None


def _mjcf(
    root: Path, folder: Path, run: dict, rollout, diags: Diagnostics
) -> Path | None:
    """The MJCF the run used: the hashed file whose name is the rollout spec's
    `mjcf`."""
    spec = rollout.get("spec") if isinstance(rollout, dict) else None
    name = spec.get("mjcf") if isinstance(spec, dict) else None
    if not isinstance(name, str):
        if rollout is not None:
            diags.error(
                folder / ROLLOUT,
                1,
                "artifact-malformed",
                "spec must be the env spec, naming its `mjcf`",
            )
        return None
    for rel in run["sha256"]:
        if Path(rel).name == name and (root / rel).is_file():
            return root / rel
    diags.error(
        folder / RUN,
        1,
        "artifact-malformed",
        f"sha256 records no {name} (the MJCF the hero rollout ran on)",
    )
    return None


def _model(mjcf: Path, diags: Diagnostics) -> mujoco.MjModel | None:
    try:
        return mujoco.MjModel.from_xml_path(str(mjcf))
    except ValueError as e:
        diags.error(mjcf, 1, "artifact-malformed", f"MuJoCo cannot load it: {e}")
        return None


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _check_hashes(
    folder: Path, run: dict, found: dict[str, bytes], files, diags: Diagnostics
) -> None:
    """Every file the record names has the sha256 it records."""
    named = [(name, digest) for name, digest in run["artifact_sha256"].items()]
    for snap in run["snapshots"]:
        named += [
            (snap["onnx"], snap["sha256"]["onnx"]),
            (snap["rollout"], snap["sha256"]["rollout"]),
        ]
    for rel, digest in named:
        p = folder / rel
        if rel not in files and escapes(diags.root, p):
            diags.error(
                folder / RUN,
                1,
                "path-escapes",
                f"run.json names {rel}, outside the course",
            )
            continue
        data = (
            found.get(rel)
            if rel in found
            else (p.read_bytes() if p.is_file() else None)
        )
        if data is None:
            if rel not in files:  # the top-level files are reported missing already
                diags.error(
                    p,
                    1,
                    "artifact-missing",
                    f"run.json names {rel}, which is missing: "
                    f"rerun the training command, or restore the folder from git",
                )
        elif _digest(data) != digest:
            diags.error(
                p,
                1,
                "artifacts-mixed",
                f"{rel} is not the file run.json recorded "
                f"(sha256 {_digest(data)[:12]}, recorded {digest[:12]}): {MIXED_HELP}",
            )


def _check_pair(
    robot: Robot,
    folder: Path,
    actor: str,
    rollout,
    onnx: bytes | None,
    model: mujoco.MjModel,
    step: int | None,
    diags: Diagnostics,
) -> bool:
    """Validate a rollout and (when both are usable) the actor that recorded it;
    `actor` is the actor's path in the folder, the rollout its sibling."""
    ok = _report(
        folder / Path(actor).parent / ROLLOUT,
        robot.rollout_problems(rollout, model.nq, model.nv),
        diags,
    )
    if ok and onnx is not None:
        problems = actor_onnx.validate(onnx, rollout, step)
        for message in problems:
            diags.error(folder / actor, 1, "onnx-invalid", message)
        ok = not problems
    return ok


def _check_snapshot(
    robot: Robot, folder: Path, snap: dict, model: mujoco.MjModel, diags: Diagnostics
) -> None:
    rollout_path, onnx_path = folder / snap["rollout"], folder / snap["onnx"]
    paths = (rollout_path, onnx_path)
    if any(escapes(diags.root, p) or not p.is_file() for p in paths):
        return  # reported by _check_hashes (outside the course, or missing)
    rollout = _json(rollout_path, rollout_path.read_bytes(), diags)
    if rollout is not None:
        _check_pair(
            robot,
            folder,
            snap["onnx"],
            rollout,
            onnx_path.read_bytes(),
            model,
            snap["step"],
            diags,
        )


def _csv(
    path: Path, columns: tuple[str, ...], diags: Diagnostics, increasing: str | None
) -> list[dict]:
    text = read_text(path, diags)
    if text is None:
        return []
    reader = csv.DictReader(io.StringIO(text))
    missing = [c for c in columns if c not in (reader.fieldnames or [])]
    if missing:
        diags.error(
            path,
            1,
            "artifact-malformed",
            f"header lacks {', '.join(missing)} (expected {','.join(columns)})",
        )
        return []
    rows = []
    for row in reader:
        try:
            parsed = {k: _cell(k, v) for k, v in row.items() if k is not None}
        except ValueError as e:
            diags.error(path, reader.line_num, "artifact-malformed", str(e))
            continue
        if increasing and rows and parsed[increasing] <= rows[-1][increasing]:
            diags.error(
                path,
                reader.line_num,
                "artifact-malformed",
                f"{increasing} must increase row by row",
            )
        rows.append(parsed)
    if not rows:
        diags.error(path, 1, "artifact-malformed", "no evaluation rows")
    return rows


def _cell(key: str, text: str | None):
    text = (text or "").strip()
    if key in R.BOOL_COLUMNS:
        if text.lower() in ("true", "1"):
            return True
        if text.lower() in ("false", "0"):
            return False
        raise ValueError(f"{key} must be True or False, got {text!r}")
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{key} must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise ValueError(f"{key} must be finite, got {text!r}")
    return int(value) if key in R.INT_COLUMNS else value


# -- staleness -------------------------------------------------------------------------


def check_fresh(root: Path, artifacts: Artifacts, diags: Diagnostics) -> None:
    """Warn (artifacts-stale) when a file run.json hashed has changed or gone since the
    run."""
    changed = []
    for rel, recorded in sorted(artifacts.run["sha256"].items()):
        p = Path(
            os.path.normpath(root / rel)
        )  # lexical: a symlinked env folder is still the course's
        if Path(rel).is_absolute() or not p.is_relative_to(root):
            diags.error(
                artifacts.path(RUN),
                1,
                "artifact-malformed",
                f"sha256 names {rel}, outside the course",
            )
            continue
        if not p.is_file():
            changed.append(f"{rel} (gone)")
        elif hashlib.sha256(p.read_bytes()).hexdigest() != recorded:
            changed.append(rel)
    if changed:
        diags.warning(
            artifacts.path(RUN),
            1,
            "artifacts-stale",
            "the artifacts were made by code that has changed since: "
            f"{', '.join(changed)}. "
            f"Retrain ({artifacts.run.get('command', 'the chapter command')}) and "
            "commit the new artifacts",
        )
