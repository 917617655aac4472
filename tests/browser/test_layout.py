"""The real chapters and the front page as a reader sees them, at 1280, 768 and 390 px,
light and dark: nothing wider than its box unless it scrolls by design, no sideways page
scroll, every SVG text at least 11 CSS px with AA contrast, the whole robot in the
viewer on every frame of the hero episode, and no console error (the new_page fixture).

Each width and scheme leaves a full-page screenshot of every page in one folder of this
run (its path is printed at the end of the run), for a person to look at.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from test_build_real_chapter import _ready as real_course_ready
from test_build_support import REPO_ROOT

from build_site import write

from . import layout
from .conftest import SCREENSHOTS

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(
        not real_course_ready(), reason="the real chapter has not landed"
    ),
]

CHAPTERS = {"ch2.2": "ch2.2_sac/index.html", "ch2.5": "ch2.5_walk/index.html"}
PAGES = {"front": "index.html", **CHAPTERS}
WIDTHS = (1280, 768, 390)
WIDE = 1280
"""From this width on, every table fits its column without a scroller."""


@pytest.fixture(scope="module")
def real_site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("layout-site")
    diags = write.build(REPO_ROOT, out, strict=True)
    assert not diags.failed(strict=True), diags.report()
    return out


@pytest.fixture(scope="module")
def screenshots(tmp_path_factory, pytestconfig) -> Path:
    folder = tmp_path_factory.mktemp("layout-screenshots")
    pytestconfig.stash[SCREENSHOTS] = folder
    return folder


def _open(new_page, url: str, width: int, scheme: str):
    page, _ = new_page(
        viewport={"width": width, "height": 900},
        color_scheme=scheme,
        reduced_motion="reduce",  # no autoplay: every run sees the same frame
    )
    page.goto(url, wait_until="load")
    return page


@pytest.mark.parametrize("scheme", ["light", "dark"])
@pytest.mark.parametrize("width", WIDTHS)
def test_pages_read_at_every_width(new_page, real_site, screenshots, width, scheme):
    found = []
    for name, rel in PAGES.items():
        page = _open(new_page, (real_site / rel).as_uri(), width, scheme)
        if name in CHAPTERS:
            page.wait_for_selector(".z2r-player.z2r-js")
        page.screenshot(
            path=str(screenshots / f"{name}-{width}-{scheme}.png"), full_page=True
        )
        where = f"{name} at {width} px, {scheme}"
        found += [f"{where}: {p}" for p in page.evaluate(layout.OVERFLOW)]
        if width >= WIDE:  # a scroller is for a phone: here every table fits
            found += [f"{where}: {p}" for p in page.evaluate(layout.TABLES_FIT)]
        text = page.evaluate(
            layout.SVG_TEXT, [layout.READABLE_PX, layout.AA_NORMAL, layout.AA_LARGE]
        )
        if name in CHAPTERS:  # the front page's thumbnails have no text
            assert text["checked"] > 20, (where, text)
        found += [f"{where}: {p}" for p in text["problems"]]
    assert not found, f"{len(found)} problems:\n" + "\n".join(found)


@pytest.mark.parametrize("chapter", CHAPTERS)
@pytest.mark.parametrize("width", WIDTHS)
def test_the_whole_robot_stays_in_view_on_every_frame(
    new_page, real_site, width, chapter
):
    page = _open(new_page, (real_site / CHAPTERS[chapter]).as_uri(), width, "light")
    page.wait_for_selector(".z2r-player.z2r-js")
    seen = page.evaluate(layout.GEOMS_IN_VIEW)
    assert seen["frames"] > 100, seen
    assert not seen["outside"], (
        f"{len(seen['outside'])} geom positions outside the viewer, first: "
        + "\n".join(seen["outside"][:10])
    )


def test_the_whole_robot_stays_in_view_live(new_page, real_site):
    """The same framing in Live: the actor on MuJoCo in the page, shoved once."""
    page = _open(new_page, (real_site / CHAPTERS["ch2.5"]).as_uri(), 390, "light")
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
