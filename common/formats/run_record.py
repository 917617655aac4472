"""The run record `run.json`, `zero2robot-run/2`, and the files of a run it vouches for.

A training run leaves, in its output folder: the final actor and its hero rollout, one
snapshot folder per curve point (`snapshots/step_005000/`, the same pair), the two CSVs,
the log, and this record. The record names every one of them with its sha256
(`artifact_sha256`, `snapshots[*].sha256`), so a set whose members come from different
runs (one interrupted while writing) is detected by whoever reads it. Field by field in
docs/artifacts.md; `validate` checks the record's own shape, the caller the files.
"""

from __future__ import annotations

from . import actor_onnx, rollout
from . import kinds as k
from .episode import (
    AGGREGATE_KINDS,
    MEASURES,
    SUMMARY_KINDS,
    aggregate_problems,
    is_int,
    is_number,
    summary_problems,
)

FORMAT = "zero2robot-run/3"
FILE = "run.json"
CURVE_FILE = "training_curve.csv"
EVALS_FILE = "training_evals.csv"
LOG_FILE = "train.log"
SNAPSHOTS_DIR = "snapshots"
SNAPSHOT_PREFIX = "step_"
"""A snapshot's folder is SNAPSHOTS_DIR/SNAPSHOT_PREFIX + its step in six digits."""


def hashed_artifacts(actor: str) -> tuple[str, ...]:
    """The files `artifact_sha256` must name, for a run whose actor file is `actor`
    (snapshots carry their own hashes)."""
    return (actor, rollout.FILE, CURVE_FILE, EVALS_FILE, LOG_FILE)


def actor_file(run) -> str | None:
    """The record's `actor`, if it is a valid actor file name (else None)."""
    name = run.get("actor") if isinstance(run, dict) else None
    ok = isinstance(name, str) and actor_onnx.NAME_RULE.fullmatch(name)
    return name if ok else None


BASELINES = ("stand", "random", "trot")
"""The quadruped's baselines, the default below until every caller names its env's."""


def curve_columns(measure: str) -> tuple[str, ...]:
    """training_curve.csv's header for a run judged by `measure` (its env's
    Outcome)."""
    stats = ("mean", "sd", "iqm", "iqm_low", "iqm_high")
    return (
        "step",
        "episodes",
        *(f"{measure}_{k}" for k in stats),
        "episode_return_mean",
        "episode_return_sd",
        "stays_up_frac",
        "length_mean",
        f"hero_{measure}",
        "hero_length",
        "hero_terminated",
    )


def evals_columns(summary: dict) -> tuple[str, ...]:
    """training_evals.csv's header: step, start, then the episode summary's fields."""
    return ("step", "start", *summary)


