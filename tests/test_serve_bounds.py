"""`serve` serves site/ and nothing else, and survives what happens around it (issue
38): a NUL byte in a URL is 400 (V14), a link in site/ that leads out of it is 404
(V18), a file removed while the sources are scanned is no crash (V21), and a site
folder inside the watched sources is refused, not rebuilt for ever (B05)."""

from __future__ import annotations

import functools
import http.client
import http.server
import threading
from pathlib import Path

import pytest

from build_site import serve


@pytest.fixture
def served(tmp_path):
    """A folder served by serve's own handler on 127.0.0.1: (folder, port)."""
    site = tmp_path / "site"
    site.mkdir()
    (site / "index.html").write_text("home\n", encoding="utf-8")
    handler = functools.partial(serve._QuietHandler, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield site, server.server_address[1]
    server.shutdown()
    server.server_close()


def status(port: int, url: str) -> int:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    try:
        conn.request("GET", url)
        return conn.getresponse().status
    finally:
        conn.close()


def test_a_nul_byte_in_the_url_is_a_bad_request(served):
    _, port = served
    assert status(port, "/%00") == 400
    assert status(port, "/index.html") == 200


def test_a_link_out_of_the_site_is_not_served(served, tmp_path):
    site, port = served
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret").write_text("not the site's\n", encoding="utf-8")
    (site / "etclink").symlink_to(outside, target_is_directory=True)
    (site / "inner").mkdir()
    (site / "inner" / "page.html").write_text("in\n", encoding="utf-8")
    (site / "innerlink").symlink_to(site / "inner", target_is_directory=True)
    assert status(port, "/etclink/secret") == 404
    assert status(port, "/innerlink/page.html") == 200


def test_a_file_removed_while_the_sources_are_scanned_is_skipped(tmp_path, monkeypatch):
    (tmp_path / "kept").write_text("x", encoding="utf-8")
    gone = tmp_path / "gone"
    real_rglob, real_is_file = Path.rglob, Path.is_file
    # listed and found to be a file, then removed before its stat (a training run's
    # temp file renamed away)
    monkeypatch.setattr(Path, "rglob", lambda self, p: [*real_rglob(self, p), gone])
    monkeypatch.setattr(
        Path, "is_file", lambda self: self == gone or real_is_file(self)
    )
    assert list(serve.snapshot([tmp_path])) == [str(tmp_path / "kept")]


def test_a_site_folder_inside_the_watched_sources_is_refused(tmp_path):
    root = tmp_path / "course"
    (root / "chapters" / "ch").mkdir(parents=True)
    site = root / "chapters" / "ch" / "site"
    with pytest.raises(serve.ServeError) as e:
        serve.serve(root, site, 0, False, threading.Event())
    assert str(e.value) == (
        f"--site-dir {site} is inside {root / 'chapters'}, which serve watches: each "
        "build would change the sources and start the next; choose a folder outside it"
    )
    assert not site.exists()
