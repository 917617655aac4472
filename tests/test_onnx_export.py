"""common/onnx_export.py on its own: the deterministic actor it builds computes
tanh(mean(obs * mask)) in float64 from float32 copies of the weights, and the file it
writes is what docs/artifacts.md says (opset 17, float32 initializers, a batch of any
size, the metadata plus the mask), or nothing at all when onnxruntime disagrees with
the torch policy. Small real networks, real onnx and onnxruntime."""

from __future__ import annotations

import json

import numpy as np
import onnx
import onnxruntime as ort
import pytest
import torch
import torch.nn as nn
from sac_helpers import load_sac

from common.formats import actor_onnx
from common.onnx_export import (
    TOLERANCE,
    DeterministicMLP,
    export_actor,
    export_sac_actor,
)

ACTOR = actor_onnx.file_for("sac.py")

OBS_DIM, ACT_DIM, HIDDEN = 6, 2, 8
MASK = np.array([1.0, 1.0, 0.0, 1.0, 0.0, 1.0])


def small_actor(seed: int = 0) -> nn.Sequential:
    """An actor's network: two hidden ReLU layers, a mean and a log-std per action."""
    torch.manual_seed(seed)
    return nn.Sequential(
        nn.Linear(OBS_DIM, HIDDEN),
        nn.ReLU(),
        nn.Linear(HIDDEN, HIDDEN),
        nn.ReLU(),
        nn.Linear(HIDDEN, 2 * ACT_DIM),
    )


def layers_of(net: nn.Sequential) -> list[nn.Linear]:
    return [m for m in net if isinstance(m, nn.Linear)]


def by_hand(net: nn.Sequential, obs: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """tanh of the mean half of the last layer, in float64 numpy, hidden layers ReLU."""
    x = obs.astype(np.float64) * mask
    *hidden, last = layers_of(net)
    for layer in hidden:
        w, b = (t.detach().double().numpy() for t in (layer.weight, layer.bias))
        x = np.maximum(x @ w.T + b, 0.0)
    w, b = (t.detach().double().numpy() for t in (last.weight, last.bias))
    return np.tanh(x @ w[:ACT_DIM].T + b[:ACT_DIM])


def observations(n: int, seed: int = 1) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=(n, OBS_DIM)).astype(np.float32)


def test_the_deterministic_actor_is_tanh_of_the_masked_mean_in_float64():
    net = small_actor()
    module = DeterministicMLP(layers_of(net), ACT_DIM, MASK)
    obs = observations(64)
    got = module(torch.from_numpy(obs))
    assert got.dtype == torch.float32 and got.shape == (64, ACT_DIM)
    np.testing.assert_allclose(
        got.numpy(), by_hand(net, obs, MASK).astype(np.float32), rtol=0, atol=1e-7
    )
    hidden_only = obs.copy()
    hidden_only[:, MASK == 0.0] += 5.0  # what the mask hides never reaches the actor
    assert torch.equal(module(torch.from_numpy(hidden_only)), got)


def test_the_deterministic_actor_keeps_float32_copies_of_the_weights():
    net = small_actor()
    module = DeterministicMLP(layers_of(net), ACT_DIM, MASK)
    obs = torch.from_numpy(observations(8))
    before = module(obs)
    with torch.no_grad():
        for layer in layers_of(net):
            layer.weight.add_(1.0)
    assert torch.equal(module(obs), before)  # copies, not the training weights
    buffers = dict(module.named_buffers())
    assert all(t.dtype == torch.float32 for t in buffers.values())
    assert buffers["obs_mask"].tolist() == MASK.tolist()


def export(tmp_path, act=None, metadata=None, check_obs=None):
    net = small_actor()
    module = DeterministicMLP(layers_of(net), ACT_DIM, MASK)
    path = tmp_path / ACTOR
    obs = observations(20) if check_obs is None else check_obs
    export_actor(
        module,
        path,
        metadata or {"producer": "a test", "step": "7"},
        obs,
        act=act or module,
    )
    return path, module


def test_the_file_runs_in_onnxruntime_on_any_batch_as_the_torch_actor_does(tmp_path):
    path, module = export(tmp_path)
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    (inp,), (out,) = session.get_inputs(), session.get_outputs()
    assert (inp.name, out.name) == (actor_onnx.INPUT, actor_onnx.OUTPUT)
    for n in (1, 5, 33):
        obs = observations(n, seed=n)
        (got,) = session.run(None, {actor_onnx.INPUT: obs})
        want = module(torch.from_numpy(obs)).numpy()
        assert got.shape == (n, ACT_DIM)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-7)


def test_the_file_declares_a_batch_of_any_size_by_the_envs_widths(tmp_path):
    """docs/artifacts.md: input float32 [batch, obs_dim], output float32 [batch,
    act_dim], where batch is symbolic."""
    path, _ = export(tmp_path)
    graph = onnx.load(str(path)).graph
    for (value,), width in ((graph.input, OBS_DIM), (graph.output, ACT_DIM)):
        tensor = value.type.tensor_type
        batch, last = tensor.shape.dim
        assert tensor.elem_type == onnx.TensorProto.FLOAT
        assert batch.dim_param and not batch.HasField("dim_value")
        assert last.dim_value == width


