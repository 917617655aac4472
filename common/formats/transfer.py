"""Chapter 2.7's transfer measurements `transfer.json`, `zero2robot-transfer/1`.

Written by chapters/ch2.7_randomize/transfer.py into chapter 2.7's run folder, read by
the page side beside it (transfer_page.py and curves_page.py, the chapter's own
figures). One file holds both arms, so every comparison on the page is between numbers
measured by the same code on the same starts: `before`, chapter 2.5's seeds (trained
with the torso-mass jitter only), and `after`, chapter 2.7's (trained through every
randomized parameter). For each seed of each arm: every fixed test body, and one curve
per parameter (that parameter swept, the others nominal). Fields in docs/artifacts.md.
"""

import hashlib
import json
import math
import os
from pathlib import Path

from common.located_json import line_of, loads_located

from . import kinds as k

FORMAT = "zero2robot-transfer/1"
FILE = "transfer.json"
ARMS = ("before", "after")
"""chapter 2.5's seeds, then chapter 2.7's, in the order the page shows them."""
PARAMETERS = ("friction", "mass_scale", "strength", "latency", "shove")
"""What a test body may change: the floor's friction coefficient, the torso's mass
(and inertia) scale, the servos' stiffness scale, the action latency in control steps,
and the strength of one backwards shove (a multiple of the env spec's)."""
PARAMETER_KINDS = {
    "friction": k.NUMBER,
    "mass_scale": k.MULTIPLE,
    "strength": k.MULTIPLE,
    "latency": k.LENGTH,
    "shove": k.MULTIPLE,
}
MEASURE_KINDS = {
    "episodes": k.COUNT,
    "stays_up": k.COUNT,
    "stays_up_frac": k.SHARE,
    "forward_distance": k.statistics(k.METRES),
    "per_start": [k.METRES],
    "body": PARAMETER_KINDS,
}
"""One policy on one body, over the held-out starts: how many stay up, how far they
walk (per start, and its statistics)."""
SEED_KINDS = {
    "seed": k.ID,
    "eval_seed": k.ID,
    "test_bodies": {k.ANY_KEY: MEASURE_KINDS},
    "curves": {k.ANY_KEY: [MEASURE_KINDS]},
}
POOLED_KINDS = {"stays_up": k.COUNT, "episodes": k.COUNT, "stays_up_frac": k.SHARE}
"""One body, every seed of an arm together: how many of all their starts stay up."""
KINDS = {
    "episodes": k.COUNT,
    "shove_at_step": k.STEPS,
    "nominal": PARAMETER_KINDS,
    "training_ranges": {name: [kind] for name, kind in PARAMETER_KINDS.items()},
    "test_bodies": {k.ANY_KEY: {"body": PARAMETER_KINDS}},
    "parameters": {name: [kind] for name, kind in PARAMETER_KINDS.items()},
    "arms": {arm: [SEED_KINDS] for arm in ARMS},
    "pooled": {
        arm: {
            "test_bodies": {k.ANY_KEY: POOLED_KINDS},
            "curves": {k.ANY_KEY: [POOLED_KINDS]},
        }
        for arm in ARMS
    },
    "wall_clock_s": k.SECONDS,
}
"""The kind of every number of the file (common/formats/kinds.py)."""


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _count(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def _measure_problem(m) -> str | None:
    """What is wrong with one measure (a policy on one body), or None."""
    if not isinstance(m, dict):
        return f"must be an object, got {type(m).__name__}"
    if not (_count(m.get("episodes")) and m["episodes"] >= 1):
        return "episodes must be an integer of at least 1"
    if not (_count(m.get("stays_up")) and m["stays_up"] <= m["episodes"]):
        return "stays_up must be an integer from 0 to episodes"
    dist, per = m.get("forward_distance"), m.get("per_start")
    if not (
        isinstance(dist, dict) and all(_number(dist.get(s)) for s in ("mean", "sd"))
    ):
        return "forward_distance must hold a finite mean and sd"
    if not (
        isinstance(per, list) and len(per) == m["episodes"] and all(map(_number, per))
    ):
        return "per_start must hold one finite distance per episode"
    return None


def problems(data) -> list[tuple[int, str]]:
    """Each problem of a transfer file read by common.located_json (so objects carry
    their line), as (line, message); [] when the page can draw it."""
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        return [(1, f"not a {FORMAT} file (format is {got!r})")]
    out = []
    for key in ("test_bodies", "parameters", "nominal", "training_ranges", "arms"):
        if not isinstance(data.get(key), dict):
            out.append((line_of(data), f"{key} must be an object"))
    if out:
        return out
    bodies, params = data["test_bodies"], data["parameters"]
    for name, values in params.items():
        ok = isinstance(values, list) and values and all(map(_number, values))
        if name not in PARAMETERS or not ok:
            out.append(
                (
                    line_of(values, params),
                    f"parameters.{name}: not a parameter "
                    f"of {', '.join(PARAMETERS)} with a list of numbers",
                )
            )
    if set(data["arms"]) != set(ARMS):
        return out + [(line_of(data["arms"]), f"arms must be {' and '.join(ARMS)}")]
    for arm, seeds in data["arms"].items():
        if not (isinstance(seeds, list) and seeds):
            out.append((line_of(seeds, data["arms"]), f"arms.{arm}: no seeds"))
            continue
        for i, entry in enumerate(seeds):
            where = f"arms.{arm}[{i}]"
            if not (
                isinstance(entry, dict)
                and isinstance(entry.get("actor_sha256"), str)
                and isinstance(entry.get("folder"), str)
                and isinstance(entry.get("actor"), str)
            ):
                out.append(
                    (
                        line_of(entry, seeds),
                        f"{where}: must name its folder, actor and actor_sha256",
                    )
                )
                continue
            tested, curves = entry.get("test_bodies"), entry.get("curves")
            if not isinstance(tested, dict) or set(tested) != set(bodies):
                out.append(
                    (
                        line_of(tested, entry),
                        f"{where}.test_bodies must be the file's: {', '.join(bodies)}",
                    )
                )
            else:
                for name, m in tested.items():
                    if (p := _measure_problem(m)) is not None:
                        out.append(
                            (line_of(m, tested), f"{where}.test_bodies.{name} {p}")
                        )
            if not isinstance(curves, dict) or set(curves) != set(params):
                out.append(
                    (
                        line_of(curves, entry),
                        f"{where}.curves must be one per "
                        f"parameter: {', '.join(params)}",
                    )
                )
                continue
            for name, ms in curves.items():
                if not (isinstance(ms, list) and len(ms) == len(params[name])):
                    out.append(
                        (
                            line_of(ms, curves),
                            f"{where}.curves.{name} must hold "
                            f"one measure per value ({len(params[name])})",
                        )
                    )
                    continue
                for j, m in enumerate(ms):
                    if (p := _measure_problem(m)) is not None:
                        out.append((line_of(m, ms), f"{where}.curves.{name}[{j}] {p}"))
    seeds = {arm: [e.get("seed") for e in data["arms"][arm]] for arm in ARMS}
    if not out and len({tuple(v) for v in seeds.values()}) > 1:
        out.append(
            (
                line_of(data["arms"]),
                "arms must hold the same seeds in the same order (a page sets each "
                "seed's gait before randomization beside its gait after): "
                + " and ".join(f"{arm} {v}" for arm, v in seeds.items()),
            )
        )
    return out


def stale_files(root: Path, data: dict) -> list[str]:
    """The measured files that have changed since, repository-relative: each actor
    (where its file is absent, as a seed run's is from a fresh clone, the sha256 its
    run record names for it stands in) and each env file."""
    changed = []
    for seeds in data["arms"].values():
        for entry in seeds:
            folder = Path(os.path.normpath(root / entry["folder"]))
            actor = folder / entry["actor"]
            if not actor.is_relative_to(root):
                changed.append(f"{entry['folder']} (outside the course)")
                continue
            if actor.is_file():
                now = hashlib.sha256(actor.read_bytes()).hexdigest()
            else:
                try:
                    record = json.loads((folder / "run.json").read_text("utf-8"))
                    now = record["artifact_sha256"][entry["actor"]]
                except (OSError, ValueError, KeyError, TypeError):
                    now = None
            if now != entry["actor_sha256"]:
                changed.append(actor.relative_to(root).as_posix())
    for rel, recorded in sorted(data.get("sha256", {}).items()):
        p = Path(os.path.normpath(root / rel))
        if not p.is_relative_to(root) or not p.is_file():
            changed.append(f"{rel} (gone)")
        elif hashlib.sha256(p.read_bytes()).hexdigest() != recorded:
            changed.append(rel)
    return changed


def _pool(measures: list[dict]) -> dict:
    up, n = sum(m["stays_up"] for m in measures), sum(m["episodes"] for m in measures)
    return {"stays_up": up, "episodes": n, "stays_up_frac": up / n}


def pooled(data: dict) -> dict:
    """Per arm, every body's and curve point's starts over all the arm's seeds: what
    a page states about an arm as a whole (the seeds stay in the file, one by one)."""
    out = {}
    for arm, seeds in data["arms"].items():
        out[arm] = {
            "test_bodies": {
                name: _pool([s["test_bodies"][name] for s in seeds])
                for name in data["test_bodies"]
            },
            "curves": {
                name: [
                    _pool([s["curves"][name][j] for s in seeds])
                    for j in range(len(values))
                ]
                for name, values in data["parameters"].items()
            },
        }
    return out


def load_checked(path: Path, text: str, diags) -> dict | None:
    """The file's data for a page (chapter 2.7's figure modules), with `pooled` added:
    each problem an error at its line (`transfer-malformed`), a `transfer-stale`
    warning when a file it measured has changed; None when it cannot be drawn. `diags`
    is a common.diagnostics.Diagnostics."""
    try:
        data = loads_located(text)
    except json.JSONDecodeError as e:
        diags.error(path, e.lineno, "transfer-malformed", f"invalid JSON: {e.msg}")
        return None
    found = problems(data)
    for line, message in found:
        diags.error(path, line, "transfer-malformed", message)
    if found:
        return None
    data["pooled"] = pooled(data)
    changed = stale_files(diags.root, data)
    if changed:
        diags.warning(
            path,
            1,
            "transfer-stale",
            "the transfer measurements were made on files that have changed since: "
            f"{', '.join(changed)}. Measure them again ({data.get('command')}) and "
            f"commit the new {FILE}",
        )
    return data
