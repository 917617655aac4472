"""What chapter 2.5's exercises measure, shared by the reader's check and the author's
recording step.

An exercise is a sweep file (sweeps/ex1.yaml, sweeps/ex2.yaml). The reader's Run
command, `python tools/sweep.py sweeps/<id>.yaml` from the repository root, writes its
runs under `runs/<id>/` (READER_RUNS); the check (checks.py) judges exactly those runs
and trains nothing (`finished_runs`). The author's step (record.py) trains the same
sweep in its own folder (AUTHOR_RUNS), timed as the reader's Run is, and writes the
chapter's results/<id>.json, which the page reads. Both read a run's verdict from its
final policy's held-out starts (walk.py's final evaluation), and an exercise's from
every seed: one episode, or one seed, is an anecdote.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy import stats

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[2]
sys.path.insert(0, str(REPO))

from common.atomic import atomic_write_text  # noqa: E402
from common.formats.exercise import FORMAT  # noqa: E402
from common.run_output import cpu_ticks, steal_share  # noqa: E402
from common.stats import aggregate  # noqa: E402
from tools.sweep import (  # noqa: E402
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
AUTHOR_RUNS = HERE / "runs"
"""Where the author's recording step trains, apart from any reader's runs."""
RESULTS = HERE / "results"
WALKS_AT = 0.5
"""Metres: a seed walks when its final policy's mean distance is beyond this."""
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
"""A budget that proves the pipeline end to end and nothing more (CI's smoke mode)."""


class NoRuns(Exception):
    """The Run command's runs are not there (or not finished, or made with other
    flags); the message names each folder and the command to run."""


def shown(path: Path) -> str:
    """A path as the reader typed it: relative to the repository when inside it."""
    return path.relative_to(REPO).as_posix() if path.is_relative_to(REPO) else str(path)


def sweep_runs(name: str, root: Path, smoke: bool = False):
    """The exercise's runs (tools/sweep.py Run), as its sweep file lays them out."""
    runs = load_spec(REPO / "sweeps" / f"{name}.yaml").runs(root=str(root))
    if smoke:
        runs = [replace(r, flags=(*r.flags, *SMOKE_FLAGS)) for r in runs]
    return runs


def finished_runs(name: str, root: Path = READER_RUNS) -> list[dict]:
    """The run records of the exercise's sweep under `root`, as the Run command left
    them: nothing is trained. Raises NoRuns naming every run that is missing,
    unfinished or made with other flags than the sweep file's."""
    runs = sweep_runs(name, root)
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
            + f"\nrun the exercise's Run command first, from the repository root: "
            f"python tools/sweep.py sweeps/{name}.yaml"
        )
    return records


def train(name: str, root: Path, smoke: bool = False) -> tuple[list[dict], dict]:
    """Run (or reuse) the exercise's sweep under `root`, as the Run command does; its
    run records, and what the sweep cost (wall clock and CPU steal share, kept only
    when it trained every run itself)."""
    runs = sweep_runs(name, root, smoke)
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


def arms(records: list[dict]) -> dict[str, list[dict]]:
    """Each run's seed, folder, wall clock and final Aggregate, by arm."""
    out: dict[str, list[dict]] = {}
    for record in records:
        arm = "blind_velocity" if record["args"]["blind_velocity"] else "full"
        out.setdefault(arm, []).append(
            {
                "seed": record["seed"],
                "run_record": shown(record["out_dir"]),
                "wall_clock_s": record["wall_clock_s"],
                "final": record["final"],
            }
        )
    return out


def pooled(runs: list[dict]) -> dict:
    """One Aggregate over every held-out start of every seed's final policy."""
    return aggregate([s for run in runs for s in run["final"]["per_start"]])


def walks(run: dict) -> bool:
    return run["final"]["forward_distance"]["mean"] > WALKS_AT


def measure(name: str, records: list[dict]) -> dict:
    """What exercise `name` reads off its runs: the arms, the budget, and ex1's seeds
    walking or ex2's gap (full minus blind) with a bootstrap interval."""
    by_arm = arms(records)
    data = {
        "arms": by_arm,
        "budget_steps": int(records[0]["total_steps"]),
        "pooled": {arm: pooled(runs) for arm, runs in by_arm.items()},
    }
    if name == "ex1":
        data["seeds_walking"] = sum(walks(r) for r in by_arm["full"])
    if name == "ex2":
        full, blind = (
            np.array([s["forward_distance"] for s in data["pooled"][k]["per_start"]])
            for k in ("full", "blind_velocity")
        )
        gap = stats.bootstrap(
            (full, blind),
            lambda a, b, axis=-1: a.mean(axis) - b.mean(axis),
            n_resamples=2000,
            method="percentile",
            rng=np.random.default_rng(0),
        )
        data["distance_gap"] = {
            "mean": float(full.mean() - blind.mean()),
            "low": float(gap.confidence_interval.low),
            "high": float(gap.confidence_interval.high),
        }
    return data


def describe(name: str, data: dict) -> str:
    """The lines a check or the recording step prints about what it measured."""
    lines = []
    for arm, runs in data["arms"].items():
        for run in runs:
            d = run["final"]["forward_distance"]
            lines.append(
                f"  {arm:<15} seed {run['seed']}: fwd_dist {d['mean']:+.3f} ± "
                f"{d['sd']:.3f} m, stays up {run['final']['stays_up']}/"
                f"{run['final']['episodes']}  ({run['run_record']})"
            )
    if "distance_gap" in data:
        g = data["distance_gap"]
        lines.append(
            f"  full - blind: {g['mean']:+.3f} m, 95% interval "
            f"[{g['low']:+.3f}, {g['high']:+.3f}] over every start of every seed"
        )
    return "\n".join(lines)


def write_results(name: str, data: dict, cost: dict) -> Path:
    """The chapter's results/<name>.json (format zero2robot-exercise/1): the author's
    step only. `minutes` is the sweep's wall clock, the time of the reader's Run."""
    out = {
        "format": FORMAT,
        **data,
        **cost,
        "machine": f"{platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores",
    }
    out["minutes"] = out["wall_clock_s"] / 60.0 if out["wall_clock_s"] else None
    path = RESULTS / f"{name}.json"
    atomic_write_text(path, json.dumps(out, indent=2) + "\n")
    return path
