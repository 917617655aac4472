"""The two posters drawn as plain SVG: the baselines bars and the gait-phase strip.

Both are data laid out by hand (no plotting library): a few rectangles and labels whose
numbers are formatted by values.FORMATS, the same as in the prose. No colour is baked
in: each mark has a class that style.css paints with the --z2r- palette (light and
dark), and `currentColor` as the fallback.
"""

from __future__ import annotations

from dataclasses import dataclass
from html import escape

from common.envs import Robot
from common.formats import kinds
from common.outcome import Outcome

from .svg import attrs, n, narrowest_px, shell, wide_or_narrow
from .values import format_kind

# -- baselines -------------------------------------------------------------------------

BAR_H = 16.0


@dataclass(frozen=True)
class BarsLayout:
    """Where one drawing of the baselines poster puts a policy's row, in SVG units."""

    bar_x: float
    """SVG x where the bars' scale starts."""
    bar_w: float
    """SVG units the scale spans, from the lowest start to the highest."""
    width: float
    row_h: float
    stacked: bool
    """Name and mean on a line over the bar, the note under it (a phone's column);
    else the name left of the bar, mean and note right of it."""


WIDE_BARS = BarsLayout(bar_x=78.0, bar_w=300.0, width=628.0, row_h=44.0, stacked=False)
NARROW_BARS = BarsLayout(bar_x=6.0, bar_w=308.0, width=320.0, row_h=64.0, stacked=True)
BAR_TOP = 18.0
"""SVG y of the first row, under the zero line's label."""


def baselines_svg(
    final: dict, baselines: dict, robot: Robot, episode_seconds: float
) -> str:
    """Per policy (the robot's baselines in its page's order, then the learned one),
    its mean measure over the held-out starts as a bar from a zero line, every start as
    a dot on it (a fall drawn hollow), and beside it the mean return and how many starts
    stayed up: the spread is part of the result. A task that cannot end early
    (`Outcome.terminates` False) says nothing of falls or staying up: every start
    would stay up. Drawn twice, WIDE_BARS and NARROW_BARS: the page shows the one its
    column holds."""
    outcome, measure = robot.outcome, robot.outcome.measure
    rows = [(b.name, baselines[b.name]) for b in robot.page.baselines]
    rows.append(("learned", final))
    desc = "; ".join(
        ", ".join(
            [
                f"{name}: mean {format_kind(outcome.kind, agg[measure]['mean'])}",
                "mean return "
                f"{format_kind(kinds.RETURN, agg['episode_return']['mean'])}",
                *_stays_up(agg, outcome),
            ]
        )
        for name, agg in rows
    )
    episodes = final["episodes"]
    title = (
        f"{outcome.noun.capitalize()} of each policy over {episodes} held-out "
        f"{episode_seconds:g} s episodes"
    )
    desc = (
        f"Bars of mean {outcome.noun} from {robot.page.bars_from}, one dot per "
        f"held-out start{' (hollow: it fell)' if outcome.terminates else ''}. "
        f"{desc}."
    )

    def drawing(lay: BarsLayout) -> str:
        body, height = _bars(rows, robot, lay)
        return shell("baselines-svg", lay.width, height, title, desc, body)

    return wide_or_narrow(
        drawing(WIDE_BARS), drawing(NARROW_BARS), narrowest_px(WIDE_BARS.width)
    )