CURVE_COLUMNS = curve_columns("forward_distance")
"""training_curve.csv: one row per evaluation, the curve points then the final."""
CURVE_KEY = "step"
"""The curve's column that must increase row by row."""
EVALS_COLUMNS = (
    "step",
    "start",
    "seed",
    "forward_distance",
    "mean_forward_velocity",
    "episode_return",
    "length",
    "terminated",
    "return_forward",
    "return_upright",
    "return_height",
    "return_alive",
    "return_action",
)
"""training_evals.csv: one row per start of every evaluation."""
ARGS_KINDS = {
    "seed": k.ID,
    "total_steps": k.STEPS,
    "hidden_dim": k.COUNT,
    "batch_size": k.COUNT,
    "buffer_size": k.COUNT,
    "lr": k.NUMBER,
    "gamma": k.NUMBER,
    "tau": k.NUMBER,
    "alpha": k.NUMBER,
    "learning_starts": k.STEPS,
    "eval_every": k.STEPS,
    "eval_episodes": k.COUNT,
    "final_eval_episodes": k.COUNT,
    "eval_seed": k.ID,
    "dr_mass_frac": k.TOLERANCE,
    "threads": k.COUNT,
    # chapter 2.7's randomizer: each parameter's range, drawn per training episode
    "friction_min": k.NUMBER,
    "friction_max": k.NUMBER,
    "mass_min": k.MULTIPLE,
    "mass_max": k.MULTIPLE,
    "strength_min": k.MULTIPLE,
    "strength_max": k.MULTIPLE,
    "latency_max": k.LENGTH,
    "shove_every": k.SECONDS,
    "shove_max": k.MULTIPLE,
}
"""`args`: the trainer's command-line settings as it parsed them. A trainer's numeric
flag that a page may show is declared here (the course's trainers share SAC's)."""
KINDS = {
    "args": ARGS_KINDS,
    "seed": k.ID,
    "machine": {
        "cpu_count": k.COUNT,
        "torch_threads": k.COUNT,
        "cpu_steal_frac": k.FINE_SHARE,
    },
    "wall_clock_s": k.SECONDS,
    "total_steps": k.STEPS,
    "emergence_step": k.STEPS,
    "evaluation": {
        "eval_seed": k.ID,
        "curve_episodes": k.COUNT,
        "final_episodes": k.COUNT,
        "hero_seed": k.ID,
    },
    "final": AGGREGATE_KINDS,
    "hero": {
        "seed": k.ID,
        "rank": k.RANK,
        "of": k.COUNT,
        "summary": {
            **SUMMARY_KINDS,
            **{c: k.RETURN for c in EVALS_COLUMNS if c.startswith("return_")},
            "return_effort": k.RETURN,  # the pendulum's action cost
        },
    },
    "baselines": {k.ANY_KEY: AGGREGATE_KINDS},
    "snapshots": [{"step": k.STEPS}],
}
"""The kind of every number of the record (common/formats/kinds.py); the rest of its
fields are text, yes/no or digests."""
INT_COLUMNS = ("step", "episodes", "hero_length", "start", "seed", "length")
BOOL_COLUMNS = ("hero_terminated", "terminated")
PLACEMENT_ARGS = ("seed", "out", "resume", "fresh", "threads")
"""walk.py flags that say which seed a run is and where and how it ran, not what it
trained: left out of the flags in which a run differs from another."""


def contract(measure: str) -> dict:
    """What a reader's run folder holds, as data for the checker in the page (the
    player's "Your run", build_site/yours.py), for a run judged by `measure` (its
    robot's Outcome): the record's format and file name, the measure its final
    evaluation leads with, the curve's file and columns (which are integers, which
    booleans, which must increase), where snapshots live, and the args that are no
    part of what was trained."""
    columns = curve_columns(measure)
    return {
        "format": FORMAT,
        "file": FILE,
        "measure": measure,
        "curve_file": CURVE_FILE,
        "curve_columns": list(columns),
        "int_columns": [c for c in INT_COLUMNS if c in columns],
        "bool_columns": [c for c in BOOL_COLUMNS if c in columns],
        "increasing": CURVE_KEY,
        "snapshot_folder": f"{SNAPSHOTS_DIR}/{SNAPSHOT_PREFIX}",
        "placement_args": list(PLACEMENT_ARGS),
    }


def snapshot_dir(step: int) -> str:
    """The folder of the curve point at env step `step`, relative to the run's
    folder."""
    return f"{SNAPSHOTS_DIR}/{SNAPSHOT_PREFIX}{step:06d}"


def _is_hex(v) -> bool:
    return (
        isinstance(v, str) and len(v) == 64 and all(c in "0123456789abcdef" for c in v)
    )


def _evaluation_problems(e) -> list[str]:
    keys = ("eval_seed", "curve_episodes", "final_episodes", "hero_seed")
    if not isinstance(e, dict) or not all(is_int(e.get(k)) for k in keys):
        return [f"evaluation must hold integers {', '.join(keys)} and hero_rule"]
    if not isinstance(e.get("hero_rule"), str):
        return ["evaluation.hero_rule must say how the hero start was chosen"]
    if e["curve_episodes"] < 1 or e["final_episodes"] < 1:
        return ["evaluation.curve_episodes and final_episodes must be positive"]
    return []


