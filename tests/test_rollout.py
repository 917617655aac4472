"""The rollout recorder: its rows agree with each other, with evaluate(), and with a
replay."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from common.envs.quadruped import QuadrupedEnv, env_spec, evaluate
from common.envs.quadruped import config as C
from common.envs.quadruped.baselines import make_random, make_trot
from common.envs.quadruped.rollout import load_rollout, record_rollout, save_rollout
from common.formats.rollout import FORMAT


@pytest.fixture(scope="module")
def trot_rollout() -> dict:
    return record_rollout(make_trot(), 0)


@pytest.fixture(scope="module")
def fallen_rollout() -> dict:
    rollout = record_rollout(make_random(2), 0)
    assert rollout["summary"]["terminated"]  # this one falls: the short-episode case
    return rollout


@pytest.mark.parametrize("name", ["trot_rollout", "fallen_rollout"])
def test_rows_are_self_consistent(request, name):
    r = request.getfixturevalue(name)
    n = r["steps"]
    assert r["format"] == FORMAT and r["seed"] == 0 and r["spec"] == env_spec()
    assert n == r["summary"]["length"]
    assert len(r["qpos"]) == len(r["qvel"]) == len(r["torso_x"]) == n + 1
    assert len(r["action"]) == len(r["foot_contact"]) == len(r["reward"]) == n
    assert np.array(r["qpos"]).shape == (n + 1, 15) and np.array(r["qvel"]).shape == (
        n + 1,
        14,
    )
    assert (
        np.array(r["action"]).shape == (n, C.ACT_DIM)
        and np.abs(r["action"]).max() <= 1.0
    )
    assert all(
        len(row) == 4 and all(isinstance(c, bool) for c in row)
        for row in r["foot_contact"]
    )
    assert r["torso_x"][-1] - r["torso_x"][0] == r["summary"]["forward_distance"]
    assert [row[0] for row in r["qpos"]] == r["torso_x"]  # the root's x is qpos[0]
    assert sum(r["reward"]) == pytest.approx(r["summary"]["episode_return"], rel=1e-12)


def test_first_row_is_the_reset_state(trot_rollout):
    env = QuadrupedEnv()
    env.reset(trot_rollout["seed"])
    assert trot_rollout["qpos"][0] == env.data.qpos.tolist()
    assert trot_rollout["qvel"][0] == env.data.qvel.tolist()


def test_replaying_the_actions_reproduces_every_state(trot_rollout):
    env = QuadrupedEnv()
    env.reset(trot_rollout["seed"])
    for i, action in enumerate(trot_rollout["action"]):
        _, reward, _, _, info = env.step(np.array(action))
        assert env.data.qpos.tolist() == trot_rollout["qpos"][i + 1], (
            f"qpos differs at step {i + 1}"
        )
        assert env.data.qvel.tolist() == trot_rollout["qvel"][i + 1], (
            f"qvel differs at step {i + 1}"
        )
        assert reward == trot_rollout["reward"][i]
        assert [info["foot_contact"][f] for f in C.FEET] == trot_rollout[
            "foot_contact"
        ][i]


def test_summary_is_evaluate_of_the_same_episode(trot_rollout):
    assert trot_rollout["summary"] == evaluate(make_trot(), 0).summary()
    assert trot_rollout["foot_contact"] == evaluate(make_trot(), 0).foot_contacts


def test_save_load_round_trips(tmp_path, fallen_rollout):
    path = tmp_path / "sub" / "hero.json"
    save_rollout(fallen_rollout, path)
    assert load_rollout(path) == fallen_rollout
    assert [p.name for p in path.parent.iterdir()] == [
        "hero.json"
    ]  # no temp file left behind


@pytest.mark.parametrize(
    "content", [{"format": "zero2robot-rollout/0"}, {"steps": 3}, {"format": None}]
)
def test_load_rejects_another_format_naming_the_file(tmp_path, content):
    path = tmp_path / "other.json"
    path.write_text(json.dumps(content), encoding="utf-8")
    with pytest.raises(
        ValueError, match=rf"{re.escape(str(path))}.*{re.escape(FORMAT)}"
    ):
        load_rollout(path)


def test_the_policy_sees_the_observation_of_each_recorded_state():
    """The recorder hands the policy the env's observation (the ONNX hero reads it);
    the state it saw is the row before its action."""
    seen = []

    def policy(obs, t):
        seen.append(np.array(obs))
        return make_trot()(obs, t)

    r = record_rollout(policy, 0)
    env = QuadrupedEnv()
    for t, obs in enumerate(seen):
        env.data.qpos[:], env.data.qvel[:] = r["qpos"][t], r["qvel"][t]
        assert np.array_equal(obs, env.observe()), f"step {t}"
    assert len(seen) == r["steps"]


def test_actions_outside_the_box_are_recorded_as_the_env_applied_them():
    """The env clips each action to [-1, 1]; the rollout records the clipped one, so a
    replay of it (the browser's) applies what Python did."""
    rng = np.random.default_rng(0)
    raw = [3.0 * rng.standard_normal(C.ACT_DIM) for _ in range(C.EPISODE_STEPS)]
    r = record_rollout(lambda obs, t: raw[t], 1)
    assert r["action"] == [np.clip(a, -1.0, 1.0).tolist() for a in raw[: r["steps"]]]
    assert any(abs(x) == 1.0 for row in r["action"] for x in row)


def test_the_summary_has_the_artifact_format_keys(trot_rollout):
    from common.formats import episode

    keys = {*episode.SUMMARY_KEYS, *episode.MEASURES, "mean_forward_velocity"}
    assert keys <= set(trot_rollout["summary"])  # docs/artifacts.md's summary
    assert episode.summary_problems("summary", trot_rollout["summary"]) == []


def test_load_says_which_format_it_found_or_that_it_is_not_json(tmp_path):
    path = tmp_path / "other.json"
    path.write_text(json.dumps({"format": "zero2robot-run/2"}), encoding="utf-8")
    with pytest.raises(ValueError) as e:
        load_rollout(path)
    assert str(e.value) == (
        f"{path}: not a {FORMAT} file (format is 'zero2robot-run/2')"
    )
    path.write_text("{", encoding="utf-8")
    with pytest.raises(ValueError, match=rf"^{re.escape(str(path))}: not a readable"):
        load_rollout(path)
