"""What chapter 2.2's exercise measures, shared by the reader's check and the author's
recording step (the runs themselves: tools/exercise_runs.py).

ex1 trains the same pendulum from seeds 0, 1 and 2 twice: with the temperature tuned
towards its entropy target (the default) and with alpha held at its starting value. It
reads each run's verdict from its final policy's held-out starts, and the exercise's
from every start of every seed.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[2]
sys.path.insert(0, str(REPO))

from common.envs import robot_for_dir  # noqa: E402
from tools import exercise_runs  # noqa: E402
from tools.exercise_runs import READER_RUNS  # noqa: E402

AUTHOR_RUNS = HERE / "runs"
"""Where the author's recording step trains, apart from any reader's runs."""
RESULTS = HERE / "results"
SWEEPS = {"ex1": REPO / "sweeps" / "ch2.2_ex1.yaml"}
"""Each exercise's sweep file: its Run command is `python tools/sweep.py <file>`."""
OUTCOME = robot_for_dir(REPO / "common" / "envs" / "pendulum").outcome
"""Seconds upright: what every number here is measured in."""


def finished_runs(name: str, root: Path = READER_RUNS) -> list[dict]:
    return exercise_runs.finished_runs(SWEEPS[name], root)


def train(name: str, root: Path, smoke: bool = False) -> tuple[list[dict], dict]:
    return exercise_runs.train(SWEEPS[name], root, smoke)


def arms(records: list[dict]) -> dict[str, list[dict]]:
    """Each run's seed, folder, wall clock and final Aggregate, by arm."""
    out: dict[str, list[dict]] = {}
    for record in records:
        arm = "tuned" if record["args"]["autotune"] else "fixed"
        out.setdefault(arm, []).append(exercise_runs.arm_entry(record))
    return out


def balances(run: dict) -> bool:
    """The run's final policy balances, on average over its held-out starts."""
    return run["final"][OUTCOME.measure]["mean"] > OUTCOME.learned_above


def measure(name: str, records: list[dict]) -> dict:
    """The arms, the budget, each arm's pooled Aggregate, how many seeds balance in
    each arm, and the gap in time upright (tuned minus fixed) with its interval."""
    by_arm = arms(records)
    pooled = {
        arm: exercise_runs.pooled(runs, OUTCOME.measures)
        for arm, runs in by_arm.items()
    }
    tuned, fixed = (
        [s[OUTCOME.measure] for s in pooled[arm]["per_start"]]
        for arm in ("tuned", "fixed")
    )
    return {
        "arms": by_arm,
        "budget_steps": int(records[0]["total_steps"]),
        "pooled": pooled,
        "seeds_balancing": {a: sum(map(balances, r)) for a, r in by_arm.items()},
        "upright_gap": exercise_runs.mean_gap(tuned, fixed),
    }


def describe(name: str, data: dict) -> str:
    """The lines a check or the recording step prints about what it measured."""
    return exercise_runs.describe(data, OUTCOME, ("upright_gap", "tuned - fixed"))


def write_results(name: str, data: dict, cost: dict) -> Path:
    """The chapter's results/<name>.json: the author's step only."""
    return exercise_runs.write_results(RESULTS / f"{name}.json", data, cost)
