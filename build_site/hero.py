"""The hero filmstrip: the robot side-on at several moments of the hero episode.

Drawn from the env's own geometry, not a cartoon: the MJCF is loaded with MuJoCo, each
chosen recorded qpos is put through `mj_kinematics`, and every geom is drawn where
MuJoCo places it (`geom_xpos`, `geom_xmat`, `geom_size`): a capsule as a round-capped
line as thick as its diameter, a sphere as a circle. The view is the world x–z plane
seen from -y, so far-side (+y) legs are drawn first and lighter. What differs by
robot is data of its row in common/envs/__init__.py (RobotPage): the colour of each
geom kind, and whether it travels (the moments where MuJoCo puts them along a ruler,
the progress bar to the distance covered) or stays put (the moments side by side, the
readout its Outcome's measure).

World to SVG, stated on the `<svg>` as data attributes for the browser player:

    svg_x = (x - data-world-x0) * data-scale
    svg_y = (data-world-z0 - z) * data-scale

equivalently `svg_x = data-origin-x + data-scale * x`,
`svg_y = data-origin-y - data-scale * z`.

Stable ids: the first moment's body is `<g id="hero-body">` with one element per geom,
`id="hero-geom-<geom name>"`; later moments are ghost copies (`data-frame="<step>"`, no
ids). The ground (the floor plane's height) and, for a robot that travels, its
distance ticks are `<g id="hero-ground">`; then the progress bar `<rect
id="hero-progress">` runs from the start x to the travelling body's x at the end of
the episode, and `<text id="hero-distance">` reads the distance travelled (for a robot
that stays put it reads the hero episode's measure, and there is no bar).

The filmstrip is drawn twice (svg.wide_or_narrow): the wide drawing above, the player's
frame 0, and one for a phone's column (_phone_filmstrip), which a page without JS shows
where the wide one would scroll sideways; the player removes it.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from html import escape
from pathlib import Path

import numpy as np

from common.envs import Robot, robot_for_spec
from common.formats import kinds

from .svg import attrs, n, narrowest_px, shell, wide_or_narrow
from .values import format_kind

SCALE = 200.0
"""SVG units per metre."""
MOMENTS = 6
"""How many moments the filmstrip shows, evenly spaced in time from reset to the last
step."""
TICK = 0.25
"""Metres between ground ticks; every second tick is labelled."""
MARGIN = 0.08
"""Metres of air around the drawing."""
BELOW = 0.32
"""Metres of room under the ground line for tick labels and the progress bar."""
READOUT_W = 70.0
"""SVG units of room right of the drawing for the distance readout."""
GAP = 0.12
"""Metres between two moments laid side by side (a robot that stays put)."""

_CAPSULE, _SPHERE, _CYLINDER = (
    3,
    2,
    5,
)  # mujoco.mjtGeom values, checked against the enum below


def moments(steps: int, count: int = MOMENTS) -> list[int]:
    """Evenly spaced qpos rows 0..steps (row 0 is the state after reset)."""
    return sorted({round(i * steps / (count - 1)) for i in range(count)})


def _geom_kind(name: str) -> str:
    """`thigh`, `shin`, `foot` or `torso`: the CSS class a geom is painted with."""
    return name.split("_")[-1] if "_" in name else name


def pose_geoms(model, data, qpos) -> list[dict]:
    """Every drawable geom at `qpos`: name, type, world centre, axis end points and
    radius."""
    import mujoco

    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    out = []
    for g in range(model.ngeom):
        kind = int(model.geom_type[g])
        if kind == int(mujoco.mjtGeom.mjGEOM_PLANE):
            continue
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
        pos = data.geom_xpos[g].copy()
        size = model.geom_size[g]
        if kind in (_CAPSULE, _CYLINDER):
            axis = data.geom_xmat[g].reshape(3, 3)[:, 2]
            out.append(
                {
                    "name": name,
                    "kind": kind,
                    "pos": pos,
                    "a": pos - axis * size[1],
                    "b": pos + axis * size[1],
                    "r": float(size[0]),
                }
            )
        elif kind == _SPHERE:
            out.append({"name": name, "kind": kind, "pos": pos, "r": float(size[0])})
        else:
            raise ValueError(
                f"geom {name!r} has type {mujoco.mjtGeom(kind).name}, which the "
                "filmstrip cannot draw "
                f"(capsules, cylinders and spheres only)"
            )
    return out


class _Map:
    """World (x, z) in metres to SVG units, `scale` units per metre."""

    def __init__(self, x0: float, z0: float, scale: float = SCALE):
        self.x0, self.z0, self.scale = x0, z0, scale

    def x(self, x: float) -> float:
        return (x - self.x0) * self.scale

    def y(self, z: float) -> float:
        return (self.z0 - z) * self.scale


def geom_style(
    poster_id: str, robot: Robot, widths: dict[str, float] | None = None
) -> str:
    """The `<style>` a poster's geoms are painted by (scoped to the poster), so each
    geom element carries only its class and geometry: the snapshots poster draws
    hundreds. Each geom kind's colour is the robot's (`RobotPage.paint`), a site
    custom property so the body reads on either background, currentColor where the
    page defines none. `widths` (geom kind -> stroke width) moves the line widths here
    too."""
    scope = f"#{poster_id}"
    rules = [
        f"{scope} line.geom{{stroke-linecap:round}}",
        f"{scope} .geom.far{{opacity:.6}}",
    ]
    for kind, prop in robot.page.paint:
        rules.append(
            f"{scope} line.geom-{kind}{{stroke:var({prop},currentColor)}}"
            f"{scope} circle.geom-{kind}{{fill:var({prop},currentColor)}}"
        )
    for kind, width in (widths or {}).items():
        rules.append(f"{scope} line.geom-{kind}{{stroke-width:{n(width)}}}")
    return f"<style>{''.join(rules)}</style>"


def line_widths(geoms: list[dict], m: _Map) -> dict[str, float]:
    """Each line geom kind's stroke width (every geom of a kind has the same radius)."""
    return {_geom_kind(g["name"]): 2 * g["r"] * m.scale for g in geoms if "a" in g}


