"""Gather everything, validate everything, then write: the build's one data flow.

`gather` reads the course and renders every page into memory, collecting every problem
in one Diagnostics. Only when nothing failed does `write_site` put the files into a
fresh sibling folder of site/ and swap it in with two renames (site/ -> old, new ->
site/), so a reader or a crash sees the old site or the new one, and a failed build
leaves the old one untouched. A folder that was not written by this builder (it lacks
the marker file) is never replaced. When the old site cannot be removed after the swap
(an immutable file, Ctrl-C), the message says that the new one is in and what is left,
and the next build removes it.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from jinja2 import Environment, FileSystemLoader, StrictUndefined, TemplateError

from common.atomic import atomic_write_text
from common.diagnostics import Diagnostics

from . import player, vendor
from .code_style import code_css
from .course import Course, load_course
from .figures import FigureCache
from .home import render_index
from .notebook import colab_url, notebook_json, notebook_name
from .page import render_chapter, shown_regions
from .regions import lock_text

PACKAGE = Path(__file__).parent
TEMPLATES = PACKAGE / "templates"
STATIC = PACKAGE / "static"
LOCK_CODES = ("lock-stale", "lock-missing", "lock-orphan", "lock-malformed")
"""The problems `lock` is there to fix: it re-pins despite them, and refuses for any
other."""
MARKER = ".zero2robot-site"
"""Written into every site this builder makes; a folder without it is not ours to
replace."""


@dataclass
class SiteFiles:
    """The whole site, in memory: file contents, files to copy, and whether runtimes are
    needed."""

    files: dict[str, bytes] = field(default_factory=dict)
    copies: list[tuple[Path, str]] = field(default_factory=list)
    needs_runtimes: bool = False


def make_jinja() -> Environment:
    return Environment(
        loader=FileSystemLoader(TEMPLATES),
        autoescape=True,
        undefined=StrictUndefined,
        keep_trailing_newline=True,
    )


def _template_error(diags: Diagnostics, e: TemplateError) -> None:
    """Report a template failure at the template line it happened on (from the
    traceback)."""
    path, line = TEMPLATES, getattr(e, "lineno", None) or 1
    if getattr(e, "filename", None):
        path = Path(e.filename)
    for frame in traceback.extract_tb(e.__traceback__):
        if frame.filename.endswith(".html"):
            path, line = Path(frame.filename), frame.lineno
    diags.error(path, line, "template", f"{type(e).__name__}: {e}")


def gather(
    root: Path, cache_writable: bool
) -> tuple[Diagnostics, Course | None, SiteFiles]:
    """Read and render the whole course; the diagnostics say whether the files may be
    written."""
    root = root.resolve()
    diags = Diagnostics(root)
    site = SiteFiles()
    player.check_robots(diags)  # the robot table's live rules, whatever the course
    course = load_course(root, diags)
    if course is None:
        return diags, None, site
    jinja = make_jinja()
    figures = FigureCache(root / ".cache" / "figures", writable=cache_writable)
    for ch in course.chapters:
        url = colab_url(course, ch)
        try:
            page = render_chapter(
                course,
                ch,
                diags,
                jinja,
                figures,
                url,
                notebook_name(ch) if url else None,
            )
        except TemplateError as e:
            _template_error(diags, e)
            continue
        site.files[f"{ch.name}/index.html"] = page.html.encode("utf-8")
        if url:
            site.files[f"{ch.name}/{notebook_name(ch)}"] = notebook_json(
                course, ch
            ).encode("utf-8")
        site.needs_runtimes |= page.uses_player
        site.files.update(
            {f"assets/{dest}": data for dest, data in page.assets.items()}
        )
    try:
        index = render_index(course, jinja, figures, diags)
    except TemplateError as e:
        _template_error(diags, e)
        index = ""
    site.files["index.html"] = index.encode("utf-8")
    site.files["assets/style.css"] = (
        (STATIC / "style.css").read_text(encoding="utf-8") + code_css()
    ).encode("utf-8")
    site.files["assets/favicon.svg"] = (STATIC / "favicon.svg").read_bytes()
    for script in ("exercises.js", "outline.js"):
        site.files[f"assets/{script}"] = (STATIC / script).read_bytes()
    if site.needs_runtimes:
        site.copies += player.assets()
    for src, dest in site.copies:
        if not Path(src).is_file():
            diags.error(
                src,
                1,
                "file-missing",
                f"the player needs {dest} in site/assets/, but {src} does not exist",
            )
    site.files[MARKER] = (
        b"Built by python -m build_site; `build` replaces this folder as a whole.\n"
    )
    return diags, course, site


def check_site_dir(site_dir: Path, diags: Diagnostics) -> None:
    """Refuse to replace a non-empty folder this builder did not make, or one it
    cannot."""
    if site_dir.exists() and (
        not site_dir.is_dir()
        or (any(site_dir.iterdir()) and not (site_dir / MARKER).is_file())
    ):
        diags.error(
            site_dir,
            1,
            "site-dir",
            f"{site_dir} exists and was not made by this builder (no {MARKER}); "
            f"refusing to replace it: choose another --site-dir or remove it yourself",
        )
    elif site_dir.is_dir() and (locked := _first_unwritable(site_dir)) is not None:
        diags.error(
            site_dir,
            1,
            "site-dir",
            f"{diags.rel(locked)} is read-only, so the old site "
            f"cannot be removed: make it writable (chmod -R u+w {diags.rel(site_dir)}) "
            f"or choose another --site-dir",
        )


def _first_unwritable(folder: Path) -> Path | None:
    """The first folder under (and including) `folder` whose entries cannot be
    deleted."""
    for here, _, _ in os.walk(folder):
        if not os.access(here, os.W_OK | os.X_OK):
            return Path(here)
    return None


def _write_file(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)


def write_site(site: SiteFiles, site_dir: Path) -> None:
    """Write everything into a sibling temp folder, then swap it in for site_dir."""
    site_dir = site_dir.resolve()
    site_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{site_dir.name}.new-", dir=site_dir.parent))
    try:
        for rel, data in site.files.items():
            _write_file(tmp / rel, data)
        for src, dest in site.copies:
            path = tmp / "assets" / dest
            path.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, path)
        if site.needs_runtimes:
            _copy_runtimes(tmp / "assets")
        os.chmod(tmp, 0o755)
        _swap(tmp, site_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _copy_runtimes(assets: Path) -> None:
    """The browser runtimes, fetched at their pinned versions and integrity-checked on
    first use."""
    vendor.copy_into(assets)


class OldSiteLeft(Exception):
    """The new site is in place, but a replaced one (this build's or a failed build's)
    could not be removed; the next build tries again."""

    def __init__(self, left: list[Path], cause: BaseException):
        super().__init__(left, cause)
        self.left, self.cause = left, cause


class SwapInterrupted(KeyboardInterrupt):
    """Ctrl-C while the replaced site was being removed: the new one is in place."""

    def __init__(self, left: list[Path]):
        super().__init__(left)
        self.left = left


def _swap(new: Path, site_dir: Path) -> None:
    """Rename the new site in; then remove the old one and whatever replaced sites a
    failed or interrupted build left beside it (they carry this builder's names)."""
    leftovers = _leftovers(site_dir)
    if not site_dir.exists():
        os.rename(new, site_dir)
    else:
        old = Path(
            tempfile.mkdtemp(prefix=f".{site_dir.name}.old-", dir=site_dir.parent)
        )
        os.rmdir(old)
        os.rename(site_dir, old)
        try:
            os.rename(new, site_dir)
        except BaseException:
            os.rename(old, site_dir)  # put the previous site back
            raise
        leftovers.insert(0, old)
    try:
        for folder in leftovers:
            _remove(folder)
    except KeyboardInterrupt:
        raise SwapInterrupted([f for f in leftovers if f.exists()]) from None
    except OSError as e:
        raise OldSiteLeft([f for f in leftovers if f.exists()], e) from None


def _leftovers(site_dir: Path) -> list[Path]:
    """Replaced sites that a build whose cleanup failed or was stopped left beside
    site_dir: folders named as `_swap` names them (`.site.old-*`) that also carry the
    marker. A folder with that name but no marker is someone's own, and is never
    touched: the name alone proves nothing. (A `.site.new-*` folder is removed by the
    build that wrote it, or is being written by another build right now: it is left
    alone.)"""
    return sorted(
        p
        for p in site_dir.parent.glob(f".{site_dir.name}.old-*")
        if p.is_dir() and not p.is_symlink() and _is_ours(p)
    )


def _is_ours(folder: Path) -> bool:
    marker = folder / MARKER
    return marker.is_file() and not marker.is_symlink()


def _remove(folder: Path) -> None:
    """Delete the replaced site, read-only parts included (it was ours: it had the
    marker). The marker goes last, so a removal stopped halfway leaves a folder the
    next build still recognises as its own."""

    def writable_then_retry(func, path, _exc_info):
        os.chmod(os.path.dirname(path), 0o755)
        func(path)

    for entry in folder.iterdir():
        if entry.name == MARKER:
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, onerror=writable_then_retry)
        else:
            _unlink(entry)
    _unlink(folder / MARKER)
    folder.rmdir()


