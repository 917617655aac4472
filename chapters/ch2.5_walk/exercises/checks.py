"""Checks for chapter 2.5's exercises: real walk.py runs, seeds 0, 1 and 2, as a sweep.

    pytest chapters/ch2.5_walk/exercises/checks.py -k ex1 -s  # multi-seed emergence
    pytest chapters/ch2.5_walk/exercises/checks.py -k ex2 -s  # full vs --blind_velocity

Each exercise is a sweep file (sweeps/ex1.yaml, sweeps/ex2.yaml) run by tools/sweep.py's
`run_sweep` as parallel processes sized to the machine's cores; finished runs with the
same flags are reused, interrupted ones resumed. A run's verdict rests on its final
policy's held-out starts (walk.py's final evaluation), and an exercise's on every seed:
one episode, or one seed, is an anecdote.

They train for minutes, so the normal test suite never collects them (its testpaths are
tests/). With ZERO2ROBOT_EXERCISE_SMOKE=1 they run the same code on a tiny budget: the
pipeline is proven end to end but no science is asserted (CI runs that mode). A full run
records what it measured, with the sweep's wall clock and CPU steal share, in
results/<exercise>.json (format zero2robot-exercise/1, docs/artifacts.md), which the
chapter reads.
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
import pytest
from scipy import stats

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[2]
sys.path.insert(0, str(REPO))

from common.atomic import atomic_write_text  # noqa: E402
from common.formats.exercise import FORMAT  # noqa: E402
from common.run_output import cpu_ticks, steal_share  # noqa: E402
from common.stats import aggregate  # noqa: E402
from tools.sweep import load_spec, run_sweep  # noqa: E402

SMOKE = os.environ.get("ZERO2ROBOT_EXERCISE_SMOKE") == "1"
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
WALKS_AT = 0.5
"""Metres: a seed walks when its final policy's mean distance is beyond this."""


def sweep(name: str, root: Path) -> dict:
    """Run (or reuse) the exercise's sweep; its records by arm, and what it cost."""
    runs = load_spec(REPO / "sweeps" / f"{name}.yaml").runs(root=str(root))
    if SMOKE:  # the same runs, on a budget that proves the pipeline and nothing more
        runs = [replace(r, flags=(*r.flags, *SMOKE_FLAGS)) for r in runs]
    start, t0 = cpu_ticks(), time.perf_counter()
    results = run_sweep(runs, resume=True)
    wall, steal = time.perf_counter() - t0, steal_share(start, cpu_ticks())
    failed = [r.summary() for r in results if not r.ok]
    assert not failed, "runs failed:\n" + "\n".join(failed)
    arms: dict[str, list[dict]] = {}
    for r in results:
        record = json.loads((r.out_dir / "run.json").read_text(encoding="utf-8"))
        arm = "blind_velocity" if record["args"]["blind_velocity"] else "full"
        arms.setdefault(arm, []).append(
            {
                "seed": record["seed"],
                "run_record": r.out_dir.relative_to(REPO).as_posix()
                if r.out_dir.is_relative_to(REPO)
                else str(r.out_dir),
                "wall_clock_s": record["wall_clock_s"],
                "final": record["final"],
            }
        )
    fresh = not any(r.reused for r in results)
    return {
        "arms": arms,
        "budget_steps": int(record["total_steps"]),
        "wall_clock_s": wall if fresh else None,
        "cpu_steal_frac": steal if fresh else None,
    }


def pooled(runs: list[dict]) -> dict:
    """One Aggregate over every held-out start of every seed's final policy."""
    return aggregate([s for run in runs for s in run["final"]["per_start"]])


def record(name: str, data: dict) -> None:
    """Keep a full run's numbers for the chapter (smoke runs record nothing). Timings
    are kept only when this sweep trained every run itself (not reused)."""
    if SMOKE:
        return
    out = {
        "format": FORMAT,
        **data,
        "machine": f"{platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores",
    }
    out["minutes"] = out["wall_clock_s"] / 60.0 if out["wall_clock_s"] else None
    atomic_write_text(
        HERE / "results" / f"{name}.json", json.dumps(out, indent=2) + "\n"
    )


@pytest.fixture(scope="module")
def root(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("exercise-runs") if SMOKE else HERE / "runs"


def budget_text(data: dict) -> str:
    return "smoke budget" if SMOKE else f"{data['budget_steps']} env steps per run"


def describe_arm(name: str, runs: list[dict]) -> None:
    for run in runs:
        d = run["final"]["forward_distance"]
        print(
            f"  {name:<15} seed {run['seed']}: fwd_dist {d['mean']:+.3f} ± "
            f"{d['sd']:.3f} m, stays up {run['final']['stays_up']}/"
            f"{run['final']['episodes']}"
        )


def test_ex1_multi_seed_emergence(root):
    """Does every seed's final policy walk, on average over its held-out starts?"""
    data = sweep("ex1", root)
    runs = data["arms"]["full"]
    print(f"\nex1: {budget_text(data)}")
    describe_arm("full", runs)
    data["seeds_walking"] = sum(
        r["final"]["forward_distance"]["mean"] > WALKS_AT for r in runs
    )
    data["pooled"] = {"full": pooled(runs)}
    record("ex1", data)
    if not SMOKE:
        assert data["seeds_walking"] == len(runs), (
            f"only {data['seeds_walking']} of {len(runs)} seeds walk past {WALKS_AT} m"
        )


def test_ex2_observation_design(root):
    """Full observation against --blind_velocity, over every start of every seed: the
    full arm must walk; the gap, with its interval, is to interpret."""
    data = sweep("ex2", root)
    arms = data["arms"]
    print(f"\nex2: {budget_text(data)}")
    for name, runs in arms.items():
        describe_arm(name, runs)
    data["pooled"] = {name: pooled(runs) for name, runs in arms.items()}
    full, blind = (
        [s["forward_distance"] for s in data["pooled"][k]["per_start"]]
        for k in ("full", "blind_velocity")
    )
    gap = stats.bootstrap(
        (np.array(full), np.array(blind)),
        lambda a, b, axis=-1: a.mean(axis) - b.mean(axis),
        n_resamples=2000,
        method="percentile",
        rng=np.random.default_rng(0),
    )
    data["distance_gap"] = {
        "mean": float(np.mean(full) - np.mean(blind)),
        "low": float(gap.confidence_interval.low),
        "high": float(gap.confidence_interval.high),
    }
    g = data["distance_gap"]
    print(
        f"  full - blind: {g['mean']:+.3f} m, 95% interval "
        f"[{g['low']:+.3f}, {g['high']:+.3f}] over every start of every seed"
    )
    record("ex2", data)
    if not SMOKE:
        assert all(
            r["final"]["forward_distance"]["mean"] > WALKS_AT for r in arms["full"]
        )
