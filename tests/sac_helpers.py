"""Chapter 2.2's sac.py loaded as a module, for the tests of its learner and of the run
plumbing it drives."""

from __future__ import annotations

import importlib.util
import signal
import sys
from pathlib import Path

SAC = Path(__file__).resolve().parents[1] / "chapters" / "ch2.2_sac" / "sac.py"
MODULE = "chapters.ch2.2_sac.sac"
"""Its path as a dotted name: the name mutmut gives the file it mutates, so that
`python benchmarks/mutation_score.py --learner` reaches it through these tests."""


def load_sac():
    """sac.py as a module (it is a script), with the test process's Ctrl-C handler
    given back (sac.py sets its own as it imports)."""
    if MODULE in sys.modules:
        return sys.modules[MODULE]
    handler = signal.getsignal(signal.SIGINT)
    spec = importlib.util.spec_from_file_location(MODULE, SAC)
    module = importlib.util.module_from_spec(spec)
    sys.modules[MODULE] = module  # dataclasses resolve annotations through sys.modules
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[MODULE]
        raise
    finally:
        signal.signal(signal.SIGINT, handler)
    return module
