"""Chapter 2.7's test bodies on the page: for each body training never drew, how many
held-out starts each seed's gait keeps upright and how far it walks, before
randomization (chapter 2.5's seeds) and after (this chapter's).

`transfer.py` beside this module measures `transfer.json` (format
`zero2robot-transfer/1`, common/formats/transfer.py) into this chapter's run folder;
the builder knows the figure only through the chapter-figure interface below
(docs/authoring.md, "A figure of your own chapter"). The file is checked (each problem
at its line, code `transfer-malformed`) and dated against the six actors and the env
files it measured (`transfer-stale`). The poster reads with JS off: a row per test
body, a dot per seed for each arm, the arm's mean as a bar, on two scales side by side
(starts that stay up, and mean distance). `curves_page.py` draws the same file's
per-parameter curves.
"""

from __future__ import annotations

from html import escape
from pathlib import Path

from build_site.svg import n, shell
from build_site.tables import Table, mean_and_spread
from build_site.values import format_kind
from common.diagnostics import Diagnostics
from common.formats import kinds
from common.formats import transfer as transfer_format
from common.formats.transfer import ARMS

NAME = "transfer"
"""`::: figure transfer`, `::: table transfer`, and the value `transfer`."""
FILE = transfer_format.FILE
MAKE = "transfer.py"
KINDS = transfer_format.KINDS
ARM_TITLES = {"before": "chapter 2.5 (torso mass only)", "after": "randomized (2.7)"}
"""How the page names each arm."""


def load(
    path: Path, text: str, diags: Diagnostics, actor_sha256: str | None
) -> dict | None:
    """The measurements in `text`, checked (`transfer-malformed`) and dated
    (`transfer-stale`); None when they cannot be drawn. The file names its own six
    actors, so `actor_sha256` (a seed run's) is not needed."""
    return transfer_format.load_checked(path, text, diags)


def metres(v: float) -> str:
    return format_kind(kinds.METRES, v)


# -- the poster ------------------------------------------------------------------------

LABEL_W, PLOT_W, GAP = 104.0, 104.0, 20.0
ROW_H, SUB_H, TOP_H, LEGEND_H = 40.0, 15.0, 64.0, 44.0
WIDTH = LABEL_W + 2 * PLOT_W + GAP + 8
WIDEST = 1.6
"""At most this many CSS px per SVG unit: drawn for a phone's column, it would blow up
in a wide one."""
STYLE = (
    "<style>"
    "#transfer-svg text{font-size:12px;fill:var(--z2r-fg,currentColor)}"
    "#transfer-svg .muted{fill:var(--z2r-muted,currentColor)}"
    "#transfer-svg .axis{stroke:var(--z2r-grid,currentColor);stroke-width:1}"
    "#transfer-svg .before{fill:var(--z2r-before,currentColor);"
    "stroke:var(--z2r-before,currentColor)}"
    "#transfer-svg .after{fill:var(--z2r-learned,currentColor);"
    "stroke:var(--z2r-learned,currentColor)}"
    "#transfer-svg circle{fill-opacity:.35;stroke-width:1.5}"
    "#transfer-svg rect.mean{stroke:none}"
    "#transfer-svg text.head{font-weight:600}"
    "</style>"
)


def distance_axis(data: dict) -> tuple[float, float]:
    """The distance scale: from the lowest seed mean (or 0) to the highest."""
    means = [
        m["forward_distance"]["mean"]
        for seeds in data["arms"].values()
        for s in seeds
        for m in s["test_bodies"].values()
    ]
    return min(0.0, min(means)), max(1.0, max(means))


def _marks(x0: float, y: float, values: list[float], lo: float, hi: float, arm: str):
    """One arm's seeds as dots along a scale, their mean as a thin bar from zero."""

    def x(v: float) -> float:
        return x0 + PLOT_W * (v - lo) / (hi - lo)

    mean = sum(values) / len(values)
    zero = x(max(lo, 0.0))
    parts = [
        f'<rect class="mean {arm}" x="{n(min(zero, x(mean)))}" y="{n(y - 2)}" '
        f'width="{n(abs(x(mean) - zero))}" height="4"/>'
    ]
    parts += [
        f'<circle class="{arm}" cx="{n(x(v))}" cy="{n(y)}" r="4.5"/>' for v in values
    ]
    return "".join(parts)


