"""The real chapters (every one course.yaml lists) and the front page as a reader sees
them, at 1280, 768, 390 and 360 px, light and dark: nothing wider than its box unless it
scrolls by design, no figure that scrolls sideways at all (posters redraw for a narrow
column), no sideways page scroll, every SVG text at least 11 CSS px with AA contrast,
table captions that stay in view while their table scrolls, code that fits its box on
a wide screen, the player's stage holding the wide filmstrip alone (its phone drawing
removed), the whole robot in the viewer on every frame of the hero episode, the
close-up's gauge in its window and moving, the player with its controls on one screen
(a laptop's window and a phone's), a curve point that loads its snapshot at every
width, and no console error (the new_page fixture).

With --screenshots (tests/conftest.py), each width and scheme leaves a full-page
screenshot of every page in one folder of this run (its path is printed at the end of
the run), for a person to look at; without it none is taken, since one costs more than
every check on its page together.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from test_build_real_chapter import _ready as real_course_ready
from test_build_support import REPO_ROOT

from build_site import write

from . import layout

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(
        not real_course_ready(), reason="the real chapter has not landed"
    ),
]

CHAPTERS = {
    ch: f"{ch}/index.html"
    for ch in yaml.safe_load((REPO_ROOT / "course.yaml").read_text())["chapters"]
}
"""Every chapter of the course, in reading order: each has a player (`::: player`)."""
PAGES = {"front": "index.html", **CHAPTERS}
WIDTHS = (1280, 768, 390, 360)
WIDE = 1280
"""From this width on, every table fits its column without a scroller, and so does
every code block."""
SHARED_PAGES = len(PAGES) * len(WIDTHS) + 2 * len(CHAPTERS)
"""Pages kept open in this module (tests/browser/conftest.py's shared_page): every page
with JS at every width, which the robot, gauge and curve-point tests read again after
the layout test, and the JS-off ones, one per chapter and scheme."""
SCREENS = ((1280, 720), (390, 740))
"""A laptop's browser window and a phone's, width by height in CSS px: the player and
its controls fit either."""


@pytest.fixture(scope="module")
def real_site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("layout-site")
    diags = write.build(REPO_ROOT, out, strict=True)
    assert not diags.failed(strict=True), diags.report()
    return out


@pytest.fixture(scope="module")
def screenshots(pytestconfig, tmp_path_factory, note_screenshots) -> Path | None:
    """The module's screenshot folder with --screenshots, else None (none taken)."""
    if not pytestconfig.getoption("screenshots"):
        note_screenshots(None)
        return None
    folder = tmp_path_factory.mktemp("layout-screenshots")
    note_screenshots(folder)
    return folder


def screenshot(page, folder: Path | None, name: str, **options) -> None:
    """`page`'s screenshot as `folder`/`name` (page.screenshot's `options`), where the
    run keeps screenshots (`folder` is not None: --screenshots)."""
    if folder is not None:
        page.screenshot(path=str(folder / name), **options)


def _open(new_page, url: str, width: int, scheme: str, height: int = 900):
    page, _ = new_page(
        viewport={"width": width, "height": height},
        color_scheme=scheme,
        reduced_motion="reduce",  # no autoplay: every run sees the same frame
    )
    page.goto(url, wait_until="load")
    return page


def _open_in(shared_page, url: str, width: int, scheme: str):
    """The page at `url` as _open opens it, in `scheme`: one page per url and width
    serves both schemes, switched on it (page.emulate_media). The pages' colours are
    CSS alone (prefers-color-scheme), which Chromium applies again on the switch, and
    the player's JS reads none of them; its layout is the width's, as loaded there."""
    page, _ = shared_page(
        ("with JS", url, width),
        lambda p: p.goto(url, wait_until="load"),
        viewport={"width": width, "height": 900},
        reduced_motion="reduce",  # no autoplay: every run sees the same frame
    )
    page.emulate_media(color_scheme=scheme)
    return page


@pytest.mark.parametrize("scheme", ["light", "dark"])
@pytest.mark.parametrize("width", WIDTHS)
def test_pages_read_at_every_width(shared_page, real_site, screenshots, width, scheme):
    found = []
    for name, rel in PAGES.items():
        page = _open_in(shared_page, (real_site / rel).as_uri(), width, scheme)
        where = f"{name} at {width} px, {scheme}"
        if name in CHAPTERS:
            page.wait_for_selector(".z2r-player.z2r-js")
            stage = page.evaluate(layout.STAGE_DRAWINGS)
            if stage != ["hero-svg"]:
                found.append(f"{where}: the player's stage shows {stage}")
        screenshot(page, screenshots, f"{name}-{width}-{scheme}.png", full_page=True)
        found += [f"{where}: {p}" for p in page.evaluate(layout.OVERFLOW)]
        fit = page.evaluate(layout.FIGURES_FIT, layout.FIGURES)
        found += [f"{where}: {p}" for p in fit]
        found += [f"{where}: {p}" for p in page.evaluate(layout.CAPTIONS_STAY)]
        if width >= WIDE:  # a scroller is for a phone: here every table and code fits
            found += [f"{where}: {p}" for p in page.evaluate(layout.TABLES_FIT)]
            found += [f"{where}: {p}" for p in page.evaluate(layout.CODE_FITS)]
        text = page.evaluate(
            layout.SVG_TEXT, [layout.READABLE_PX, layout.AA_NORMAL, layout.AA_LARGE]
        )
        if name in CHAPTERS:  # the front page's thumbnails have no text
            assert text["checked"] > 20, (where, text)
        found += [f"{where}: {p}" for p in text["problems"]]
    assert not found, f"{len(found)} problems:\n" + "\n".join(found)


def without_js(
    shared_page, url: str, width: int, scheme: str, shots: Path | None, shot: str
) -> list[str]:
    """What is wrong with the page at `url` read without JS, where it shows the posters
    themselves (no player): each, the player's filmstrip, gait strip and snapshots
    too, must be the drawing its column holds (a CSS container query picks), so that
    no figure scrolls sideways, nor the page, with readable text. Leaves its
    screenshot as `shot` in `shots` (a folder; None, no screenshot).

    One page per url and scheme serves every width, resized to it: with no JS nothing
    on the page depends on the width it loaded at, and Chromium answers the container
    queries again for the new size (a poster whose wide drawing stayed shown in a
    phone's column fails here at 390 px, on a page loaded at 1280)."""
    viewport = {"width": width, "height": 900}
    page, _ = shared_page(
        ("without JS", url, scheme),
        lambda p: p.goto(url, wait_until="load"),
        viewport=viewport,
        color_scheme=scheme,
        java_script_enabled=False,
    )
    page.set_viewport_size(viewport)
    screenshot(page, shots, shot, full_page=True)
    text = page.evaluate(
        layout.SVG_TEXT, [layout.READABLE_PX, layout.AA_NORMAL, layout.AA_LARGE]
    )
    assert text["checked"] > 20, (url, text)
    fit = page.evaluate(layout.FIGURES_FIT, layout.FIGURES)
    return page.evaluate(layout.OVERFLOW) + fit + text["problems"]


@pytest.mark.parametrize("scheme", ["light", "dark"])
@pytest.mark.parametrize("width", WIDTHS)
def test_the_posters_fit_and_read_with_js_off(
    shared_page, real_site, screenshots, width, scheme
):
    found = []
    for chapter, rel in CHAPTERS.items():
        url = (real_site / rel).as_uri()
        shot = f"{chapter}-{width}-{scheme}-no-js.png"
        where = f"{chapter} at {width} px without JS, {scheme}"
        problems = without_js(shared_page, url, width, scheme, screenshots, shot)
        found += [f"{where}: {p}" for p in problems]
    assert not found, f"{len(found)} problems:\n" + "\n".join(found)


@pytest.mark.parametrize("chapter", CHAPTERS)
@pytest.mark.parametrize("width", WIDTHS)
def test_the_whole_robot_stays_in_view_on_every_frame(
    shared_page, real_site, width, chapter
):
    url = (real_site / CHAPTERS[chapter]).as_uri()
    page = _open_in(shared_page, url, width, "light")
    page.wait_for_selector(".z2r-player.z2r-js")
    seen = page.evaluate(layout.GEOMS_IN_VIEW)
    assert seen["frames"] > 100, seen
    assert not seen["outside"], (
        f"{len(seen['outside'])} geom positions outside the viewer, first: "
        + "\n".join(seen["outside"][:10])
    )


@pytest.mark.parametrize("screen", SCREENS, ids=lambda s: f"{s[0]}x{s[1]}")
@pytest.mark.parametrize("chapter", CHAPTERS)
def test_the_player_and_its_controls_fit_one_screen(
    new_page, real_site, screenshots, chapter, screen
):
    """Scrolled into view, the drawing, the transport and the readouts are all on the
    screen at once (the pendulum's square close-up was once taller than a laptop's
    window by itself)."""
    width, height = screen
    page = _open(
        new_page, (real_site / CHAPTERS[chapter]).as_uri(), width, "light", height
    )
    page.wait_for_selector(".z2r-player.z2r-js")
    span = page.evaluate(layout.PLAYER_SPAN)
    screenshot(page, screenshots, f"player-{chapter}-{width}x{height}.png")
    assert min(span["drawing"]) > 100, span  # a drawing, not a sliver
    assert span["top"] >= -0.5 and span["bottom"] <= span["viewport"] + 0.5, span


@pytest.mark.parametrize("width", WIDTHS)
def test_the_close_ups_gauge_moves_inside_its_window(shared_page, real_site, width):
    """For each chapter whose robot travels, the progress bar and the distance
    readout sit in the close-up's window and the bar fills as the episode goes."""
    found, bars = [], 0
    for chapter, rel in CHAPTERS.items():
        page = _open_in(shared_page, (real_site / rel).as_uri(), width, "light")
        page.wait_for_selector(".z2r-player.z2r-js")
        seen = page.evaluate(layout.GAUGE)
        bars += seen["bar"]
        found += [f"{chapter} at {width} px: {p}" for p in seen["problems"]]
    assert bars, "no chapter's close-up has a progress bar to check"
    assert not found, "\n".join(found)


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("chapter", CHAPTERS)
def test_a_curve_point_loads_its_snapshot_at_every_width(
    shared_page, real_site, chapter, width
):
    """The training curve drawn for this width (wide or narrow) is the one whose
    points choose: clicking its first snapshot's point plays that snapshot."""
    url = (real_site / CHAPTERS[chapter]).as_uri()
    page = _open_in(shared_page, url, width, "light")
    page.wait_for_selector(".z2r-player.z2r-js")
    points = page.locator('.tc-point[role="radio"]:visible')
    assert points.count() > 1, "the curve shown has no choosable points"
    step = points.first.get_attribute("data-step")
    points.first.click()
    page.wait_for_function(
        "(step) => { const r = document.querySelector('.z2r-player');"
        " return r.dataset.policy === step && r.dataset.policyState === 'ready'; }",
        arg=step,
        timeout=30_000,
    )


def test_the_whole_robot_stays_in_view_live(new_page, real_site):
    """The same framing in Live: the actor on MuJoCo in the page, shoved once."""
    page = _open(new_page, (real_site / CHAPTERS["ch2.5_walk"]).as_uri(), 390, "light")
    page.wait_for_selector(".z2r-player.z2r-js")
    page.click('[data-act="live"]')
    page.wait_for_function(
        "() => { const r = document.querySelector('.z2r-player');"
        " return r.dataset.mode === 'live' || r.dataset.liveError; }",
        timeout=60_000,
    )
    assert page.get_attribute(".z2r-player", "data-live-error") is None
    page.evaluate(
        "async () => { const p = Z2RPlayer.players[0]; p.pause(); await p.whenIdle(); }"
    )
    seen = page.evaluate(layout.GEOMS_IN_VIEW_LIVE, 100)
    assert seen["frames"] > 100, seen
    assert not seen["outside"], (
        f"{len(seen['outside'])} geom positions outside the viewer, first: "
        + "\n".join(seen["outside"][:10])
    )


CARD_PAINT = """() => [
  ...document.querySelectorAll('svg[id^="hero-thumb"]'),
].map(svg => ({
  id: svg.id,
  geoms: svg.querySelectorAll('.geom').length,
  unpainted: [...svg.querySelectorAll('.geom')].filter(el => {
    const cs = getComputedStyle(el);
    const paint = el.tagName === 'line' ? cs.stroke : cs.fill;
    const thin = el.tagName === 'line' && parseFloat(cs.strokeWidth) < 1;
    return paint === 'none' || thin;
  }).map(el => el.getAttribute('class')),
}))"""
"""Each front-page card's drawing: its geoms and those its own <style> failed to paint
(an id the style's `#id` selector cannot name leaves a line with no stroke)."""


def test_every_card_draws_its_robot(new_page, real_site):
    page = _open(new_page, (real_site / PAGES["front"]).as_uri(), 1280, "light")
    cards = page.evaluate(CARD_PAINT)
    assert len(cards) == len(CHAPTERS), cards
    for card in cards:
        assert card["geoms"] > 0 and not card["unpainted"], card
