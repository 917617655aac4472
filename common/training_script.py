"""What every training script does around its loop: pick the device, size the CPU
threads, and end in one line and an exit status."""

from __future__ import annotations

import os
import sys

import torch

from common.training_run import Interrupted, RunError


def pick_device(name: str) -> torch.device:
    """`auto` takes the best device present; a named one must be there."""
    if name == "auto":
        cuda, mps = torch.cuda.is_available(), torch.backends.mps.is_available()
        name = "cuda" if cuda else "mps" if mps else "cpu"
    available = {
        "cpu": True,
        "cuda": torch.cuda.is_available(),
        "mps": torch.backends.mps.is_available(),
    }
    if name not in available:
        raise RunError(f"--device must be cpu, cuda, mps or auto, not {name!r}")
    if not available[name]:
        raise RunError(
            f"--device {name} is not available on this machine (try --device auto)"
        )
    return torch.device(name)


def set_threads(threads: int) -> int:
    """Threads for torch's intra-op pool (0: one per core), never more than the cores
    this process may use."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    cores = cores or os.cpu_count() or 1
    torch.set_num_threads(min(threads, cores) if threads else cores)
    return torch.get_num_threads()


def run_script(prog: str, train, cfg) -> int:
    """A training script's `main`: run `train(cfg)` and turn every way it can end into
    one line and an exit status (0, 1, or 130 for Ctrl-C)."""
    try:
        train(cfg)
    except RunError as e:
        raise SystemExit(f"{prog}: error: {e}") from None
    except Interrupted as e:
        print(f"\n{prog}: {e}", file=sys.stderr)
        return 130
    except FloatingPointError as e:
        print(f"\n{prog}: error: {e}", file=sys.stderr)
        return 1
    except OSError as e:  # a full disk, a folder made read-only mid-run
        where = f" {e.filename}" if e.filename else ""
        print(f"\n{prog}: error: cannot write{where}: {e.strerror}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # Ctrl-C while the final artifacts are being made
        print(
            f"\n{prog}: interrupted while finishing: --out keeps its previous "
            "artifacts and the training is checkpointed; continue with the same flags "
            "plus --resume",
            file=sys.stderr,
        )
        return 130
    return 0