def svg(data: dict) -> str:
    """A row per test body; in it a line per arm, each seed a dot, on two scales."""
    k, lo, hi = data["episodes"], *distance_axis(data)
    x_up, x_dist = LABEL_W, LABEL_W + PLOT_W + GAP
    parts = [
        STYLE,
        f'<text x="{n(x_up)}" y="16" class="head">stay up, of {k}</text>',
        f'<text x="{n(x_dist)}" y="16" class="head">mean distance</text>',
    ]
    for arm, dy in zip(ARMS, (0, 16)):
        parts.append(
            f'<circle class="{arm}" cx="6" cy="{n(34 + dy)}" r="4.5"/>'
            f'<text x="16" y="{n(38 + dy)}">{escape(ARM_TITLES[arm])}</text>'
        )
    y_axis_top = TOP_H - 4
    bodies = list(data["test_bodies"].items())
    bottom = TOP_H + ROW_H * len(bodies)
    for x0, ticks in (
        (x_up, [(0.0, "0"), (1.0, str(k))]),
        (x_dist, [((0.0 - lo) / (hi - lo), "0"), (1.0, metres(hi))]),
    ):
        for frac, label in ticks:
            x = x0 + PLOT_W * frac
            anchor = "end" if frac == 1.0 else "middle"  # the right end stays inside
            parts.append(
                f'<line class="axis" x1="{n(x)}" x2="{n(x)}" y1="{n(y_axis_top)}" '
                f'y2="{n(bottom)}"/><text x="{n(x)}" y="{n(bottom + 14)}" '
                f'text-anchor="{anchor}" class="muted">{escape(label)}</text>'
            )
    parts.append(
        f'<text x="0" y="{n(bottom + 32)}" class="muted">a dot per seed; the bar, '
        "their mean</text>"
    )
    for i, (name, body) in enumerate(bodies):
        y0 = TOP_H + ROW_H * i
        parts.append(
            f'<g class="transfer-body" data-body="{escape(name)}">'
            f'<text x="0" y="{n(y0 + ROW_H / 2 + 4)}">{escape(body["label"])}</text>'
        )
        for j, arm in enumerate(ARMS):
            seeds = data["arms"][arm]
            y = y0 + 6 + SUB_H * (j + 0.5)
            ups = [s["test_bodies"][name]["stays_up"] for s in seeds]
            dists = [s["test_bodies"][name]["forward_distance"]["mean"] for s in seeds]
            parts.append(_marks(x_up, y, ups, 0.0, float(k), arm))
            parts.append(_marks(x_dist, y, dists, lo, hi, arm))
        parts.append("</g>")
    height = bottom + LEGEND_H - 6
    return shell(
        "transfer-svg",
        WIDTH,
        height,
        "Test bodies: staying up and distance, before and after randomization",
        _desc(data),
        "".join(parts),
        smallest_text=12.0,
        widest=WIDEST,
    )


def _desc(data: dict) -> str:
    """Every dot of the poster, in words."""
    k = data["episodes"]
    rows = []
    for name, body in data["test_bodies"].items():
        arms = []
        for arm in ARMS:
            cells = ", ".join(
                f"seed {s['seed']} {s['test_bodies'][name]['stays_up']} up "
                f"{metres(s['test_bodies'][name]['forward_distance']['mean'])}"
                for s in data["arms"][arm]
            )
            arms.append(f"{ARM_TITLES[arm]}: {cells}")
        rows.append(f"{body['label']}: " + "; ".join(arms))
    return (
        f"For each test body, each seed's gait over {k} held-out starts: how many "
        f"stay up and their mean forward distance. " + ". ".join(rows) + "."
    )


# -- the table -------------------------------------------------------------------------


def table(data: dict) -> Table:
    """A row per test body and seed, the two arms of that seed side by side, so each
    row reads as before against after."""
    k = data["episodes"]
    rows = []
    for name, body in data["test_bodies"].items():
        for before, after in zip(*(data["arms"][arm] for arm in ARMS), strict=True):
            pair = [before["test_bodies"][name], after["test_bodies"][name]]
            walked = [m["forward_distance"] for m in pair]
            rows.append(
                [
                    body["label"],
                    str(after["seed"]),
                    *(f"{m['stays_up']}\u00a0of\u00a0{m['episodes']}" for m in pair),
                    *(
                        mean_and_spread(kinds.METRES, d["mean"], d["sd"])
                        for d in walked
                    ),
                ]
            )
    return Table(
        f"Test bodies, {k} held-out starts per seed: how many stay up and how far "
        "they walk (mean ± sd), each seed before and after randomization",
        [
            "body",
            "seed",
            *(f"stay up, {ARM_TITLES[arm]}" for arm in ARMS),
            *(f"distance, {ARM_TITLES[arm]}" for arm in ARMS),
        ],
        rows,
        [False, True, True, True, True, True],
    )
