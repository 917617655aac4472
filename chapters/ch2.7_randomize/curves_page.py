"""Chapter 2.7's robustness curves on the page: one parameter of the body swept at a
time, the others nominal, and how many held-out starts stay up and how far they walk,
for every seed of both arms, with the range training drew that parameter from shaded.

The same `transfer.json` as `transfer_page.py` draws (format `zero2robot-transfer/1`,
measured by `transfer.py`), checked and dated the same way (common/formats/transfer.py
`load_checked`). The poster reads with JS off: a row per parameter, the share of
starts that stay up on the left, the mean distance on the right; a thin line per seed,
a thick one for each arm's mean over its seeds.
"""

from __future__ import annotations

from html import escape
from pathlib import Path

from build_site.svg import n, shell
from build_site.tables import Table
from build_site.values import format_kind
from common.diagnostics import Diagnostics
from common.formats import kinds
from common.formats import transfer as transfer_format
from common.formats.transfer import ARMS, PARAMETER_KINDS

NAME = "transfer-curves"
"""`::: figure transfer-curves` and `::: table transfer-curves`."""
FILE = transfer_format.FILE
MAKE = "transfer.py"
KINDS = transfer_format.KINDS
ARM_TITLES = {"before": "chapter 2.5", "after": "randomized"}
AXIS_TITLES = {
    "friction": "floor friction",
    "mass_scale": "torso mass",
    "strength": "motor strength",
    "latency": "latency (control steps)",
    "shove": "shove",
}


def load(
    path: Path, text: str, diags: Diagnostics, actor_sha256: str | None
) -> dict | None:
    """As transfer_page.py's: the file names its own actors."""
    return transfer_format.load_checked(path, text, diags)


def value_text(name: str, v: float) -> str:
    return format_kind(PARAMETER_KINDS[name], v)


# -- the poster ------------------------------------------------------------------------

LEFT, PLOT_W, PLOT_H, GAP = 40.0, 132.0, 84.0, 24.0
ROW_H, TOP_H = PLOT_H + 52.0, 58.0
WIDTH = LEFT + 2 * PLOT_W + GAP + 10
WIDEST = 1.6
STYLE = (
    "<style>"
    "#curves-svg text{font-size:12px;fill:var(--z2r-fg,currentColor)}"
    "#curves-svg .muted{fill:var(--z2r-muted,currentColor)}"
    "#curves-svg .frame{fill:none;stroke:var(--z2r-grid,currentColor)}"
    "#curves-svg .trained{fill:var(--z2r-grid,currentColor);fill-opacity:.55}"
    "#curves-svg polyline{fill:none;stroke-linejoin:round}"
    "#curves-svg .before{stroke:var(--z2r-before,currentColor)}"
    "#curves-svg .after{stroke:var(--z2r-learned,currentColor)}"
    "#curves-svg .seed{stroke-width:1;stroke-opacity:.55}"
    "#curves-svg .mean{stroke-width:2.5}"
    "#curves-svg text.head{font-weight:600}"
    "</style>"
)


def _metric(m: dict, which: str) -> float:
    return m["stays_up_frac"] if which == "up" else m["forward_distance"]["mean"]


def distance_range(data: dict) -> tuple[float, float]:
    means = [
        m["forward_distance"]["mean"]
        for seeds in data["arms"].values()
        for s in seeds
        for ms in s["curves"].values()
        for m in ms
    ]
    return min(0.0, min(means)), max(1.0, max(means))


def _panel(data: dict, name: str, which: str, x0: float, y0: float, lo, hi) -> str:
    values = data["parameters"][name]
    v_lo, v_hi = values[0], values[-1]

    def x(v: float) -> float:
        return x0 + PLOT_W * (v - v_lo) / ((v_hi - v_lo) or 1.0)

    def y(v: float) -> float:
        return y0 + PLOT_H * (1 - (v - lo) / ((hi - lo) or 1.0))

    t_lo, t_hi = data["training_ranges"][name]
    t_lo, t_hi = max(t_lo, v_lo), min(t_hi, v_hi)
    parts = []
    if t_hi > t_lo:
        parts.append(
            f'<rect class="trained" x="{n(x(t_lo))}" y="{n(y0)}" '
            f'width="{n(x(t_hi) - x(t_lo))}" height="{n(PLOT_H)}"/>'
        )
    elif t_hi == t_lo:
        parts.append(
            f'<rect class="trained" x="{n(x(t_lo) - 1.5)}" y="{n(y0)}" width="3" '
            f'height="{n(PLOT_H)}"/>'
        )
    parts.append(
        f'<rect class="frame" x="{n(x0)}" y="{n(y0)}" width="{n(PLOT_W)}" '
        f'height="{n(PLOT_H)}"/>'
    )
    for arm in ARMS:
        seeds = data["arms"][arm]
        lines = [[_metric(m, which) for m in s["curves"][name]] for s in seeds]
        for line in lines:
            parts.append(_polyline(f"{arm} seed", values, line, x, y))
        mean = [sum(col) / len(col) for col in zip(*lines)]
        parts.append(_polyline(f"{arm} mean", values, mean, x, y))
    # the ends of the axis and the nominal value, the ends' labels kept inside it
    ticks = {v_lo: "start", v_hi: "end"}
    if min(abs(x(data["nominal"][name]) - x(v)) for v in (v_lo, v_hi)) > 48:
        ticks[data["nominal"][name]] = "middle"  # unless it would overlap an end's
    for v, anchor in ticks.items():
        parts.append(
            f'<text x="{n(x(v))}" y="{n(y0 + PLOT_H + 14)}" text-anchor="{anchor}" '
            f'class="muted">{escape(value_text(name, v))}</text>'
        )
    if which == "up":
        parts.append(
            f'<text x="{n(x0 - 4)}" y="{n(y0 + 10)}" text-anchor="end" '
            f'class="muted">100%</text><text x="{n(x0 - 4)}" y="{n(y0 + PLOT_H)}" '
            'text-anchor="end" class="muted">0</text>'
        )
    else:  # the scale's top, inside the frame
        parts.append(
            f'<text x="{n(x0 + 4)}" y="{n(y0 + 13)}" class="muted">'
            f"{escape(format_kind(kinds.METRES, hi))}</text>"
        )
    return "".join(parts)


