"""The exported actor, `<program>_actor.onnx`: the contract every consumer of it relies
on.

The file is named after the chapter's program that exported it (chapter 2.5's walk.py
writes `walk_actor.onnx`, chapter 2.2's sac.py `sac_actor.onnx`), and the run record
names it (`actor`), so a reader finds it without knowing the chapter.

One input `obs`, float32 [batch, obs_dim]; one output `action`, float32
[batch, act_dim]; metadata_props `env_spec` (JSON, the spec it was trained under),
`blind_velocity` ("true"/"false"), `obs_mask` (JSON list of obs_dim numbers: 0 hides an
observation entry from the actor), `producer`, `seed`, `total_steps` and `step` (the env
step it was taken at). `validate` loads it, checks that contract against the rollout it
was recorded with, and runs it with onnxruntime on the rollout's first observations: its
actions must be the recorded ones, so a corrupt, swapped or mis-exported model never
reaches a page.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from .episode import is_number

SUFFIX = "_actor.onnx"
NAME_RULE = re.compile(r"[a-z][a-z0-9_]*_actor\.onnx")
"""What a run record's `actor` may be: a plain file name, no folder, no link out."""


def file_for(program: str) -> str:
    """The actor's file name for a chapter's program (a path or a file name)."""
    return Path(program).stem + SUFFIX


INPUT = "obs"
OUTPUT = "action"
ELEMENT_TYPE = "float32"
"""The input's and the output's element type (numpy's name; onnxruntime-web's too)."""
FINGERPRINT = "env_spec"
"""The metadata entry that says which env the actor was exported for: that env's spec,
as JSON."""
METADATA = (
    FINGERPRINT,
    "blind_velocity",
    "obs_mask",
    "producer",
    "seed",
    "total_steps",
    "step",
)
VELOCITY_BLOCK = "torso_velocity"
"""The observation block a blind-velocity actor does not see (its obs_mask entries are
0)."""
CHECK_STEPS = 20
"""How many of the rollout's first steps the actor is re-run on."""
TOLERANCE = 1e-6
"""Largest |ONNX action - recorded action| accepted (float32 output, float64 record)."""


def observations(spec: dict, qpos_rows, qvel_rows) -> np.ndarray:
    """The observation of each recorded state, as the env that exported `spec`
    computes it."""
    from common.envs import env_for_spec

    env = env_for_spec(spec)
    out = np.empty((len(qpos_rows), env.OBS_DIM))
    for i, (q, v) in enumerate(zip(qpos_rows, qvel_rows)):
        env.data.qpos[:], env.data.qvel[:] = q, v
        out[i] = env.observe()
    return out


def contract(spec: dict) -> dict:
    """This contract as data, for the checker in the page (the player's "Your policy",
    build_site/yours.py): the input's and the output's name, width and element type
    for env `spec`, and the metadata entry holding the env fingerprint."""
    return {
        "input": {"name": INPUT, "width": spec["obs_dim"], "type": ELEMENT_TYPE},
        "output": {"name": OUTPUT, "width": spec["act_dim"], "type": ELEMENT_TYPE},
        "fingerprint": FINGERPRINT,
    }


def _shape(value_info) -> tuple[int, list]:
    t = value_info.type.tensor_type
    return t.elem_type, [
        d.dim_value if d.HasField("dim_value") else d.dim_param or None
        for d in t.shape.dim
    ]


def _io_problems(graph, spec: dict) -> list[str]:
    from onnx import TensorProto, helper

    wanted = contract(spec)  # the one the page checks too
    out = []
    for kind, values in (("input", graph.input), ("output", graph.output)):
        name, width = wanted[kind]["name"], wanted[kind]["width"]
        expected = helper.np_dtype_to_tensor_dtype(np.dtype(wanted[kind]["type"]))
        initializers = {i.name for i in graph.initializer}
        real = [v for v in values if v.name not in initializers]
        if [v.name for v in real] != [name]:
            out.append(
                f"{kind}s are {[v.name for v in real]}, expected one named {name!r}"
            )
            continue
        elem, dims = _shape(real[0])
        if elem != expected:
            out.append(
                f"{kind} {name!r} is {TensorProto.DataType.Name(elem)}, expected "
                f"{TensorProto.DataType.Name(expected)}"
            )
        if len(dims) != 2 or isinstance(dims[0], int) or dims[1] != width:
            out.append(f"{kind} {name!r} has shape {dims}, expected [batch, {width}]")
    return out


