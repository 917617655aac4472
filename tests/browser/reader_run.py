"""A reader's own run, written by the tests: tiny actors exported through the real
export path (common/onnx_export.py, as walk.py calls it), a run record, a training
curve and snapshots, laid out as walk.py lays out its out folder; and bad files of each
kind the page must refuse."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import torch
import torch.nn as nn

from common.formats import run_record as R
from common.onnx_export import DeterministicMLP, export_actor

HIDDEN = 8
"""Width of the tiny actors' hidden layers (the shipped actor's is 256)."""
READER_SEED = 7
READER_STEPS = (5000, 10000, 15000)
"""The reader's run: evaluations at these env steps, the last its final one."""


def tiny_actor(
    path: Path, spec: dict, step: int, total: int, obs_dim: int | None = None
) -> Path:
    """A seeded obs_dim-8-8-act_dim actor written by export_actor with walk.py's
    metadata (`env_spec` is `spec`, the env fingerprint the page compares)."""
    obs_dim = spec["obs_dim"] if obs_dim is None else obs_dim
    torch.manual_seed(step)
    layers = [
        nn.Linear(obs_dim, HIDDEN),
        nn.Linear(HIDDEN, HIDDEN),
        nn.Linear(HIDDEN, 2 * spec["act_dim"]),  # mean and log-std, as walk.py's
    ]
    module = DeterministicMLP(layers, spec["act_dim"], np.ones(obs_dim))
    metadata = {
        "env_spec": json.dumps(spec),
        "blind_velocity": "true",
        "producer": "zero2robot tests",
        "seed": str(READER_SEED),
        "total_steps": str(total),
        "step": str(step),
    }
    check = np.random.default_rng(step).standard_normal((4, obs_dim))
    path.parent.mkdir(parents=True, exist_ok=True)
    export_actor(module, path, metadata, check, act=module)
    return path


def curve_rows() -> list[dict]:
    """The reader's training_curve.csv: a run that starts to walk (made-up values; the
    page only draws them)."""
    rows = []
    for i, step in enumerate(READER_STEPS):
        mean, sd = 0.5 * i * i, 0.2 + 0.1 * i
        row = {c: 0.0 for c in R.CURVE_COLUMNS}
        row.update(
            step=step,
            episodes=10,
            forward_distance_mean=mean,
            forward_distance_sd=sd,
            stays_up_frac=1.0,
            length_mean=500.0,
            hero_length=500,
            hero_terminated=False,
        )
        rows.append(row)
    return rows


def write_curve(path: Path, rows: list[dict], columns=R.CURVE_COLUMNS) -> Path:
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=list(columns), extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    return path


def reader_run(folder: Path, reference_run: dict, spec: dict) -> Path:
    """A run folder as walk.py writes it: run.json (the reference's record, with the
    reader's seed, budget and --blind_velocity), the curve, the final actor and one per
    snapshot."""
    total = READER_STEPS[-1]
    record = json.loads(json.dumps(reference_run))
    record["seed"] = READER_SEED
    record["total_steps"] = total
    record["args"].update(
        seed=READER_SEED, total_steps=total, blind_velocity=True, out=str(folder)
    )
    record["snapshots"] = [
        {"step": s, "onnx": f"{R.snapshot_dir(s)}/walk_actor.onnx"}
        for s in READER_STEPS[:-1]
    ]
    folder.mkdir(parents=True)
    (folder / R.FILE).write_text(json.dumps(record), encoding="utf-8")
    write_curve(folder / R.CURVE_FILE, curve_rows())
    tiny_actor(folder / "walk_actor.onnx", spec, total, total)
    for s in READER_STEPS[:-1]:
        tiny_actor(folder / R.snapshot_dir(s) / "walk_actor.onnx", spec, s, total)
    (folder / "train.log").write_text("a log the page ignores\n", encoding="utf-8")
    return folder


def bad_files(folder: Path, spec: dict) -> dict[str, Path]:
    """One file per refusal the page must make, by what is wrong with it."""
    folder.mkdir(parents=True)
    other_env = {**spec, "episode_steps": spec["episode_steps"] * 2}
    not_onnx = folder / "not-an-onnx" / "walk_actor.onnx"
    not_onnx.parent.mkdir()
    not_onnx.write_text("step,episodes\n1,2\n", encoding="utf-8")
    empty = folder / "empty" / "walk_actor.onnx"
    empty.parent.mkdir()
    empty.write_bytes(b"")
    huge = folder / "huge" / "walk_actor.onnx"
    huge.parent.mkdir()
    with open(huge, "wb") as f:  # sparse: nothing is written but its length
        f.truncate(65 * 2**20)
    columns = folder / "other-columns" / R.CURVE_FILE
    columns.parent.mkdir()
    write_curve(columns, curve_rows(), columns=("step", "episodes", "reward"))
    record = folder / "old-record" / R.FILE
    record.parent.mkdir()
    record.write_text(json.dumps({"format": "zero2robot-run/1"}), encoding="utf-8")
    empty_curve = folder / "empty-curve" / R.CURVE_FILE
    empty_record = folder / "empty-record" / R.FILE
    huge_curve = folder / "huge-curve" / R.CURVE_FILE
    for path in (empty_curve, empty_record, huge_curve):
        path.parent.mkdir()
        path.write_bytes(b"")
    with open(huge_curve, "wb") as f:  # sparse, as the huge actor
        f.truncate(17 * 2**20)
    hex_curve = folder / "hex-number" / R.CURVE_FILE
    hex_curve.parent.mkdir()
    write_curve(hex_curve, [dict(curve_rows()[0], forward_distance_mean="0x10")])
    return {
        "hex number": hex_curve,
        "empty curve": empty_curve,
        "empty record": empty_record,
        "very large curve": huge_curve,
        "not an ONNX": not_onnx,
        "another width": tiny_actor(
            folder / "narrow" / "walk_actor.onnx", spec, 1, 1, obs_dim=10
        ),
        "another env": tiny_actor(
            folder / "other-env" / "walk_actor.onnx", other_env, 1, 1
        ),
        "other columns": columns,
        "another record format": record,
        "empty": empty,
        "very large": huge,
    }