def _draw_geom(
    g: dict, m: _Map, with_id: bool, far: bool, inline_width: bool = True
) -> str:
    kind = _geom_kind(g["name"])
    cls = f"geom geom-{kind} {'far' if far else 'near'}"
    head = attrs(id=f"hero-geom-{g['name']}" if with_id else None, class_=cls)
    if "a" in g:
        (ax, _, az), (bx, _, bz) = g["a"], g["b"]
        cap = "" if g["kind"] == _CAPSULE else ' stroke-linecap="butt"'
        width = f' stroke-width="{n(2 * g["r"] * m.scale)}"' if inline_width else ""
        return (
            f'<line {head} x1="{n(m.x(ax))}" y1="{n(m.y(az))}" x2="{n(m.x(bx))}" '
            f'y2="{n(m.y(bz))}"{width}{cap}/>'
        )
    cx, _, cz = g["pos"]
    r = n(g["r"] * m.scale)
    return f'<circle {head} cx="{n(m.x(cx))}" cy="{n(m.y(cz))}" r="{r}"/>'


def _draw_body(
    geoms: list[dict], m: _Map, with_ids: bool, compact: bool = False
) -> str:
    """One pose of the body, far-side (+y) geoms first so the near side is on top.

    `compact` (the snapshots poster, hundreds of poses): the near side only, which a
    side-on view shows whole, and line widths left to the poster's style. Near and far
    are either side of the pose's own middle, not of the world's y = 0: a body that
    has drifted sideways still has both."""
    ys = [g["pos"][1] for g in geoms]
    middle = sum(ys) / len(ys)
    far = [y > middle + 0.25 * (max(ys) - min(ys)) + 1e-9 for y in ys]
    order = sorted(range(len(geoms)), key=lambda i: -geoms[i]["pos"][1])
    if compact:
        order = [i for i in order if not far[i]]
    drawn = (_draw_geom(geoms[i], m, with_ids, far[i], not compact) for i in order)
    return "".join(drawn)


def _extent(poses) -> tuple[float, float, float]:
    """(x min, x max, z max) in metres over the geoms of every pose, radii included."""
    xs = [
        c
        for gs in poses
        for g in gs
        for c in (g["pos"][0] - g["r"], g["pos"][0] + g["r"])
    ]
    zs = [g["pos"][2] + g["r"] for gs in poses for g in gs] + [
        g[p][2] + g["r"] for gs in poses for g in gs for p in ("a", "b") if p in g
    ]
    return min(xs), max(xs), max(zs)


def _reach(poses) -> tuple[float, float, float, float]:
    """(x min, x max, z min, z max) in metres over the geoms of every pose: a sphere's
    centre and a capsule's axis ends, each padded by its radius. Unlike _extent's x
    (each geom's centre), what a cell must hold: a tilted pole reaches sideways by
    its length, not its thickness."""
    ends = [
        (g[p][0], g[p][2], g["r"])
        for gs in poses
        for g in gs
        for p in ("pos", "a", "b")
        if p in g
    ]
    return (
        min(x - r for x, _, r in ends),
        max(x + r for x, _, r in ends),
        min(z - r for _, z, r in ends),
        max(z + r for _, z, r in ends),
    )


