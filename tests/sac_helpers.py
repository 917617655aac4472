"""The chapters' training programs loaded as modules, for the tests of their learner,
their env and loop regions, and the run plumbing they drive."""

from __future__ import annotations

import importlib.util
import signal
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SAC = REPO / "chapters" / "ch2.2_sac" / "sac.py"
WALK = REPO / "chapters" / "ch2.5_walk" / "walk.py"
RANDOMIZE = REPO / "chapters" / "ch2.7_randomize" / "randomize.py"


def module_name(path: Path) -> str:
    """The dotted name of a file's path in the repository (chapters/ch2.5_walk/walk.py
    -> chapters.ch2.5_walk.walk): the name mutmut gives the file it mutates, so a
    program loaded under it is what `python benchmarks/mutation_score.py` reaches."""
    return path.relative_to(REPO).with_suffix("").as_posix().replace("/", ".")


def load_program(path: Path):
    """A chapter's program as a module (it is a script), under its dotted name, with
    the test process's Ctrl-C handler given back (each program sets its own as it
    imports)."""
    name = module_name(path)
    if name in sys.modules:
        return sys.modules[name]
    handler = signal.getsignal(signal.SIGINT)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses resolve annotations through sys.modules
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    finally:
        signal.signal(signal.SIGINT, handler)
    return module


def load_sac():
    """Chapter 2.2's sac.py."""
    return load_program(SAC)


def load_walk_program():
    """Chapter 2.5's walk.py under its dotted name (walk_helpers.load_walk loads it as
    `walk`, for the tests of its whole runs)."""
    return load_program(WALK)


def load_randomize():
    """Chapter 2.7's randomize.py."""
    return load_program(RANDOMIZE)
