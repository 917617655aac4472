"""Browser-suite set-up: runtimes, artifacts, one test site, a 127.0.0.1 server,
headless Chromium.

Made once per session and shared: the vendor cache (fetched on first use into
.cache/vendor/), the test site in a temp dir, and one Chromium. Each test gets a fresh
page (new_page), or one kept for its module's tests (shared_page), that fails the test
on any console error or uncaught exception.
"""

from __future__ import annotations

import functools
import http.server
import json
import os
import shutil
import threading
from pathlib import Path

import mujoco
import pytest

from build_site import vendor
from common.envs.quadruped.config import MJCF_PATH
from common.envs.quadruped.rollout import load_rollout
from common.envs.quadruped.spec import env_spec

from . import fixtures, pages

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
REAL_ARTIFACTS = vendor.REPO_ROOT / "policies" / "ch2.5_walk"
CHAPTER = "ch2.5_walk"
"""The real walk.py artifacts when they exist, else the fixture WALKER."""
FALL = "fall"
"""A second chapter: the fixture actor that falls, for the fall rule and the "fell at"
line."""
SNAP = "snapshots"
"""A third chapter: a v2 run with training snapshots, its curve poster on the page."""
TINY_RUN = Path("/work/wt/tinyrun")
"""A tiny real walk.py v2 run (real SAC actors per snapshot), where this machine has
one."""
FIXTURE_RUN = (
    vendor.REPO_ROOT / "tests" / "fixtures" / "course" / "policies" / "ch0_fixture"
)
"""The fixture course's v2 run (lookup-table actors standing in for learned ones)."""


def pytest_collection_modifyitems(items):
    if CHROMIUM.exists():
        return
    skip = pytest.mark.skip(
        reason=(
            f"{CHROMIUM} not found: install Debian's chromium to run the browser tests"
        )
    )
    for item in items:
        if "browser" in item.keywords:
            item.add_marker(skip)


def snapshot_run() -> Path:
    """The v2 run the SNAP chapter plays: the real chapter's once it has snapshots, else
    the tiny real run, else the fixture course's."""
    real = REAL_ARTIFACTS / "run.json"
    if real.is_file() and json.loads(real.read_text(encoding="utf-8")).get("snapshots"):
        return REAL_ARTIFACTS
    return TINY_RUN if (TINY_RUN / "run.json").is_file() else FIXTURE_RUN


def real_artifacts() -> bool:
    return (REAL_ARTIFACTS / "hero_rollout.json").is_file() and (
        REAL_ARTIFACTS / "walk_actor.onnx"
    ).is_file()


def recorded_mujoco() -> str | None:
    """The MuJoCo version the committed run recorded its rollouts with (run.json)."""
    run = REAL_ARTIFACTS / "run.json"
    if not run.is_file():
        return None
    return json.loads(run.read_text(encoding="utf-8"))["versions"]["mujoco"]


def hero_artifacts(tmp: Path) -> tuple[Path, dict, str]:
    """(artifacts dir, hero rollout, where from) for the hero chapter.

    The committed run, when its MuJoCo is the installed one. After a MuJoCo bump and
    before the retrain, its recording is another engine's (4.0.1 and 4.1.0 part from
    the third step on the quadruped), so comparing the browser with it would measure
    the version change, not the player: the committed actor is then re-recorded from
    the same hero seed with the installed MuJoCo into `tmp`, as walk.py would."""
    rollout = load_rollout(REAL_ARTIFACTS / "hero_rollout.json")
    if recorded_mujoco() == mujoco.__version__:
        return REAL_ARTIFACTS, rollout, str(REAL_ARTIFACTS)
    shutil.copytree(REAL_ARTIFACTS, tmp, ignore=shutil.ignore_patterns("seeds"))
    rerecorded = fixtures.make_rollout(
        tmp / "walk_actor.onnx", tmp / "hero_rollout.json", rollout["seed"]
    )
    return (
        tmp,
        rerecorded,
        f"{REAL_ARTIFACTS}'s actor re-recorded with mujoco {mujoco.__version__} "
        f"(the committed rollout is mujoco {recorded_mujoco()}'s; retrain pending)",
    )