def ground_z(model) -> float:
    """World z of the floor: the first plane geom's height (0 where there is none)."""
    import mujoco

    planes = np.flatnonzero(model.geom_type == int(mujoco.mjtGeom.mjGEOM_PLANE))
    return float(model.geom_pos[planes[0], 2]) if len(planes) else 0.0


def _shifted(geoms: list[dict], dx: float) -> list[dict]:
    """The same pose moved `dx` metres along world x."""
    step = np.array([dx, 0.0, 0.0])
    return [
        {k: v + step if k in ("pos", "a", "b") else v for k, v in g.items()}
        for g in geoms
    ]


def slot(poses: list[list[dict]]) -> float:
    """Metres from one moment to the next when a robot that stays put has its moments
    laid side by side: the width all `poses` together cover, and a GAP."""
    lo, hi, _ = _extent(poses)
    return hi - lo + GAP


def side_by_side(poses: list[list[dict]], width: float) -> list[list[dict]]:
    """Pose k moved `width` metres right of pose k - 1 (the first stays where MuJoCo
    put it), so the moments read left to right."""
    return [_shifted(g, k * width) for k, g in enumerate(poses)]


def hero_svg(rollout: dict, mjcf_path: Path) -> str:
    """The filmstrip poster for a recorded rollout (format zero2robot-rollout/1)."""
    import mujoco

    assert (
        int(mujoco.mjtGeom.mjGEOM_CAPSULE) == _CAPSULE
        and int(mujoco.mjtGeom.mjGEOM_SPHERE) == _SPHERE
    )
    assert int(mujoco.mjtGeom.mjGEOM_CYLINDER) == _CYLINDER
    robot = robot_for_spec(rollout["spec"])
    travel = robot.page.travel
    model = mujoco.MjModel.from_xml_path(str(mjcf_path))
    data = mujoco.MjData(model)
    steps = rollout["steps"]
    frames = moments(steps)
    posed = [pose_geoms(model, data, rollout["qpos"][t]) for t in frames]
    if travel:  # each moment labelled over its highest geom
        poses = dict(zip(frames, posed))
        label_x = {
            t: max(g, key=lambda g: g["pos"][2])["pos"][0] for t, g in poses.items()
        }
    else:  # each moment labelled over the middle of its slot
        lo, hi, _ = _extent(posed)
        width = slot(posed)
        poses = dict(zip(frames, side_by_side(posed, width)))
        label_x = {t: (lo + hi) / 2 + k * width for k, t in enumerate(frames)}
    floor = ground_z(model)
    x_min, x_max, z_max = _extent(list(poses.values()))
    if travel:
        start_x, end_x = rollout[travel.trace][0], rollout[travel.trace][-1]
        x_lo, x_hi = (
            min(x_min, start_x, end_x) - MARGIN,
            max(x_max, start_x, end_x) + MARGIN,
        )
    else:  # every slot whole, so each label sits over the middle of its moment
        x_lo, x_hi = lo - MARGIN, lo + len(frames) * width - GAP + MARGIN
    z_top = z_max + MARGIN + 0.06  # room for the time labels
    m = _Map(x_lo, z_top)
    width = (x_hi - x_lo) * SCALE + READOUT_W
    height = (z_top - floor + BELOW) * SCALE

    widths = line_widths(poses[frames[0]], m)
    ticks_from = start_x if travel else None
    parts = [
        geom_style("hero-svg", robot, widths),
        _ground(m, x_lo, x_hi, floor, ticks_from),
    ]
    for t in reversed(frames):  # later ghosts first, so the solid first body is on top
        geoms = poses[t]
        first = t == frames[0]
        # the first body is the player's, every geom by id; the ghosts are background
        body = _draw_body(geoms, m, first, compact=not first)
        label = (
            f'<text class="frame-label" x="{n(m.x(label_x[t]))}" '
            f'y="{n(m.y(z_top - 0.05))}" '
            f'text-anchor="middle">{t * rollout["spec"]["control_period"]:g} s</text>'
        )
        if first:
            parts.append(
                '<g id="hero-body" class="hero-frame" '
                f'data-frame="{t}">{body}</g>{label}'
            )
        else:
            parts.append(  # the label outside the faded ghost, so it keeps its contrast
                f'<g class="hero-frame hero-ghost" data-frame="{t}" '
                f'opacity="0.45">{body}</g>{label}'
            )
    summary = rollout["summary"]
    outcome = robot.outcome
    if travel:
        distance = end_x - start_x
        gauge = Gauge(format_kind(kinds.METRES, distance), start_x, distance)
        parts.append(_progress(m, floor, start_x, end_x, distance))
        went = (
            f"Its {travel.body} travels {format_kind(kinds.METRES, distance)} in "
            f"{steps:,} control steps"
        )
    else:
        value = format_kind(outcome.kind, summary[outcome.measure])
        gauge = Gauge(f"{outcome.noun} {value}")
        parts.append(_readout(m, floor, x_lo, gauge.readout))
        went = f"Its {outcome.noun} is {value} of {steps:,} control steps"
    ending = (
        f" and it falls at step {summary['length']:,}"
        if summary["terminated"]
        else f" and it stays up for all {summary['length']:,} steps"
        if outcome.terminates  # a task that cannot end early: always all its steps
        else ""
    )
    period = rollout["spec"]["control_period"]
    times = ", ".join(f"{t * period:g}" for t in frames)
    laid = "" if travel else ", the moments side by side"
    desc = (
        f"The {robot.page.name} drawn side-on from its recorded joint angles at "
        f"{times} s{laid}. {went}{ending}."
    )
    data_attrs = {
        "world-x0": repr(float(x_lo)),
        "world-z0": repr(float(z_top)),
        "scale": repr(SCALE),
        "origin-x": repr(float(-x_lo * SCALE)),
        "origin-y": repr(float(z_top * SCALE)),
        **(
            {
                "start-x": repr(float(start_x)),
                "final-distance": repr(float(distance)),
            }
            if travel
            else {}
        ),
        "steps": steps,
        "frames": ",".join(map(str, frames)),
    }
    seconds = rollout["spec"]["episode_steps"] * period
    title = (
        f"The hero episode, side-on: the {robot.page.skill} over "
        f"{_seconds_in_words(seconds)}"
    )
    wide = shell(
        "hero-svg", width, height, title, desc, "\n".join(parts), data=data_attrs
    )
    labels = [f"{t * period:g} s" for t in frames]
    phone_h, phone = _phone_filmstrip(posed, frames, labels, robot, floor, gauge)
    narrow = shell(
        "hero-svg", PHONE_W, phone_h, title, desc, phone, widest=PHONE_WIDEST
    )
    return wide_or_narrow(wide, narrow, narrowest_px(width))


