"""The numbers a chapter's prose, tables and claims read, derived from the artifacts at
build time.

Nothing measured is copied into meta.yaml, so nothing there can drift from the run
records: meta.yaml names which records to read (`seed_runs`, the exercise results) and
the builder computes the namespace from them on every build. What a page can name:

    run              the reference run's record (run.json), as written by walk.py
    spec             the env spec the hero rollout ran under
    reference_run    run's headline numbers: total_steps, wall_clock_minutes,
                     cpu_steal_frac, emergence_step, final, hero, baselines
    seeds            one entry per record in meta.yaml's `seed_runs`: seed, run_record,
                     emergence_step, the robot's Outcome verb (`walks`,
                     `balances`: its final mean past the Outcome's level), final (an
                     Aggregate), actor_sha256
                     (as the record names it), and each of the chapter's own
                     figures' data (below) where that run's folder has its file
    seeds_pooled     an Aggregate over every held-out episode of every seed's final
                     policy
    training_curve   evals, evals_after_emergence, learned_evals_after_emergence
                     (evaluations past the Outcome's level), and evals_with_falls
                     only for a robot whose episodes can end early
    exercise_runs    each exercises/results/<id>.json, as the exercise checks wrote it
    <NAME>           each of the chapter's own figures (meta.yaml `figures`,
                     build_site/chapter_figures.py): the reference run's file, read
"""

from __future__ import annotations

import json
from pathlib import Path

from common.diagnostics import Diagnostics
from common.formats import env_spec, exercise, run_record
from common.formats import kinds as k
from common.formats.episode import AGGREGATE_KINDS, aggregate_problems, is_int
from common.outcome import Outcome
from common.stats import aggregate

from .sources import escapes, line_of, read_text

DERIVED = (
    "run",
    "spec",
    "reference_run",
    "seeds",
    "seeds_pooled",
    "training_curve",
    "exercise_runs",
)
"""Names the builder owns; meta.yaml may not define them."""
KINDS = {
    "run": run_record.KINDS,
    "spec": env_spec.KINDS,
    "reference_run": {
        "total_steps": k.STEPS,
        "wall_clock_minutes": k.MINUTES,
        "cpu_steal_frac": k.FINE_SHARE,
        "emergence_step": k.STEPS,
        "final": AGGREGATE_KINDS,
        "hero": run_record.KINDS["hero"],
        "baselines": run_record.KINDS["baselines"],
    },
    "seeds": [
        {
            "seed": k.ID,
            "emergence_step": k.STEPS,
            "final": AGGREGATE_KINDS,
        }
    ],
    "seeds_pooled": AGGREGATE_KINDS,
    "training_curve": {
        "evals": k.COUNT,
        "evals_with_falls": k.COUNT,
        "evals_after_emergence": k.COUNT,
        "learned_evals_after_emergence": k.COUNT,
    },
    "exercise_runs": {k.ANY_KEY: exercise.KINDS},
}
"""The kind of every number in the namespace: each artifact's from its format
(common/formats/), the derived ones' here. The page formats a value by it
(build_site/values.py)."""


def kinds_with(own: dict[str, dict]) -> dict:
    """KINDS with a chapter's own figures' (name -> the kinds of its data), where
    course.py puts their data: at the top, and in each seed's entry."""
    if not own:
        return KINDS
    return {**KINDS, **own, "seeds": [{**KINDS["seeds"][0], **own}]}


def chapter_namespace(
    meta: dict, meta_path: Path, chapter_folder: Path, artifacts, diags: Diagnostics
) -> dict:
    run = artifacts.run
    namespace = {
        "run": run,
        "spec": artifacts.spec,
        "reference_run": {
            "total_steps": run["total_steps"],
            "wall_clock_minutes": run["wall_clock_s"] / 60.0,
            "cpu_steal_frac": run["machine"].get("cpu_steal_frac"),
            "emergence_step": run["emergence_step"],
            "final": run["final"],
            "hero": run["hero"],
            "baselines": run["baselines"],
        },
        "training_curve": curve_facts(
            artifacts.curve, run["emergence_step"], artifacts.robot.outcome
        ),
    }
    seeds = seed_entries(meta, meta_path, artifacts, diags)
    if seeds is not None:
        namespace["seeds"] = seeds
        namespace["seeds_pooled"] = aggregate(
            [s for entry in seeds for s in entry["final"]["per_start"]],
            artifacts.robot.outcome.measures,
        )
    results = chapter_folder / "exercises" / "results"
    if results.is_dir():
        namespace["exercise_runs"] = {
            p.stem: _exercise_result(p, diags) for p in sorted(results.glob("*.json"))
        }
    return namespace