def _snapshot_problems(snaps, total_steps, actor: str) -> list[str]:
    if not isinstance(snaps, list):
        return ["snapshots must be a list of {step, onnx, rollout, sha256}"]
    out, last = [], 0
    for i, s in enumerate(snaps):
        where = f"snapshots[{i}]"
        if not (isinstance(s, dict) and is_int(s.get("step"))):
            out.append(
                f"{where} must be {{step, onnx, rollout, sha256}} with an integer step"
            )
            continue
        folder = snapshot_dir(s["step"])
        if not last < s["step"] < total_steps:
            out.append(
                f"{where}.step {s['step']} must increase and stay below total_steps"
            )
        last = s["step"]
        for key, name in (("onnx", actor), ("rollout", rollout.FILE)):
            if s.get(key) != f"{folder}/{name}":
                out.append(f"{where}.{key} must be {folder}/{name}, got {s.get(key)!r}")
        hashes = s.get("sha256")
        if not (
            isinstance(hashes, dict)
            and all(_is_hex(hashes.get(k)) for k in ("onnx", "rollout"))
        ):
            out.append(
                f"{where}.sha256 must map onnx and rollout to 64-digit hex digests"
            )
    return out


def validate(
    run, measures: tuple[str, ...] = MEASURES, baselines: tuple[str, ...] = BASELINES
) -> list[str]:
    """Problems with the record's own fields (not yet with the files it names), for a
    run whose env's Outcome describes `measures` and whose env has `baselines`."""
    if not isinstance(run, dict) or run.get("format") != FORMAT:
        got = run.get("format") if isinstance(run, dict) else type(run).__name__
        return [f"not a {FORMAT} record (format is {got!r})"]
    out = []
    if not isinstance(run.get("command"), str):
        out.append("command must be the training command line, a string")
    total = run.get("total_steps")
    if not (is_int(total) and total > 0):
        out.append(f"total_steps must be a positive integer, got {total!r}")
        total = None
    if not is_number(run.get("wall_clock_s")):
        out.append(f"wall_clock_s must be a number, got {run.get('wall_clock_s')!r}")
    step = run.get("emergence_step", "absent")
    if not (step is None or is_int(step)):
        out.append(f"emergence_step must be an integer or null, got {step!r}")
    problems = _evaluation_problems(run.get("evaluation"))
    out += problems
    final_n = None if problems else run["evaluation"]["final_episodes"]
    out += aggregate_problems("final", run.get("final"), final_n, measures)
    found = run.get("baselines")
    if not isinstance(found, dict):
        out.append(f"baselines must map {', '.join(baselines)} to Aggregates")
    else:
        for name in baselines:
            agg = found.get(name)
            out += aggregate_problems(f"baselines.{name}", agg, final_n, measures)
    hero = run.get("hero")
    if not (
        isinstance(hero, dict)
        and is_int(hero.get("seed"))
        and is_int(hero.get("rank"))
        and is_int(hero.get("of"))
    ):
        out.append("hero must be {seed, rank, of, summary}")
    else:
        if not 1 <= hero["rank"] <= hero["of"]:
            out.append(f"hero.rank must be 1..{hero['of']}")
        out += summary_problems("hero.summary", hero.get("summary"), measures)
    actor = actor_file(run)
    if actor is None:
        out.append(
            f"actor must be the actor's file name, <program>{actor_onnx.SUFFIX}, got "
            f"{run.get('actor')!r}"
        )
        return out
    if total is not None:
        out += _snapshot_problems(run.get("snapshots"), total, actor)
    named, hashed = run.get("artifact_sha256"), hashed_artifacts(actor)
    if not (
        isinstance(named, dict)
        and set(named) == set(hashed)
        and all(_is_hex(v) for v in named.values())
    ):
        out.append(
            f"artifact_sha256 must map exactly {', '.join(hashed)} "
            f"to 64-digit hex digests"
        )
    hashes = run.get("sha256")
    if not (
        isinstance(hashes, dict)
        and hashes
        and all(isinstance(k, str) and _is_hex(v) for k, v in hashes.items())
    ):
        out.append("sha256 must map repo-relative paths to 64-digit hex digests")
    return out
