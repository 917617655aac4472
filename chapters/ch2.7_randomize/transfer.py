"""\
transfer.py: a trained gait on bodies no training episode drew, the sim-to-sim check.

The real robot is never the simulated one: its floor, its mass, its motors and its
latency differ from the model's. Before hardware, the field's first check is to move a
policy to simulated bodies it never trained on. This measures, for every run folder
given (each training seed's actor), on the run's own held-out starts:

- each of the fixed test bodies (TEST_BODIES, chosen before any training), and
- one curve per parameter (PARAMETERS): that parameter swept, the others nominal,

counting how many starts stay up and how far they walk. Each body change is the env's
own setter (the ones chapter 2.7's randomizer matches field for field).

    python chapters/ch2.7_randomize/transfer.py policies/ch2.5_walk
    python chapters/ch2.7_randomize/transfer.py policies/ch2.5_walk --episodes 5

Prints a table per folder and writes <folder>/transfer.json.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))  # run as a plain script from a checkout, no install

from common.atomic import atomic_write_text
from common.envs.quadruped import QuadrupedEnv
from common.envs.quadruped.evaluate import evaluate_many
from common.formats.run_record import actor_file
from common.onnx_policy import onnx_policy
from common.stats import describe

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
    "nominal": {},
    "slippery floor": {"friction": 0.3},
    "heavy torso": {"mass_scale": 1.5},
    "weak motors": {"strength": 0.6},
    "long latency": {"latency": 3},
    "hard shove": {"shove": 2.0},
    "all at once": {
        "friction": 0.4,
        "mass_scale": 1.3,
        "strength": 0.75,
        "latency": 2,
        "shove": 1.5,
    },
}
"""The bodies that stand in for the real robot: each outside, or at the edge of,
chapter 2.7's training ranges, fixed before training like the hero rule."""


def set_body(env: QuadrupedEnv, body: dict) -> None:
    """The nominal body, then the test body's changes (its shove comes later)."""
    env.set_floor_friction(body.get("friction", env.nominal_floor_friction))
    env.set_torso_mass_scale(body.get("mass_scale", 1.0))
    env.set_motor_strength(body.get("strength", 1.0))
    env.set_action_latency(body.get("latency", 0))


def measure_body(policy, seeds: list[int], envs: list[QuadrupedEnv], body: dict):
    """The held-out starts on one body, shoved backwards at SHOVE_AT if it says so."""
    for env in envs:
        set_body(env, body)
    scale = body.get("shove", 0.0)

    def shove(t: int, env: QuadrupedEnv) -> None:
        if t == SHOVE_AT and scale > 0:
            env.shove(-1, scale)

    episodes = evaluate_many(policy, seeds, envs, before_step=shove)
    distance = describe([e.forward_distance for e in episodes])
    return {
        "body": body,
        "episodes": len(episodes),
        "stays_up_frac": sum(not e.terminated for e in episodes) / len(episodes),
        "forward_distance_mean": distance["mean"],
        "forward_distance_sd": distance["sd"],
        "forward_distance": [e.forward_distance for e in episodes],
    }


def measure_folder(folder: Path, episodes: int) -> dict:
    record = json.loads((folder / "run.json").read_text(encoding="utf-8"))
    actor = folder / (actor_file(record) or "")
    if not actor.is_file():
        raise SystemExit(f"transfer.py: error: {folder}: no actor that run.json names")
    eval_seed = record["evaluation"]["eval_seed"]
    seeds = [eval_seed + i for i in range(episodes)]
    envs = [QuadrupedEnv() for _ in seeds]
    policy = onnx_policy(actor)
    return {
        "actor": actor.name,
        "actor_sha256": hashlib.sha256(actor.read_bytes()).hexdigest(),
        "seed": record["seed"],
        "eval_seed": eval_seed,
        "shove_at_step": SHOVE_AT,
        "test_bodies": {
            name: measure_body(policy, seeds, envs, body)
            for name, body in TEST_BODIES.items()
        },
        "curves": {
            name: [measure_body(policy, seeds, envs, {name: v}) for v in values]
            for name, values in PARAMETERS.items()
        },
    }


def table(result: dict) -> str:
    lines = [f"{'body':<16} {'stays up':>8} {'distance':>16}"]
    rows = [(name, m) for name, m in result["test_bodies"].items()]
    rows += [
        (f"{name}={m['body'][name]}", m)
        for name, ms in result["curves"].items()
        for m in ms
    ]
    for name, m in rows:
        lines.append(
            f"{name:<16} {m['stays_up_frac']:>8.2f} "
            f"{m['forward_distance_mean']:>+7.2f} ± {m['forward_distance_sd']:.2f} m"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    p.add_argument("folders", nargs="+", help="run folders, each with its run.json")
    p.add_argument("--episodes", type=int, default=20, help="held-out starts per body")
    a = p.parse_args(argv)
    if a.episodes < 1:
        p.error(f"--episodes must be at least 1, got {a.episodes}")
    for name in a.folders:
        folder = Path(name) if Path(name).is_absolute() else REPO / name
        if not (folder / "run.json").is_file():
            p.error(f"{folder / 'run.json'} is missing: train that run first")
        t0 = time.perf_counter()
        result = measure_folder(folder, a.episodes)
        result["wall_clock_s"] = round(time.perf_counter() - t0, 2)
        print(f"{name} (seed {result['seed']}, {result['wall_clock_s']:.0f} s)")
        print(table(result))
        text = json.dumps(result, indent=1) + "\n"
        atomic_write_text(folder / "transfer.json", text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
