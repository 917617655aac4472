"""The runs behind a chapter's exercise, shared by every chapter's check and recording
step.

An exercise is a sweep file. The reader's Run command, `python tools/sweep.py
sweeps/<file>.yaml` from the repository root, writes its runs under `runs/`
(READER_RUNS); the reader's check judges exactly those (`finished_runs`) and trains
nothing. The author's step trains the same sweep in a folder of its own (`train`),
timed as the reader's Run is, and writes the chapter's results file (`write_results`),
which the page reads. What an exercise measures off its runs is the chapter's own code.
"""

from __future__ import annotations

import json
import os
import platform
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy import stats

from common.atomic import atomic_write_text
from common.formats.exercise import FORMAT
from common.run_output import cpu_ticks, steal_share
from common.stats import aggregate
from tools.sweep import (
    REPO,
    SpecError,
    check_flags,
    finished_record,
    load_spec,
    run_sweep,
    same_flags,
)

READER_RUNS = REPO / "runs"
"""Where the Run command writes (tools/sweep.py's default --root, from the repository
root): the runs a reader's check judges."""
SMOKE_FLAGS = (
    "--total_steps",
    "400",
    "--learning_starts",
    "200",
    "--eval_every",
    "200",
    "--hidden_dim",
    "32",
    "--batch_size",
    "32",
    "--eval_episodes",
    "2",
    "--final_eval_episodes",
    "3",
)
"""A budget that proves the pipeline end to end and nothing more (CI's smoke mode).
Smoke mode also trains only the sweep's first seed, in every arm of its grid
(`sweep_runs`): what is proven is the pipeline, not the science, and every line of a
chapter's measure, describe and check runs on one seed per arm as on three (the gaps'
bootstrap resamples the pooled held-out starts, of which each run has several)."""


class NoRuns(Exception):
    """The Run command's runs are not there (or not finished, or made with other
    flags); the message names each folder and the command to run."""


def shown(path: Path) -> str:
    """A path as the reader typed it: relative to the repository when inside it."""
    return path.relative_to(REPO).as_posix() if path.is_relative_to(REPO) else str(path)


def sweep_runs(sweep_file: Path, root: Path, smoke: bool = False):
    """The exercise's runs (tools/sweep.py Run), as its sweep file lays them out; in
    smoke mode those of its first seed only, each on the SMOKE_FLAGS budget."""
    spec = load_spec(sweep_file)
    if smoke:
        spec = replace(spec, seeds=spec.seeds[:1])
    runs = spec.runs(root=str(root))
    if smoke:
        runs = [replace(r, flags=(*r.flags, *SMOKE_FLAGS)) for r in runs]
    return runs


def finished_runs(sweep_file: Path, root: Path = READER_RUNS) -> list[dict]:
    """The run records of the exercise's sweep under `root`, as the Run command left
    them: nothing is trained. Raises NoRuns naming every run that is missing,
    unfinished or made with other flags than the sweep file's."""
    runs = sweep_runs(sweep_file, root)
    configs = check_flags(runs)
    records, problems = [], []
    for run in runs:
        record, why = finished_record(run)
        if record is None:
            problems.append(f"{shown(run.out_dir)}: {why or 'no finished run there'}")
            continue
        try:
            same_flags(run, record, configs[run.name])
        except SpecError as e:
            problems.append(str(e).replace(str(REPO) + os.sep, ""))
            continue
        records.append(dict(record, out_dir=run.out_dir))
    if problems:
        raise NoRuns(
            "\n".join(problems)
            + "\nrun the exercise's Run command first, from the repository root: "
            f"python tools/sweep.py {shown(sweep_file)}"
        )
    return records


def train(sweep_file: Path, root: Path, smoke: bool = False) -> tuple[list[dict], dict]:
    """Run (or reuse) the exercise's sweep under `root`, as the Run command does; its
    run records, and what the sweep cost (wall clock and CPU steal share, kept only
    when it trained every run itself)."""
    runs = sweep_runs(sweep_file, root, smoke)
    start, t0 = cpu_ticks(), time.perf_counter()
    results = run_sweep(runs, resume=True)
    wall, steal = time.perf_counter() - t0, steal_share(start, cpu_ticks())
    failed = [r.summary() for r in results if not r.ok]
    if failed:
        raise RuntimeError("runs failed:\n" + "\n".join(failed))
    records = [
        dict(
            json.loads((r.out_dir / "run.json").read_text(encoding="utf-8")),
            out_dir=r.out_dir,
        )
        for r in results
    ]
    fresh = not any(r.reused for r in results)
    return records, {
        "wall_clock_s": wall if fresh else None,
        "cpu_steal_frac": steal if fresh else None,
    }


def arm_entry(record: dict) -> dict:
    """What a results file keeps of one run: its seed, folder, wall clock and final
    Aggregate."""
    return {
        "seed": record["seed"],
        "run_record": shown(record["out_dir"]),
        "wall_clock_s": record["wall_clock_s"],
        "final": record["final"],
    }


def pooled(runs: list[dict], measures: tuple[str, ...]) -> dict:
    """One Aggregate over every held-out start of every seed's final policy."""
    starts = [s for run in runs for s in run["final"]["per_start"]]
    return aggregate(starts, measures)


def mean_gap(a, b) -> dict:
    """The difference of two arms' means over their pooled episodes, with a 95%
    percentile-bootstrap interval (fixed random state, so the same episodes give the
    same numbers). It treats every start as independent; the seeds are the real sample
    size, so a page reads it as a trend."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    gap = stats.bootstrap(
        (a, b),
        lambda x, y, axis=-1: x.mean(axis) - y.mean(axis),
        n_resamples=2000,
        method="percentile",
        rng=np.random.default_rng(0),
    )
    return {
        "mean": float(a.mean() - b.mean()),
        "low": float(gap.confidence_interval.low),
        "high": float(gap.confidence_interval.high),
    }


def describe(data: dict, outcome, gap: tuple[str, str] | None = None) -> str:
    """The lines a check or the recording step prints about an exercise's runs: each
    arm's seeds by the task's Outcome (and how many starts stayed up, where an episode
    can end early), then `gap` = (its key in `data`, its words: "tuned - fixed")."""
    lines = []
    for arm, runs in data["arms"].items():
        for run in runs:
            final, d = run["final"], run["final"][outcome.measure]
            up = f", stays up {final['stays_up']}/{final['episodes']}"
            lines.append(
                f"  {arm:<15} seed {run['seed']}: {outcome.label} {d['mean']:+.3f} ± "
                f"{d['sd']:.3f} {outcome.unit}{up if outcome.terminates else ''}  "
                f"({run['run_record']})"
            )
    if gap is not None and gap[0] in data:
        g = data[gap[0]]
        lines.append(
            f"  {gap[1]}: {g['mean']:+.3f} {outcome.unit}, 95% interval "
            f"[{g['low']:+.3f}, {g['high']:+.3f}] over every start of every seed"
        )
    return "\n".join(lines)


def write_results(path: Path, data: dict, cost: dict) -> Path:
    """A chapter's results/<id>.json (format zero2robot-exercise/1): the author's step
    only. `minutes` is the sweep's wall clock, the time of the reader's Run."""
    out = {
        "format": FORMAT,
        **data,
        **cost,
        "machine": f"{platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores",
    }
    out["minutes"] = out["wall_clock_s"] / 60.0 if out["wall_clock_s"] else None
    atomic_write_text(path, json.dumps(out, indent=2) + "\n")
    return path
