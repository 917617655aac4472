"""The posters by name, and the cache that makes a no-change rebuild skip drawing them.

A poster's cache key is the sha256 of its name, the poster code itself (these modules'
source), and the bytes of every input it is drawn from (the artifact files, the MJCF).
Same key, same SVG: the file `.cache/figures/<name>-<key>.svg` is read instead of
importing matplotlib or MuJoCo. `check` reads the cache but never writes it.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from functools import cache
from pathlib import Path

from common.atomic import atomic_write_text
from common.formats.rollout import FILE as ROLLOUT
from common.formats.run_record import CURVE_FILE as CURVE
from common.formats.run_record import FILE as RUN

from .artifacts import Artifacts

FIGURES = ("training-curve", "baselines", "gait-phases", "hero")
_CODE = (
    "figures.py",
    "curve.py",
    "posters.py",
    "hero.py",
    "svg.py",
    "values.py",
    "page.py",
)


@cache
def _code_digest() -> str:
    here = Path(__file__).parent
    h = hashlib.sha256()
    for name in _CODE:
        h.update((here / name).read_bytes())
    try:
        import importlib.metadata as md

        h.update(md.version("matplotlib").encode() + md.version("pygments").encode())
    except Exception:  # noqa: BLE001 - the version only sharpens the key
        pass
    return h.hexdigest()


class FigureCache:
    """Drawn text by key under `folder`; `writable=False` for `check`, which writes
    nothing.

    Also holds highlighted code (`suffix=".html"`), keyed by its lexer and text, so a
    no-change rebuild does not compile Pygments' lexers either."""

    def __init__(self, folder: Path, writable: bool):
        self.folder, self.writable = folder, writable
        self.hits = self.misses = 0

    def get(
        self,
        name: str,
        inputs: list[bytes],
        draw: Callable[[], str],
        suffix: str = ".svg",
    ) -> str:
        h = hashlib.sha256(name.encode() + b"\0" + _code_digest().encode())
        for data in inputs:
            h.update(hashlib.sha256(data).digest())
        path = self.folder / f"{name}-{h.hexdigest()[:24]}{suffix}"
        if path.is_file():
            self.hits += 1
            return path.read_text(encoding="utf-8")
        self.misses += 1
        svg = draw()
        if self.writable:
            atomic_write_text(path, svg)
        return svg


def poster(name: str, artifacts: Artifacts, mjcf: Path, cache: FigureCache) -> str:
    """The SVG of poster `name` (one of FIGURES) for a chapter's artifacts."""
    run, rollout = artifacts.run, artifacts.rollout
    if name == "training-curve":
        from .curve import curve_svg

        return cache.get(
            name,
            [artifacts.inputs[CURVE], artifacts.inputs[RUN]],
            lambda: curve_svg(
                artifacts.curve,
                run["baselines"],
                run["emergence_step"],
                run["total_steps"],
                artifacts.robot,
            ),
        )
    if name == "baselines":
        from .posters import baselines_svg

        return cache.get(
            name,
            [artifacts.inputs[RUN]],
            lambda: baselines_svg(
                run["final"],
                run["baselines"],
                artifacts.robot,
                artifacts.spec["episode_steps"] * artifacts.spec["control_period"],
            ),
        )
    if name == "gait-phases":
        from .posters import gait_svg

        if "feet" not in artifacts.spec:
            raise ValueError(
                f"the {artifacts.robot.page.name} has no feet (its env spec names "
                "none), so there is no gait to draw"
            )

        return cache.get(
            name,
            [artifacts.inputs[ROLLOUT]],
            lambda: gait_svg(
                rollout["foot_contact"],
                rollout["spec"]["feet"],
                rollout["spec"]["control_period"],
            ),
        )
    if name == "hero":
        from .hero import hero_svg

        return cache.get(
            name,
            [artifacts.inputs[ROLLOUT], mjcf.read_bytes()],
            lambda: hero_svg(rollout, mjcf),
        )
    if name == "hero-thumbnail":  # the front page's card picture, not a page figure
        from .hero import thumbnail_svg

        return cache.get(
            name,
            [artifacts.inputs[ROLLOUT], mjcf.read_bytes()],
            lambda: thumbnail_svg(rollout, mjcf),
        )
    raise KeyError(name)
