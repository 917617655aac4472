"""\
transfer.py: both chapters' gaits on bodies no training episode drew, the sim-to-sim
check.

The real robot is never the simulated one: its floor, its mass, its motors and its
latency differ from the model's. Before hardware, the field's first check is to move a
policy to simulated bodies it never trained on. This measures two arms, each a run
folder per training seed: `before`, chapter 2.5's gaits (trained with the torso-mass
jitter only), and `after`, chapter 2.7's (trained through every randomized parameter),
on each seed's own held-out starts:

- each of the fixed test bodies (TEST_BODIES, chosen before any training), and
- one curve per parameter (PARAMETERS): that parameter swept, the others nominal,

counting how many starts stay up and how far they walk. Each body change is the env's
own setter (the ones chapter 2.7's randomizer matches field for field).

    python chapters/ch2.7_randomize/transfer.py              # both arms, every seed
    python chapters/ch2.7_randomize/transfer.py --episodes 5 --out /tmp/transfer.json

Prints a table per arm and writes policies/ch2.7_randomize/transfer.json (format
zero2robot-transfer/1, docs/artifacts.md), which chapter 2.7's page draws. Every folder
is checked before any is measured: its actor must be the file its run.json records.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))  # run as a plain script from a checkout, no install

from common.atomic import atomic_write_text
from common.envs.quadruped import QuadrupedEnv
from common.envs.quadruped.evaluate import evaluate_many
from common.formats import transfer
from common.formats.run_record import actor_file
from common.onnx_policy import onnx_policy
from common.stats import describe

ARMS = {
    "before": REPO / "policies" / "ch2.5_walk",
    "after": REPO / "policies" / "ch2.7_randomize",
}
"""Each arm's reference run folder; its seeds/seed<N>/ runs join it."""
OUT = ARMS["after"] / transfer.FILE
SHOVE_AT = 100
"""The control step (2 s in) at which a test body's shove pushes the torso backwards,
as chapter 2.5's robustness grid does."""
PARAMETERS = {
    "friction": (0.15, 0.2, 0.3, 0.4, 0.5, 0.75, 1.0, 1.25, 1.5),
    "mass_scale": (0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0),
    "strength": (0.4, 0.5, 0.6, 0.7, 0.8, 1.0, 1.2, 1.4),
    "latency": (0, 1, 2, 3, 4),
    "shove": (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0),
}
"""Each parameter's test values (nominal: friction 1.0, mass and strength 1.0, no
latency, no shove)."""
TEST_BODIES = {
    "nominal": ("nominal", {}),
    "slippery": ("slippery floor", {"friction": 0.3}),
    "heavy": ("heavy torso", {"mass_scale": 1.5}),
    "weak": ("weak motors", {"strength": 0.6}),
    "laggy": ("long latency", {"latency": 3}),
    "shoved": ("hard shove", {"shove": 2.0}),
    "combined": (
        "all at once",
        {
            "friction": 0.4,
            "mass_scale": 1.3,
            "strength": 0.75,
            "latency": 2,
            "shove": 1.5,
        },
    ),
}
"""The bodies that stand in for the real robot, each a label and its changes: each
outside, or at the edge of, chapter 2.7's training ranges, fixed before training like
the hero rule."""
NOMINAL = {"friction": 1.0, "mass_scale": 1.0, "strength": 1.0, "latency": 0}
NOMINAL_SHOVE = 0.0


def set_body(env: QuadrupedEnv, body: dict) -> None:
    """The nominal body, then the test body's changes (its shove comes later)."""
    env.set_floor_friction(body.get("friction", NOMINAL["friction"]))
    env.set_torso_mass_scale(body.get("mass_scale", NOMINAL["mass_scale"]))
    env.set_motor_strength(body.get("strength", NOMINAL["strength"]))
    env.set_action_latency(body.get("latency", NOMINAL["latency"]))