def pytest_report_header(config):
    if not real_artifacts():
        which = "the fixture WALKER (no walk.py artifacts yet)"
    elif recorded_mujoco() == mujoco.__version__:
        which = str(REAL_ARTIFACTS)
    else:
        which = (
            f"{REAL_ARTIFACTS}'s actor, re-recorded with mujoco {mujoco.__version__} "
            f"(committed with {recorded_mujoco()})"
        )
    return f"browser tests: hero chapter from {which}; snapshots from {snapshot_run()}"


TEST_SHOVE = {"force_n": 45.0, "control_steps": 3, "axis": "x", "body": "torso"}
"""The FALL chapter's env spec carries this shove (not the env's own), so a test can
tell that the player applies the spec's shove rather than a constant of its own."""


def _fixture_chapter(d: Path, weights: dict, spec: dict | None = None) -> dict:
    onnx = fixtures.make_actor_onnx(d / "walk_actor.onnx", **weights)
    rollout = fixtures.make_rollout(onnx, d / "hero_rollout.json")
    if spec is not None:
        rollout["spec"] = spec
    return {"dir": d, "rollout": rollout, "spec": spec or env_spec()}


@pytest.fixture(scope="session")
def artifacts(tmp_path_factory) -> dict:
    """Per chapter: {artifacts dir, rollout}; fixture ONNX files and rollouts are made
    here.

    Every chapter runs the shipped MJCF (common/envs/quadruped/quadruped.xml), as the
    page does."""
    root = tmp_path_factory.mktemp("artifacts")
    if real_artifacts():
        hero_dir, rollout, _ = hero_artifacts(root / CHAPTER)
        hero = {"dir": hero_dir, "rollout": rollout, "spec": rollout["spec"]}
    else:
        hero = _fixture_chapter(root / CHAPTER, fixtures.WALKER)
    fall = _fixture_chapter(
        root / FALL, fixtures.FALLER, {**env_spec(), "shove": TEST_SHOVE}
    )
    # a copy, so no test can touch the run it plays
    snap_dir = shutil.copytree(snapshot_run(), root / SNAP)
    snap_rollout = load_rollout(snap_dir / "hero_rollout.json")
    snap = {"dir": snap_dir, "rollout": snap_rollout, "spec": snap_rollout["spec"]}
    return {CHAPTER: hero, FALL: fall, SNAP: snap}


@pytest.fixture(scope="session")
def site(tmp_path_factory, artifacts) -> Path:
    """The test site's root folder; one page per chapter at
    <root>/<chapter>/index.html."""
    vendor.ensure()
    root = tmp_path_factory.mktemp("site")
    for name, a in artifacts.items():
        pages.build_site(
            root,
            name,
            a["dir"],
            a["rollout"],
            a["spec"],
            MJCF_PATH,
            builders_poster=name == CHAPTER,
        )
    return root


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="session")
def server(site):
    """Base URL of a static server on 127.0.0.1 serving the test site, no special
    headers."""
    httpd = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(_QuietHandler, directory=str(site))
    )
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


@pytest.fixture(scope="session")
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(
            executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True
        )
        yield b
        b.close()


@pytest.fixture(params=["http", "file"])
def url_of(request, server, site):
    """`url_of(chapter)`: the chapter page over the local server, then (second run) over
    file://."""
    if request.param == "http":
        return lambda chapter: f"{server}/{chapter}/index.html"
    return lambda chapter: (site / chapter / "index.html").as_uri()


class ConsoleWatch:
    """Console errors and uncaught exceptions of a page; `allow` takes substrings that
    are expected."""

    def __init__(self, page):
        self.errors: list[str] = []
        self.allowed: list[str] = []
        page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        page.on("pageerror", lambda e: self.errors.append(f"uncaught: {e}"))

    def allow(self, substring: str) -> None:
        self.allowed.append(substring)

    def unexpected(self) -> list[str]:
        return [e for e in self.errors if not any(a in e for a in self.allowed)]


JS_COVERAGE = os.environ.get("Z2R_JS_COVERAGE")
"""A file to which each test page appends which of the player's functions ran
(tools/js_coverage.py lists those no test ran); unset, nothing is measured."""


