"""The env spec: complete, consistent with the MJCF and the env, and its JSON
round-trips.

The ONNX export, the page's observation table and the browser's live player read only
this spec, so every fact in it is checked against the compiled model it describes.
"""

from __future__ import annotations

import json
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from common.envs.quadruped import QuadrupedEnv, env_spec
from common.envs.quadruped import config as C
from common.envs.quadruped.spec import main


def to_json(spec: dict) -> str:
    return json.dumps(spec, indent=2) + "\n"


@pytest.fixture
def spec() -> dict:
    return env_spec()


@pytest.fixture
def model(spec) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(C.MJCF_PATH.with_name(spec["mjcf"])))


def test_observation_ranges_tile_the_observation_contiguously(spec):
    blocks = spec["observation"]
    assert [b["name"] for b in blocks] == [
        "joint_angle",
        "joint_velocity",
        "torso_height",
        "torso_up",
        "torso_velocity",
    ]
    assert blocks[0]["start"] == 0
    for prev, nxt in zip(blocks, blocks[1:]):
        assert nxt["start"] == prev["stop"], f"{prev['name']} -> {nxt['name']}"
    assert all(b["stop"] > b["start"] for b in blocks)
    assert blocks[-1]["stop"] == spec["obs_dim"] == QuadrupedEnv.OBS_DIM == 23
    sizes = {b["name"]: b["stop"] - b["start"] for b in blocks}
    assert sizes == {
        "joint_angle": 8,
        "joint_velocity": 8,
        "torso_height": 1,
        "torso_up": 3,
        "torso_velocity": 3,
    }
    assert all(isinstance(b["unit"], str) and b["meaning"] for b in blocks)


def test_names_exist_in_the_mjcf_and_line_up(spec, model):
    assert (
        spec["act_dim"]
        == QuadrupedEnv.ACT_DIM
        == model.nu
        == len(spec["actuator_names"])
        == 8
    )
    hinges = [
        model.joint(j).name
        for j in range(model.njnt)
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
    ]
    assert (
        sorted(hinges) == sorted(spec["joint_names"])
        and len(set(spec["joint_names"])) == 8
    )
    for joint, actuator in zip(spec["joint_names"], spec["actuator_names"]):
        act = model.actuator(actuator)
        assert model.actuator_trntype[act.id] == mujoco.mjtTrn.mjTRN_JOINT
        assert act.trnid[0] == model.joint(joint).id, (
            f"actuator {actuator} does not drive joint {joint}"
        )
        assert (
            model.actuator_biastype[act.id] == mujoco.mjtBias.mjBIAS_AFFINE
        )  # a position servo
    assert (
        model.jnt_type[model.joint(spec["root_joint"]).id] == mujoco.mjtJoint.mjJNT_FREE
    )
    assert (
        model.joint(spec["root_joint"]).bodyid[0] == model.body(spec["torso_body"]).id
    )
    assert spec["feet"] == ["FL", "FR", "HL", "HR"]
    for sensor in spec["foot_touch_sensors"]:
        assert (
            model.sensor_type[model.sensor(sensor).id] == mujoco.mjtSensor.mjSENS_TOUCH
        )


def test_timing_and_action_constants_are_the_documented_ones(spec, model):
    """Numbers from the task's documentation (50 Hz control, 10 s episodes, the fall
    rule, the crouch, +-0.5 rad residuals, the 60 N shove), written out here, not read
    back from the constants the spec is built from; the compiled MJCF must agree."""
    assert model.opt.timestep == 0.005 and spec["substeps"] == 4
    assert spec["substeps"] * model.opt.timestep == pytest.approx(
        spec["control_period"], rel=1e-12
    )
    assert spec["control_period"] == 0.02 and spec["episode_steps"] == 500
    assert spec["default_pose"] == [-0.5, 1.0, -0.5, 1.0, 0.5, -1.0, 0.5, -1.0]
    scale = (spec["action_scale"], spec["action_low"], spec["action_high"])
    assert scale == (0.5, -1.0, 1.0)
    lo = np.asarray(spec["default_pose"]) + spec["action_scale"] * spec["action_low"]
    hi = np.asarray(spec["default_pose"]) + spec["action_scale"] * spec["action_high"]
    ids = [model.actuator(a).id for a in spec["actuator_names"]]
    ctrl_lo, ctrl_hi = model.actuator_ctrlrange[ids].T
    assert np.all(lo >= ctrl_lo) and np.all(hi <= ctrl_hi), (
        "servo targets would leave ctrlrange"
    )
    assert {k: spec["fall"][k] for k in ("min_height", "min_upright")} == {
        "min_height": 0.15,
        "min_upright": 0.5,
    }
    assert spec["reset"]["height"] == 0.33 and spec["reset"]["joint_jitter"] == 0.02
    shove = spec["shove"]
    assert (shove["force_n"], shove["control_steps"], shove["axis"], shove["body"]) == (
        60.0,
        5,
        "x",
        "torso",
    )
    assert list(spec["reward"]["weights"]) == [
        "forward",
        "upright",
        "height",
        "alive",
        "action",
    ]


def test_spec_is_plain_json_and_round_trips(spec):
    text = to_json(spec)
    assert json.loads(text) == spec  # tuples or numpy scalars would not compare equal
    assert to_json(json.loads(text)) == text


def test_spec_command_writes_the_same_json(tmp_path, repo_root, spec):
    out = tmp_path / "spec.json"
    subprocess.run(
        [sys.executable, "-m", "common.envs.quadruped.spec", "-o", str(out)],
        cwd=repo_root,
        check=True,
        capture_output=True,
        timeout=60,
    )
    assert out.read_text(encoding="utf-8") == to_json(spec)
    assert json.loads(out.read_text(encoding="utf-8")) == spec


def test_spec_command_prints_the_json(capsys, spec):
    assert main([]) == 0
    assert capsys.readouterr().out == to_json(spec)
