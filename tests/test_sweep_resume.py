"""tools/sweep.py refuses two runs in one folder (out dirs compared resolved), and
--resume reuses a run only when every file its record lists by sha256 is there as
recorded; a missing file or an unreadable run.json trains the run again (issue 25).
Nothing here trains."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import pytest

from common.formats.run_record import hashed_artifacts
from tools import sweep

HASHED = hashed_artifacts("walk_actor.onnx")


def _sweep_error(capsys, *argv: str) -> str:
    assert sweep.main([*argv, "--dry-run"]) == 2
    return capsys.readouterr().err


def test_two_runs_in_one_folder_are_refused_even_spelt_apart(tmp_path, capsys):
    (tmp_path / "a.yaml").write_text("seeds: [0]\nout: runs/same\n")
    (tmp_path / "b.yaml").write_text("seeds: [1]\nout: runs/x/../same\n")
    err = _sweep_error(capsys, str(tmp_path / "a.yaml"), str(tmp_path / "b.yaml"))
    assert err == (
        "sweep: error: runs a/seed0 and b/seed1 would both write to runs/same: give "
        "each run its own out dir\n"
    )


def _finished_run(run: sweep.Run, config: dict, code: dict) -> None:
    """An out dir as a finished walk.py run leaves it: its files, and a record naming
    each by sha256 (stand-in bytes: nothing here trains)."""
    files = {name: name.encode() for name in HASHED}
    snap = "snapshots/step_000200"
    files |= {f"{snap}/walk_actor.onnx": b"onnx", f"{snap}/hero_rollout.json": b"{}"}
    for rel, data in files.items():
        (run.out_dir / rel).parent.mkdir(parents=True, exist_ok=True)
        (run.out_dir / rel).write_bytes(data)

    def sha(rel: str) -> str:
        return hashlib.sha256(files[rel]).hexdigest()

    record = {
        "actor": "walk_actor.onnx",
        "args": config,
        "sha256": code,
        "artifact_sha256": {name: sha(name) for name in HASHED},
        "snapshots": [
            {
                "step": 200,
                "onnx": f"{snap}/walk_actor.onnx",
                "rollout": f"{snap}/hero_rollout.json",
                "sha256": {
                    "onnx": sha(f"{snap}/walk_actor.onnx"),
                    "rollout": sha(f"{snap}/hero_rollout.json"),
                },
            }
        ],
    }
    (run.out_dir / "run.json").write_text(json.dumps(record), encoding="utf-8")


@pytest.fixture
def finished(tmp_path) -> list[sweep.Run]:
    runs = sweep.grid_runs("t", [0, 1, 2], root=str(tmp_path))
    walk = sweep.load_walk()
    configs, code = sweep.check_flags(runs), walk.file_hashes()
    for run in runs:
        _finished_run(run, configs[run.name], code)
    return runs


def test_resume_retrains_a_run_whose_recorded_files_are_gone(finished):
    (finished[1].out_dir / "walk_actor.onnx").unlink()
    shutil.rmtree(finished[1].out_dir / "snapshots")
    (finished[2].out_dir / "train.log").write_text("edited\n")
    prepared = sweep.prepare(finished, resume=True)
    assert list(prepared.reused) == [finished[0].name]
    assert [run for run, _ in prepared.todo] == finished[1:]
    plan = prepared.plan_text().splitlines()
    assert (
        "  t/seed1: not finished: its run.json lists "
        "snapshots/step_000200/hero_rollout.json, "
        "snapshots/step_000200/walk_actor.onnx, "
        "walk_actor.onnx, missing or changed since the run; training it again"
    ) in plan
    assert (
        "  t/seed2: not finished: its run.json lists train.log, missing or changed "
        "since the run; training it again"
    ) in plan


@pytest.mark.parametrize(
    "change,why",
    [
        (lambda text: text[:40], "JSONDecodeError"),
        (lambda text: "[]", "TypeError"),
        (
            lambda text: json.dumps({**json.loads(text), "args": []}),
            "no args or sha256",
        ),
    ],
    ids=["truncated", "a-list", "args-a-list"],
)
def test_resume_over_an_unreadable_run_json_trains_it_again(finished, change, why):
    record = finished[0].out_dir / "run.json"
    record.write_text(change(record.read_text()))
    prepared = sweep.prepare(finished, resume=True)
    assert (finished[0], False) in prepared.todo
    assert (
        "  t/seed0: not finished: its run.json is not a readable run record "
        f"({why}); training it again"
    ) in prepared.plan_text().splitlines()


def test_the_plan_says_all_done_only_when_every_file_is_there(finished, capsys):
    root = Path(finished[0].out_dir).parents[1]
    args = ["--name", "t", "--seeds", "0", "1", "2", "--root", str(root), "--resume"]
    assert sweep.main([*args, "--dry-run"]) == 0
    assert "sweep: 3 runs (3 already done)" in capsys.readouterr().out
    (finished[2].out_dir / "walk_actor.onnx").unlink()
    assert sweep.main([*args, "--dry-run"]) == 0
    assert "sweep: 3 runs (2 already done)" in capsys.readouterr().out


def test_a_record_naming_a_file_outside_its_run_is_not_finished(finished):
    """A run is finished by the files in its own folder: a record whose snapshot
    points at ../../../etc/hostname, with that file's sha256, vouches for nothing
    (issue 38, W25)."""
    outside = finished[0].out_dir.parents[2] / "elsewhere"
    outside.write_bytes(b"host\n")
    path = finished[0].out_dir / "run.json"
    record = json.loads(path.read_text())
    rel = "../../../elsewhere"
    assert (finished[0].out_dir / rel).resolve() == outside.resolve()
    record["snapshots"][0]["onnx"] = rel
    record["snapshots"][0]["sha256"]["onnx"] = hashlib.sha256(b"host\n").hexdigest()
    path.write_text(json.dumps(record))
    prepared = sweep.prepare(finished, resume=True)
    assert (finished[0], False) in prepared.todo
    assert (
        f"  t/seed0: not finished: its run.json lists {rel}, missing or changed "
        "since the run; training it again"
    ) in prepared.plan_text().splitlines()
