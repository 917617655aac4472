"""A training checkpoint as a file that is safe to load: tensors and plain data only.

Checkpoints are files people share, and a pickle can run any code as it loads. So a
checkpoint holds nothing but tensors, numbers, strings, lists and dicts, and is read
with `torch.load(weights_only=True)`, which refuses everything else. Numpy arrays (the
env's physics state, the replay table) ride as tensors, tagged to come back as arrays.
Writes are atomic: an interrupted save leaves the previous checkpoint whole.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import torch

from common.atomic import atomic_write_bytes

NDARRAY = "__ndarray__"
"""The key of a dict that stands for one numpy array."""


class CheckpointError(ValueError):
    """The file is not a checkpoint this run can continue from; says why in one line."""


def encode(value):
    """`value` with every numpy array a tagged tensor and every tuple a list."""
    if isinstance(value, np.ndarray):
        return {NDARRAY: torch.from_numpy(np.array(value))}
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: encode(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [encode(v) for v in value]
    return value


def decode(value):
    """The inverse of encode (tuples come back as lists)."""
    if isinstance(value, dict):
        if set(value) == {NDARRAY} and isinstance(value[NDARRAY], torch.Tensor):
            return value[NDARRAY].numpy()
        return {k: decode(v) for k, v in value.items()}
    if isinstance(value, list):
        return [decode(v) for v in value]
    return value


def save(path: Path, blob: dict) -> None:
    buffer = io.BytesIO()
    torch.save(encode(blob), buffer)
    atomic_write_bytes(path, buffer.getvalue())


def load(path: Path) -> dict:
    """The checkpoint's contents, or CheckpointError: truncated, not a checkpoint, or
    holding something other than tensors and plain data."""
    try:
        blob = torch.load(path, weights_only=True, map_location="cpu")
    except Exception as e:  # unpickling errors come in many types
        reason = str(e).strip().splitlines()[0] if str(e).strip() else ""
        if "weights_only" in str(e) or "Unsupported global" in str(e):
            reason = "it holds Python objects, not just tensors and plain data"
        raise CheckpointError(
            f"not a readable checkpoint ({type(e).__name__}: {reason})"
        ) from None
    if not isinstance(blob, dict):
        raise CheckpointError(f"not a checkpoint (a {type(blob).__name__}, not a dict)")
    return decode(blob)