def _bars(rows: list[tuple[str, dict]], robot: Robot, lay: BarsLayout):
    """The rows of one drawing, and its height."""
    outcome, measure = robot.outcome, robot.outcome.measure
    every = [s[measure] for _, agg in rows for s in agg["per_start"]]
    lo, hi = min(0.0, *every), max(0.0, *every)
    span = (hi - lo) or 1.0
    x_of = lambda d: lay.bar_x + (d - lo) / span * lay.bar_w  # noqa: E731
    zero = x_of(0.0)
    height = BAR_TOP + lay.row_h * len(rows) + 8
    parts = [
        f'<text class="axis-note" x="{n(zero)}" y="12" '
        f'text-anchor="{"start" if lay.stacked else "middle"}">'
        f"0 {escape(outcome.unit)}</text>"
    ]
    for i, (name, agg) in enumerate(rows):
        top = BAR_TOP + i * lay.row_h
        y = top + 20 if lay.stacked else top  # the bar's top
        mean = agg[measure]["mean"]
        scripted = " bar-scripted" if name == robot.page.scripted else ""
        x0, x1 = sorted((zero, x_of(mean)))
        dots = "".join(
            f'<circle class="start {"fell" if s["terminated"] else "up"}" '
            f'cx="{n(x_of(s[measure]))}" cy="{n(y + BAR_H / 2)}" r="2.6"/>'
            for s in agg["per_start"]
        )
        note = " · ".join(
            [
                f"return {format_kind(kinds.RETURN, agg['episode_return']['mean'])}",
                *_stays_up(agg, outcome),
            ]
        )
        value = f"{escape(format_kind(outcome.kind, mean))} mean"
        if lay.stacked:  # name and mean over the bar, the note under it
            label = (
                f'<text class="bar-label" x="0" y="{n(top + 13)}">{escape(name)}</text>'
            )
            said = (
                f'<text class="bar-value" x="{n(lay.width - 2)}" y="{n(top + 13)}" '
                f'text-anchor="end">{value}</text>'
                f'<text class="bar-note" x="0" y="{n(y + BAR_H + 14)}">'
                f"{escape(note)}</text>"
            )
            axis = (
                f'<line class="axis" x1="{n(zero)}" y1="{n(y - 3)}" x2="{n(zero)}" '
                f'y2="{n(y + BAR_H + 3)}" stroke="currentColor"/>'
            )
        else:  # the name left of the bar, mean and note right of it
            label = (
                f'<text class="bar-label" x="{n(lay.bar_x - 8)}" '
                f'y="{n(y + BAR_H - 3)}" text-anchor="end">{escape(name)}</text>'
            )
            right = n(lay.bar_x + lay.bar_w + 10)
            said = (
                f'<text class="bar-value" x="{right}" y="{n(y + BAR_H - 3)}">'
                f"{value}</text>"
                f'<text class="bar-note" x="{right}" y="{n(y + BAR_H + 13)}">'
                f"{escape(note)}</text>"
            )
            axis = ""
        parts.append(
            f'<g class="bar-row bar-{name}" {attrs(data_policy=name)}>{label}'
            f'<rect class="bar bar-{name}{scripted}" x="{n(x0)}" y="{n(y)}" '
            f'width="{n(max(x1 - x0, 1.0))}" height="{n(BAR_H)}" '
            f'fill="currentColor"/>{dots}{said}{axis}</g>'
        )
    if not lay.stacked:  # one zero line through every row
        parts.append(
            f'<line class="axis" x1="{n(zero)}" y1="16" x2="{n(zero)}" '
            f'y2="{n(height - 6)}" stroke="currentColor"/>'
        )
    return "\n".join(parts), height


def _stays_up(agg: dict, outcome: Outcome) -> list[str]:
    """["stays up 12 of 20"] for a task whose episodes can end early, else []."""
    if not outcome.terminates:
        return []
    return [f"stays up {agg['stays_up']} of {agg['episodes']}"]


# -- gait phases -----------------------------------------------------------------------

GAIT_LABEL_W, GAIT_W, GAIT_ROW_H, GAIT_GAP = 34.0, 600.0, 14.0, 6.0
NARROW_GAIT_W = 270.0
"""The strip's width in the drawing for a phone's column."""
GAIT_RIGHT = 14.0
"""SVG units right of the strip, for half its last tick's label."""


