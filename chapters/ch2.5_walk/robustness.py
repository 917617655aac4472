"""\
robustness.py: how the learned gait and the scripted trot hold up off the nominal task.

A grid of torso mass scales x shoves: each cell plays K held-out starts of a policy on a
torso that heavy (or light), shoved backwards at one fixed moment with a multiple of the
shove the page's Shove button applies (the env spec's `shove`), and counts how many
starts stay up and how far they get. Training only ever saw masses within ±dr_mass_frac
and no shove at all. One seed's policy is one draw of training's luck, so the grid is
measured for every training seed's actor, each into its own run folder.

    python chapters/ch2.5_walk/robustness.py  # the reference run and its seeds/seed<N>/
    python chapters/ch2.5_walk/robustness.py --episodes 20 --mass_scales 0.5 1.0 2.0
    python chapters/ch2.5_walk/robustness.py --artifacts policies/ch2.5_walk
    python chapters/ch2.5_walk/robustness.py --artifacts policies/ch2.7_randomize \
        --before policies/ch2.5_walk   # chapter 2.5's gait beside chapter 2.7's

Writes <artifacts>/robustness.json for each folder (format zero2robot-robustness/1,
docs/artifacts.md). The file records the sha256 of the actor and of the env it measured,
so the site's build says it is stale when either changes. Every folder is checked
before any is measured: its run.json must read as a run record, and its actor must be
the file that record names by sha256 (a grid of another actor would be dated by the
wrong run).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(
    0, str(REPO)
)  # run as a plain script from a checkout, no install needed

from common.atomic import atomic_write_text  # noqa: E402
from common.envs.quadruped import QuadrupedEnv, env_spec  # noqa: E402
from common.envs.quadruped.baselines import make_trot  # noqa: E402
from common.envs.quadruped.evaluate import evaluate_many  # noqa: E402
from common.formats.robustness import BEFORE, FILE, FORMAT  # noqa: E402
from common.formats.run_record import validate as validate_record  # noqa: E402
from common.onnx_policy import onnx_policy  # noqa: E402
from common.stats import describe  # noqa: E402

ARTIFACTS = REPO / "policies" / "ch2.5_walk"


def batched_trot():
    """The open-loop trot for a batch of starts: its action depends on time only."""
    trot = make_trot()
    return lambda obs, t: np.tile(trot(obs[0], t), (len(obs), 1))


def measure_cell(
    policy,
    seeds: list[int],
    envs: list[QuadrupedEnv],
    mass_scale: float,
    shove_scale: float,
    at_step: int,
    direction: int,
) -> dict:
    """K starts on one body with one shove; the fraction that stays up and the
    distance."""
    for env in envs:
        env.set_torso_mass_scale(mass_scale)

    def shove(t: int, env: QuadrupedEnv) -> None:
        if t == at_step and shove_scale > 0:
            env.shove(direction, shove_scale)

    episodes = evaluate_many(policy, seeds, envs, before_step=shove)
    distance = describe([e.forward_distance for e in episodes])
    return {
        "mass_scale": mass_scale,
        "shove_scale": shove_scale,
        "episodes": len(episodes),
        "stays_up_frac": sum(not e.terminated for e in episodes) / len(episodes),
        "forward_distance_mean": distance["mean"],
        "forward_distance_sd": distance["sd"],
    }


def env_hashes(record: dict) -> dict[str, str]:
    """The env files' sha256 as the run record lists them (walk.py's own hash left out:
    the grid measures the actor file and the env, not the trainer)."""
    return {
        rel: digest
        for rel, digest in record["sha256"].items()
        if rel.startswith("common/envs/")
    }


def seed_folders(reference: Path) -> list[Path]:
    """The reference run's folder and each seeds/seed<N>/ run beside it that has an
    actor (the sweep in sweeps/ch2.5_seeds.yaml writes them there)."""
    seeds = sorted(
        (f for f in (reference / "seeds").glob("seed*") if (f / "run.json").is_file()),
        key=lambda f: (len(f.name), f.name),
    )
    return [reference, *seeds]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--artifacts",
        nargs="+",
        default=None,
        help="folders with walk_actor.onnx and run.json, each measured into its own "
        "robustness.json (default: the reference run and its seeds/seed<N>/ runs)",
    )
    p.add_argument("--episodes", type=int, default=10, help="held-out starts per cell")
    p.add_argument(
        "--eval_seed",
        type=int,
        default=None,
        help="first start's reset seed (default: the run's held-out eval_seed)",
    )
    p.add_argument("--mass_scales", type=float, nargs="+", default=[0.7, 1.0, 1.3, 1.6])
    p.add_argument(
        "--shove_scales",
        type=float,
        nargs="+",
        default=[0.0, 1.0, 2.0, 3.0],
        help="multiples of the env spec's shove force",
    )
    p.add_argument("--at_step", type=int, default=100, help="control step of the shove")
    p.add_argument(
        "--before",
        nargs="+",
        default=None,
        help="one run folder per --artifacts folder, of the same training seed: its "
        "actor is measured too, as the grid's `before` policy (chapter 2.7 measures "
        "chapter 2.5's gaits beside its own)",
    )
    a = p.parse_args(argv)
    if (problem := flag_problem(a)) is not None:
        p.error(problem)
    argv_used = sys.argv[1:] if argv is None else argv
    folders = (
        [Path(f) if Path(f).is_absolute() else REPO / f for f in a.artifacts]
        if a.artifacts
        else seed_folders(ARTIFACTS)
    )
    before = [Path(f) if Path(f).is_absolute() else REPO / f for f in a.before or []]
    if a.before is not None and len(before) != len(folders):
        p.error(
            f"--before names {len(before)} folders for {len(folders)} run folders: "
            "give one per folder, in the same order"
        )
    outside = [f for f in before if not f.resolve().is_relative_to(REPO)]
    if outside:  # the grid names the actor by its path in the course
        p.error(f"--before {outside[0]} is outside the course ({REPO})")
    for folder in folders + before:
        if not (folder / "run.json").is_file():
            p.error(
                f"{folder / 'run.json'} is missing: train first "
                "(python chapters/ch2.5_walk/walk.py)"
            )
    try:
        records = [run_record(folder) for folder in folders]  # all, before measuring
        earlier = [run_record(folder) for folder in before]
    except NotTheRun as e:
        p.error(str(e))
    for folder, record, old, old_record in zip(folders, records, before, earlier):
        if old_record["seed"] != record["seed"]:
            p.error(
                f"--before {old} is seed {old_record['seed']}'s run, but {folder} is "
                f"seed {record['seed']}'s: pair each run with the same seed's"
            )
    pairs = [(f, r) for f, r in zip(before, earlier)] or [None] * len(folders)
    for folder, record, pair in zip(folders, records, pairs, strict=True):
        measure_folder(folder, record, a, argv_used, pair)
    return 0


def flag_problem(a: argparse.Namespace) -> str | None:
    """The first flag out of its range, named with its rule; None when all hold."""
    rules = [
        ("--episodes", a.episodes >= 1, "at least 1", a.episodes),
        ("--at_step", a.at_step >= 0, "at least 0", a.at_step),
        (
            "--mass_scales",
            all(math.isfinite(x) and x > 0 for x in a.mass_scales),
            "finite and > 0",
            a.mass_scales,
        ),
        (
            "--shove_scales",
            all(math.isfinite(x) and x >= 0 for x in a.shove_scales),
            "finite and >= 0",
            a.shove_scales,
        ),
    ]
    for flag, holds, rule, value in rules:
        if not holds:
            return f"{flag} must be {rule} (got {value})"
    return None


class NotTheRun(Exception):
    """A folder whose run record is unreadable, or whose actor is not the one it
    records: a grid measured on it would be dated by a file it never measured."""


def run_record(folder: Path) -> dict:
    """The folder's run.json, checked against its format, with the actor it names
    (`actor`) the file it records by sha256 (which also turns away an actor of another
    size or a truncated one before onnxruntime reads it)."""
    path = folder / "run.json"
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise NotTheRun(f"{path}: not a readable run record ({e})") from None
    if (env := other_env(record)) is not None:
        raise NotTheRun(
            f"{path}: not a quadruped run (it was trained on common/envs/{env}); "
            "robustness.py measures the quadruped's runs"
        )
    problems = validate_record(record)
    if problems:
        raise NotTheRun(f"{path}: not a run record: {problems[0]}")
    actor_path = folder / record["actor"]
    if not actor_path.is_file():
        raise NotTheRun(f"{actor_path} is missing: train first, or restore it")
    actor = hashlib.sha256(actor_path.read_bytes()).hexdigest()
    recorded = record["artifact_sha256"][record["actor"]]
    if actor != recorded:
        raise NotTheRun(
            f"{actor_path} is not the actor {path} records (sha256 {actor[:12]}, "
            f"recorded {recorded[:12]}): restore that run's actor or retrain"
        )
    return record


def other_env(record) -> str | None:
    """The env package other than the quadruped's whose code the record hashes, if
    any (a pendulum run's record names common/envs/pendulum/)."""
    code = record.get("sha256") if isinstance(record, dict) else None
    envs = {
        Path(k).parts[2]
        for k in (code if isinstance(code, dict) else {})
        if isinstance(k, str)
        and k.startswith("common/envs/")
        and len(Path(k).parts) > 3
    }
    return next(iter(sorted(envs - {"quadruped"})), None)


def measure_folder(
    folder: Path,
    record: dict,
    a: argparse.Namespace,
    argv_used: list[str],
    before: tuple[Path, dict] | None = None,
) -> None:
    """One run's actor and the trot over the grid, into <folder>/robustness.json, and
    `before` (an earlier run's folder and record, same seed) as a third policy."""
    onnx_path = folder / record["actor"]
    eval_seed = (
        record["evaluation"]["eval_seed"] if a.eval_seed is None else a.eval_seed
    )
    seeds = [eval_seed + i for i in range(a.episodes)]
    envs = [QuadrupedEnv() for _ in seeds]
    spec_shove = env_spec()["shove"]
    direction = -1  # backwards, against the gait, as the page's Shove button pushes
    policies = {"learned": onnx_policy(onnx_path), "trot": batched_trot()}
    if before is not None:
        before_actor = before[0] / before[1]["actor"]
        policies[BEFORE] = onnx_policy(before_actor)
    t0 = time.perf_counter()
    grid = {
        name: [
            [
                measure_cell(policy, seeds, envs, m, s, a.at_step, direction)
                for s in a.shove_scales
            ]
            for m in a.mass_scales
        ]
        for name, policy in policies.items()
    }
    result = {
        "format": FORMAT,
        "command": " ".join(
            ["python", "chapters/ch2.5_walk/robustness.py", *argv_used]
        ),
        "policy_sha256": hashlib.sha256(onnx_path.read_bytes()).hexdigest(),
        "sha256": env_hashes(record),
        "episodes_per_cell": a.episodes,
        "eval_seed": eval_seed,
        "seeds": seeds,
        "mass_scales": a.mass_scales,
        "shove": {
            "force_n": spec_shove["force_n"],
            "control_steps": spec_shove["control_steps"],
            "at_step": a.at_step,
            "direction": direction,
        },
        "shove_scales": a.shove_scales,
        "policies": grid,
    }
    if before is not None:
        result["before_actor"] = {
            "path": before_actor.resolve().relative_to(REPO).as_posix(),
            "sha256": before[1]["artifact_sha256"][before[1]["actor"]],
            "seed": before[1]["seed"],
        }
    atomic_write_text(folder / FILE, json.dumps(result, indent=1) + "\n")
    cells = len(a.mass_scales) * len(a.shove_scales)
    print(
        f"robustness: {len(policies)} policies x {cells} cells x {a.episodes} starts "
        f"in {time.perf_counter() - t0:.1f} s -> {folder / FILE}"
    )
    for name, rows in grid.items():
        print(
            f"{name}: stays-up fraction, rows = mass x{a.mass_scales}, "
            f"columns = shove x{a.shove_scales}"
        )
        for row in rows:
            print("  " + "  ".join(f"{c['stays_up_frac']:4.0%}" for c in row))


if __name__ == "__main__":
    raise SystemExit(main())
