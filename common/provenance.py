"""What a run record says about where its numbers came from: the sha256 of the code
that made them and the versions of the packages it ran on.

The builder compares these hashes with today's files to say when a committed run is
older than the code on the page (stale), and `tools/sweep.py --resume` to decide whether
a finished run can be reused.
"""

from __future__ import annotations

import hashlib
import platform
from pathlib import Path


def sha256_of(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def code_hashes(program: Path, env_dir: Path, root: Path) -> dict[str, str]:
    """sha256 of the training script and of every .py and .xml file of its env, keyed
    by repository-relative path."""
    files = [program.resolve()] + sorted(
        p for p in env_dir.iterdir() if p.suffix in (".py", ".xml")
    )
    return {p.relative_to(root).as_posix(): sha256_of(p) for p in files}


def versions() -> dict[str, str]:
    """The versions that decide a run's numbers, bit for bit."""
    import mujoco
    import numpy
    import onnx
    import onnxruntime
    import scipy
    import torch

    return {
        "python": platform.python_version(),
        "torch": torch.__version__,
        "mujoco": mujoco.__version__,
        "onnx": onnx.__version__,
        "onnxruntime": onnxruntime.__version__,
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
    }