def stance_runs(contacts: list[bool]) -> list[tuple[int, int]]:
    """[start, stop) step ranges in which a foot is on the ground."""
    runs, start = [], None
    for t, down in enumerate(contacts + [False]):
        if down and start is None:
            start = t
        elif not down and start is not None:
            runs.append((start, t))
            start = None
    return runs


def gait_svg(
    foot_contact: list[list[bool]], feet: list[str], control_period: float
) -> str:
    """One row per foot over the hero episode: stance (foot down) filled, swing left
    empty. Drawn twice, GAIT_W and NARROW_GAIT_W wide: the page shows the one its
    column holds."""
    args = (foot_contact, feet, control_period)
    return wide_or_narrow(
        _gait_drawing(*args, GAIT_W),
        _gait_drawing(*args, NARROW_GAIT_W),
        narrowest_px(GAIT_LABEL_W + GAIT_W + GAIT_RIGHT),
    )


def _gait_drawing(
    foot_contact: list[list[bool]], feet: list[str], control_period: float, span: float
) -> str:
    """One drawing of the gait poster, its strip `span` SVG units wide."""
    steps = len(foot_contact)
    w = span / steps
    top, parts, shares = 4.0, [], []
    for row, foot in enumerate(feet):
        y = top + row * (GAIT_ROW_H + GAIT_GAP)
        column = [bool(c[row]) for c in foot_contact]
        shares.append(f"{foot} {100 * sum(column) / steps:.0f}%")
        # every stance stretch of the foot as one path of boxes: a few characters each
        boxes = "".join(
            f"M{n(GAIT_LABEL_W + a * w)} {n(y)}h{n((b - a) * w)}v{n(GAIT_ROW_H)}"
            f"h{n(-(b - a) * w)}z"
            for a, b in stance_runs(column)
        )
        rects = (
            f'<path class="stance" d="{boxes}" fill="currentColor"/>' if boxes else ""
        )
        parts.append(
            f'<g id="gait-row-{escape(foot)}" class="gait-row" {attrs(data_foot=foot)}>'
            f'<text class="gait-label" x="{n(GAIT_LABEL_W - 6)}" '
            f'y="{n(y + GAIT_ROW_H - 3)}" '
            f'text-anchor="end">{escape(foot)}</text>'
            f'<rect class="swing" x="{n(GAIT_LABEL_W)}" y="{n(y)}" width="{n(span)}" '
            f'height="{n(GAIT_ROW_H)}" '
            f'fill="none" stroke="currentColor"/>{rects}</g>'
        )
    axis_y = top + len(feet) * (GAIT_ROW_H + GAIT_GAP) + 4
    seconds = steps * control_period
    tick_every = 1.0 if seconds <= 6 else 2.0
    ticks, s = [], 0.0
    while s <= seconds + 1e-9:
        x = GAIT_LABEL_W + s / control_period * w
        ticks.append(
            f'<line x1="{n(x)}" y1="{n(axis_y - 3)}" x2="{n(x)}" y2="{n(axis_y + 2)}" '
            'stroke="currentColor"/>'
            f'<text class="tick" x="{n(x)}" y="{n(axis_y + 13)}" '
            f'text-anchor="middle">{s:g} s</text>'
        )
        s += tick_every
    parts.append(f'<g class="gait-axis">{"".join(ticks)}</g>')
    height = axis_y + 18
    title = "Gait phases of the hero episode: which feet are on the ground"
    desc = (
        f"Four rows, {', '.join(feet)}, over {steps:,} control steps ({seconds:g} s); "
        "a filled stretch is "
        "stance (foot on the ground), an empty one swing. Share of steps in stance: "
        f"{', '.join(shares)}."
    )
    return shell(
        "gait-svg",
        GAIT_LABEL_W + span + GAIT_RIGHT,
        height,
        title,
        desc,
        '<g id="gait-strip" '
        f"{attrs(data_steps=steps, data_x0=n(GAIT_LABEL_W), data_step_width=repr(w))}>"
        + "\n".join(parts)
        + "</g>",
    )