def test_the_file_is_opset_17_with_float32_weights_cast_inside(tmp_path):
    path, _ = export(tmp_path)
    model = onnx.load(str(path))
    assert [
        op.version for op in model.opset_import if op.domain in ("", "ai.onnx")
    ] == [17]
    weights = [t for t in model.graph.initializer if len(t.dims) == 2]
    assert len(weights) == 3  # the three layers' weights, as the trained float32 ones
    assert all(t.data_type == onnx.TensorProto.FLOAT for t in model.graph.initializer)
    assert any(node.op_type == "Cast" for node in model.graph.node)


def test_the_file_carries_the_metadata_and_the_mask(tmp_path):
    path, _ = export(tmp_path, metadata={"producer": "a test", "step": "7"})
    meta = {p.key: p.value for p in onnx.load(str(path)).metadata_props}
    assert meta == {
        "producer": "a test",
        "step": "7",
        "obs_mask": json.dumps(MASK.tolist()),
    }


@pytest.mark.parametrize(
    "off_by, written", [(TOLERANCE / 4, True), (TOLERANCE * 4, False)]
)
def test_an_export_that_disagrees_with_the_torch_policy_writes_nothing(
    tmp_path, off_by, written
):
    """The check compares onnxruntime with `act`, the policy as trained: within
    TOLERANCE the file is written, beyond it a one-line error and no file."""
    module = DeterministicMLP(layers_of(small_actor()), ACT_DIM, MASK)

    def act(x):
        return module(x) + off_by

    if written:
        path, _ = export(tmp_path, act=act)
        assert path.is_file()
        return
    with pytest.raises(RuntimeError) as refused:
        export(tmp_path, act=act)
    message = str(refused.value)
    assert (
        "\n" not in message and "ONNX export disagrees with the torch actor" in message
    )
    assert f"on 20 observations; {tmp_path / ACTOR} not written" in message
    assert not (tmp_path / ACTOR).exists()
    assert list(tmp_path.iterdir()) == []


def export_small_sac_actor(actor, path, spec: dict, mask: np.ndarray) -> None:
    """export_sac_actor as a run at step 20 of 40, seed 3, would call it."""
    export_sac_actor(
        actor,
        path,
        spec=spec,
        producer="sac.py",
        seed=3,
        total_steps=40,
        step=20,
        check_obs=observations(16),
        obs_mask=mask,
    )


@pytest.mark.parametrize("mask, blind", [(MASK, True), (np.ones(OBS_DIM), False)])
def test_a_chapters_sac_actor_is_written_with_its_mask_spec_and_identity(
    tmp_path, mask, blind
):
    """export_sac_actor, on chapter 2.2's own Actor: the file acts as the actor's
    deterministic policy on the masked observation (a hidden entry changes nothing),
    and its metadata carry the env's spec, the run's identity and whether the mask
    hides an entry (a blind-velocity run)."""
    torch.manual_seed(0)
    actor = load_sac().Actor(OBS_DIM, ACT_DIM, HIDDEN)
    spec = {"obs_dim": OBS_DIM, "act_dim": ACT_DIM, "name": "a test's env"}
    path = tmp_path / ACTOR
    export_small_sac_actor(actor, path, spec, mask)
    model = onnx.load(str(path))
    meta = {p.key: p.value for p in model.metadata_props}
    assert json.loads(meta[actor_onnx.FINGERPRINT]) == spec
    assert json.loads(meta["blind_velocity"]) is blind
    assert meta["producer"] == "zero2robot sac.py"
    assert (meta["seed"], meta["total_steps"], meta["step"]) == ("3", "40", "20")
    assert json.loads(meta["obs_mask"]) == mask.tolist()
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    obs = observations(5, seed=2)
    hidden_changed = np.where(mask == 0, obs + 3.0, obs).astype(np.float32)
    with torch.no_grad():
        masked = torch.from_numpy(obs) * torch.tensor(mask, dtype=torch.float32)
        want = actor.act(masked).numpy()
    for x in (obs, hidden_changed):
        got = session.run(None, {actor_onnx.INPUT: x})[0]
        np.testing.assert_allclose(got, want, atol=TOLERANCE)


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_an_actor_trained_on_the_gpu_is_written_as_it_acts_there(tmp_path):
    """A `--device cuda` run's actor: the mask and the observations meet it on its own
    device, so the file is checked against the policy as trained (and written)."""
    torch.manual_seed(0)
    actor = load_sac().Actor(OBS_DIM, ACT_DIM, HIDDEN).cuda()
    path = tmp_path / ACTOR
    export_small_sac_actor(actor, path, {"obs_dim": OBS_DIM, "act_dim": ACT_DIM}, MASK)
    obs = observations(5, seed=2)
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    with torch.no_grad():
        masked = torch.from_numpy(obs * MASK.astype(np.float32)).cuda()
        want = actor.act(masked).cpu().numpy()
    got = session.run(None, {actor_onnx.INPUT: obs})[0]
    np.testing.assert_allclose(got, want, atol=TOLERANCE)