# -- the filmstrip drawn again for a phone's column -----------------------------------

PHONE_W = 320.0
"""SVG units across the filmstrip drawn for a phone's column: its CSS min-width, at
which its 11-unit text reads at 11 px."""
PHONE_WIDEST = 1.6
"""At most this many CSS px per SVG unit. A page without JS shows the phone's drawing
in any column narrower than the wide one (chapter 2.7's walk is about 900 units
wide, more than a laptop's column), where at the column's full width it would blow
up."""
PHONE_H = 480.0
"""SVG units down that it keeps under, drawing its moments smaller if need be."""
CELL_GAP = 12.0
"""SVG units between two moments of it, across and down."""
CELL_LABEL_H = 16.0
"""SVG units over a moment for its time."""
CELL_RULER_H = 24.0
"""SVG units under a travelling moment's ground for its ticks' labels."""
READOUT_H = 20.0
"""SVG units under the moments for the measure of a robot that stays put."""
GAUGE_H = 34.0
"""SVG units under the moments for a travelling robot's distance bar and ruler."""
GAUGE_STEPS = (0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0)
"""Metres between two labelled ticks of the distance ruler: the first that leaves
GAUGE_TICK_W between them."""
GAUGE_TICK_W = 48.0
"""SVG units at least between two labelled ticks of the ruler, so their labels (up to
"100 m") keep apart."""
READOUT_CHAR_W = 8.0
"""A generous width of one character of the readout's 13-px bold text, in SVG units."""


@dataclass(frozen=True)
class Gauge:
    """What a filmstrip says under its moments: the readout, and for a robot that
    travels where it started (world x, metres) and how far it went, drawn as a bar."""

    readout: str
    start_x: float | None = None
    distance: float | None = None


