"""Chapter 2.2's sac.py: the learner it teaches is chapter 2.5's, byte for byte, and a
whole tiny run on the pendulum leaves a run record that the formats accept, judged by
the pendulum's Outcome, with an exported actor that replays its own hero episode."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import onnxruntime as ort
import pytest
from shared_runs import shared_run

from build_site.regions import parse_regions
from common.diagnostics import Diagnostics
from common.envs import robot_for_dir
from common.envs.pendulum import lowest_start
from common.envs.pendulum.baselines import BASELINES
from common.formats import run_record

REPO = Path(__file__).resolve().parents[1]
SAC = REPO / "chapters" / "ch2.2_sac" / "sac.py"
WALK = REPO / "chapters" / "ch2.5_walk" / "walk.py"
SHARED = ("model", "replay", "update")
TINY = (
    "--total_steps 400 --learning_starts 100 --eval_every 200 --eval_episodes 2 "
    "--final_eval_episodes 3 --batch_size 32 --hidden_dim 16 --device cpu"
).split()


def regions(path: Path) -> dict:
    diags = Diagnostics(REPO)
    found = parse_regions(path.read_text(), path, path.name, diags)
    assert not diags.items, diags.report()
    return {key.split("#")[1]: r.text for key, r in found.items() if "#" in key}


@pytest.mark.parametrize("name", SHARED)
def test_the_learner_regions_are_chapter_25s_byte_for_byte(name):
    assert regions(SAC)[name] == regions(WALK)[name]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory) -> Path:
    """The pendulum course's reference run (tests/test_build_pendulum_chapter.py), the
    same command: trained once per session, read here."""
    return shared_run(tmp_path_factory, SAC, TINY)


def test_a_tiny_run_leaves_a_record_judged_by_the_pendulums_outcome(tiny_run):
    record = json.loads((tiny_run / run_record.FILE).read_text())
    outcome = robot_for_dir(REPO / "common" / "envs" / "pendulum").outcome
    assert run_record.validate(record, outcome.measures, tuple(BASELINES)) == []
    assert list(record["baselines"]) == list(BASELINES)
    swing_up, zero = record["baselines"]["swing_up"], record["baselines"]["zero"]
    assert swing_up["upright_time"]["mean"] > zero["upright_time"]["mean"]
    with open(tiny_run / run_record.CURVE_FILE, newline="") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == run_record.curve_columns("upright_time")
    assert [int(r["step"]) for r in rows] == [200, 400]
    curve_seeds = [int(r["seed"]) for r in record["final"]["per_start"]][:2]
    index, rule = lowest_start(curve_seeds)
    hero = record["final"]["per_start"][index]
    assert record["hero"]["seed"] == record["evaluation"]["hero_seed"] == hero["seed"]
    assert record["evaluation"]["hero_rule"] == f"{rule}, fixed before training"
    assert record["hero"]["summary"] == hero
    assert float(rows[-1]["hero_upright_time"]) == hero["upright_time"]


def test_a_pendulum_log_counts_no_falls_it_cannot_have(tiny_run):
    log = (tiny_run / run_record.LOG_FILE).read_text()
    assert "upright" in log and "stays up" not in log


def test_the_exported_actor_replays_its_hero_episode(tiny_run):
    rollout = json.loads((tiny_run / "hero_rollout.json").read_text())
    obs = np.array(
        [
            [np.cos(q[0]), np.sin(q[0]), v[0]]
            for q, v in zip(rollout["qpos"], rollout["qvel"])
        ]
    )[:-1]
    session = ort.InferenceSession(
        str(tiny_run / "sac_actor.onnx"), providers=["CPUExecutionProvider"]
    )
    actions = session.run(None, {"obs": obs.astype(np.float32)})[0]
    assert np.abs(actions - np.array(rollout["action"])).max() < 1e-6
    assert rollout["spec"]["name"] == "zero2robot-pendulum"