def _polyline(cls: str, xs, ys, x, y) -> str:
    points = " ".join(f"{n(x(a))},{n(y(b))}" for a, b in zip(xs, ys))
    return f'<polyline class="{cls}" points="{points}"/>'


def svg(data: dict) -> str:
    """A row per parameter: stays-up share left, mean distance right."""
    lo, hi = distance_range(data)
    x_up, x_dist = LEFT, LEFT + PLOT_W + GAP
    parts = [
        STYLE,
        f'<text x="{n(x_up)}" y="14" class="head">stay up</text>',
        f'<text x="{n(x_dist)}" y="14" class="head">mean distance</text>',
    ]
    for i, arm in enumerate(ARMS):
        lx = 4 + i * 130
        parts.append(
            f'<polyline class="{arm} mean" points="{n(lx)},32 {n(lx + 22)},32"/>'
            f'<text x="{n(lx + 28)}" y="36">{ARM_TITLES[arm]}</text>'
        )
    parts.append(
        '<rect class="trained" x="4" y="44" width="22" height="10"/>'
        '<text x="32" y="54">what training drew (2.7); thin: each seed</text>'
    )
    for i, name in enumerate(data["parameters"]):
        y0 = TOP_H + 16 + ROW_H * i
        parts.append(
            f'<g class="curve-row" data-parameter="{name}">'
            f'<text x="4" y="{n(y0 - 6)}" class="head">'
            f"{escape(AXIS_TITLES[name])}</text>"
            + _panel(data, name, "up", x_up, y0, 0.0, 1.0)
            + _panel(data, name, "distance", x_dist, y0, lo, hi)
            + "</g>"
        )
    height = TOP_H + 16 + ROW_H * len(data["parameters"]) - 20
    return shell(
        "curves-svg",
        WIDTH,
        height,
        "Robustness curves: one body parameter at a time, before and after "
        "randomization",
        _desc(data),
        "".join(parts),
        smallest_text=12.0,
        widest=WIDEST,
    )


def _desc(data: dict) -> str:
    rows = []
    for name, values in data["parameters"].items():
        t_lo, t_hi = data["training_ranges"][name]
        arms = []
        for arm in ARMS:
            seeds = data["arms"][arm]
            points = ", ".join(
                f"{value_text(name, v)} "
                f"{sum(s['curves'][name][j]['stays_up'] for s in seeds)} of "
                f"{sum(s['curves'][name][j]['episodes'] for s in seeds)} up"
                for j, v in enumerate(values)
            )
            arms.append(f"{ARM_TITLES[arm]}, pooled over seeds: {points}")
        rows.append(
            f"{AXIS_TITLES[name]} (training drew {value_text(name, t_lo)} to "
            f"{value_text(name, t_hi)}): " + "; ".join(arms)
        )
    return (
        "For each body parameter, swept with the others nominal, the share of "
        "held-out starts that stay up and their mean distance, per seed and per arm. "
        + ". ".join(rows)
        + "."
    )


# -- the table -------------------------------------------------------------------------


def table(data: dict) -> Table:
    """A row per point of a curve, the two arms side by side, so each row reads as
    before against after; counts and distances pooled over each arm's seeds."""
    rows = []
    for name, values in data["parameters"].items():
        for j, v in enumerate(values):
            ups, dists = [], []
            for arm in ARMS:
                ms = [s["curves"][name][j] for s in data["arms"][arm]]
                up = sum(m["stays_up"] for m in ms)
                total = sum(m["episodes"] for m in ms)
                ups.append(f"{up}\u00a0of\u00a0{total}")
                dist = sum(m["forward_distance"]["mean"] for m in ms) / len(ms)
                dists.append(format_kind(kinds.METRES, dist).replace(" ", "\u00a0"))
            rows.append([AXIS_TITLES[name], value_text(name, v), *ups, *dists])
    return Table(
        "Robustness curves, pooled over each arm's seeds: one parameter changed, "
        "the others nominal; distance is the mean of the seeds' means",
        [
            "parameter",
            "value",
            *(f"stay up, {ARM_TITLES[arm]}" for arm in ARMS),
            *(f"distance, {ARM_TITLES[arm]}" for arm in ARMS),
        ],
        rows,
        [False, True, True, True, True, True],
    )
