"""The pendulum chapter (tests/test_build_pendulum_chapter.py's course, from tiny real
sac.py runs) and its front page as a reader sees them, at 1280, 768, 390 and 360 px,
light and dark: the layout test's checks (nothing wider than its box unless it scrolls
by design, no poster that scrolls sideways, captions that stay in view, every table
fits at 1280 px, every SVG text at least 11 CSS px with AA contrast) and no console
error, on posters drawn from the pendulum's page data; without JS too, where the page
shows the player's posters (its filmstrip the moments side by side, 1,000 units wide
in this course) and none may scroll sideways.

The player's close-up of a robot that stays put, on that course and on one over
chapter 2.2's committed run (a swing-up to both sides and a balance): the camera holds
still (the pole turns on its mount), every geom stays in the viewer on every frame,
recorded and live, and the episode's sweep fills most of the view."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from test_build_pendulum_chapter import (
    CHAPTER,
    committed_run_landed,
    make_committed_course,
    make_course,
)

from build_site import write

from . import layout
from .test_layout import WIDE, WIDTHS, _open, _open_in, screenshot, without_js
from .test_layout import screenshots as layout_screenshots
from .test_player import go_live

pytestmark = pytest.mark.browser
screenshots = layout_screenshots  # the layout test's fixture: one folder per run


@pytest.fixture(scope="module")
def pendulum_site(tmp_path_factory) -> Path:
    root = make_course(
        tmp_path_factory.mktemp("pendulum-layout") / "course", tmp_path_factory
    )
    diags = write.build(root, root / "site", strict=True)
    assert not diags.failed(strict=True), diags.report()
    return root / "site"


@pytest.mark.parametrize("scheme", ["light", "dark"])
@pytest.mark.parametrize("width", WIDTHS)
def test_the_pendulum_pages_read_at_every_width(
    shared_page, pendulum_site, screenshots, width, scheme
):
    found = []
    for name, rel in {
        "front": "index.html",
        "chapter": f"{CHAPTER}/index.html",
    }.items():
        page = _open_in(shared_page, (pendulum_site / rel).as_uri(), width, scheme)
        shot = f"pendulum-{name}-{width}-{scheme}.png"
        screenshot(page, screenshots, shot, full_page=True)
        where = f"pendulum {name} at {width} px, {scheme}"
        found += [f"{where}: {p}" for p in page.evaluate(layout.OVERFLOW)]
        fit = page.evaluate(layout.FIGURES_FIT, layout.FIGURES)
        found += [f"{where}: {p}" for p in fit]
        found += [f"{where}: {p}" for p in page.evaluate(layout.CAPTIONS_STAY)]
        if width >= WIDE:
            found += [f"{where}: {p}" for p in page.evaluate(layout.TABLES_FIT)]
        text = page.evaluate(
            layout.SVG_TEXT, [layout.READABLE_PX, layout.AA_NORMAL, layout.AA_LARGE]
        )
        if name == "chapter":  # the filmstrip's, the curve's and the bars' text
            assert text["checked"] > 20, (where, text)
        found += [f"{where}: {p}" for p in text["problems"]]
    assert not found, f"{len(found)} problems:\n" + "\n".join(found)


@pytest.mark.parametrize("scheme", ["light", "dark"])
@pytest.mark.parametrize("width", WIDTHS)
def test_the_pendulum_posters_fit_and_read_with_js_off(
    shared_page, pendulum_site, screenshots, width, scheme
):
    url = (pendulum_site / CHAPTER / "index.html").as_uri()
    shot = f"pendulum-chapter-{width}-{scheme}-no-js.png"
    found = without_js(shared_page, url, width, scheme, screenshots, shot)
    where = f"{width} px without JS, {scheme}"
    assert not found, f"{len(found)} problems at {where}:\n" + "\n".join(found)


@pytest.fixture(scope="module", params=["tiny runs", "committed run"])
def player_site(request, pendulum_site, tmp_path_factory) -> Path:
    """The chapter's site over the tiny runs, or over chapter 2.2's committed run."""
    if request.param == "tiny runs":
        return pendulum_site
    if not committed_run_landed():
        pytest.skip("chapter 2.2's reference run has not landed")
    root = make_committed_course(tmp_path_factory.mktemp("pendulum-real") / "course")
    diags = write.build(root, root / "site", strict=True)
    assert not diags.failed(strict=True), diags.report()
    return root / "site"


SHARED_PAGES = 2 * len(WIDTHS) * 2 + 2
"""Pages kept open in this module (tests/browser/conftest.py's shared_page): the front
page and the chapter with JS at every width on the tiny runs' site (which the frame
checks read again), the chapter at every width on the committed run's site, and the
JS-off chapter in each scheme."""


def _player(shared_page, site: Path, width: int):
    """The chapter's player at `width`, kept for the module's frame checks: each scrubs
    to the frames it reads itself."""
    url = (site / CHAPTER / "index.html").as_uri()
    page = _open_in(shared_page, url, width, "light")
    page.wait_for_selector(".z2r-player.z2r-js")
    return page


@pytest.mark.parametrize("width", WIDTHS)
def test_the_whole_pendulum_stays_in_view_on_every_frame(
    shared_page, player_site, width
):
    seen = _player(shared_page, player_site, width).evaluate(layout.GEOMS_IN_VIEW)
    assert seen["frames"] > 100, seen
    assert not seen["outside"], (
        f"{len(seen['outside'])} geom positions outside the viewer, first: "
        + "\n".join(seen["outside"][:10])
    )


def test_the_whole_pendulum_stays_in_view_live(new_page, player_site):
    """The same framing in Live: the actor on MuJoCo in the page (nothing to shove)."""
    url = (player_site / CHAPTER / "index.html").as_uri()
    page = _open(new_page, url, 390, "light")
    page.wait_for_selector(".z2r-player.z2r-js")
    go_live(page)
    seen = page.evaluate(layout.GEOMS_IN_VIEW_LIVE, -1)
    assert seen["frames"] > 100, seen
    assert not seen["outside"], (
        f"{len(seen['outside'])} geom positions outside the viewer, first: "
        + "\n".join(seen["outside"][:10])
    )


@pytest.mark.parametrize("width", WIDTHS)
def test_the_pendulums_sweep_fills_most_of_the_view(shared_page, player_site, width):
    """Framed tightly: over the recorded episode the pole reaches across at least
    60% of the viewer's smaller side, both across and up and down (the camera frames
    a robot that stays put by its sweep, to both sides, not by the quadruped's 2.4 m
    window over the whole poster; a camera that followed the pole's middle drew it
    swinging over less than half the width)."""
    got = _player(shared_page, player_site, width).evaluate(layout.SWEEP)
    assert min(got["sweep"]) >= 0.6 * min(got["viewer"]), got


def test_the_pole_turns_on_its_mount(shared_page, player_site):
    """The camera holds still for a robot that stays put: on every frame the pole's
    hinge end is drawn where the mount is (a camera that followed the pole's middle
    would carry the hinge off the mount as it swings)."""
    page = _player(shared_page, player_site, 768)
    frames = page.evaluate(layout.GEOM_AT, ["hero-geom-pole", "hero-geom-mount"])
    mount = frames[0][1][0]  # a cylinder along y: both its ends are its centre
    end = min((0, 1), key=lambda k: math.dist(frames[0][0][k], mount))  # the hinge
    off = [
        (i, round(pole[end][0] - mount[0][0], 1), round(pole[end][1] - mount[0][1], 1))
        for i, (pole, mount) in enumerate(frames)
        if math.dist(pole[end], mount[0]) > 1
    ]
    assert len(frames) > 100 and not off, f"{len(off)} frames, first: {off[:5]}"
