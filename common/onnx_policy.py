"""An exported actor (a chapter's <program>_actor.onnx) as a policy the env's evaluate
routines take.

The shipped file, run through onnxruntime, is what anyone can rerun: the trainer
measures its snapshots and final actor this way, and so does the robustness grid.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def onnx_policy(path: Path):
    """`policy(obs [n, 23], t) -> actions [n, 8]`: one onnxruntime call per batch of
    starts."""
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.intra_op_num_threads = (
        1  # batches of a few rows: a thread pool only adds hand-offs
    )
    session = ort.InferenceSession(
        str(path), options, providers=["CPUExecutionProvider"]
    )

    def policy(obs: np.ndarray, t: int) -> np.ndarray:
        return session.run(None, {"obs": obs.astype(np.float32)})[0].astype(np.float64)

    return policy


def one_by_one(batched):
    """A batched policy as the single-episode `policy(obs, t)` that evaluate() takes."""
    return lambda obs, t: batched(obs[None], t)[0]
