"""Chapter 2.5's robustness grid on the page: how often a policy stays up, and how far
it walks, as the torso's mass and a shove change, for the learned policy and the trot
side by side.

The grid is this chapter's own figure, so it lives here, beside the script that
measures it (`robustness.py`, which writes `robustness.json` in each run folder, format
`zero2robot-robustness/1`), and the builder knows it only through the chapter-figure
interface below (docs/authoring.md, "A figure of your own chapter"; meta.yaml names
this module under `figures`). Here the grid is read and checked (every problem at its
file and line, code `robustness-malformed`), dated against the ONNX actor it measured
and the env files it ran on (`robustness-stale`, a warning like `artifacts-stale`), and
drawn two ways: a poster that reads with JS off (one heatmap per policy: mass scale
down, shove scale across, the shade the share of starts that stay up, the mean distance
written in each cell) and a table of the same cells. Colours are the page's CSS custom
properties, so the poster follows light and dark mode.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
from html import escape
from pathlib import Path

from build_site.svg import n, shell
from build_site.tables import Table, mean_and_spread
from build_site.values import format_kind
from common.diagnostics import Diagnostics
from common.formats import kinds, run_record
from common.formats import robustness as grid_format
from common.formats.robustness import BEFORE, FILE, FORMAT, ORDER, POLICIES
from common.located_json import line_of, loads_located

# -- what the builder reads (build_site/chapter_figures.py) ----------------------------
# NAME, FILE (robustness.json, the format's, imported above), MAKE and KINDS here;
# load, svg and table below.

NAME = "robustness"
"""`::: figure robustness`, `::: table robustness`, and the values `robustness` (the
reference run's grid) and `seeds[i].robustness` (each seed run's)."""
MAKE = "robustness.py"
"""The script beside this module that measures FILE."""
KINDS = grid_format.KINDS
"""The kind of every number of the grid, for the values that name one."""

CELL_NUMBERS = (
    "mass_scale",
    "shove_scale",
    "stays_up_frac",
    "forward_distance_mean",
    "forward_distance_sd",
)
_HEX = re.compile(r"^[0-9a-f]{64}$")


def load(
    path: Path, text: str, diags: Diagnostics, actor_sha256: str | None
) -> dict | None:
    """The grid in `text` (read from `path`), checked and dated; None when it is
    unusable (reported). `actor_sha256` is what a seed run's record names for its actor,
    which stays out of git (None for the reference run, whose actor is beside it)."""
    before = len(diags.errors())
    try:
        data = loads_located(text)
    except json.JSONDecodeError as e:
        diags.error(
            path,
            e.lineno,
            "robustness-malformed",
            f"invalid JSON: {e.msg} (column {e.colno})",
        )
        return None
    _check(path, data, diags)
    if len(diags.errors()) != before:
        return None
    check_fresh(path, data, diags, actor_sha256)
    return data


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _is_count(v, least: int) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= least


def _check(path: Path, d, diags: Diagnostics) -> None:
    def bad(where, message: str) -> None:
        diags.error(path, getattr(where, "line", 1), "robustness-malformed", message)

    if not isinstance(d, dict) or d.get("format") != FORMAT:
        got = d.get("format") if isinstance(d, dict) else type(d).__name__
        return bad(d, f"not a {FORMAT} file (format is {got!r})")
    if not isinstance(d.get("command"), str):
        bad(d, "command must be the command line that measured the grid, a string")
    if not (isinstance(d.get("policy_sha256"), str) and _HEX.match(d["policy_sha256"])):
        bad(
            d,
            "policy_sha256 must be the 64-digit hex sha256 of the run's actor, "
            f"got {d.get('policy_sha256')!r}",
        )
    hashes = d.get("sha256")
    if not (
        isinstance(hashes, dict)
        and hashes
        and all(
            isinstance(k, str) and isinstance(v, str) and _HEX.match(v)
            for k, v in hashes.items()
        )
    ):
        bad(
            hashes if isinstance(hashes, dict) else d,
            "sha256 must map repo-relative env file paths to 64-digit hex digests",
        )
    k = d.get("episodes_per_cell")
    if not _is_count(k, 1):
        return bad(d, f"episodes_per_cell must be a positive integer, got {k!r}")
    seeds = d.get("seeds")
    if not (
        isinstance(seeds, list)
        and len(seeds) == k
        and all(_is_count(s, 0) for s in seeds)
    ):
        bad(
            seeds if isinstance(seeds, list) else d,
            f"seeds must list the {k} reset seeds of each cell's starts",
        )
    shove = d.get("shove")
    if not (
        isinstance(shove, dict)
        and _is_number(shove.get("force_n"))
        and _is_count(shove.get("control_steps"), 1)
    ):
        bad(
            shove if isinstance(shove, dict) else d,
            "shove must be the env spec's shove: force_n (a number), "
            "control_steps (an integer)",
        )
    axes = {}
    for key, floor_ok, floor in (
        ("mass_scales", lambda x: x > 0, "above 0"),
        ("shove_scales", lambda x: x >= 0, "0 or more"),
    ):
        v = d.get(key)
        if (
            isinstance(v, list)
            and v
            and all(_is_number(x) and floor_ok(x) for x in v)
            and all(a < b for a, b in zip(v, v[1:]))
        ):
            axes[key] = v
        else:
            bad(
                v if isinstance(v, list) else d,
                f"{key} must be increasing finite numbers, {floor}, got {v!r}",
            )
    policies = d.get("policies")
    allowed = (set(POLICIES), {*POLICIES, BEFORE})
    if not (isinstance(policies, dict) and set(policies) in allowed):
        got = (
            sorted(policies) if isinstance(policies, dict) else type(policies).__name__
        )
        return bad(
            policies if isinstance(policies, dict) else d,
            f"policies must hold {' and '.join(POLICIES)} (and {BEFORE}, optionally), "
            f"got {got}",
        )
    actor = d.get("before_actor")
    if (BEFORE in policies) != (actor is not None) or not (
        actor is None
        or isinstance(actor, dict)
        and isinstance(actor.get("path"), str)
        and isinstance(actor.get("sha256"), str)
        and _HEX.match(actor["sha256"])
        and _is_count(actor.get("seed"), 0)
    ):
        return bad(
            actor if isinstance(actor, dict) else d,
            f"a grid with a {BEFORE} policy names its actor in before_actor (path, "
            "sha256, seed), and only such a grid has one",
        )
    if len(axes) == 2:
        for name in policies:
            _check_grid(path, name, policies[name], policies, axes, k, diags)


def _check_grid(path: Path, name: str, rows, parent, axes: dict, k: int, diags) -> None:
    masses, shoves = axes["mass_scales"], axes["shove_scales"]

    def bad(line: int, message: str) -> None:
        diags.error(path, line, "robustness-malformed", f"policies.{name}{message}")

    if not (isinstance(rows, list) and len(rows) == len(masses)):
        got = len(rows) if isinstance(rows, list) else type(rows).__name__
        return bad(
            line_of(rows, parent),
            f" must have one row per mass scale ({len(masses)}), has {got}",
        )
    for i, row in enumerate(rows):
        if not (isinstance(row, list) and len(row) == len(shoves)):
            got = len(row) if isinstance(row, list) else type(row).__name__
            bad(
                line_of(row, rows),
                f"[{i}] must have one cell per shove scale ({len(shoves)}), has {got}",
            )
            continue
        for j, cell in enumerate(row):
            where = f"[{i}][{j}]"
            line = line_of(cell, row)
            if not isinstance(cell, dict):
                bad(line, f"{where} must be a cell object, got {type(cell).__name__}")
                continue
            missing = [key for key in (*CELL_NUMBERS, "episodes") if key not in cell]
            if missing:
                bad(line, f"{where} lacks {', '.join(missing)}")
                continue
            wrong = [key for key in CELL_NUMBERS if not _is_number(cell[key])]
            if wrong:
                bad(
                    line,
                    f"{where}: {', '.join(f'{key} = {cell[key]!r}' for key in wrong)}: "
                    f"must be finite numbers",
                )
                continue
            if (cell["mass_scale"], cell["shove_scale"]) != (masses[i], shoves[j]):
                bad(
                    line,
                    f"{where} is the cell of mass x{cell['mass_scale']:g}, shove "
                    f"x{cell['shove_scale']:g}; its place in the grid is "
                    f"mass x{masses[i]:g}, "
                    f"shove x{shoves[j]:g}",
                )
            if cell["episodes"] != k:
                bad(
                    line,
                    f"{where}.episodes is {cell['episodes']!r}, "
                    f"not episodes_per_cell ({k})",
                )
            stays = cell["stays_up_frac"] * k
            if not (
                0.0 <= cell["stays_up_frac"] <= 1.0 and abs(stays - round(stays)) < 1e-6
            ):
                bad(
                    line,
                    f"{where}.stays_up_frac {cell['stays_up_frac']!r} is not a "
                    f"share of "
                    f"{k} starts",
                )
            if cell["forward_distance_sd"] < 0:
                bad(line, f"{where}.forward_distance_sd must be 0 or more")


def stays_up(cell: dict) -> int:
    """How many of the cell's starts stayed up the whole episode."""
    return round(cell["stays_up_frac"] * cell["episodes"])