def _metadata_problems(meta: dict, spec: dict, expected_step: int | None) -> list[str]:
    missing = [k for k in METADATA if k not in meta]
    if missing:
        return [f"metadata_props lack {', '.join(missing)}"]
    out = []
    try:
        if json.loads(meta[FINGERPRINT]) != spec:
            out.append(
                f"metadata {FINGERPRINT} differs from the spec its hero rollout ran "
                "under: the actor and the rollout come from different runs or env "
                "versions"
            )
    except json.JSONDecodeError as e:
        out.append(f"metadata {FINGERPRINT} is not JSON: {e.msg}")
    try:
        mask = json.loads(meta["obs_mask"])
    except json.JSONDecodeError as e:
        return out + [f"metadata obs_mask is not JSON: {e.msg}"]
    if not (
        isinstance(mask, list)
        and len(mask) == spec["obs_dim"]
        and all(is_number(m) for m in mask)
    ):
        return out + [f"metadata obs_mask must be a list of {spec['obs_dim']} numbers"]
    blind = meta["blind_velocity"]
    if blind not in ("true", "false"):
        return out + [
            f'metadata blind_velocity must be "true" or "false", got {blind!r}'
        ]
    block = next((b for b in spec["observation"] if b["name"] == VELOCITY_BLOCK), None)
    if block is not None:
        hidden = [m == 0 for m in mask[block["start"] : block["stop"]]]
        if all(hidden) != (blind == "true") or any(hidden) != (blind == "true"):
            out.append(
                f"metadata blind_velocity is {blind} but obs_mask "
                f"{'shows' if blind == 'true' else 'hides'} {VELOCITY_BLOCK} "
                f"(entries {block['start']}..{block['stop'] - 1})"
            )
    if expected_step is not None and meta["step"] != str(expected_step):
        out.append(
            f"metadata step is {meta['step']}, but this actor belongs to step "
            f"{expected_step}: the file comes from another point of the run"
        )
    return out


def validate(data: bytes, rollout: dict, expected_step: int | None = None) -> list[str]:
    """Problems with actor bytes `data` for the (already validated) `rollout` it
    recorded."""
    import onnx
    import onnxruntime as ort

    spec = rollout["spec"]
    try:
        model = onnx.load_model_from_string(data)
        onnx.checker.check_model(model)
    except Exception as e:  # noqa: BLE001 - protobuf and checker errors have no common base
        first = (str(e).strip().splitlines() or [type(e).__name__])[0]
        return [
            f"not a loadable ONNX model ({first}): the file is truncated or corrupt; "
            f"rerun the training command or restore it from git"
        ]
    out = _io_problems(model.graph, spec)
    out += _metadata_problems(
        {p.key: p.value for p in model.metadata_props}, spec, expected_step
    )
    if out:
        return out
    n = min(CHECK_STEPS, rollout["steps"])
    obs = observations(spec, rollout["qpos"][:n], rollout["qvel"][:n]).astype(
        np.float32
    )
    try:
        session = ort.InferenceSession(data, providers=["CPUExecutionProvider"])
        [actions] = session.run([OUTPUT], {INPUT: obs})
    except Exception as e:  # noqa: BLE001 - onnxruntime raises its own untyped errors
        return [f"onnxruntime cannot run it: {str(e).strip().splitlines()[0]}"]
    recorded = np.asarray(rollout["action"][:n], dtype=np.float64)
    if actions.shape != recorded.shape:
        return [
            f"it returns actions of shape {list(actions.shape)} for {n} observations, "
            f"expected {list(recorded.shape)}"
        ]
    err = np.abs(actions.astype(np.float64) - recorded)
    if not (err <= TOLERANCE).all():
        t = int(np.argwhere(~(err <= TOLERANCE))[0][0])
        return [
            f"on the hero rollout's observation {t} it acts {actions[t].tolist()}, "
            f"but the rollout recorded {recorded[t].tolist()} (max difference "
            f"{err[t].max():.3g} > {TOLERANCE:g}): the actor is not the policy that "
            "recorded this rollout"
        ]
    return []
