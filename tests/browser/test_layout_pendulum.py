"""The pendulum chapter (tests/test_build_pendulum_chapter.py's course, from tiny real
sac.py runs) and its front page as a reader sees them, at 1280, 768 and 390 px, light
and dark: the layout test's checks (nothing wider than its box unless it scrolls by
design, every table fits at 1280 px, every SVG text at least 11 CSS px with AA
contrast) and no console error, on posters drawn from the pendulum's page data."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_build_pendulum_chapter import CHAPTER, make_course

from build_site import write

from . import layout
from .test_layout import WIDE, WIDTHS, _open
from .test_layout import screenshots as layout_screenshots

pytestmark = pytest.mark.browser
screenshots = layout_screenshots  # the layout test's fixture: one folder per run


@pytest.fixture(scope="module")
def pendulum_site(tmp_path_factory) -> Path:
    root = make_course(tmp_path_factory.mktemp("pendulum-layout") / "course")
    diags = write.build(root, root / "site", strict=True)
    assert not diags.failed(strict=True), diags.report()
    return root / "site"


@pytest.mark.parametrize("scheme", ["light", "dark"])
@pytest.mark.parametrize("width", WIDTHS)
def test_the_pendulum_pages_read_at_every_width(
    new_page, pendulum_site, screenshots, width, scheme
):
    found = []
    for name, rel in {
        "front": "index.html",
        "chapter": f"{CHAPTER}/index.html",
    }.items():
        page = _open(new_page, (pendulum_site / rel).as_uri(), width, scheme)
        page.screenshot(
            path=str(screenshots / f"pendulum-{name}-{width}-{scheme}.png"),
            full_page=True,
        )
        where = f"pendulum {name} at {width} px, {scheme}"
        found += [f"{where}: {p}" for p in page.evaluate(layout.OVERFLOW)]
        if width >= WIDE:
            found += [f"{where}: {p}" for p in page.evaluate(layout.TABLES_FIT)]
        text = page.evaluate(
            layout.SVG_TEXT, [layout.READABLE_PX, layout.AA_NORMAL, layout.AA_LARGE]
        )
        if name == "chapter":  # the filmstrip's, the curve's and the bars' text
            assert text["checked"] > 20, (where, text)
        found += [f"{where}: {p}" for p in text["problems"]]
    assert not found, f"{len(found)} problems:\n" + "\n".join(found)