def _unlink(path: Path) -> None:
    try:
        path.unlink(missing_ok=True)
    except PermissionError:
        os.chmod(path.parent, 0o755)
        path.unlink(missing_ok=True)


def _describe(e: BaseException) -> str:
    if isinstance(e, PermissionError):
        where = f" ({e.filename})" if e.filename else ""
        return (
            f"permission denied{where}: make site/ and its folder writable, or "
            "choose another --site-dir"
        )
    return f"{type(e).__name__}: {e}"


def build(root: Path, site_dir: Path, strict: bool) -> Diagnostics:
    """Fetch the runtimes, gather, validate, and (only if nothing failed) write the
    site.

    The runtimes come first because pages record their sizes (the player's download
    progress): rendered before a first fetch, a page would differ from the next
    build's."""
    try:
        vendor.ensure()
        fetch_error = None
    except vendor.VendorError as e:
        fetch_error = e  # an error only if some page needs the player
    diags, _, site = gather(root, cache_writable=True)
    if fetch_error is not None and site.needs_runtimes:
        diags.error(vendor.CACHE_ROOT, 1, "vendor", str(fetch_error))
    check_site_dir(site_dir, diags)
    if not diags.failed(strict):
        try:
            write_site(site, site_dir)
        except OldSiteLeft as e:
            diags.error(site_dir, 1, "write", left_behind(e.left, e.cause, diags))
        except Exception as e:  # noqa: BLE001 - a runtime fetch or a disk problem: report, keep the old site
            diags.error(
                site_dir, 1, "write", f"{_describe(e)}; the previous site is untouched"
            )
    return diags