def phone_grid(
    count: int, cell_m: float, tall_m: float, per_row: float, footer: float
) -> tuple[int, float]:
    """(columns, SVG units per metre) of the phone's filmstrip: `count` moments in
    cells `cell_m` by `tall_m` metres, each cell `per_row` SVG units taller for its
    words, `footer` units under them all. The moments as large as fits PHONE_W across
    and PHONE_H down (never over SCALE, the wide drawing's); of layouts that draw them
    equally large, the one with fewest rows, then fewest columns (six as 3 + 3, not
    4 + 2), so no row is emptier than it must be."""

    def rows(cols: int) -> int:
        return -(-count // cols)

    def scale(cols: int) -> float:
        across = (PHONE_W - (cols - 1) * CELL_GAP) / (cols * cell_m)
        room = PHONE_H - footer - rows(cols) * (per_row + CELL_GAP)
        return min(SCALE, across, room / (rows(cols) * tall_m))

    cols = max(range(1, count + 1), key=lambda c: (scale(c), -rows(c), -c))
    return cols, scale(cols)


def _cell_spans(posed: list[list[dict]], travels: bool) -> list[tuple[float, float]]:
    """World x (metres) from where to where each moment's cell must show: for a robot
    that travels its own body, for one that stays put every moment's sweep, so that
    the cells frame the same window and compare."""
    if travels:
        return [_reach([g])[:2] for g in posed]
    return [_reach(posed)[:2]] * len(posed)


def _phone_filmstrip(
    posed: list[list[dict]],
    frames: list[int],
    labels: list[str],
    robot: Robot,
    floor: float,
    gauge: Gauge,
) -> tuple[float, str]:
    """(height, drawing) of the filmstrip for a phone's column, PHONE_W units wide:
    the moments (`frames`, their times `labels`) one to a cell, a few cells a row
    (phone_grid), each with its time over it, then the gauge. A robot that travels:
    each cell centred on its body, over its stretch of the ground with the wide
    drawing's ticks (metres from the start); one that stays put: each cell the same
    window. The floor only where the body comes near it. No ids but the poster's own:
    the player draws in the wide drawing and removes this one."""
    travels = robot.page.travel is not None
    spans = _cell_spans(posed, travels)
    cell_m = max(hi - lo for lo, hi in spans) + 2 * MARGIN
    _, _, z_lo, z_hi = _reach(posed)
    z_top = z_hi + MARGIN
    bottom = max(floor, z_lo - MARGIN)  # a floor far under the body is left out
    per_row = CELL_LABEL_H + (CELL_RULER_H if travels else 0)
    footer = READOUT_H if gauge.distance is None else GAUGE_H
    cols, scale = phone_grid(len(frames), cell_m, z_top - bottom, per_row, footer)
    cell_w = (PHONE_W - (cols - 1) * CELL_GAP) / cols
    cell_h = per_row + (z_top - bottom) * scale
    parts = [geom_style("hero-svg", robot)]
    for k, (frame, label, geoms, (lo, hi)) in enumerate(
        zip(frames, labels, posed, spans)
    ):
        m = _Map((lo + hi - cell_w / scale) / 2, z_top, scale)
        ground = (
            _cell_ground(m, cell_w, floor, gauge.start_x) if bottom == floor else ""
        )
        at = (k % cols) * (cell_w + CELL_GAP), (k // cols) * (cell_h + CELL_GAP)
        parts.append(
            _phone_cell(frame, label, at, cell_w, ground + _draw_body(geoms, m, False))
        )
    top = -(-len(frames) // cols) * (cell_h + CELL_GAP)
    parts.append(_phone_gauge(top, gauge))
    return top + footer, "\n".join(parts)


def _phone_cell(
    frame: int, label: str, at: tuple[float, float], cell_w: float, drawing: str
) -> str:
    """One moment of the phone's filmstrip, `cell_w` units wide with its top left
    corner `at`: its time (`label`) centred over `drawing`, its ground and body."""
    x, y = at
    return (
        f'<g class="hero-moment" data-frame="{frame}" '
        f'transform="translate({n(x)} {n(y)})">'
        f'<text class="frame-label" x="{n(cell_w / 2)}" y="11" '
        f'text-anchor="middle">{escape(label)}</text>'
        f'<g transform="translate(0 {n(CELL_LABEL_H)})">{drawing}</g></g>'
    )


def _cell_ground(m: _Map, cell_w: float, floor: float, start_x: float | None) -> str:
    """The floor across a cell `cell_w` units wide whose window starts at world x
    `m.x0`; for a robot that travels (`start_x`), the wide drawing's ticks every TICK
    metres from the start, each second one labelled where its label fits the cell."""
    y0 = m.y(floor)
    out = [
        f'<line class="ground" x1="0" y1="{n(y0)}" x2="{n(cell_w)}" y2="{n(y0)}" '
        'stroke="currentColor"/>'
    ]
    if start_x is None:
        return "".join(out)
    first = int(np.ceil((m.x0 - start_x) / TICK))
    last = int(np.floor((m.x0 + cell_w / m.scale - start_x) / TICK))
    for k in range(first, last + 1):
        x, major = m.x(start_x + k * TICK), k % 2 == 0
        out.append(
            f'<line class="tick{" major" if major else ""}" x1="{n(x)}" y1="{n(y0)}" '
            f'x2="{n(x)}" y2="{n(y0 + (8 if major else 4))}" stroke="currentColor"/>'
        )
        label = f"{k * TICK:g} m"
        half = len(label) * NOTE_CHAR_W / 2
        if major and half <= x <= cell_w - half:
            out.append(
                f'<text class="tick-label" x="{n(x)}" y="{n(y0 + 20)}" '
                f'text-anchor="middle">{label}</text>'
            )
    return "".join(out)


def _phone_gauge(top: float, gauge: Gauge) -> str:
    """What the phone's filmstrip says under its cells, from `top` down. A robot that
    stays put: its measure. One that travels: the whole walk as a ruler from the start
    to where it ended, the distance a bar along it and the readout right of it, at
    the drawing's right edge (given room by a generous guess of its width)."""
    readout = escape(gauge.readout)
    if gauge.distance is None:
        return (
            f'<g class="hero-progress-group"><text id="hero-distance" '
            f'class="distance" x="0" y="{n(top + 13)}">{readout}</text></g>'
        )
    lo, hi = min(0.0, gauge.distance), max(0.0, gauge.distance)
    inset = 14.0  # half the first tick's label, left of the ruler's start
    room = len(gauge.readout) * READOUT_CHAR_W + 10
    per_m = (PHONE_W - room - inset) / ((hi - lo) or 1.0)
    step = next((s for s in GAUGE_STEPS if s * per_m >= GAUGE_TICK_W), GAUGE_STEPS[-1])
    x = lambda d: inset + (d - lo) * per_m  # noqa: E731
    ticks = "".join(
        f'<line class="tick" x1="{n(x(d))}" y1="{n(top + 8)}" x2="{n(x(d))}" '
        f'y2="{n(top + 12)}" stroke="currentColor"/>'
        f'<text class="tick-label" x="{n(x(d))}" y="{n(top + 24)}" '
        f'text-anchor="middle">{d:g} m</text>'
        for d in np.arange(np.ceil(lo / step) * step, hi + 1e-9, step)
    )
    return (
        f'<g class="hero-progress-group">'
        f'<rect id="hero-progress" class="progress" x="{n(inset)}" y="{n(top)}" '
        f'width="{n(max((hi - lo) * per_m, 0.5))}" height="6" rx="3" '
        f'style="fill: var(--z2r-learned, currentColor)"/>'
        f'<text id="hero-distance" class="distance" x="{n(PHONE_W)}" '
        f'y="{n(top + 7)}" text-anchor="end">{readout}</text>'
        f"{ticks}</g>"
    )


def _seconds_in_words(seconds: float) -> str:
    """ "ten seconds" for a title (up to ten in words, as prose writes them), else
    "12.5 s"."""
    words = ("zero one two three four five six seven eight nine ten").split()
    whole = float(seconds).is_integer() and 0 <= seconds <= 10
    return f"{words[int(seconds)]} seconds" if whole else f"{seconds:g} s"


THUMB_ASPECT = 2.4
"""Width over height of the front page's thumbnail: a card's picture, not a strip."""
THUMB_AIR = 0.22
"""Metres of ground shown before and behind the body in the thumbnail."""


def thumbnail_svg(rollout: dict, mjcf_path: Path) -> str:
    """The front page's card picture: the body side-on, mid-stride (the filmstrip's
    second moment), on a stretch of ground that ends inside the picture, so it reads
    at card size where the whole ten-second strip would be a sliver. No text: a card
    names its chapter in words."""
    import mujoco

    robot = robot_for_spec(rollout["spec"])
    model = mujoco.MjModel.from_xml_path(str(mjcf_path))
    data = mujoco.MjData(model)
    t = moments(rollout["steps"])[1]
    geoms = pose_geoms(model, data, rollout["qpos"][t])
    x_min, x_max, z_max = _extent([geoms])
    z_top = z_max + MARGIN
    depth = 0.06  # metres under the ground line, for its ticks
    floor = ground_z(model)
    height = z_top - floor + depth
    width = max(x_max - x_min + 2 * THUMB_AIR, THUMB_ASPECT * height)
    x_lo = (x_min + x_max - width) / 2
    m = _Map(x_lo, z_top)
    y0 = m.y(floor)
    ticks = "".join(
        f'<line class="tick" x1="{n(m.x(x))}" y1="{n(y0)}" x2="{n(m.x(x))}" '
        f'y2="{n(y0 + 6)}" stroke="currentColor"/>'
        for x in np.arange(np.ceil(x_lo / TICK) * TICK, x_lo + width, TICK)
    )
    ground = (
        f'<line class="ground" x1="0" y1="{n(y0)}" x2="{n(width * SCALE)}" '
        f'y2="{n(y0)}" stroke="currentColor"/>{ticks}'
    )
    seconds = t * rollout["spec"]["control_period"]
    return shell(
        "hero-thumb",
        width * SCALE,
        height * SCALE,
        robot.page.thumbnail,
        f"The robot side-on at {seconds:g} s of the chapter's hero episode.",
        geom_style("hero-thumb", robot, line_widths(geoms, m))
        + ground
        + _draw_body(geoms, m, False),
        smallest_text=None,  # no text: the card's picture fits any card
    )


def _ground(
    m: _Map, x_lo: float, x_hi: float, floor: float, start_x: float | None
) -> str:
    """The floor at height `floor`, drawn well past both ends of the path: the viewBox
    clips it on the poster, and the player scrolls this group as its camera follows
    the body. With `start_x` (a robot that travels), ticks every TICK metres from it."""
    x_lo, x_hi = x_lo - 1.0, x_hi + max(2.0, x_hi - x_lo)
    y0 = m.y(floor)
    out = [
        f'<line class="ground" x1="{n(m.x(x_lo))}" y1="{n(y0)}" x2="{n(m.x(x_hi))}" '
        f'y2="{n(y0)}" '
        f'stroke="currentColor"/>'
    ]
    if start_x is None:
        return f'<g id="hero-ground">{"".join(out)}</g>'
    first = int(np.ceil((x_lo - start_x) / TICK))
    last = int(np.floor((x_hi - start_x) / TICK))
    for k in range(first, last + 1):
        x = m.x(start_x + k * TICK)
        major = k % 2 == 0
        out.append(
            f'<line class="tick{" major" if major else ""}" x1="{n(x)}" y1="{n(y0)}" '
            f'x2="{n(x)}" '
            f'y2="{n(y0 + (8 if major else 4))}" stroke="currentColor"/>'
        )
        if major:
            out.append(
                f'<text class="tick-label" x="{n(x)}" y="{n(y0 + 20)}" '
                'text-anchor="middle">'
                f"{k * TICK:g} m</text>"
            )
    return f'<g id="hero-ground">{"".join(out)}</g>'


def _progress(
    m: _Map, floor: float, start_x: float, end_x: float, distance: float
) -> str:
    y = m.y(floor) + 32
    x0, x1 = sorted((m.x(start_x), m.x(end_x)))
    text = escape(format_kind(kinds.METRES, distance))
    return (
        f'<g class="hero-progress-group">'
        f'<rect id="hero-progress" class="progress" x="{n(x0)}" y="{n(y)}" '
        f'width="{n(max(x1 - x0, 0.5))}" height="6" rx="3" '
        f'style="fill: var(--z2r-learned, currentColor)"/>'
        f'<text id="hero-distance" class="distance" x="{n(max(x1, x0) + 6)}" '
        f'y="{n(y + 6)}">{text}</text></g>'
    )


def _readout(m: _Map, floor: float, x_lo: float, text: str) -> str:
    """The hero episode's measure under the floor, for a robot with no distance."""
    return (
        f'<g class="hero-progress-group"><text id="hero-distance" class="distance" '
        f'x="{n(m.x(x_lo))}" y="{n(m.y(floor) + 38)}">{escape(text)}</text></g>'
    )


# -- the snapshots poster: the skill taking shape, one row per evaluation ----------

SNAPSHOT_TIMES = 4
"""How many fixed times of each episode a snapshot row draws (evenly spaced)."""
ROW_LABEL_W = 130.0
"""SVG units left of the drawings for a row's step and held-out mean distance."""
SNAPSHOT_W = 560.0
"""SVG units the widest row's drawing spans."""
NARROW_SNAPSHOT_W = 320.0
"""The same for a phone's column, where a row's words go over its drawing."""
NOTE_CHAR_W = 6.2
"""A generous width of one character of the note's 11-px text, in SVG units, for
breaking it into lines that fit the drawing (the font is the reader's)."""


@dataclass
class SnapshotRow:
    step: int
    """The env step the policy was taken at."""
    measure_mean: float
    """Held-out mean of the robot's Outcome measure at that evaluation
    (training_curve.csv)."""
    rollout: dict
    """Its recorded episode from the hero start (format zero2robot-rollout/1)."""


def snapshots_svg(rows: list[SnapshotRow], mjcf_path: Path) -> str:
    """Small multiples: per evaluation point, the body side-on at the same fixed times
    of its hero-start episode, every row on one shared x scale, so reading down the rows
    shows the crouch holding still, the first steps and the stride. Drawn with the
    filmstrip's code."""
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(mjcf_path))
    data = mujoco.MjData(model)
    spec = rows[0].rollout["spec"]
    robot = robot_for_spec(spec)
    travel = robot.page.travel
    times = moments(spec["episode_steps"], SNAPSHOT_TIMES)
    drawn = []
    for row in rows:
        steps = row.rollout["steps"]
        shown = [t for t in times if t <= steps] + (
            [steps] if steps not in times else []
        )
        drawn.append(
            [(t, pose_geoms(model, data, row.rollout["qpos"][t])) for t in shown]
        )
    if not travel:  # the moments side by side, one slot width for every row
        width = slot([g for poses in drawn for _, g in poses])
        drawn = [
            list(zip([t for t, _ in poses], side_by_side([g for _, g in poses], width)))
            for poses in drawn
        ]
    args = (rows, drawn, model, robot, times)
    return wide_or_narrow(
        _snapshots_drawing(*args, SNAPSHOT_W, False),
        _snapshots_drawing(*args, NARROW_SNAPSHOT_W, True),
        narrowest_px(ROW_LABEL_W + SNAPSHOT_W),
    )


def _snapshots_drawing(
    rows: list[SnapshotRow],
    drawn: list,
    model,
    robot,
    times: list[int],
    span: float,
    stacked: bool,
) -> str:
    """One drawing of the snapshots poster, its rows' drawings `span` SVG units wide:
    a row's words left of its drawing, or (`stacked`, a phone's column) in one line
    over it, under a note broken into lines that fit."""
    outcome = robot.outcome
    value = lambda v: format_kind(outcome.kind, v)  # noqa: E731
    spec = rows[0].rollout["spec"]
    x_min, x_max, z_max = _extent([g for poses in drawn for _, g in poses])
    x_lo, z_top = x_min - MARGIN, z_max + MARGIN
    scale = min(SCALE / 2, span / (x_max + MARGIN - x_lo))
    m = _Map(x_lo, z_top, scale)
    floor = ground_z(model)
    words_h = 18.0 if stacked else 0.0  # a stacked row's line of words
    label_w = 0.0 if stacked else ROW_LABEL_W
    row_h = (z_top - floor + 0.04) * scale + 14 + words_h
    period = spec["control_period"]
    listed = ", ".join(f"{t * period:g}" for t in times)
    note = (
        f"Each row: the body at {listed} s of its held-out episode from the hero "
        "start (first solid), near legs, one x scale for all rows."
    )
    lines = textwrap.wrap(note, int((label_w + span) / NOTE_CHAR_W))
    head = 24.0 + 14 * (len(lines) - 1)
    parts = [geom_style("snapshots-svg", robot, line_widths(drawn[0][0][1], m))] + [
        f'<text class="axis-note" x="0" y="{n(12 + 14 * i)}" font-size="11">'
        f"{escape(line)}</text>"
        for i, line in enumerate(lines)
    ]
    ghost = ' opacity="0.45"'
    for k, (row, poses) in enumerate(zip(rows, drawn)):
        ground = m.y(floor) + words_h
        bodies = "".join(
            f'<g class="snapshot-moment" data-time="{t}"{ghost if i else ""}>'
            f"{_draw_body(geoms, m, False, compact=True)}</g>"
            for i, (t, geoms) in reversed(list(enumerate(poses)))
        )
        summary = row.rollout["summary"]
        end = (
            f"falls at {summary['length'] * period:g} s"
            if summary["terminated"]
            else f"hero start {value(summary[outcome.measure])}"
        )
        mean = escape(value(row.measure_mean))
        if stacked:
            words = (
                f'<text x="0" y="13"><tspan class="snapshot-step" font-size="13" '
                f'font-weight="600">step {row.step:,}</tspan>'
                f'<tspan class="snapshot-distance" font-size="12"> · {mean} mean'
                f'</tspan><tspan class="tick-label" font-size="11"> · {escape(end)}'
                "</tspan></text>"
            )
        else:
            words = (
                f'<text class="snapshot-step" x="0" y="{n(ground - 26)}" '
                f'font-size="13" font-weight="600">step {row.step:,}</text>'
                f'<text class="snapshot-distance" x="0" y="{n(ground - 10)}" '
                f'font-size="12">{mean} mean</text>'
                f'<text class="tick-label" x="0" y="{n(ground + 6)}" font-size="11">'
                f"{escape(end)}</text>"
            )
        parts.append(
            f'<g class="snapshot-row" data-step="{row.step}" '
            f'transform="translate(0 {n(head + k * row_h)})">{words}'
            f'<g transform="translate({n(label_w)} {n(words_h)})">'
            f'<line class="ground" x1="0" y1="{n(m.y(floor))}" x2="{n(span)}" '
            f'y2="{n(m.y(floor))}" style="stroke: var(--z2r-grid, currentColor)"/>'
            f"{bodies}</g></g>"
        )
    height = head + len(rows) * row_h
    first, last = rows[0], rows[-1]
    each = "; ".join(
        f"step {r.step:,}, held-out mean {value(r.measure_mean)}" for r in rows
    )
    desc = (
        f"{len(rows)} rows, one per evaluation from step {first.step:,} to step "
        f"{last.step:,}: {each}."
    )
    return shell(
        "snapshots-svg",
        label_w + span,
        height,
        f"The {robot.page.skill} taking shape: the policy at each evaluation, side-on",
        desc,
        "\n".join(parts),
    )
