"""A one-chapter test site for the player: its template, its assets, and a hero SVG of
our own.

The SVG follows the hero-poster contract the builder's figures.py draws to (frame 0 of
the rollout in `<g id="hero-body">`, one element per geom with id `hero-geom-<geom>`,
ghosts without ids, `hero-ground`, `hero-progress`, `hero-distance`, the world->SVG
mapping as `data-scale`, `data-origin-x`, `data-origin-y`), so the player is tested
against the contract rather than against one drawing; the shipped chapter's page uses
the builder's own poster.
"""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import jinja2
import mujoco
import numpy as np
from markupsafe import Markup

from build_site import hero, player, vendor
from build_site.curve import curve_svg
from common.envs import robot_for_spec
from common.formats import run_record as R

TEMPLATES = Path(player.__file__).with_name("templates")
SCALE = 400.0
"""SVG units per metre."""


def hero_svg(model: mujoco.MjModel, rollout: dict, ghosts=(250, 500)) -> str:
    data = mujoco.MjData(model)
    ox, oy = 200.0 - SCALE * rollout["qpos"][0][0], 180.0

    def X(x):
        return ox + SCALE * x

    def Y(z):
        return oy - SCALE * z

    def body(qpos, with_ids: bool) -> str:
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        parts = []
        for g in range(model.ngeom):
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g)
            if model.geom_bodyid[g] == 0:
                continue
            gid = f' id="hero-geom-{name}"' if with_ids else ""
            c, R, size = (
                data.geom_xpos[g],
                data.geom_xmat[g].reshape(3, 3),
                model.geom_size[g],
            )
            if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE:
                # A rounded rect along the capsule axis, placed by its own transform
                # (which the viewer must keep, composing its motion in front of it).
                r, half = SCALE * size[0], SCALE * size[1]
                angle = np.degrees(np.arctan2(-R[2, 2], R[0, 2]))
                parts.append(
                    f'<rect{gid} x="{-half - r:.2f}" y="{-r:.2f}" '
                    f'width="{2 * (half + r):.2f}" height="{2 * r:.2f}" rx="{r:.2f}" '
                    f'fill="#369" transform="translate({X(c[0]):.2f} {Y(c[2]):.2f}) '
                    f'rotate({angle:.3f})"/>'
                )
            else:
                parts.append(
                    f'<circle{gid} cx="{X(c[0]):.2f}" cy="{Y(c[2]):.2f}" '
                    f'r="{SCALE * size[0]:.2f}" fill="#222"/>'
                )
        return "".join(parts)

    ticks = "".join(
        f'<line x1="{X(x):.1f}" y1="{Y(0):.1f}" x2="{X(x):.1f}" y2="{Y(0) + 8:.1f}" '
        'stroke="#888"/>'
        for x in np.arange(-2.0, 6.01, 0.25)
    )
    ghost = "".join(
        f'<g class="hero-ghost" opacity="0.3">{body(rollout["qpos"][i], False)}</g>'
        for i in ghosts
        if i < len(rollout["qpos"])
    )
    return Markup(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 800 240" role="img" '
        f'data-scale="{SCALE}" data-origin-x="{ox:.6f}" data-origin-y="{oy:.6f}" '
        f'data-start-x="{rollout["torso_x"][0]!r}"><title>The hero walk, frame '
        f'0</title><g id="hero-ground">{ticks}</g>{ghost}<g '
        f'id="hero-body">{body(rollout["qpos"][0], True)}</g><rect id="hero-progress" '
        f'x="{X(rollout["torso_x"][0]):.2f}" y="225" '
        f'width="{abs(SCALE * rollout["summary"]["forward_distance"]):.2f}" height="6" '
        'fill="#369"/><text id="hero-distance" x="780" y="20" '
        f'text-anchor="end">{rollout["summary"]["forward_distance"]:+.3f} m</text>'
        f"</svg>"
    )


def read_curve(artifacts_dir: Path) -> list[dict] | None:
    """training_curve.csv's rows (docs/artifacts.md) with numbers parsed, or None
    without one."""
    path = artifacts_dir / R.CURVE_FILE
    if not path.is_file():
        return None

    def cell(key: str, text: str):
        if key in R.BOOL_COLUMNS:
            return text == "True"
        return int(text) if key in R.INT_COLUMNS else float(text)

    with open(path, newline="") as f:
        return [{k: cell(k, v) for k, v in row.items()} for row in csv.DictReader(f)]


def build_site(
    out: Path,
    chapter: str,
    artifacts_dir: Path,
    rollout: dict,
    spec: dict,
    mjcf_path: Path,
    builders_poster: bool = False,
) -> Path:
    """Write `out/<chapter>/index.html` and `out/assets/`; return the page's path.

    `builders_poster` draws the hero SVG with the builder's own build_site.hero instead
    of ours. A v2 run (run.json with snapshots and a training curve) also gets the
    builder's training- curve poster below the player, whose points then choose the
    player's policy."""
    model = mujoco.MjModel.from_xml_path(str(mjcf_path))
    curve = read_curve(artifacts_dir)
    ctx = player.player_context(
        out / "_chapters" / chapter,
        artifacts_dir,
        rollout,
        spec,
        mjcf_path,
        curve=curve,
    )
    live_files = ctx.pop("player_assets")
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATES), autoescape=True)
    poster = (
        Markup(hero.hero_svg(rollout, mjcf_path))
        if builders_poster
        else hero_svg(model, rollout)
    )
    body = env.get_template("player.html").render(
        hero_svg=poster,
        gait_svg=Markup(
            '<svg class="gait-poster" viewBox="0 0 10 10"><title>gait '
            'poster</title><rect width="10" height="10"/></svg>'
        ),
        rollout=rollout,
        spec=spec,
        chapter=chapter,
        asset_prefix="../assets/",
        **ctx,
    )
    if curve is not None and json.loads(ctx["player_manifest_json"])["snapshots"]:
        run = json.loads((artifacts_dir / R.FILE).read_text(encoding="utf-8"))
        body = (
            Markup(body)
            + Markup('<figure class="figure">')
            + Markup(
                curve_svg(
                    curve,
                    run["baselines"],
                    run["emergence_step"],
                    run["total_steps"],
                    robot_for_spec(rollout["spec"]),
                )
            )
            + Markup("</figure>")
        )
    page = out / chapter / "index.html"
    page.parent.mkdir(parents=True, exist_ok=True)
    page.write_text(
        '<!doctype html><html lang="en"><head><meta charset="utf-8"><link rel="icon" '
        'type="image/svg+xml" '
        f'href="../assets/favicon.svg"><title>{chapter}</title></head>'
        f"<body><main>{body}</main></body></html>",
        encoding="utf-8",
    )
    assets = out / "assets"
    # the favicon as build_site/write.py ships it (no request for a missing
    # /favicon.ico), then the player's files
    for src, dest in [(player.STATIC / "favicon.svg", "favicon.svg"), *player.assets()]:
        (assets / dest).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, assets / dest)
    for dest, data in live_files.items():
        (assets / dest).parent.mkdir(parents=True, exist_ok=True)
        (assets / dest).write_bytes(data)
    vendor.copy_into(assets)
    return page
