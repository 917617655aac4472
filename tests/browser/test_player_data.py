"""build_site.player: the baked poses and the data scripts, checked against MuJoCo and
the files."""

from __future__ import annotations

import base64
import json

import mujoco
import numpy as np
import pytest

from build_site import player
from common.envs.quadruped.config import MJCF_PATH
from common.envs.quadruped.spec import env_spec
from common.formats import actor_onnx, run_record

from . import fixtures


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    d = tmp_path_factory.mktemp("ch") / "ch2.5_walk"
    onnx = fixtures.make_actor_onnx(d / "walk_actor.onnx", **fixtures.WALKER)
    rollout = fixtures.make_rollout(onnx, d / "hero_rollout.json")
    ctx = player.player_context(d, d, rollout, env_spec(), MJCF_PATH)
    return d, rollout, ctx


def test_baked_poses_are_mujocos_body_poses_rounded(made):
    _, rollout, ctx = made
    rec = json.loads(ctx["player_recorded_json"])
    assert rec["format"] == "zero2robot-poses/2"
    poses = np.cumsum(
        np.array(rec["poses"]), axis=0
    )  # rows after the first: differences
    model = mujoco.MjModel.from_xml_path(str(MJCF_PATH))
    data = mujoco.MjData(model)
    for t in (0, 137, rollout["steps"]):
        data.qpos[:] = rollout["qpos"][t]
        mujoco.mj_kinematics(model, data)
        row = poses[t].reshape(-1, 3)
        b = model.body(rec["bodies"][3]).id
        assert row[3, 0] * rec["pos_unit"] == pytest.approx(
            data.xpos[b, 0], abs=rec["pos_unit"] / 2 + 1e-12
        )
        assert row[3, 1] * rec["pos_unit"] == pytest.approx(
            data.xpos[b, 2], abs=rec["pos_unit"] / 2 + 1e-12
        )
    assert (
        rec["geom_body"]["FL_foot"]
        == rec["geom_body"]["FL_shin"]
        == rec["bodies"].index("FL_shin")
    )
    assert "floor" not in rec["geom_body"]
    assert rec["final_distance"] == rollout["summary"]["forward_distance"]
    assert rec["contacts"][10] == "".join(
        "1" if c else "0" for c in rollout["foot_contact"][10]
    )


def payload_of(ctx: dict, file: dict) -> dict:
    """The payload a data script registers (player.data_script), parsed back."""
    script = ctx["player_assets"][file["path"]].decode("utf-8")
    assert f"[{json.dumps(file['key'])}] = " in script
    assert file["bytes"] == len(script.encode("utf-8"))
    return json.loads(script[script.index("] = ") + 4 :].rstrip().rstrip(";"))


def test_the_live_data_scripts_carry_the_same_bytes_as_the_files(made):
    d, rollout, ctx = made
    manifest = json.loads(ctx["player_manifest_json"])
    env = payload_of(ctx, manifest["env_data"])
    assert env == {
        "spec": env_spec(),
        "mjcf": MJCF_PATH.read_text(encoding="utf-8"),
        "live": {
            "action": "servo_targets",
            "reset": "crouch_jitter",
            "ending": "fall",
            "trace": "torso_x",
            "readouts": ["distance", "speed"],
            "controls": ["shove", "mass", "friction", "strength", "latency"],
            "gait": True,
        },
        "sliders": {
            "mass": {"min": 0.5, "max": 2.0, "step": 0.05, "value": 1.0},
            "friction": {"min": 0.1, "max": 1.5, "step": 0.05, "value": 1.0},
            "strength": {"min": 0.4, "max": 1.4, "step": 0.05, "value": 1.0},
            "latency": {
                "min": 0,
                "max": env_spec()["body_changes"]["max_latency_steps"],
                "step": 1,
                "value": 0,
            },
        },
    }
    policy = payload_of(ctx, manifest["final"]["policy"])
    assert (
        base64.b64decode(policy["onnx_base64"]) == (d / "walk_actor.onnx").read_bytes()
    )
    assert policy["initial"] == {
        "seed": rollout["seed"],
        "qpos": rollout["qpos"][0],
        "qvel": rollout["qvel"][0],
    }
    assert [c["path"] for c in manifest["code"]] == [
        "player-runtimes.js",
        "player-sim.js",
        "player-actor.js",
    ]
    assert (
        manifest["snapshots"] == [] and ctx["player_snapshots_svg"] == ""
    )  # a run without snapshots


def test_a_rollout_that_does_not_fit_the_mjcf_names_the_file(made):
    d, rollout, _ = made
    bad = dict(rollout, qpos=[row[:-1] for row in rollout["qpos"]])
    with pytest.raises(
        player.PlayerDataError,
        match=r"hero_rollout\.json: qpos row 0 has 14 numbers, expected 15 \(nq of",
    ):
        player.player_context(d, d, bad, env_spec(), MJCF_PATH)
    with pytest.raises(
        player.PlayerDataError,
        match=r"_actor\.onnx: the ONNX actor live play runs is missing",
    ):
        player.player_context(d, d.parent, rollout, env_spec(), MJCF_PATH)


def test_recorded_json_cannot_close_its_script_element():
    assert player._json_for_script({"x": "</script>"}) == '{"x":"<\\/script>"}'


def test_the_page_gets_the_contracts_the_builder_checks(made, tmp_path):
    """player-yours.js reads every rule from the manifest: the actor's contract for
    this env, the run folder's, and the reference run's seed and args."""
    d, rollout, ctx = made
    yours = json.loads(ctx["player_manifest_json"])["yours"]
    spec = env_spec()
    assert yours["actor"] == actor_onnx.contract(spec)
    assert yours["actor"]["input"]["width"] == spec["obs_dim"]
    assert yours["actor"]["output"]["width"] == spec["act_dim"]
    assert yours["run"]["curve_columns"] == list(run_record.CURVE_COLUMNS)
    assert yours["reference"] is None  # this folder has no run.json
    run = {"seed": 4, "args": {"seed": 4, "total_steps": 9}, "total_steps": 9}
    (tmp_path / "walk_actor.onnx").write_bytes((d / "walk_actor.onnx").read_bytes())
    (tmp_path / "run.json").write_text(json.dumps(run), encoding="utf-8")
    with_run = player.player_context(tmp_path, tmp_path, rollout, spec, MJCF_PATH)
    reference = json.loads(with_run["player_manifest_json"])["yours"]["reference"]
    assert reference == run
