"""The training-curve poster: the held-out measure (the robot's Outcome: a quadruped's
forward distance, a pendulum's time upright) and, for a task whose episodes can end
early, the share staying up.

Drawn as plain SVG (no plotting library) because its points are more than ink: each
evaluation is a `<g class="tc-point" data-step="…">` with a `<title>` of its numbers,
which the player (static/player.js) turns into a radio group that loads that
evaluation's policy snapshot. With JS off they are the poster's points, the title their
tooltip.

Per evaluation (training_curve.csv, format v2): the mean measure over its K
held-out starts with a band of one standard deviation, and below it, on the same step
axis, the fraction of the K starts that stay up for the whole episode. A task that
cannot end early (`Outcome.terminates` False: the pendulum) has no such panel, since
every start would stay up: its step axis sits under the measure's panel and the poster
is that much shorter. Colours are the site's CSS custom properties (`--z2r-*`, light
and dark), never one baked for one background.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from html import escape

from common.envs import Robot
from common.outcome import Outcome

from .svg import attrs, n, narrowest_px, shell, wide_or_narrow
from .values import format_kind


@dataclass(frozen=True)
class Layout:
    """Where one drawing of the poster puts things, in SVG units. The wide drawing
    names its baselines and the stays-up panel's colours right of the plot; the
    narrow one (a phone's column, read at 1:1 or larger) names them in a legend under
    the step axis, breaks its note in two lines and has fewer step ticks."""

    width: float
    left: float
    """SVG x of the plot's step 0."""
    right: float
    """SVG x of its last step."""
    note: tuple[str, ...]
    """How the note over the plot breaks into lines: "{starts}" and "{band}" are
    filled in."""
    step_ticks: int
    """About how many step ticks the axis gets."""
    names_beside: bool
    """The baselines' and the stays-up panel's names right of the plot (else in a
    legend under the step axis)."""


WIDE = Layout(
    width=640.0,
    left=58.0,
    right=548.0,
    note=("mean over {starts} per evaluation{band}",),
    step_ticks=6,
    names_beside=True,
)
NARROW = Layout(
    width=320.0,
    left=46.0,
    right=300.0,
    note=("mean over {starts}", "per evaluation{band}"),
    step_ticks=3,
    names_beside=False,
)
LINE = 14.0
"""SVG units between two lines of the note."""
PANEL_H, UP_GAP, UP_H = 192.0, 26.0, 52.0
"""The measure's panel's height, the gap under it, the stays-up panel's height."""
BELOW_AXIS = 52.0
"""SVG units under the step axis, for its tick labels and its name."""
LEGEND_LINE = 18.0
"""SVG units per line of the narrow drawing's legend."""
CHAR_W = 6.6
"""A generous width of one character of 11-px tick-label text, in SVG units, for
laying out the legend's entries (the font is the reader's, so not measured here)."""


def _el(
    tag: str, text: str | None = None, paint: tuple[str, str] | None = None, **kw
) -> str:
    """One SVG element: float attributes through n(); `paint` = (colour, "stroke" or
    "fill"), a site colour `--z2r-<colour>` (currentColor where the page sets none)."""
    values = {k: n(v) if isinstance(v, float) else v for k, v in kw.items()}
    style = f' style="{paint[1]}: var(--z2r-{paint[0]}, currentColor)"' if paint else ""
    head = " ".join(p for p in (f"<{tag}", attrs(**values)) if p) + style
    return f"{head}/>" if text is None else f"{head}>{escape(text)}</{tag}>"


def _label(x: float, y: float, text: str, anchor: str = "start", **kw) -> str:
    return _el("text", text, class_="tick-label", x=x, y=y, text_anchor=anchor, **kw)


def nice_ticks(lo: float, hi: float, count: int = 5) -> list[float]:
    """Round tick values (1, 2 or 5 times a power of ten apart) covering [lo, hi]."""
    raw = (hi - lo) / max(count, 1) or 1.0
    power = 10 ** math.floor(math.log10(raw))
    step = next(m * power for m in (1, 2, 5, 10) if m * power >= raw)
    first = math.floor(lo / step + 1e-9)
    last = math.ceil(hi / step - 1e-9)
    return [round(k * step, 10) for k in range(first, last + 1)]


def point_label(row: dict, outcome: Outcome) -> str:
    """What one evaluation says, for its `<title>` (and the player's control label)."""
    k, m = row["episodes"], outcome.measure
    value = lambda v: format_kind(outcome.kind, v)  # noqa: E731
    sd = f" ± {value(row[f'{m}_sd']).lstrip('+')} sd" if k > 1 else ""
    up = (
        f", {round(row['stays_up_frac'] * k)} of {k} stay up"
        if outcome.terminates
        else ""
    )
    return (
        f"step {row['step']:,}: mean {outcome.noun} "
        f"{value(row[f'{m}_mean'])}{sd} over {k} held-out "
        f"start{'s' if k != 1 else ''}{up}"
    )


def curve_svg(
    curve: list[dict],
    baselines: dict,
    emergence_step: int | None,
    total_steps: int,
    robot: Robot,
) -> str:
    """The poster: the measure's band and mean, stays-up bars (for a task whose
    episodes can end early), a line per baseline the robot's page names one for, and
    the emergence marker, drawn twice (WIDE and NARROW: the page shows the one its
    column holds). `curve`: training_curve.csv's rows; `baselines`: run.json's
    Aggregates by name (docs/artifacts.md)."""
    args = (curve, baselines, emergence_step, total_steps, robot)
    return wide_or_narrow(
        _drawing(*args, WIDE), _drawing(*args, NARROW), narrowest_px(WIDE.width)
    )


def _drawing(
    rows: list[dict],
    baselines: dict,
    emergence_step: int | None,
    total_steps: int,
    robot: Robot,
    lay: Layout,
) -> str:
    """One drawing of the poster, laid out by `lay`."""
    outcome = robot.outcome
    steps = [r["step"] for r in rows]
    mean = [r[f"{outcome.measure}_mean"] for r in rows]
    sd = [r[f"{outcome.measure}_sd"] or 0.0 for r in rows]
    lines = [
        (baselines[b.name][outcome.measure]["mean"], b.curve_line, b.name)
        for b in robot.page.baselines
        if b.curve_line
    ]
    levels = [value for value, _, _ in lines]
    x_max = max(total_steps, steps[-1])
    lows, highs = [m - s for m, s in zip(mean, sd)], [m + s for m, s in zip(mean, sd)]
    if outcome.lowest is not None:  # the band stops where the measure does
        lows = [max(low, outcome.lowest) for low in lows]
    y_ticks = nice_ticks(
        min(lows + levels + [0.0]), max(highs + levels + [outcome.learned_above])
    )
    y_lo, y_hi = y_ticks[0], y_ticks[-1]

    left, right = lay.left, lay.right
    top = 22.0 + LINE * (len(lay.note) - 1)  # the measure's panel, under the note
    bottom = top + PANEL_H
    up_top = bottom + UP_GAP

    def x(step: float) -> float:
        return left + (right - left) * step / x_max

    def y(d: float) -> float:
        return bottom - (bottom - top) * (d - y_lo) / (y_hi - y_lo)

    def y_up(frac: float) -> float:
        return up_top + UP_H * (1 - frac)

    axis = y_up(0) if outcome.terminates else bottom  # the step axis's SVG y

    k = max(r["episodes"] for r in rows)
    counts = sorted({r["episodes"] for r in rows})
    starts = " or ".join(str(c) for c in counts)  # the final evaluation may play more
    starts += f" held-out start{'s' if k != 1 else ''}"
    band = ", band ± 1 sd" if k > 1 else ""
    parts = [
        _el(
            "text",
            line.format(starts=starts, band=band),
            class_="axis-note",
            x=left,
            y=12.0 + LINE * i,
        )
        for i, line in enumerate(lay.note)
    ]
    for t in y_ticks:
        parts.append(
            _el(
                "line",
                class_="tc-grid",
                x1=left,
                y1=y(t),
                x2=right,
                y2=y(t),
                stroke_width="0.6",
                paint=("grid", "stroke"),
            )
        )
        parts.append(_label(left - 6, y(t) + 4, f"{t:g}", "end"))
    for t in (t for t in nice_ticks(0, x_max, lay.step_ticks) if t <= x_max):
        parts.append(
            _el(
                "line",
                class_="tc-grid",
                x1=x(t),
                y1=axis,
                x2=x(t),
                y2=axis + 4,
                paint=("fg", "stroke"),
            )
        )
        parts.append(_label(x(t), axis + 16, f"{t:,.0f}", "middle"))
    mid = n((top + bottom) / 2)
    parts += [
        _label((left + right) / 2, axis + 34, "env steps", "middle"),
        _el(
            "text",
            f"{outcome.noun} ({outcome.unit})",
            class_="tick-label",
            text_anchor="middle",
            transform=f"translate(14 {mid}) rotate(-90)",
        ),
        _el("line", x1=left, y1=top, x2=left, y2=bottom, paint=("fg", "stroke")),
    ]

    def colour_of(baseline: str) -> str:
        return "trot" if baseline == robot.page.scripted else "muted"

    for value, name, baseline in lines:
        colour = colour_of(baseline)
        parts.append(
            _el(
                "line",
                class_="tc-baseline",
                x1=left,
                y1=y(value),
                x2=right,
                y2=y(value),
                stroke_width="1.2",
                stroke_dasharray="4 3",
                paint=(colour, "stroke"),
            )
        )
        if lay.names_beside:
            parts.append(_label(right + 12, y(value) + 4, name, paint=(colour, "fill")))
    if emergence_step is not None:
        ex = x(emergence_step)
        # the label goes where the plot is emptier
        on_left = emergence_step / x_max > 0.35
        parts.append(
            _el(
                "line",
                class_="tc-emergence",
                x1=ex,
                y1=top,
                x2=ex,
                y2=bottom,
                stroke_dasharray="1 2",
                paint=("fg", "stroke"),
            )
        )
        parts.append(
            _label(
                ex + (-4 if on_left else 4),
                top + 12,
                f"{outcome.learned} (> {outcome.learned_above:g} {outcome.unit}) at "
                f"step {emergence_step:,}",
                "end" if on_left else "start",
            )
        )

    if k > 1:
        outline = [(x(s), y(h)) for s, h in zip(steps, highs)] + [
            (x(s), y(lo)) for s, lo in reversed(list(zip(steps, lows)))
        ]
        path = "M" + " L".join(f"{n(a)} {n(b)}" for a, b in outline) + " Z"
        parts.append(
            _el(
                "path",
                class_="tc-band",
                d=path,
                fill_opacity="0.2",
                paint=("learned", "fill"),
            )
        )
    points = " ".join(f"{n(x(s))},{n(y(m))}" for s, m in zip(steps, mean))
    parts.append(
        _el(
            "polyline",
            class_="tc-mean",
            fill="none",
            stroke_width="2",
            points=points,
            paint=("learned", "stroke"),
        )
    )

    if outcome.terminates:
        parts += _stays_up_panel(rows, x, y_up, lay)
    else:  # no panel under the measure's: its step axis is drawn here instead
        parts.append(
            _el("line", x1=left, y1=axis, x2=right, y2=axis, paint=("fg", "stroke"))
        )

    controls = []
    for r, m in zip(rows, mean):
        at = {"cx": x(r["step"]), "cy": y(m)}
        controls.append(
            f'<g class="tc-point" data-step="{r["step"]}">'
            + _el("title", point_label(r, outcome))
            + _el("circle", class_="tc-hit", r="11", fill="transparent", **at)
            + _el(
                "circle",
                class_="tc-ring",
                r="7.5",
                fill="none",
                stroke_width="2.5",
                paint=("accent", "stroke"),
                **at,
            )
            + _el("circle", class_="tc-dot", r="3.5", paint=("learned", "fill"), **at)
            + "</g>"
        )
    parts.append(f'<g class="tc-points">{"".join(controls)}</g>')
    title, desc = _describe(rows, lines, emergence_step, robot)
    # the plot's mapping, for curves the page draws over this one (player-yours.js)
    mapping = {"x-max": x_max, "left": left, "right": right, "top": top}
    mapping.update({"bottom": bottom, "y-lo": y_lo, "y-hi": y_hi})
    height = axis + BELOW_AXIS
    if not lay.names_beside:
        entries = [(name, colour_of(baseline), "dash") for _, name, baseline in lines]
        if outcome.terminates:
            entries += [("stays up", "learned", "box"), ("falls", "fall", "box")]
        legend, lines_used = _legend(entries, lay.left, height - 8, lay.width)
        parts.append(legend)
        height += LEGEND_LINE * lines_used
    return shell(
        "training-curve-svg",
        lay.width,
        height,
        title,
        desc,
        "\n".join(parts) + "\n",
        data=mapping,
    )


def _legend(
    entries: list[tuple[str, str, str]], x0: float, y0: float, width: float
) -> tuple[str, int]:
    """The narrow drawing's legend from SVG y `y0` down: per entry (name, site
    colour, "dash" for a baseline's line or "box" for a bar's colour) a swatch and
    its name, left to right, a new line where the next would pass `width`. The
    legend's SVG and how many lines it took."""
    out, x, line = [], x0, 1
    for name, colour, swatch in entries:
        room = 22 + CHAR_W * len(name)
        if x > x0 and x + room > width:
            x, line = x0, line + 1
        y = y0 + LEGEND_LINE * line
        if swatch == "dash":
            out.append(
                _el(
                    "line",
                    x1=x,
                    y1=y - 4,
                    x2=x + 16,
                    y2=y - 4,
                    stroke_width="1.2",
                    stroke_dasharray="4 3",
                    paint=(colour, "stroke"),
                )
            )
        else:
            out.append(
                _el(
                    "rect",
                    x=x + 4,
                    y=y - 10,
                    width=8.0,
                    height=10.0,
                    paint=(colour, "fill"),
                )
            )
        out.append(_label(x + 20, y, name, paint=(colour, "fill")))
        x += room + 10
    return f'<g class="tc-legend">{"".join(out)}</g>', line


def _stays_up_panel(rows: list[dict], x, y_up, lay: Layout) -> list[str]:
    """The stays-up panel: per evaluation a bar, the share staying up below, falls
    above; `x` maps a step and `y_up` a share to SVG. Its colours are named right of
    it (the narrow drawing names them in its legend)."""
    bar = min(12.0, 0.6 * (lay.right - lay.left) / max(len(rows), 1))
    top, bottom = y_up(1), y_up(0)
    parts = [
        _label(lay.left - 6, top + 4, "100%", "end"),
        _label(lay.left - 6, bottom, "0", "end"),
        _el(
            "text",
            "stay up",
            class_="tick-label",
            text_anchor="middle",
            transform=f"translate(14 {n((top + bottom) / 2)}) rotate(-90)",
        ),
        _el(
            "line",
            x1=lay.left,
            y1=bottom,
            x2=lay.right,
            y2=bottom,
            paint=("fg", "stroke"),
        ),
    ]
    for r in rows:
        left_x, up = x(r["step"]) - bar / 2, r["stays_up_frac"]
        parts.append(
            _el(
                "rect",
                class_="tc-up",
                x=left_x,
                y=y_up(up),
                width=bar,
                height=y_up(0) - y_up(up),
                paint=("learned", "fill"),
            )
        )
        parts.append(
            _el(
                "rect",
                class_="tc-fall",
                x=left_x,
                y=y_up(1),
                width=bar,
                height=y_up(up) - y_up(1),
                fill_opacity="0.7",
                paint=("fall", "fill"),
            )
        )
    if lay.names_beside:
        right = lay.right + 10
        parts.append(_label(right, top + 10, "falls", paint=("fall", "fill")))
        parts.append(_label(right, bottom, "stays up", paint=("learned", "fill")))
    return parts


def _describe(
    rows: list[dict], lines: list, emergence_step: int | None, robot: Robot
) -> tuple[str, str]:
    outcome = robot.outcome
    column = f"{outcome.measure}_mean"
    d = lambda v: format_kind(outcome.kind, v)  # noqa: E731
    best = max(rows, key=lambda r: r[column])
    first, last = rows[0], rows[-1]
    level = f"{outcome.learned_above:g} {outcome.unit}"
    learned = (
        f"the mean first clears {level} at step {emergence_step:,}"
        if emergence_step is not None
        else f"the mean never clears {level}"
    )
    staying = (
        " Fraction of starts staying up, evaluation by evaluation: "
        + ", ".join(f"{round(100 * r['stays_up_frac'])}%" for r in rows)
        + "."
        if outcome.terminates
        else ""
    )
    described = {b.name: b.described for b in robot.page.baselines}
    dashed = " and ".join(f"{described[name]} ({d(v)})" for v, _, name in lines)
    desc = (
        f"{len(rows)} held-out evaluations from step {first['step']:,} to "
        f"{last['step']:,}: mean {outcome.noun} {d(first[column])} at the first, "
        f"{d(last[column])} at the last, best {d(best[column])} at step "
        f"{best['step']:,}; {learned}.{staying}"
        + (f" Dashed lines: {dashed}." if lines else "")
    )
    also = " and staying up" if outcome.terminates else ""
    return (f"Training curve: held-out {outcome.noun}{also}, against env steps", desc)
