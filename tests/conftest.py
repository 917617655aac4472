"""Shared fixtures. Kept minimal: no autouse fixtures, nothing that changes global
state."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_build_support import copy_course

from common.envs.quadruped import QuadrupedEnv

REPO_ROOT = Path(__file__).resolve().parents[1]


SCREENSHOTS = pytest.StashKey[list[str]]()
"""Where test_layout.py's modules left this run's screenshots, for the summary to name
("" for a module that took none: the run had no --screenshots). Kept here, in the root
conftest: under pytest-xdist the controller collects nothing, so it loads no conftest
below tests/ and would never run these hooks from one."""


def pytest_addoption(parser):
    parser.addoption(
        "--screenshots",
        action="store_true",
        help="keep a screenshot of every page the layout tests check, at each width "
        "and scheme, in a folder the run names at its end (off by default, as in "
        "Playwright's own pytest plugin: a full-page screenshot costs more than all "
        "the layout checks on that page together)",
    )


@pytest.fixture(scope="session")
def note_screenshots(pytestconfig):
    """Note a module's screenshot folder (None: it took none) for the run's
    summary."""
    return lambda folder: pytestconfig.stash.setdefault(SCREENSHOTS, []).append(
        "" if folder is None else str(folder)
    )


def pytest_sessionfinish(session):
    if hasattr(session.config, "workeroutput"):  # an xdist worker
        folders = session.config.stash.get(SCREENSHOTS, [])
        session.config.workeroutput["screenshots"] = folders


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    """xdist's controller: a worker is done; keep the folders it names."""
    folders = node.config.stash.setdefault(SCREENSHOTS, [])
    folders += getattr(node, "workeroutput", {}).get("screenshots", [])


def pytest_terminal_summary(terminalreporter, config):
    folders = config.stash.get(SCREENSHOTS, [])
    for folder in filter(None, folders):
        terminalreporter.write_line(
            f"layout screenshots, one per page, width and scheme: {folder}"
        )
    if "" in folders:
        terminalreporter.write_line(
            "layout screenshots: none taken (run with --screenshots for one per "
            "page, width and scheme)"
        )


@pytest.fixture
def repo_root() -> Path:
    """The repository root, for subprocess runs (`python -m ...`) from the right
    directory."""
    return REPO_ROOT


@pytest.fixture
def env() -> QuadrupedEnv:
    """A fresh quadruped on the nominal body, not yet reset."""
    return QuadrupedEnv()


@pytest.fixture
def course(tmp_path, warm_cache) -> Path:
    """A copy of the fixture course to change, its figure cache warm."""
    return copy_course(tmp_path / "course", warm_cache)


@pytest.fixture(scope="module")
def walk():
    """chapters/ch2.5_walk/walk.py as a module."""
    from walk_helpers import load_walk

    return load_walk()


@pytest.fixture
def keep_process_state():
    """A chapter program's main(), train() or parse_config() called in the test
    process: torch's thread count and the signal handlers given back after
    (walk_helpers.process_state_kept)."""
    from walk_helpers import process_state_kept

    with process_state_kept():
        yield


@pytest.fixture(scope="session")
def warm_cache(tmp_path_factory) -> Path:
    """The fixture's figure cache after one build: copies start warm, so tests skip
    matplotlib."""
    from build_site import write

    root = copy_course(tmp_path_factory.mktemp("warm") / "course")
    diags = write.check(root)
    assert not diags.failed(), diags.report()
    write.build(root, root / "site", strict=False)
    return root / ".cache" / "figures"