def play_body(policy, seeds: list[int], envs: list[QuadrupedEnv], body: dict):
    """The held-out starts on one body, shoved backwards at SHOVE_AT if it says so:
    each episode's EpisodeStats."""
    for env in envs:
        set_body(env, body)
    scale = body.get("shove", NOMINAL_SHOVE)

    def shove(t: int, env: QuadrupedEnv) -> None:
        if t == SHOVE_AT and scale > 0:
            env.shove(-1, scale)

    return evaluate_many(policy, seeds, envs, before_step=shove)


def measure_body(policy, seeds: list[int], envs: list[QuadrupedEnv], body: dict):
    """How many of the starts on one body stay up, and how far they walk."""
    episodes = play_body(policy, seeds, envs, body)
    up = sum(not e.terminated for e in episodes)
    distances = [e.forward_distance for e in episodes]
    return {
        "body": body,
        "episodes": len(episodes),
        "stays_up": up,
        "stays_up_frac": up / len(episodes),
        "forward_distance": describe(distances),
        "per_start": distances,
    }


class NotTheRun(Exception):
    """A folder whose record is unreadable or whose actor is not the file it records:
    its numbers would be dated by an actor nobody measured."""


def checked_run(folder: Path) -> tuple[dict, Path]:
    """The folder's run record and its actor, the file the record names by sha256."""
    path = folder / "run.json"
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise NotTheRun(f"{path}: not a readable run record ({e})") from None
    name = actor_file(record)
    actor = folder / (name or "")
    if name is None or not actor.is_file():
        raise NotTheRun(f"{folder}: no actor that its run.json names: train it first")
    now = hashlib.sha256(actor.read_bytes()).hexdigest()
    recorded = record.get("artifact_sha256", {}).get(name)
    if now != recorded:
        raise NotTheRun(
            f"{actor} is not the actor {path} records (sha256 {now[:12]}, recorded "
            f"{str(recorded)[:12]}): restore that run's actor or retrain"
        )
    return record, actor


def seed_folders(reference: Path) -> list[Path]:
    """The reference run's folder, then each seeds/seed<N>/ run beside it."""
    seeds = sorted(
        (f for f in (reference / "seeds").glob("seed*") if (f / "run.json").is_file()),
        key=lambda f: (len(f.name), f.name),
    )
    return [reference, *seeds]


def measure_folder(folder: Path, episodes: int) -> dict:
    """One seed's actor on every test body and along every parameter's curve."""
    record, actor = checked_run(folder)
    eval_seed = record["evaluation"]["eval_seed"]
    seeds = [eval_seed + i for i in range(episodes)]
    envs = [QuadrupedEnv() for _ in seeds]
    policy = onnx_policy(actor)
    return {
        "seed": record["seed"],
        "folder": folder.resolve().relative_to(REPO).as_posix(),
        "actor": actor.name,
        "actor_sha256": hashlib.sha256(actor.read_bytes()).hexdigest(),
        "eval_seed": eval_seed,
        "test_bodies": {
            name: measure_body(policy, seeds, envs, body)
            for name, (_, body) in TEST_BODIES.items()
        },
        "curves": {
            name: [measure_body(policy, seeds, envs, {name: v}) for v in values]
            for name, values in PARAMETERS.items()
        },
    }


def training_ranges(record: dict) -> dict:
    """What the after arm's reference run drew each parameter from: randomize.py's
    flags, or for a walk.py run the nominal body with its torso-mass jitter."""
    a = record["args"]
    if "friction_min" not in a:
        frac = a.get("dr_mass_frac", 0.0) if a.get("domain_rand") else 0.0
        return {
            "friction": [NOMINAL["friction"]] * 2,
            "mass_scale": [1.0 - frac, 1.0 + frac],
            "strength": [NOMINAL["strength"]] * 2,
            "latency": [0, 0],
            "shove": [0.0, 0.0],
        }
    return {
        "friction": [a["friction_min"], a["friction_max"]],
        "mass_scale": [a["mass_min"], a["mass_max"]],
        "strength": [a["strength_min"], a["strength_max"]],
        "latency": [0, a["latency_max"]],
        "shove": [0.0, a["shove_max"] if a["shove_every"] > 0 else 0.0],
    }


