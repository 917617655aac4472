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
from html import escape

from common.envs import Robot
from common.outcome import Outcome

from .svg import attrs, n, shell
from .values import format_kind

WIDTH, HEIGHT = 640.0, 344.0
LEFT, RIGHT = 58.0, 548.0
"""SVG x of the plot's step 0 and of its last step; the baselines' labels go right."""
TOP, BOTTOM = 22.0, 214.0
"""SVG y of the distance panel's top and bottom."""
UP_TOP, UP_BOTTOM = 240.0, 292.0
"""SVG y of the stays-up panel's 100% and 0%."""
BELOW_AXIS = HEIGHT - UP_BOTTOM
"""SVG units under the step axis, for its tick labels and its name."""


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
    """The poster's `<svg>`: the measure's band and mean, stays-up bars (for a task
    whose episodes can end early), a line per baseline the robot's page names one for,
    and the emergence marker. `curve`:
    training_curve.csv's rows; `baselines`: run.json's Aggregates by name
    (docs/artifacts.md)."""
    outcome, rows = robot.outcome, curve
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

    def x(step: float) -> float:
        return LEFT + (RIGHT - LEFT) * step / x_max

    def y(d: float) -> float:
        return BOTTOM - (BOTTOM - TOP) * (d - y_lo) / (y_hi - y_lo)

    def y_up(frac: float) -> float:
        return UP_BOTTOM - (UP_BOTTOM - UP_TOP) * frac

    axis = UP_BOTTOM if outcome.terminates else BOTTOM  # the step axis's SVG y

    k = max(r["episodes"] for r in rows)
    counts = sorted({r["episodes"] for r in rows})
    starts = " or ".join(str(c) for c in counts)  # the final evaluation may play more
    starts += f" held-out start{'s' if k != 1 else ''}"
    band = ", band ± 1 sd" if k > 1 else ""
    parts = [
        _el(
            "text",
            f"mean over {starts} per evaluation{band}",
            class_="axis-note",
            x=LEFT,
            y=12.0,
        )
    ]
    for t in y_ticks:
        parts.append(
            _el(
                "line",
                class_="tc-grid",
                x1=LEFT,
                y1=y(t),
                x2=RIGHT,
                y2=y(t),
                stroke_width="0.6",
                paint=("grid", "stroke"),
            )
        )
        parts.append(_label(LEFT - 6, y(t) + 4, f"{t:g}", "end"))
    for t in (t for t in nice_ticks(0, x_max, 6) if t <= x_max):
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
    mid = n((TOP + BOTTOM) / 2)
    parts += [
        _label((LEFT + RIGHT) / 2, axis + 34, "env steps", "middle"),
        _el(
            "text",
            f"{outcome.noun} ({outcome.unit})",
            class_="tick-label",
            text_anchor="middle",
            transform=f"translate(14 {mid}) rotate(-90)",
        ),
        _el("line", x1=LEFT, y1=TOP, x2=LEFT, y2=BOTTOM, paint=("fg", "stroke")),
    ]
    for value, name, baseline in lines:
        colour = "trot" if baseline == robot.page.scripted else "muted"
        parts.append(
            _el(
                "line",
                class_="tc-baseline",
                x1=LEFT,
                y1=y(value),
                x2=RIGHT,
                y2=y(value),
                stroke_width="1.2",
                stroke_dasharray="4 3",
                paint=(colour, "stroke"),
            )
        )
        parts.append(_label(RIGHT + 4, y(value) + 4, name, paint=(colour, "fill")))
    if emergence_step is not None:
        ex = x(emergence_step)
        left = emergence_step / x_max > 0.35  # the label goes where the plot is emptier
        parts.append(
            _el(
                "line",
                class_="tc-emergence",
                x1=ex,
                y1=TOP,
                x2=ex,
                y2=BOTTOM,
                stroke_dasharray="1 2",
                paint=("fg", "stroke"),
            )
        )
        parts.append(
            _label(
                ex + (-4 if left else 4),
                TOP + 12,
                f"{outcome.learned} (> {outcome.learned_above:g} {outcome.unit}) at "
                f"step {emergence_step:,}",
                "end" if left else "start",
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
        parts += _stays_up_panel(rows, x, y_up)
    else:  # no panel under the measure's: its step axis is drawn here instead
        parts.append(
            _el("line", x1=LEFT, y1=axis, x2=RIGHT, y2=axis, paint=("fg", "stroke"))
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
    mapping = {"x-max": x_max, "left": LEFT, "right": RIGHT, "top": TOP}
    mapping.update({"bottom": BOTTOM, "y-lo": y_lo, "y-hi": y_hi})
    return shell(
        "training-curve-svg",
        WIDTH,
        axis + BELOW_AXIS,
        title,
        desc,
        "\n".join(parts) + "\n",
        data=mapping,
    )


def _stays_up_panel(rows: list[dict], x, y_up) -> list[str]:
    """The stays-up panel: per evaluation a bar, the share staying up below, falls
    above; `x` maps a step and `y_up` a share to SVG."""
    bar = min(12.0, 0.6 * (RIGHT - LEFT) / max(len(rows), 1))
    parts = [
        _label(LEFT - 6, UP_TOP + 4, "100%", "end"),
        _label(LEFT - 6, UP_BOTTOM, "0", "end"),
        _el(
            "text",
            "stay up",
            class_="tick-label",
            text_anchor="middle",
            transform=f"translate(14 {n((UP_TOP + UP_BOTTOM) / 2)}) rotate(-90)",
        ),
        _el(
            "line",
            x1=LEFT,
            y1=UP_BOTTOM,
            x2=RIGHT,
            y2=UP_BOTTOM,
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
    parts.append(_label(RIGHT + 10, UP_TOP + 10, "falls", paint=("fall", "fill")))
    parts.append(_label(RIGHT + 10, UP_BOTTOM, "stays up", paint=("learned", "fill")))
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