def left_behind(left: list[Path], cause: BaseException, diags: Diagnostics) -> str:
    """What a swap that could not clean up did: the new site is in; these are left."""
    return (
        "the new site is in place, but the replaced one could not be removed "
        f"({type(cause).__name__}: {cause}): {', '.join(diags.rel(p) for p in left)} "
        f"{'is' if len(left) == 1 else 'are'} left, partly deleted; once it can be "
        "deleted (chattr -i, chmod -R u+w) the next build removes it"
    )


def check(root: Path) -> Diagnostics:
    """Everything build validates; nothing written (the figure cache is only read)."""
    diags, _, _ = gather(root, cache_writable=False)
    return diags


def lock(root: Path) -> tuple[Diagnostics, list[Path]]:
    """Re-pin every chapter's regions.lock to the regions its page shows now.

    Refuses (writing nothing) while the course has problems other than the lock's
    own."""
    found, course, _ = gather(root, cache_writable=False)
    other = [d for d in found.items if d.code not in LOCK_CODES]
    diags = Diagnostics(found.root, other)
    if course is None or diags.failed():
        return diags, []
    jinja = make_jinja()
    pending = [
        (ch, lock_text(shown_regions(course, ch, Diagnostics(found.root), jinja)))
        for ch in course.chapters
    ]
    written = []
    for ch, text in pending:
        if ch.lock_text != text:
            atomic_write_text(ch.lock_path, text)
            written.append(ch.lock_path)
    return diags, written
