"""What the walk.py tests share: the script loaded as a module, its tiny-budget command
line, and the exported actor run through onnxruntime."""

from __future__ import annotations

import contextlib
import importlib.util
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort

REPO = Path(__file__).resolve().parents[1]
WALK = REPO / "chapters" / "ch2.5_walk" / "walk.py"
TINY_NETWORKS = [
    "--hidden_dim",
    "32",
    "--batch_size",
    "32",
    "--threads",
    "1",
    "--eval_episodes",
    "2",
    "--final_eval_episodes",
    "3",
]
"""Small networks and few held-out starts: every tiny-budget run's flags but its
schedule."""
TINY = [
    "--total_steps",
    "600",
    "--learning_starts",
    "200",
    "--eval_every",
    "200",
    *TINY_NETWORKS,
]
"""A whole run in seconds: 400 gradient steps, evaluations at 200 and 400, final 600."""
ARTIFACTS = [
    "walk_actor.onnx",
    "hero_rollout.json",
    "training_curve.csv",
    "training_evals.csv",
    "train.log",
]
"""The members of run.json's artifact_sha256 (docs/artifacts.md); run.json completes
the set."""


def load_walk():
    """walk.py as a module (it is a script, not a package member), with the test
    process's Ctrl-C handler given back (walk.py sets its own as it imports), as
    tests/sac_helpers.py's load_program does."""
    handler = signal.getsignal(signal.SIGINT)
    spec = importlib.util.spec_from_file_location("walk", WALK)
    walk = importlib.util.module_from_spec(spec)
    sys.modules["walk"] = (
        walk  # dataclasses resolve string annotations through sys.modules
    )
    try:
        spec.loader.exec_module(walk)
    finally:
        signal.signal(signal.SIGINT, handler)
    return walk


@contextlib.contextmanager
def process_state_kept():
    """A chapter program's main() or train() run in the test process sets torch's
    thread count and its own Ctrl-C and SIGTERM handlers: give the test process its own
    back after, however the call ended."""
    import torch

    threads = torch.get_num_threads()
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        torch.set_num_threads(threads)
        for s, handler in handlers.items():
            signal.signal(s, handler)


def walk_command(out: Path, *extra: str) -> list[str]:
    return [sys.executable, str(WALK), *TINY, "--out", str(out), *extra]


def run_walk(out: Path, *extra: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(
        walk_command(out, *extra),
        capture_output=True,
        text=True,
        check=check,
        timeout=300,
    )


def onnx_actions(path: Path, obs: np.ndarray) -> np.ndarray:
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    return session.run(None, {"obs": obs.astype(np.float32)})[0]


def onnx_metadata(path: Path) -> dict[str, str]:
    return {p.key: p.value for p in onnx.load(str(path)).metadata_props}


def ignores_velocity(act, rng: np.random.Generator) -> tuple[bool, bool]:
    """(outputs unchanged when only obs 20..22 change, outputs changed when obs 0..19
    do) for a batched policy `act(obs [n, 23]) -> actions`."""
    obs = rng.normal(size=(64, 23)).astype(np.float32)
    moved_velocity, moved_joints = obs.copy(), obs.copy()
    moved_velocity[:, 20:23] += rng.normal(scale=3.0, size=(64, 3)).astype(np.float32)
    moved_joints[:, 0:20] += rng.normal(scale=3.0, size=(64, 20)).astype(np.float32)
    base = act(obs)
    return (
        bool(np.array_equal(base, act(moved_velocity))),
        bool(not np.allclose(base, act(moved_joints))),
    )


def start_as_from_a_terminal(command: list[str]) -> subprocess.Popen:
    """Start `command` with Ctrl-C at its default, as a shell's foreground job gets it.
    Under `nohup ... &` the suite itself ignores SIGINT, and a child would inherit
    that: Python then never raises KeyboardInterrupt, and walk.py's final phase could
    not be interrupted at all."""
    return subprocess.Popen(
        command,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
