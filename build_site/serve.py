"""`serve`: build, serve site/ on 127.0.0.1, and rebuild when a source changes.

Changes are found by polling modification times (no file-watching dependency) of the
course's chapters, course.yaml, the artifacts folders (policies/), and the builder's own
templates and static files. A failed rebuild prints its errors and keeps serving the
last good site, which `build` left untouched.
"""

from __future__ import annotations

import functools
import http.server
import stat
import threading
import time
from pathlib import Path

from .write import STATIC, TEMPLATES, build

POLL_S = 0.5


def watched(root: Path) -> list[Path]:
    return [
        root / "course.yaml",
        root / "chapters",
        root / "policies",
        TEMPLATES,
        STATIC,
    ]


def snapshot(paths: list[Path]) -> dict[str, tuple[float, int]]:
    """(mtime, size) of every file under `paths`; a change in it means rebuild."""
    seen = {}
    for base in paths:
        files = [base] if base.is_file() else (base.rglob("*") if base.is_dir() else [])
        for f in files:
            if "__pycache__" in f.parts:
                continue
            try:
                st = f.stat()
            except OSError:  # removed between the listing and now (a training run's
                continue  # temp file): it is not there to rebuild from
            if stat.S_ISREG(st.st_mode):
                seen[str(f)] = (st.st_mtime, st.st_size)
    return seen


def _rebuild(root: Path, site_dir: Path, strict: bool) -> bool:
    started = time.perf_counter()
    diags = build(root, site_dir, strict)
    if diags.items:
        print(diags.report(strict), flush=True)
    ok = not diags.failed(strict)
    print(
        f"{'built' if ok else 'build failed; still serving the last good site'} "
        f"in {time.perf_counter() - started:.2f} s",
        flush=True,
    )
    return ok


class ServeError(Exception):
    """The server cannot start (its port is taken); the message says so in one
    line."""


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    """Serves site/ and nothing else: a path that cannot name a file (a NUL byte) is
    400, and one whose links lead out of site/ is 404, as if it were not there."""

    def log_message(self, format, *args):  # noqa: A002 - the stdlib's signature
        pass

    def send_head(self):
        try:
            path = Path(self.translate_path(self.path))
            inside = path.resolve().is_relative_to(Path(self.directory).resolve())
        except ValueError:
            self.send_error(400, "a path here names a file of the site")
            return None
        if not inside:
            self.send_error(404, "File not found")
            return None
        return super().send_head()


def serve(
    root: Path,
    site_dir: Path,
    port: int,
    strict: bool,
    stop: threading.Event | None = None,
) -> None:
    """Serve until interrupted (or until `stop` is set, for tests)."""
    root = root.resolve()
    site_dir = site_dir.resolve()
    for source in watched(root):
        if site_dir.is_relative_to(source.resolve()):
            raise ServeError(
                f"--site-dir {site_dir} is inside {source}, which serve watches: each "
                "build would change the sources and start the next; choose a folder "
                "outside it"
            )
    handler = functools.partial(_QuietHandler, directory=str(site_dir))
    try:  # before the build: a port in use is said at once
        server = http.server.ThreadingHTTPServer(("127.0.0.1", port), handler)
    except OSError as e:
        raise ServeError(
            f"cannot listen on 127.0.0.1:{port}: {e.strerror or e}; "
            "choose another --port"
        ) from None
    _rebuild(root, site_dir, strict)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    print(
        f"serving {site_dir} at http://127.0.0.1:{server.server_address[1]}/ (Ctrl-C "
        "to stop)",
        flush=True,
    )
    stop = stop or threading.Event()
    before = snapshot(watched(root))
    try:
        while not stop.wait(POLL_S):
            now = snapshot(watched(root))
            if now != before:
                before = now
                _rebuild(root, site_dir, strict)
    except KeyboardInterrupt:
        pass
    finally:
        server.shutdown()
        server.server_close()
