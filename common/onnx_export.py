"""The trained actor as an ONNX file the page and onnxruntime run (docs/artifacts.md).

What is exported is the deterministic policy, tanh of the mean, as an MLP of ReLU
layers. Its weights stay float32 but it computes in float64: Python's onnxruntime and
the browser's then agree to ~1e-16 instead of ~1e-7, so the page's live rollout can
follow the recorded one step for step (a walking policy amplifies a 1e-7 difference in
its actions to centimetres). The observation mask rides inside the graph, so the file
takes the env's raw observation.
"""

from __future__ import annotations

import io
import json
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from common.atomic import atomic_write_bytes
from common.formats import actor_onnx

TOLERANCE = 1e-5
"""Largest |ONNX action - torch action| an export may show on the check observations."""


class DeterministicMLP(nn.Module):
    """tanh(mean(obs * mask)), where the mean is the first `act_dim` outputs of the
    last layer: float32 copies of the weights, float64 arithmetic."""

    def __init__(self, layers: list[nn.Linear], act_dim: int, obs_mask: np.ndarray):
        super().__init__()
        self.register_buffer("obs_mask", torch.tensor(obs_mask, dtype=torch.float32))
        *hidden, last = layers
        pairs = [(layer.weight, layer.bias) for layer in hidden]
        pairs.append((last.weight[:act_dim], last.bias[:act_dim]))
        for i, (w, b) in enumerate(pairs):
            self.register_buffer(f"w{i}", w.detach().cpu().float().clone())
            self.register_buffer(f"b{i}", b.detach().cpu().float().clone())
        self.depth = len(pairs)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        x = obs.double() * self.obs_mask.double()
        for i in range(self.depth):
            w, b = getattr(self, f"w{i}").double(), getattr(self, f"b{i}").double()
            x = F.linear(x, w, b)
            x = torch.relu(x) if i < self.depth - 1 else torch.tanh(x)
        return x.float()


def export_actor(
    module: DeterministicMLP,
    path: Path,
    metadata: dict[str, str],
    check_obs: np.ndarray,
    act: Callable[[torch.Tensor], torch.Tensor],
) -> None:
    """Write `module` with embedded weights and `metadata`; fail loudly (and write
    nothing) if onnxruntime disagrees with `act`, the torch policy as trained, on
    `check_obs`."""
    import onnx
    import onnxruntime as ort

    buf = io.BytesIO()
    with warnings.catch_warnings():  # the TorchScript exporter is deprecated, but it is
        warnings.simplefilter("ignore")  # the one that writes the plain opset-17 graph
        torch.onnx.export(
            module,
            (torch.zeros(1, check_obs.shape[1]),),
            buf,
            input_names=[actor_onnx.INPUT],
            output_names=[actor_onnx.OUTPUT],
            dynamic_axes={
                actor_onnx.INPUT: {0: "batch"},
                actor_onnx.OUTPUT: {0: "batch"},
            },
            opset_version=17,
            do_constant_folding=False,  # weights stay float32, cast to float64 inside
            dynamo=False,
        )
    model = onnx.load_from_string(buf.getvalue())
    for key, value in {
        **metadata,
        "obs_mask": json.dumps(module.obs_mask.tolist()),
    }.items():
        model.metadata_props.add(key=key, value=value)
    onnx.checker.check_model(model)
    data = model.SerializeToString()
    session = ort.InferenceSession(data, providers=["CPUExecutionProvider"])
    x = check_obs.astype(np.float32)
    got = session.run(None, {actor_onnx.INPUT: x})[0]
    with torch.inference_mode():
        want = act(torch.from_numpy(x)).cpu().numpy()
    err = float(np.max(np.abs(got - want)))
    if not err <= TOLERANCE:
        raise RuntimeError(
            f"ONNX export disagrees with the torch actor: max |diff| "
            f"{err:.3g} > {TOLERANCE:g} on {len(x)} observations; {path} not written"
        )
    atomic_write_bytes(path, data)


def export_sac_actor(
    actor: nn.Module,
    path: Path,
    *,
    spec: dict,
    producer: str,
    seed: int,
    total_steps: int,
    step: int,
    check_obs: np.ndarray,
    obs_mask: np.ndarray,
) -> None:
    """A chapter's SAC actor (its `net` of Linear layers, `act` its deterministic
    policy) as the ONNX file: `obs_mask` inside the graph, the env's spec and the run's
    identity in its metadata. An entry the mask hides is a blind-velocity run's."""
    layers = [m for m in actor.net if isinstance(m, nn.Linear)]
    device = next(actor.parameters()).device
    mask_t = torch.tensor(obs_mask, dtype=torch.float32, device=device)
    metadata = {
        actor_onnx.FINGERPRINT: json.dumps(spec),
        "blind_velocity": json.dumps(bool((np.asarray(obs_mask) == 0).any())),
        "producer": f"zero2robot {producer}",
        "seed": str(seed),
        "total_steps": str(total_steps),
        "step": str(step),
    }
    export_actor(
        DeterministicMLP(layers, spec["act_dim"], obs_mask),
        path,
        metadata,
        check_obs,
        act=lambda x: actor.act(x.to(device) * mask_t),
    )