class JsCoverage:
    """V8's function coverage of one page (Chromium's DevTools protocol): per player
    script, the source offsets of the functions called at least once."""

    def __init__(self, ctx, page):
        self.cdp = ctx.new_cdp_session(page)
        self.cdp.send("Profiler.enable")
        self.cdp.send(
            "Profiler.startPreciseCoverage", {"callCount": True, "detailed": False}
        )

    def append_to(self, path: str) -> None:
        ran: dict[str, list[int]] = {}
        for script in self.cdp.send("Profiler.takePreciseCoverage")["result"]:
            name = script["url"].rsplit("/", 1)[-1].split("?")[0]
            if name.startswith("player"):
                ran.setdefault(name, []).extend(
                    f["ranges"][0]["startOffset"]
                    for f in script["functions"]
                    if f["ranges"][0]["count"] > 0
                )
        # one unbuffered write of the whole line, appended: the pytest-xdist workers
        # share the file, and each line stays whole
        with open(path, "ab", buffering=0) as f:
            f.write((json.dumps(ran) + "\n").encode("utf-8"))


@pytest.fixture
def new_page(browser):
    """`new_page(**context options) -> (page, console)`; any unexpected console error
    fails the test."""
    made = []

    def make(**options):
        ctx = browser.new_context(**options)
        page = ctx.new_page()
        watch = ConsoleWatch(page)
        coverage = JsCoverage(ctx, page) if JS_COVERAGE else None
        made.append((ctx, watch, coverage))
        return page, watch

    yield make
    errors = [e for _, w, _ in made for e in w.unexpected()]
    for ctx, _, coverage in made:
        if coverage:
            coverage.append_to(JS_COVERAGE)
        ctx.close()
    assert not errors, f"console errors: {json.dumps(errors, indent=1)}"


FAILED = pytest.StashKey[bool]()
"""Set on a test whose call failed: shared_page then drops the pages it used."""


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    report = yield
    if report.when == "call" and report.failed:
        item.stash[FAILED] = True
    return report


class SharedPages:
    """A module's pages kept between its tests, one per key: loading a chapter page
    and starting Live cost more than most checks on it, and a parametrized test's
    cases differ only in what they set on it (a slider, a viewport)."""

    KEEP = 8
    """The most pages kept at once: the least recently used is closed past that (a
    test asking for it again gets a new one), so that no module holds a Chromium page
    per case. A module that reads the same pages in several tests may keep more
    (SHARED_PAGES in the module)."""

    def __init__(self, browser, keep: int = KEEP):
        self.browser, self.keep = browser, keep
        self.kept: dict = {}  # key -> (context, page, console, coverage), oldest first

    def get(self, key, setup, options: dict):
        if key in self.kept:
            self.kept[key] = self.kept.pop(key)  # the most recently used, now
        else:
            while len(self.kept) >= self.keep:
                self.drop(next(iter(self.kept)))
            ctx = self.browser.new_context(**options)
            page = ctx.new_page()
            watch = ConsoleWatch(page)
            coverage = JsCoverage(ctx, page) if JS_COVERAGE else None
            self.kept[key] = (ctx, page, watch, coverage)
            try:
                setup(page)
            except BaseException:
                self.drop(key)
                raise
        return self.kept[key][1], self.kept[key][2]

    def drop(self, key) -> None:
        if key not in self.kept:  # closed already: a test used it twice
            return
        ctx, _, _, coverage = self.kept.pop(key)
        if coverage:
            coverage.append_to(JS_COVERAGE)
        ctx.close()


@pytest.fixture(scope="module")
def _shared_pages(browser, request):
    pages = SharedPages(
        browser, getattr(request.module, "SHARED_PAGES", SharedPages.KEEP)
    )
    yield pages
    for key in list(pages.kept):
        pages.drop(key)


@pytest.fixture
def shared_page(request, _shared_pages):
    """`shared_page(key, setup, **context options) -> (page, console)`: the module's
    page for `key`, made (a new context with `options`, then `setup(page)`: load it,
    say) by the first test that asks for that key and kept for the module's later
    ones, which must each set what they test on it themselves (so `key` must name
    everything `setup` and `options` fix). As new_page: any unexpected console error
    the page has had since it was made fails the test. A failed test drops the pages
    it used, for the next to make afresh."""
    used = []

    def get(key, setup, **options):
        page, watch = _shared_pages.get(key, setup, options)
        used.append((key, watch))
        return page, watch

    yield get
    errors = list(dict.fromkeys(e for _, w in used for e in w.unexpected()))
    if errors or request.node.stash.get(FAILED, False):
        for key in dict.fromkeys(k for k, _ in used):
            _shared_pages.drop(key)
    assert not errors, f"console errors: {json.dumps(errors, indent=1)}"
