"""The data tables a page can show by name: each a caption, column headers and rows of
text.

Every number goes through values.format_kind, so a table reads like the prose around
it.
"""

from __future__ import annotations

from dataclasses import dataclass

from common.envs import Robot
from common.formats import kinds

from .values import format_kind

TABLES = ("baselines", "wallclock", "observation", "seeds")


@dataclass
class Table:
    caption: str
    headers: list[str]
    rows: list[list[str]]
    numeric: list[bool]
    """Per column: right-aligned figures."""
    code_columns: tuple[int, ...] = ()


class TableUnavailable(LookupError):
    """The chapter lacks the data this table is made from."""


def stays_up_text(agg: dict) -> str:
    """ "12 of 20": how many held-out starts lasted the whole episode."""
    return f"{agg['stays_up']:,} of {agg['episodes']:,}"


def _unbroken(text: str) -> str:
    """`text` with no-break spaces, so a cell wraps only where a table allows it."""
    return text.replace(" ", "\u00a0")


def mean_and_spread(kind: str, mean: float, sd: float) -> str:
    """A mean and its sd as one cell, "+1.23 m ± 0.40 m", breakable only before the ±
    (a chapter's own tables use it too)."""
    spread = format_kind(kinds.spread(kind), sd)
    return f"{_unbroken(format_kind(kind, mean))} {_unbroken(f'± {spread}')}"


def _aggregate_cells(agg: dict, robot: Robot) -> list[str]:
    """A mean with its spread, and an IQM with its interval, each allowed one line break
    (before the spread or the interval), so the table fits the column; how many stay
    up and the mean length only for a task whose episodes can end early
    (`Outcome.terminates`): elsewhere every episode is as long as the others."""
    kind = robot.outcome.kind
    d, r = agg[robot.outcome.measure], agg["episode_return"]
    iqm, low, high = (format_kind(kind, d[s]) for s in ("iqm", "iqm_low", "iqm_high"))
    ends = robot.outcome.terminates
    stays_up = [_unbroken(stays_up_text(agg))] if ends else []
    length = [_unbroken(format_kind(kinds.LENGTH, agg["length_mean"]))] if ends else []
    return [
        mean_and_spread(kind, d["mean"], d["sd"]),
        f"{_unbroken(iqm)} {_unbroken(f'[{low}, {high}]')}",
        *stays_up,
        format_kind(kinds.RETURN, r["mean"]),
        *length,
    ]


def _aggregate_headers(robot: Robot) -> list[str]:
    ends = robot.outcome.terminates
    return [
        f"{robot.outcome.noun}, mean ± sd",
        "IQM [95% CI]",
        *(["stays up"] if ends else []),
        "mean return",
        *(["mean length"] if ends else []),
    ]


def _aggregate_numeric(robot: Robot) -> list[bool]:
    """Every aggregate column is figures, right-aligned."""
    return [True] * len(_aggregate_headers(robot))


def baselines_table(run: dict, robot: Robot) -> Table:
    rows = [
        [b.name, *_aggregate_cells(run["baselines"][b.name], robot)]
        for b in robot.page.baselines
    ]
    rows.append(["learned", *_aggregate_cells(run["final"], robot)])
    n = run["final"]["episodes"]
    return Table(
        f"The baselines and the learned {robot.page.skill} on the same {n} held-out "
        "starts",
        ["policy", *_aggregate_headers(robot)],
        rows,
        [False, *_aggregate_numeric(robot)],
    )


def seeds_table(seeds, robot: Robot) -> Table:
    if not isinstance(seeds, list) or not seeds:
        raise TableUnavailable("the chapter has no seed runs (meta.yaml's `seed_runs`)")
    rows = [
        [
            format_kind(kinds.ID, s["seed"]),
            *_aggregate_cells(s["final"], robot),
            format_kind(kinds.STEPS, s["emergence_step"])
            if s["emergence_step"] is not None
            else "never",
        ]
        for s in seeds
    ]
    n = seeds[0]["final"]["episodes"]
    return Table(
        f"Each training seed's final policy at the same budget, on {n} held-out starts",
        ["seed", *_aggregate_headers(robot), f"first {robot.outcome.learned} at step"],
        rows,
        [True, *_aggregate_numeric(robot), True],
    )


def machine_text(machine: dict) -> str:
    """ "x86_64, 2 cores, cpu (2 torch threads)": the machine a run record says it ran
    on."""
    return (
        f"{machine['processor']}, {machine['cpu_count']} cores, {machine['device']} "
        f"({machine['torch_threads']} torch threads)"
    )


def wallclock_table(rows: list[dict] | None) -> Table:
    if rows is None:
        raise TableUnavailable("the chapter has no wallclock.csv")
    out = []
    for r in rows:
        record = r["record"]
        if record is None:
            out.append([r["tier"], r["machine"], r["command"], "not yet measured", "—"])
            continue
        steal = record["machine"].get("cpu_steal_frac")
        out.append(
            [
                r["tier"],
                machine_text(record["machine"]),
                r["command"],
                format_kind(kinds.MINUTES, record["minutes"]),
                format_kind(kinds.FINE_SHARE, steal) if steal is not None else "—",
            ]
        )
    return Table(
        "Wall-clock time of the training run, per machine tier (from its run record)",
        ["tier", "machine", "command", "time", "CPU steal"],
        out,
        [False, False, False, True, True],
        code_columns=(2,),
    )


def observation_table(spec: dict) -> Table:
    rows = []
    for block in spec["observation"]:
        start, stop = block["start"], block["stop"]
        index = str(start) if stop - start == 1 else f"{start}–{stop - 1}"
        rows.append(
            [index, block["name"], block.get("unit") or "—", block.get("meaning", "")]
        )
    return Table(
        f"The {spec.get('obs_dim', '')}-number observation, block by block (from the "
        "env spec)",
        ["index", "name", "unit", "meaning"],
        rows,
        [True, False, False, False],
        code_columns=(1,),
    )


def make_table(name: str, chapter) -> Table:
    """Table `name` (one of TABLES) from a chapter's data; TableUnavailable if it lacks
    some."""
    if name == "baselines":
        return baselines_table(chapter.artifacts.run, chapter.artifacts.robot)
    if name == "seeds":
        return seeds_table(chapter.namespace.get("seeds"), chapter.artifacts.robot)
    if name == "wallclock":
        return wallclock_table(chapter.wallclock)
    if name == "observation":
        return observation_table(chapter.artifacts.spec)
    raise KeyError(name)