# -- staleness -------------------------------------------------------------------------


def actor_name(record_path: Path) -> str:
    """The actor file the run record beside the grid names (its `actor`), or a
    placeholder that names no file when the record cannot say."""
    try:
        record = json.loads(record_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        record = None
    return run_record.actor_file(record) or "(the actor run.json names)"


def check_fresh(
    path: Path, grid: dict, diags: Diagnostics, recorded_actor: str | None
) -> None:
    """Warn (robustness-stale) when the actor it measured or an env file it ran on
    has changed. A seed run's actor stays out of git: where the file is absent, the
    sha256 its run record names for it (`recorded_actor`) stands in for it."""
    root, changed = diags.root, []
    actor = path.with_name(actor_name(path.with_name(run_record.FILE)))
    if actor.is_file():
        actor_sha256 = hashlib.sha256(actor.read_bytes()).hexdigest()
    else:
        actor_sha256 = recorded_actor
    if actor_sha256 is None:
        changed.append(f"{diags.rel(actor)} (gone)")
    elif actor_sha256 != grid["policy_sha256"]:
        changed.append(diags.rel(actor))
    if (before := grid.get("before_actor")) is not None:
        changed += _before_changed(root, before)
    for rel, recorded in sorted(grid["sha256"].items()):
        p = Path(os.path.normpath(root / rel))
        if Path(rel).is_absolute() or not p.is_relative_to(root):
            diags.error(
                path,
                grid["sha256"].line,
                "robustness-malformed",
                f"sha256 names {rel}, outside the course",
            )
        elif not p.is_file():
            changed.append(f"{rel} (gone)")
        elif hashlib.sha256(p.read_bytes()).hexdigest() != recorded:
            changed.append(rel)
    if changed:
        diags.warning(
            path,
            1,
            "robustness-stale",
            f"the robustness grid was measured on files that have changed since: "
            f"{', '.join(changed)}. Measure it again ({grid['command']}) and "
            f"commit the new {FILE}",
        )


def _before_changed(root: Path, before: dict) -> list[str]:
    """The `before` policy's actor, if it is not the file the grid measured: the
    file's own sha256 where it is present, else what its run record names for it (a
    seed run's actor stays out of git)."""
    actor = Path(os.path.normpath(root / before["path"]))
    if Path(before["path"]).is_absolute() or not actor.is_relative_to(root):
        return [f"{before['path']} (outside the course)"]
    if actor.is_file():
        now = hashlib.sha256(actor.read_bytes()).hexdigest()
    else:
        try:
            record = json.loads(actor.with_name(run_record.FILE).read_text("utf-8"))
            now = record["artifact_sha256"][actor.name]
        except (OSError, ValueError, KeyError, TypeError):
            return [f"{before['path']} (gone)"]
    return [] if now == before["sha256"] else [before["path"]]


# -- the poster ------------------------------------------------------------------------

CELL_W, CELL_H = 72.0, 44.0
ROW_LABEL_W, TOP_H, PANEL_GAP, LEGEND_H = 56.0, 58.0, 22.0, 100.0
MIN_OPACITY, MAX_OPACITY = 0.06, 0.72
"""The shade of a cell where no start stays up (faint, so it still reads as a cell) and
where all do: no darker, so the cell's text keeps WCAG AA contrast on it in light and
dark mode (style.css's --z2r-shade is a blue chosen for that)."""
WIDEST = 1.35
"""The poster is drawn at most this many CSS px per SVG unit: the panels are stacked
for a phone's width, and a wide column would otherwise blow them up."""
STYLE = (
    "<style>"
    "#robustness-svg text{font-size:12px}"
    "#robustness-svg .fg{fill:var(--z2r-fg,currentColor)}"
    "#robustness-svg .muted{fill:var(--z2r-muted,currentColor)}"
    "#robustness-svg .strong{font-weight:600}"
    "#robustness-svg rect.shade{fill:var(--z2r-shade,var(--z2r-accent,currentColor));"
    "stroke:var(--z2r-grid,currentColor);stroke-width:1}"
    "#robustness-svg rect.fell{stroke:var(--z2r-fall,currentColor);stroke-width:2;"
    "stroke-dasharray:5 3}"
    "#robustness-svg rect.fell-key{fill:none}"
    "#robustness-svg .title-learned{fill:var(--z2r-learned,currentColor);"
    "font-weight:700;font-size:14px}"
    "#robustness-svg .title-trot{fill:var(--z2r-trot,currentColor);font-weight:700;"
    "font-size:14px}"
    "#robustness-svg .title-before{fill:var(--z2r-before,currentColor);"
    "font-weight:700;font-size:14px}"
    "</style>"
)
"""The poster's colours and sizes, once: classes over the --z2r-* variables (light and
dark)."""


SPREAD_OF_METRES = kinds.spread(kinds.METRES)


def multiple(v: float) -> str:
    """A scale as a multiple of the nominal: ×1.3 (a grid input, not a measurement)."""
    return format_kind(kinds.MULTIPLE, v)


def _shade(frac: float) -> str:
    return n(MIN_OPACITY + (MAX_OPACITY - MIN_OPACITY) * frac)


def _cell_svg(x: float, y: float, cell: dict, policy: str) -> str:
    k, up = cell["episodes"], stays_up(cell)
    shade = "shade fell" if up < k else "shade"
    dist = format_kind(kinds.METRES, cell["forward_distance_mean"])
    return (
        f'<g class="robustness-cell" data-policy="{policy}" '
        f'data-mass-scale="{cell["mass_scale"]!r}" '
        f'data-shove-scale="{cell["shove_scale"]!r}" data-stays-up="{up}">'
        f'<rect x="{n(x + 1)}" y="{n(y + 1)}" width="{n(CELL_W - 2)}" '
        f'height="{n(CELL_H - 2)}" class="{shade}" '
        f'fill-opacity="{_shade(cell["stays_up_frac"])}"/>'
        f'<text x="{n(x + CELL_W / 2)}" y="{n(y + 19)}" text-anchor="middle" '
        f'class="fg strong">{up} of {k}</text>'
        f'<text x="{n(x + CELL_W / 2)}" y="{n(y + 35)}" text-anchor="middle" '
        f'class="fg">{escape(dist)}</text></g>'
    )


def policies_of(grid: dict) -> list[str]:
    """The grid's policies in the order the poster and the table show them."""
    return [name for name in ORDER if name in grid["policies"]]


def title(grid: dict, policy: str) -> str:
    """A policy's name on the page: `before` by the chapter whose run it is
    (policies/<chapter>/...), and then `learned` as this run's."""
    if BEFORE not in grid["policies"] or policy == "trot":
        return policy
    if policy == BEFORE:
        return f"learned in {Path(grid['before_actor']['path']).parts[1]}"
    return "learned here"


def _panel_svg(y0: float, grid: dict, policy: str) -> str:
    masses, shoves = grid["mass_scales"], grid["shove_scales"]
    grid_w = CELL_W * len(shoves)
    parts = [
        f'<text x="{n(ROW_LABEL_W + grid_w / 2)}" y="{n(y0 + 16)}" '
        f'text-anchor="middle" class="title-{policy}">{escape(title(grid, policy))}'
        "</text>",
        f'<text x="{n(ROW_LABEL_W + grid_w / 2)}" y="{n(y0 + 33)}" '
        f'text-anchor="middle" class="muted">'
        f"shove (× {grid['shove']['force_n']:g} N)</text>",
    ]
    for j, s in enumerate(shoves):
        parts.append(
            f'<text x="{n(ROW_LABEL_W + (j + 0.5) * CELL_W)}" '
            f'y="{n(y0 + TOP_H - 6)}" text-anchor="middle" class="fg">'
            f"{multiple(s)}</text>"
        )
    for i, m in enumerate(masses):
        y = y0 + TOP_H + i * CELL_H
        parts.append(
            f'<text x="{n(ROW_LABEL_W - 6)}" y="{n(y + CELL_H / 2 + 4)}" '
            f'text-anchor="end" class="fg">{multiple(m)}</text>'
        )
        parts += [
            _cell_svg(ROW_LABEL_W + j * CELL_W, y, cell, policy)
            for j, cell in enumerate(grid["policies"][policy][i])
        ]
    mid = y0 + TOP_H + CELL_H * len(masses) / 2
    parts.append(
        f'<text x="12" y="{n(mid)}" text-anchor="middle" '
        f'transform="rotate(-90 12 {n(mid)})" class="muted">torso mass</text>'
    )
    return f'<g class="robustness-panel" data-policy="{policy}">{"".join(parts)}</g>'


def _legend_svg(y: float, k: int) -> str:
    lines = (
        f"upper line and shade: of {k} starts,",
        "how many stay up the whole episode;",
        "lower line: their mean forward distance",
    )
    parts = [
        f'<text x="{n(ROW_LABEL_W)}" y="{n(y + 14 + 16 * i)}" class="muted">{t}</text>'
        for i, t in enumerate(lines)
    ]
    x, key_y = ROW_LABEL_W, y + 14 + 16 * len(lines)
    for up in sorted({0, k // 2, k}):
        parts.append(
            f'<rect x="{n(x)}" y="{n(key_y - 13)}" width="28" height="18" '
            f'class="shade" fill-opacity="{_shade(up / k)}"/>'
            f'<text x="{n(x + 34)}" y="{n(key_y + 1)}" class="fg">{up}</text>'
        )
        x += 62
    parts.append(
        f'<rect x="{n(ROW_LABEL_W)}" y="{n(key_y + 12)}" width="28" height="18" '
        f'class="fell fell-key"/>'
        f'<text x="{n(ROW_LABEL_W + 34)}" y="{n(key_y + 26)}" class="fg">'
        "some starts fell</text>"
    )
    return f'<g class="robustness-legend">{"".join(parts)}</g>'


def svg(grid: dict) -> str:
    """Learned (then an earlier chapter's, where the grid holds one) above trot: per
    cell, the share of starts that stay up and their mean distance. Stacked, so it
    reads at a phone's width with text of 12 px."""
    shove, k = grid["shove"], grid["episodes_per_cell"]
    width = ROW_LABEL_W + CELL_W * len(grid["shove_scales"])
    panel_h = TOP_H + CELL_H * len(grid["mass_scales"])
    body = "".join(
        _panel_svg(p * (panel_h + PANEL_GAP), grid, name)
        for p, name in enumerate(policies_of(grid))
    )
    count = len(grid["policies"])
    grids_h = count * panel_h + (count - 1) * PANEL_GAP
    body = STYLE + body + _legend_svg(grids_h + 6, k)
    cells = "; ".join(  # a row per policy and mass: per shove, starts up and distance
        f"{title(grid, name)}, mass {multiple(row[0]['mass_scale'])}: "
        + ", ".join(
            f"shove {multiple(c['shove_scale'])} {stays_up(c)} up "
            f"{format_kind(kinds.METRES, c['forward_distance_mean'])}"
            for c in row
        )
        for name in policies_of(grid)
        for row in grid["policies"][name]
    )
    desc = (
        f"{len(grid['policies'])} grids, "
        f"{', '.join(title(grid, p) for p in policies_of(grid))}: torso mass "
        f"scale down, shove scale across (× "
        f"{shove['force_n']:g} N for {shove['control_steps']} control steps). "
        f"Each cell is {k} held-out starts, shaded by how many stay up the "
        f"whole episode; each names that count and their mean distance. {cells}."
    )
    return shell(
        "robustness-svg",
        width,
        grids_h + LEGEND_H + 6,
        "Robustness: staying up and distance as torso mass and shove grow",
        desc,
        body,
        smallest_text=12.0,
        widest=WIDEST,
    )


# -- the table -------------------------------------------------------------------------


def table(grid: dict) -> Table:
    """A row per cell, its policies side by side (how many stay up, then how far they
    walk, mean ± sd), so each row reads as one body and shove against every policy."""
    shove, k = grid["shove"], grid["episodes_per_cell"]
    names = policies_of(grid)
    each = [[c for row in grid["policies"][name] for c in row] for name in names]
    rows = []
    for cells in zip(*each, strict=True):  # the same cell of every policy's grid
        rows.append(
            [
                multiple(cells[0]["mass_scale"]),
                multiple(cells[0]["shove_scale"]),
                *(f"{stays_up(c)}\u00a0of\u00a0{c['episodes']}" for c in cells),
                *(
                    mean_and_spread(
                        kinds.METRES,
                        c["forward_distance_mean"],
                        c["forward_distance_sd"],
                    )
                    for c in cells
                ),
            ]
        )
    return Table(
        f"Robustness, {k} held-out starts per cell: torso mass scale and "
        f"shove scale (× {shove['force_n']:g} N for {shove['control_steps']} "
        "control steps), each policy beside the others",
        [
            "torso mass",
            "shove",
            *(f"stay up, {title(grid, name)}" for name in names),
            *(f"distance, {title(grid, name)}" for name in names),
        ],
        rows,
        [True] * (2 + 2 * len(names)),
    )
