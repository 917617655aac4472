"""Shared fixtures. Kept minimal: no autouse fixtures, nothing that changes global
state."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_build_support import copy_course

from common.envs.quadruped import QuadrupedEnv

REPO_ROOT = Path(__file__).resolve().parents[1]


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
def keep_threads():
    """walk.py's train() sets torch's thread count; give the test process its own
    back."""
    import torch

    threads = torch.get_num_threads()
    yield
    torch.set_num_threads(threads)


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
