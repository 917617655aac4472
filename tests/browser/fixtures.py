"""Test fixtures made at set-up, never committed: a small ONNX actor and its recorded
rollout.

The actor has the shipped actor's interface and numerics (input `obs` [batch, 23]
float32, output `action` [batch, 8] float32 in [-1, 1], float64 inside as walk.py
exports it, opset 17, weights embedded) and the shipped network's shape (23-256-256-8,
tanh output), with seeded random weights, scaled so the body does something worth
checking: WALKER shuffles forward through all 500 steps, FALLER falls.

Both are chaotic (a 1e-7 nudge to one action grows to centimetres within 100 steps),
which is why the export computes in float64: the two onnxruntimes then agree to the last
float32 bit instead of to ~1e-7, and the browser's closed loop can follow Python's (see
docs/player.md).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import onnxruntime as ort
import torch

from common.envs.quadruped import ACT_DIM, OBS_DIM, QuadrupedEnv
from common.envs.quadruped.rollout import record_rollout, save_rollout

FIXTURE_SEED = 3
"""The reset seed of the fixture rollout (not 0, so a bug that ignores the seed
shows)."""


WALKER = {"seed": 3, "hidden_gain": 1.5, "out_gain": 2.0}
"""Weights whose rollout from FIXTURE_SEED lasts 500 steps and travels about a metre."""
FALLER = {"seed": 0, "hidden_gain": 1.5, "out_gain": 1.5}
"""Weights whose rollout from FIXTURE_SEED ends in a fall well before the episode's
end."""


class _Float64Inside(torch.nn.Module):
    """float32 in and out, float64 inside: the graph walk.py's export_onnx writes
    (Cast -> Gemm/Relu/Tanh in double -> Cast)."""

    def __init__(self, net: torch.nn.Module):
        super().__init__()
        self.net = net.double()

    def forward(self, obs):
        return self.net(obs.double()).float()


def make_actor_onnx(path: Path, seed: int, hidden_gain: float, out_gain: float) -> Path:
    """Export a seeded 23-256-256-8 tanh MLP to ONNX with torch's legacy exporter, as
    walk.py does.

    Each layer's default-initialized weights are multiplied by a gain (hidden layers by
    `hidden_gain`, the output layer by `out_gain`)."""
    torch.manual_seed(seed)
    net = torch.nn.Sequential(
        torch.nn.Linear(OBS_DIM, 256),
        torch.nn.ReLU(),
        torch.nn.Linear(256, 256),
        torch.nn.ReLU(),
        torch.nn.Linear(256, ACT_DIM),
        torch.nn.Tanh(),
    )
    with torch.no_grad():
        net[0].weight.mul_(hidden_gain)
        net[2].weight.mul_(hidden_gain)
        net[4].weight.mul_(out_gain)
    path.parent.mkdir(parents=True, exist_ok=True)
    # the TorchScript exporter is deprecated; it writes the plain graph walk.py ships
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        torch.onnx.export(
            _Float64Inside(net).eval(),
            (torch.zeros(1, OBS_DIM),),
            str(path),
            dynamo=False,
            opset_version=17,
            input_names=["obs"],
            output_names=["action"],
            dynamic_axes={"obs": {0: "batch"}, "action": {0: "batch"}},
        )
    return path


def onnx_policy(onnx_path: Path):
    """`policy(obs, t)` running the ONNX actor on Python onnxruntime, as walk.py's
    replay does."""
    sess = ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    return lambda obs, t: sess.run(None, {"obs": obs[None].astype(np.float32)})[0][0]


def make_rollout(onnx_path: Path, out: Path, seed: int = FIXTURE_SEED) -> dict:
    rollout = record_rollout(onnx_policy(onnx_path), seed)
    save_rollout(rollout, out)
    return rollout


def distance_given_observation(rollout: dict, policy, k: int, obs_k) -> float:
    """Python's closed loop along the recorded episode, handed `obs_k` (say the
    browser's float32 observation) instead of its own at step k: the forward distance it
    then ends at. Shows how far the policy itself carries a difference that small."""
    env = QuadrupedEnv()
    obs = env.reset(rollout["seed"])
    x0, x, t, done = float(env.data.qpos[0]), None, 0, False
    while not done:
        a = (
            rollout["action"][t]
            if t < k
            else policy(np.asarray(obs_k) if t == k else obs, t)
        )
        obs, _, term, trunc, info = env.step(a)
        x, t, done = info["torso_x"], t + 1, term or trunc
    return x - x0


def distances_given_one_ulp(rollout: dict, policy, k: int) -> list[float]:
    """Python's closed loop along the recorded episode, its own float32 observation at
    step k moved by one float32 ulp, one entry at a time, each way: the forward
    distances it then ends at. The spread is what this policy makes of a float32
    rounding at that step, with no second implementation involved."""
    env = QuadrupedEnv()
    env.data.qpos[:] = rollout["qpos"][k]
    env.data.qvel[:] = rollout["qvel"][k]
    own = env.observe().astype(np.float32)
    out = []
    for i in range(len(own)):
        for way in (np.inf, -np.inf):
            nudged = own.copy()
            nudged[i] = np.nextafter(nudged[i], np.float32(way))
            out.append(distance_given_observation(rollout, policy, k, nudged))
    return out
