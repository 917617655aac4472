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

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[2]
sys.path.insert(0, str(REPO))

from common.envs import robot_for_dir  # noqa: E402
from common.stats import MEASURES  # noqa: E402
from tools import exercise_runs  # noqa: E402
from tools.exercise_runs import READER_RUNS  # noqa: E402

AUTHOR_RUNS = HERE / "runs"
"""Where the author's recording step trains, apart from any reader's runs."""
RESULTS = HERE / "results"
OUTCOME = robot_for_dir(REPO / "common" / "envs" / "quadruped").outcome
WALKS_AT = 0.5
"""Metres: a seed walks when its final policy's mean distance is beyond this."""


def sweep_file(name: str) -> Path:
    return REPO / "sweeps" / f"{name}.yaml"


def sweep_runs(name: str, root: Path, smoke: bool = False):
    return exercise_runs.sweep_runs(sweep_file(name), root, smoke)


def finished_runs(name: str, root: Path = READER_RUNS) -> list[dict]:
    return exercise_runs.finished_runs(sweep_file(name), root)


def train(name: str, root: Path, smoke: bool = False) -> tuple[list[dict], dict]:
    return exercise_runs.train(sweep_file(name), root, smoke)


def arms(records: list[dict]) -> dict[str, list[dict]]:
    """Each run's seed, folder, wall clock and final Aggregate, by arm."""
    out: dict[str, list[dict]] = {}
    for record in records:
        arm = "blind_velocity" if record["args"]["blind_velocity"] else "full"
        out.setdefault(arm, []).append(exercise_runs.arm_entry(record))
    return out


def pooled(runs: list[dict]) -> dict:
    """One Aggregate over every held-out start of every seed's final policy."""
    return exercise_runs.pooled(runs, MEASURES)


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
            [s["forward_distance"] for s in data["pooled"][k]["per_start"]]
            for k in ("full", "blind_velocity")
        )
        data["distance_gap"] = exercise_runs.mean_gap(full, blind)
    return data


def describe(name: str, data: dict) -> str:
    """The lines a check or the recording step prints about what it measured."""
    return exercise_runs.describe(data, OUTCOME, ("distance_gap", "full - blind"))


def write_results(name: str, data: dict, cost: dict) -> Path:
    """The chapter's results/<name>.json: the author's step only."""
    return exercise_runs.write_results(RESULTS / f"{name}.json", data, cost)
