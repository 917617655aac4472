"""The built site served under a sub-path, as a GitHub project site is (`/<repo>/`).

Every link the builder writes must be relative: an absolute `/assets/...` 404s there.
The fixture course is built by the real builder and served from a folder above it;
the chapter page, its posters and the player (recorded, then live, which fetches the
runtimes and the live-play data) must load with no failed request or console error."""

from __future__ import annotations

import functools
import http.server
import threading

import pytest
from test_build_support import copy_course

from build_site import vendor, write

from .conftest import _QuietHandler
from .test_player import go_live, open_player

pytestmark = pytest.mark.browser

SUB_PATH = "zero2robot"
POSTERS = ("hero-svg", "gait-svg", "training-curve-svg", "baselines-svg")


@pytest.fixture(scope="module")
def sub_path_server(tmp_path_factory, warm_cache):
    vendor.ensure()
    top = tmp_path_factory.mktemp("host")
    root = copy_course(top / "course", warm_cache)
    diags = write.build(root, top / SUB_PATH, strict=True)
    assert not diags.failed(True), diags.report()
    handler = functools.partial(_QuietHandler, directory=str(top))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}/{SUB_PATH}"
    httpd.shutdown()
    httpd.server_close()


def test_site_under_a_sub_path_loads_the_chapter_posters_and_player(
    new_page, sub_path_server
):
    page, _ = new_page()
    failed = []
    page.on(
        "response", lambda r: r.status >= 400 and failed.append(f"{r.status} {r.url}")
    )
    page.on("requestfailed", lambda r: failed.append(f"failed {r.url}: {r.failure}"))
    page.goto(f"{sub_path_server}/index.html")
    page.click("a[href='ch0_fixture/index.html']")
    page.wait_for_url(f"{sub_path_server}/ch0_fixture/index.html")
    for poster in POSTERS:
        assert page.locator(f"svg#{poster}").count() >= 1, poster
    assert page.evaluate(
        "() => [...document.styleSheets].some(s => s.href"
        " && s.href.endsWith('/zero2robot/assets/style.css') && s.cssRules.length)"
    )
    open_player(page, page.url)
    go_live(page)
    page.click("a.course-title")
    page.wait_for_url(f"{sub_path_server}/index.html")
    assert not failed, failed
