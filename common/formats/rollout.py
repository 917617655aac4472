"""The recorded episode, `zero2robot-rollout/1` (written by each robot's
common/envs/<robot>/rollout.py).

Fields (JSON, one object): `format`, `seed`, `spec` (the env spec it ran under),
`steps` N, then per state (N + 1 rows: after reset, then after each step) `qpos`,
`qvel` and the robot's own traces (the quadruped's `torso_x`, the pendulum's
`angle`), and per step (N rows) `action`, `reward`, `foot_contact` where the spec
names `feet`, and `summary` (the episode's EpisodeStats.summary()). `validate` is
the one check of that shape: row counts, row widths against the model and the spec,
and finiteness, each problem naming its field and row.
"""

from __future__ import annotations

from .episode import MEASURES, is_int, is_number, summary_problems

FORMAT = "zero2robot-rollout/1"
FILE = "hero_rollout.json"
STATE_FIELDS = ("qpos", "qvel")
"""N + 1 rows each: the state after reset, then after each of the N steps (a robot's
traces, numbers, are more such fields)."""
STEP_FIELDS = ("action", "reward")
"""N rows each: what each step did and got (and `foot_contact`, for a robot with
feet)."""
SPEC_KEYS = ("observation", "mjcf", "control_period", "act_dim", "obs_dim")


def _row_problem(field: str, i: int, row, width: int | None, what: str) -> str | None:
    """What is wrong with row i of a number field (None when nothing); width None: a
    scalar."""
    if width is None:
        return (
            None
            if is_number(row)
            else f"{field} row {i} is {row!r}, not a finite number"
        )
    if not isinstance(row, list):
        return f"{field} row {i} is not a list of {width} numbers ({what})"
    if len(row) != width:
        return f"{field} row {i} has {len(row)} numbers, expected {width} ({what})"
    for j, x in enumerate(row):
        if not is_number(x):
            return f"{field} row {i}, entry {j} is {x!r}, not a finite number"
    return None


def validate(
    r,
    nq: int,
    nv: int,
    traces: tuple[str, ...] = ("torso_x",),
    measures: tuple[str, ...] = MEASURES,
) -> list[str]:
    """Problems with rollout `r` recorded on a model with `nq` qpos and `nv` qvel
    entries, by a robot whose rollouts carry `traces` per state and whose summaries
    the Outcome `measures` describe (common/envs/__init__.py)."""
    if not isinstance(r, dict) or r.get("format") != FORMAT:
        got = r.get("format") if isinstance(r, dict) else type(r).__name__
        return [f"not a {FORMAT} file (format is {got!r})"]
    spec = r.get("spec")
    if not (
        isinstance(spec, dict)
        and all(k in spec for k in SPEC_KEYS)
        and isinstance(spec.get("feet", []), list)
        and is_int(spec["act_dim"])
    ):
        return [f"spec must be the env spec ({', '.join(SPEC_KEYS)}, ...)"]
    n = r.get("steps")
    if not (is_int(n) and n > 0):
        return [f"steps must be a positive integer, got {n!r}"]
    if not is_int(r.get("seed")):
        return [f"seed must be an integer, got {r.get('seed')!r}"]
    widths = {
        "qpos": (nq, f"nq of {spec['mjcf']}"),
        "qvel": (nv, f"nv of {spec['mjcf']}"),
        **{trace: (None, "") for trace in traces},
        "action": (spec["act_dim"], "the spec's act_dim"),
        "reward": (None, ""),
    }
    states = (*STATE_FIELDS, *traces)
    steps = (*STEP_FIELDS, *(("foot_contact",) if "feet" in spec else ()))
    out = []
    for field in (*states, *steps):
        rows = r.get(field)
        count = n + 1 if field in states else n
        if not isinstance(rows, list) or len(rows) != count:
            got = len(rows) if isinstance(rows, list) else type(rows).__name__
            out.append(f"{field} must have {count} rows for {n} steps, has {got}")
            continue
        if field == "foot_contact":
            feet = len(spec["feet"])
            bad = next(
                (
                    i
                    for i, c in enumerate(rows)
                    if not (
                        isinstance(c, list)
                        and len(c) == feet
                        and all(isinstance(b, bool) for b in c)
                    )
                ),
                None,
            )
            if bad is not None:
                out.append(
                    f"foot_contact row {bad} is {rows[bad]!r}, expected {feet} "
                    f"booleans ({', '.join(spec['feet'])})"
                )
            continue
        width, what = widths[field]
        problem = next(
            (
                p
                for i, row in enumerate(rows)
                if (p := _row_problem(field, i, row, width, what))
            ),
            None,
        )
        if problem:
            out.append(problem)
    return out + summary_problems("summary", r.get("summary"), measures)