def _hostile(path: Path, spec: dict, nodes: list, initializers: list) -> Path:
    """An actor of the contract's exact signature (obs [batch, obs_dim] float32 in,
    action [batch, act_dim] float32 out, the page's env fingerprint) whose action is
    `z` (a zero of the right shape, sliced from obs) run through `nodes`: what it does
    at run time is all that is wrong with it."""
    from onnx import TensorProto, checker, helper, numpy_helper, save

    from common.formats import actor_onnx as A

    def value(name, kind, dims):
        return helper.make_tensor_value_info(name, kind, dims)

    consts = {
        "starts": np.array([0], np.int64),
        "ends": np.array([spec["act_dim"]], np.int64),
        "axes": np.array([1], np.int64),
        "zero": np.array(0.0, np.float32),
    }
    zeros = [
        helper.make_node("Slice", [A.INPUT, "starts", "ends", "axes"], ["sliced"]),
        helper.make_node("Mul", ["sliced", "zero"], ["z"]),
    ]
    graph = helper.make_graph(
        zeros + nodes,
        "hostile",
        [value(A.INPUT, TensorProto.FLOAT, ["batch", spec["obs_dim"]])],
        [value(A.OUTPUT, TensorProto.FLOAT, ["batch", spec["act_dim"]])],
        initializer=[numpy_helper.from_array(v, k) for k, v in consts.items()]
        + initializers,
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    helper.set_model_props(model, {A.FINGERPRINT: json.dumps(spec)})
    checker.check_model(model)
    path.parent.mkdir(parents=True, exist_ok=True)
    save(model, str(path))
    return path


def hostile_actors(folder: Path, spec: dict) -> dict[str, Path]:
    """Actors that meet the contract on paper and misbehave when run (issue 38's Y16,
    Y17b, Y18, as /work/shared/probe/mkhostile.py wrote them): a Loop of 10^15 trips,
    an allocation of batch * 2^20 x 1024 * obs_dim floats, a NaN action."""
    from onnx import TensorProto, helper, numpy_helper

    def const(name, value):
        return numpy_helper.from_array(np.asarray(value), name)

    body = helper.make_graph(
        [
            helper.make_node("Identity", ["cond_in"], ["cond_out"]),
            helper.make_node("Add", ["v_in", "one"], ["v_out"]),
        ],
        "body",
        [
            helper.make_tensor_value_info("i", TensorProto.INT64, []),
            helper.make_tensor_value_info("cond_in", TensorProto.BOOL, []),
            helper.make_tensor_value_info("v_in", TensorProto.FLOAT, []),
        ],
        [
            helper.make_tensor_value_info("cond_out", TensorProto.BOOL, []),
            helper.make_tensor_value_info("v_out", TensorProto.FLOAT, []),
        ],
        initializer=[const("one", np.float32(1.0))],
    )
    loop = [
        helper.make_node("Loop", ["trips", "go", "v0"], ["v"], body=body),
        helper.make_node("Mul", ["v", "zero"], ["vz"]),
        helper.make_node("Add", ["z", "vz"], ["action"]),
    ]
    ones = helper.make_tensor("one", TensorProto.FLOAT, [1], [1.0])
    alloc = [
        helper.make_node("Shape", ["obs"], ["shape"]),
        helper.make_node("Mul", ["shape", "scale"], ["huge"]),
        helper.make_node("ConstantOfShape", ["huge"], ["big"], value=ones),
        helper.make_node("ReduceSum", ["big"], ["sum"], keepdims=0),
        helper.make_node("Mul", ["sum", "zero"], ["sz"]),
        helper.make_node("Add", ["z", "sz"], ["action"]),
    ]
    return {
        "endless loop": _hostile(
            folder / "loop" / "walk_actor.onnx",
            spec,
            loop,
            [
                const("trips", np.int64(10**15)),
                const("go", np.bool_(True)),
                const("v0", np.float32(0.0)),
            ],
        ),
        "huge allocation": _hostile(
            folder / "alloc" / "walk_actor.onnx",
            spec,
            alloc,
            [const("scale", np.array([2**20, 2**10], np.int64))],
        ),
        "NaN action": _hostile(
            folder / "nan" / "walk_actor.onnx",
            spec,
            [helper.make_node("Add", ["z", "nan"], ["action"])],
            [const("nan", np.float32(np.nan))],
        ),
    }
