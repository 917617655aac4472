"""robustness.py refuses, in one line and before measuring anything, what would make a
grid that lies or a traceback: an actor that is not the one its run record names (of
another width, truncated, or another valid actor), a run.json that does not read, and
scales that are not finite (issue 25)."""

from __future__ import annotations

import hashlib
import json

import pytest
from test_build_support import ARTIFACTS, FIXTURE, REPO_ROOT
from test_robustness import a_run_folder, robustness_script

FOLDER = FIXTURE / ARTIFACTS
ONE_CELL = ["--episodes", "1", "--mass_scales", "1.0", "--shove_scales", "0"]


def _refusal(capsys, *argv: str) -> str:
    """The last stderr line of a run that exits 2, measuring nothing."""
    with pytest.raises(SystemExit) as e:
        robustness_script().main(list(argv))
    assert e.value.code == 2
    return capsys.readouterr().err.strip().splitlines()[-1].partition("error: ")[2]


@pytest.mark.parametrize(
    "actor",
    [
        lambda: (REPO_ROOT / "policies/ch2.5_walk/walk_actor.onnx").read_bytes(),
        lambda: (FOLDER / "walk_actor.onnx").read_bytes()[:1000],
        lambda: (FOLDER / "snapshots/step_002000/walk_actor.onnx").read_bytes(),
    ],
    ids=["another-width", "truncated", "another-actor"],
)
def test_an_actor_that_is_not_the_runs_is_refused(tmp_path, capsys, actor):
    folder = a_run_folder(tmp_path / "run")
    data = actor()
    (folder / "walk_actor.onnx").write_bytes(data)
    recorded = json.loads((folder / "run.json").read_text())["artifact_sha256"]
    now = hashlib.sha256(data).hexdigest()
    assert _refusal(capsys, "--artifacts", str(folder), *ONE_CELL) == (
        f"{folder}/walk_actor.onnx is not the actor {folder}/run.json records "
        f"(sha256 {now[:12]}, recorded {recorded['walk_actor.onnx'][:12]}): restore "
        "that run's actor or retrain"
    )
    assert not (folder / "robustness.json").exists()


def test_an_unreadable_run_record_is_refused(tmp_path, capsys):
    folder = a_run_folder(tmp_path / "run")
    (folder / "run.json").write_text("{")
    assert _refusal(capsys, "--artifacts", str(folder), *ONE_CELL) == (
        f"{folder}/run.json: not a readable run record (Expecting property name "
        "enclosed in double quotes: line 1 column 2 (char 1))"
    )


def test_every_folder_is_checked_before_any_is_measured(tmp_path, capsys):
    good = a_run_folder(tmp_path / "good")
    bad = a_run_folder(tmp_path / "bad")
    (bad / "run.json").write_text("[]")
    assert _refusal(capsys, "--artifacts", str(good), str(bad), *ONE_CELL) == (
        f"{bad}/run.json: not a run record: not a zero2robot-run/3 record "
        "(format is 'list')"
    )
    assert not (good / "robustness.json").exists()


@pytest.mark.parametrize(
    "flags, said",
    [
        (["--mass_scales", "nan"], "--mass_scales must be finite and > 0 (got [nan])"),
        (
            ["--shove_scales", "inf"],
            "--shove_scales must be finite and >= 0 (got [inf])",
        ),
        (
            ["--shove_scales", "0", "NaN"],
            "--shove_scales must be finite and >= 0 (got [0.0, nan])",
        ),
        (["--episodes", "0"], "--episodes must be at least 1 (got 0)"),
        (["--at_step", "-1"], "--at_step must be at least 0 (got -1)"),
    ],
)
def test_a_flag_out_of_its_range_is_named(tmp_path, capsys, flags, said):
    """One line naming the flag and its rule, not every rule (issue 38, R04)."""
    folder = a_run_folder(tmp_path / "run")
    assert _refusal(capsys, "--artifacts", str(folder), *flags) == said


def test_a_run_of_another_robot_is_refused_as_such(tmp_path, capsys):
    """A pendulum run (chapter 2.2's) is not measured on the quadruped's grid, and the
    refusal says so (issue 38, R02)."""
    folder = a_run_folder(tmp_path / "run")
    record = json.loads((REPO_ROOT / "policies/ch2.2_sac/run.json").read_text())
    (folder / "run.json").write_text(json.dumps(record))
    assert _refusal(capsys, "--artifacts", str(folder), *ONE_CELL) == (
        f"{folder}/run.json: not a quadruped run (it was trained on "
        "common/envs/pendulum); robustness.py measures the quadruped's runs"
    )


def test_the_runs_own_actor_is_measured(tmp_path):
    folder = a_run_folder(tmp_path / "run")
    assert robustness_script().main(["--artifacts", str(folder), *ONE_CELL]) == 0
    assert (folder / "robustness.json").is_file()