def curve_facts(curve: list[dict], emergence: int | None, outcome: Outcome) -> dict:
    """What the prose says about the curve: how many evaluations, whether the skill
    keeps coming back once it has appeared, and (only for a robot that can fall) how
    many evaluations had a start that fell."""
    after = [r for r in curve if emergence is not None and r["step"] >= emergence]
    column = f"{outcome.measure}_mean"
    facts = {
        "evals": len(curve),
        "evals_after_emergence": len(after),
        "learned_evals_after_emergence": sum(
            r[column] > outcome.learned_above for r in after
        ),
    }
    if outcome.terminates:
        facts["evals_with_falls"] = sum(r["stays_up_frac"] < 1.0 for r in curve)
    return facts


def seed_entries(meta: dict, meta_path: Path, artifacts, diags: Diagnostics):
    """meta.yaml's `seed_runs` (run records relative to the artifacts folder, the
    reference run's own run.json among them), each read and checked to share the
    reference budget."""
    outcome = artifacts.robot.outcome
    paths = meta.get("seed_runs")
    if paths is None:
        return None
    line = line_of(meta, "seed_runs")
    if not (
        isinstance(paths, list) and paths and all(isinstance(p, str) for p in paths)
    ):
        diags.error(
            meta_path,
            line,
            "schema",
            "seed_runs must be a list of run.json paths "
            "relative to the artifacts folder",
        )
        return None
    entries = []
    for i, rel in enumerate(paths):
        where = line_of(paths, i, line)
        path = artifacts.folder / rel
        if Path(rel).is_absolute() or escapes(diags.root, path):
            diags.error(
                meta_path,
                where,
                "path-escapes",
                f"seed_runs[{i}]: {rel} is outside the course",
            )
            continue
        if not path.is_file():
            diags.error(
                meta_path,
                where,
                "artifact-missing",
                f"seed_runs[{i}]: no run record {diags.rel(path)}",
            )
            continue
        record = _read_json(path, diags)
        if record is None:
            continue
        problems = seed_record_problems(record, outcome)
        if problems:
            for message in problems:
                diags.error(path, 1, "artifact-malformed", message)
            continue
        if record.get("total_steps") != artifacts.run["total_steps"]:
            diags.error(
                meta_path,
                where,
                "meta-mismatch",
                f"seed_runs[{i}]: {rel} ran {record.get('total_steps')} steps, the "
                f"reference run {artifacts.run['total_steps']}: seeds share a budget",
            )
            continue
        if not (
            isinstance(record.get("final"), dict) and "per_start" in record["final"]
        ):
            diags.error(
                path,
                1,
                "artifact-malformed",
                "final must be an Aggregate with per_start (a zero2robot-run/3 record)",
            )
            continue
        entries.append(
            {
                "seed": record["seed"],
                "run_record": rel,
                "emergence_step": record["emergence_step"],
                outcome.learned: record["final"][outcome.measure]["mean"]
                > outcome.learned_above,
                "final": record["final"],
                "actor_sha256": (record.get("artifact_sha256") or {}).get(
                    record.get("actor")
                ),
            }
        )
    return entries if len(entries) == len(paths) else None


def seed_record_problems(record, outcome: Outcome) -> list[str]:
    """What a seed's run record must hold for the seeds table and claims: the fields
    seed_entries reads, each of its type (a seed record need not carry the reference
    run's hero or snapshots)."""
    if not isinstance(record, dict):
        return [f"a run record is a JSON object, got {type(record).__name__}"]
    out = [
        f"{key} must be an integer, got {record.get(key)!r}"
        for key in ("seed", "total_steps")
        if not is_int(record.get(key))
    ]
    step = record.get("emergence_step", "absent")
    if not (step is None or is_int(step)):
        out.append(f"emergence_step must be an integer or null, got {step!r}")
    return out + aggregate_problems(
        "final", record.get("final"), measures=outcome.measures
    )


def _exercise_result(path: Path, diags: Diagnostics):
    """An exercise's results file, or None (reported) when it is not one of its
    format: a file of another format would be read as if it were."""
    data = _read_json(path, diags)
    if data is not None and (
        not isinstance(data, dict) or data.get("format") != exercise.FORMAT
    ):
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        diags.error(
            path,
            1,
            "artifact-malformed",
            f"not a {exercise.FORMAT} result (format is {str(found)[:40]!r}): "
            "record it again with the exercise's record.py",
        )
        return None
    return data


def _read_json(path: Path, diags: Diagnostics):
    text = read_text(path, diags)  # inside the course, and UTF-8
    if text is None:
        return None
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        diags.error(
            path, getattr(e, "lineno", 1), "artifact-malformed", f"invalid JSON: {e}"
        )
        return None