def env_hashes(record: dict) -> dict[str, str]:
    """The env files' sha256 as the run record lists them (the trainer's left out)."""
    return {k: v for k, v in record["sha256"].items() if k.startswith("common/envs/")}


def table(arm: str, seeds: list[dict]) -> str:
    lines = [f"{arm}: {'body':<16}" + "".join(f"  seed {s['seed']:<14}" for s in seeds)]
    for name, (label, _) in TEST_BODIES.items():
        cells = "".join(
            f"  {s['test_bodies'][name]['stays_up']:>2} up "
            f"{s['test_bodies'][name]['forward_distance']['mean']:+6.2f} m"
            for s in seeds
        )
        lines.append(f"{' ' * len(arm)}  {label:<16}{cells}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    p.add_argument(
        "--before",
        nargs="+",
        default=None,
        help="chapter 2.5's run folders (default: its reference run and seeds)",
    )
    p.add_argument(
        "--after",
        nargs="+",
        default=None,
        help="chapter 2.7's run folders (default: its reference run and seeds)",
    )
    p.add_argument("--episodes", type=int, default=20, help="held-out starts per body")
    p.add_argument("--out", default=str(OUT), help="the file to write")
    a = p.parse_args(argv)
    if a.episodes < 1:
        p.error(f"--episodes must be at least 1, got {a.episodes}")
    arms = {
        arm: [Path(f) if Path(f).is_absolute() else REPO / f for f in given]
        if given
        else seed_folders(ARMS[arm])
        for arm, given in (("before", a.before), ("after", a.after))
    }
    outside = [
        f for fs in arms.values() for f in fs if not f.resolve().is_relative_to(REPO)
    ]
    if outside:  # the file names each folder by its path in the course
        p.error(f"{outside[0]} is outside the course ({REPO})")
    try:  # every folder checked before any is measured
        records = {arm: [checked_run(f)[0] for f in fs] for arm, fs in arms.items()}
    except NotTheRun as e:
        p.error(str(e))
    seeds = {arm: [r["seed"] for r in rs] for arm, rs in records.items()}
    if seeds["before"] != seeds["after"]:  # the page sets each seed's pair side by side
        p.error(
            "--before and --after must be the same seeds in the same order, got "
            f"{seeds['before']} and {seeds['after']}"
        )
    t0 = time.perf_counter()
    jobs = [(arm, f) for arm, fs in arms.items() for f in fs]
    with ProcessPoolExecutor(max_workers=min(len(jobs), os.cpu_count() or 1)) as pool:
        done = list(
            pool.map(measure_folder, [f for _, f in jobs], [a.episodes] * len(jobs))
        )
    measured = {arm: [m for (j, _), m in zip(jobs, done) if j == arm] for arm in arms}
    after = records["after"][0]
    result = {
        "format": transfer.FORMAT,
        "command": " ".join(
            [
                "python",
                "chapters/ch2.7_randomize/transfer.py",
                *(argv if argv is not None else sys.argv[1:]),
            ]
        ),
        "sha256": env_hashes(after),
        "episodes": a.episodes,
        "shove_at_step": SHOVE_AT,
        "nominal": {**NOMINAL, "shove": NOMINAL_SHOVE},
        "training_ranges": training_ranges(after),
        "test_bodies": {
            name: {"label": label, "body": body}
            for name, (label, body) in TEST_BODIES.items()
        },
        "parameters": {name: list(values) for name, values in PARAMETERS.items()},
        "arms": measured,
        "wall_clock_s": round(time.perf_counter() - t0, 2),
    }
    for arm, seeds in measured.items():
        print(table(arm, seeds))
    out = Path(a.out) if Path(a.out).is_absolute() else REPO / a.out
    atomic_write_text(out, json.dumps(result, indent=1) + "\n")
    print(f"{len(jobs)} actors in {result['wall_clock_s']:.0f} s -> {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
