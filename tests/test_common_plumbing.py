"""The run's plumbing that walk.py calls, on its own: flags, checkpoints, the run
folder, the memory estimate, the code hashes. Each module is shared by every chapter's
script, so each is tested without one."""

from __future__ import annotations

import os
import signal
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import torch

from common import checkpoint, flags, memory, provenance, run_folder
from common.formats import run_record

HASHED = run_record.hashed_artifacts("walk_actor.onnx")
"""The files a finished walk.py run stages besides its record."""


@dataclass
class Small:
    steps: int = flags.flag(10, "how many", flags.AT_LEAST_1)
    rate: float = flags.flag(0.5, "how fast", flags.POSITIVE)
    fancy: bool = flags.flag(True, "whether")


def test_flags_take_both_spellings_and_the_no_form():
    cfg = flags.parse_flags(Small, ["--steps", "3", "--no-fancy"], "prog", "d")
    assert cfg == Small(steps=3, rate=0.5, fancy=False)
    assert flags.parse_flags(Small, ["--rate=2"], "prog", "d").rate == 2.0


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--steps", "0"], "prog: error: --steps must be at least 1 (got 0)"),
        (["--rate", "inf"], "--rate must be a finite number greater than 0 (got inf)"),
        (["--rate", "-1"], "--rate must be a finite number greater than 0 (got -1.0)"),
    ],
)
def test_a_flag_out_of_range_is_one_line_naming_it(argv, message, capsys):
    with pytest.raises(SystemExit) as exit_:
        flags.parse_flags(Small, argv, "prog", "d")
    assert exit_.value.code == 2
    assert capsys.readouterr().err.strip().splitlines()[-1].endswith(message)


def test_a_checkpoint_round_trips_arrays_tensors_and_big_integers(tmp_path):
    rng = np.random.default_rng(3)
    blob = {
        "table": np.arange(12, dtype=np.float32).reshape(3, 4),
        "physics": np.linspace(0, 1, 5),
        "rng": rng.bit_generator.state,  # 128-bit integers
        "weights": {"w": torch.randn(2, 3)},
        "shove": (np.zeros(6), 0),
        "none": None,
    }
    checkpoint.save(tmp_path / "c.pt", blob)
    back = checkpoint.load(tmp_path / "c.pt")
    np.testing.assert_array_equal(back["table"], blob["table"])
    assert back["table"].dtype == np.float32 and isinstance(back["physics"], np.ndarray)
    assert back["rng"] == blob["rng"]
    assert torch.equal(back["weights"]["w"], blob["weights"]["w"])
    assert isinstance(back["shove"][0], np.ndarray) and back["shove"][1] == 0
    assert back["none"] is None


def test_a_checkpoint_holding_an_object_is_refused(tmp_path):
    torch.save({"x": Path("/")}, tmp_path / "c.pt")
    with pytest.raises(checkpoint.CheckpointError, match="holds Python objects"):
        checkpoint.load(tmp_path / "c.pt")


def test_a_checkpoint_that_is_not_a_dict_is_refused(tmp_path):
    torch.save([1, 2], tmp_path / "c.pt")
    with pytest.raises(checkpoint.CheckpointError, match="a list, not a dict"):
        checkpoint.load(tmp_path / "c.pt")


def test_the_run_folder_is_claimed_only_when_new_empty_or_marked(tmp_path):
    new = run_folder.claim(tmp_path / "new", tmp_path, resume=False, fresh=False)
    assert (new.out / run_folder.MARKER).is_file() and new.stage.is_dir()
    again = run_folder.claim(tmp_path / "new", tmp_path, resume=False, fresh=False)
    assert again.out == new.out
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    (theirs / "notes.txt").write_text("mine")
    with pytest.raises(run_folder.RunFolderError, match="holds files that no training"):
        run_folder.claim(theirs, tmp_path, resume=False, fresh=False)
    assert sorted(p.name for p in theirs.iterdir()) == ["notes.txt"]


def test_a_folder_with_an_unfinished_run_needs_resume_or_fresh(tmp_path):
    run = run_folder.claim(tmp_path / "r", tmp_path, resume=False, fresh=False)
    run.checkpoint.write_bytes(b"x")
    with pytest.raises(run_folder.RunFolderError, match="holds an unfinished run"):
        run_folder.claim(run.out, tmp_path, resume=False, fresh=False)
    run_folder.claim(run.out, tmp_path, resume=False, fresh=True)
    assert not run.checkpoint.exists()


def test_out_paths_resolve_inside_the_repository_and_refuse_empty(tmp_path):
    assert run_folder.out_path("runs/x/../y", tmp_path) == tmp_path / "runs" / "y"
    with pytest.raises(run_folder.RunFolderError, match="--out is empty"):
        run_folder.out_path("  ", tmp_path)


def test_the_memory_estimate_counts_the_replay_table_exactly():
    need = memory.needed_bytes(23, 8, 256, 256, replay_rows=1000, eval_envs=0)
    assert need["replay buffer"] == 1000 * (2 * 23 + 8 + 2) * 4
    assert need["evaluation envs"] == 0 and need["networks"] > 4 * 256 * 256 * 4


def test_the_memory_check_refuses_more_than_is_available(monkeypatch):
    monkeypatch.setattr(memory, "available_bytes", lambda: 2**30)
    memory.check_fits(
        obs_dim=23, act_dim=8, hidden=64, batch=32, replay_rows=100, eval_envs=2
    )
    with pytest.raises(
        flags.FlagError, match=r"need at least .* 1\.0 GiB is available"
    ):
        memory.check_fits(
            obs_dim=23, act_dim=8, hidden=64, batch=32, replay_rows=10**8, eval_envs=2
        )


def test_code_hashes_name_the_script_and_every_env_file(tmp_path):
    env = tmp_path / "env"
    env.mkdir()
    (env / "a.py").write_text("x = 1\n")
    (env / "body.xml").write_text("<mujoco/>\n")
    (env / "notes.txt").write_text("not code\n")
    script = tmp_path / "train.py"
    script.write_text("print()\n")
    hashes = provenance.code_hashes(script, env, tmp_path)
    assert list(hashes) == ["train.py", "env/a.py", "env/body.xml"]
    assert hashes["train.py"] == provenance.sha256_of(script)


# -- the run folder's refusals name the folder, and its swap ------------------------


def test_shown_paths_are_relative_inside_the_repository_and_whole_outside(tmp_path):
    root = tmp_path / "repo"
    assert run_folder.shown(root / "runs" / "a", root) == str(Path("runs") / "a")
    assert run_folder.shown(tmp_path / "else", root) == str(tmp_path / "else")


def test_an_absolute_out_is_kept_and_a_relative_one_joins_the_repository(tmp_path):
    elsewhere = tmp_path / "elsewhere" / "run"
    assert run_folder.out_path(str(elsewhere), tmp_path / "repo") == elsewhere
    assert run_folder.out_path("run", tmp_path / "repo") == tmp_path / "repo" / "run"


@pytest.mark.parametrize(
    "case, message",
    [
        ("a file", "--out runs/r is a file, not a folder"),
        ("their files", "--out runs/r holds files that no training run wrote"),
        (
            "no checkpoint",
            "--resume, but there is no checkpoint at runs/r/checkpoint.pt",
        ),
        ("unfinished", "runs/r/checkpoint.pt holds an unfinished run; continue it"),
        ("under a file", "--out runs/r is not writable: Not a directory"),
    ],
)
def test_each_refusal_names_the_folder_as_the_repository_shows_it(
    tmp_path, case, message
):
    out, resume = tmp_path / "runs" / "r", case == "no checkpoint"
    if case == "under a file":
        (tmp_path / "runs").write_text("a file where the folder's parent should be")
    else:
        out.parent.mkdir()
    if case == "a file":
        out.write_text("x")
    elif case == "their files":
        out.mkdir()
        (out / "notes.txt").write_text("mine")
    elif case == "unfinished":
        run_folder.claim(out, tmp_path, resume=False, fresh=False)
        (out / run_folder.CHECKPOINT).write_bytes(b"x")
    with pytest.raises(run_folder.RunFolderError) as refused:
        run_folder.claim(out, tmp_path, resume=resume, fresh=False)
    assert str(refused.value).startswith(message)
    assert "\n" not in str(refused.value)


def test_a_new_folder_is_made_with_its_parents(tmp_path):
    run = run_folder.claim(tmp_path / "a" / "b" / "c", tmp_path, False, False)
    assert run.stage.is_dir() and (run.out / run_folder.MARKER).is_file()


def test_a_resumed_claim_keeps_the_checkpoint_and_the_staged_files(tmp_path):
    run = run_folder.claim(tmp_path / "r", tmp_path, resume=False, fresh=False)
    run.checkpoint.write_bytes(b"saved")
    (run.stage / "staged.txt").write_text("kept")
    again = run_folder.claim(run.out, tmp_path, resume=True, fresh=False)
    assert again.checkpoint.read_bytes() == b"saved"
    assert (again.stage / "staged.txt").read_text() == "kept"


def stage_a_run(run, text: str, snapshots: bool) -> None:
    """Write every file a finished run stages, each holding `text`."""
    for name in (*HASHED, run_record.FILE):
        (run.stage / name).write_text(text)
    if snapshots:
        snap = run.stage / run_record.snapshot_dir(100)
        snap.mkdir(parents=True)
        (snap / "actor.onnx").write_text(text)


@pytest.mark.parametrize("snapshots", [True, False], ids=["snapshots", "none"])
def test_the_swap_replaces_the_last_run_as_one_set_and_leaves_no_stage(
    tmp_path, monkeypatch, snapshots
):
    run = run_folder.claim(tmp_path / "r", tmp_path, resume=False, fresh=False)
    stage_a_run(run, "old", snapshots=True)
    run_folder.swap_in(run, HASHED)
    run = run_folder.claim(run.out, tmp_path, resume=False, fresh=False)
    stage_a_run(run, "new", snapshots=snapshots)
    run.checkpoint.write_bytes(b"the new run's checkpoint")
    real_replace, held = os.replace, []

    def spy_replace(src, dst):
        held.append(signal.getsignal(signal.SIGINT))
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", spy_replace)
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    run_folder.swap_in(run, HASHED)
    assert held and all(h == signal.SIG_IGN for h in held)  # Ctrl-C held off
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before
    for name in (*HASHED, run_record.FILE):
        assert (run.out / name).read_text() == "new"
    snapshot = run.out / run_record.snapshot_dir(100) / "actor.onnx"
    if snapshots:
        assert snapshot.read_text() == "new"
    else:  # the last run's snapshots do not stay beside this run's record
        assert not (run.out / run_record.SNAPSHOTS_DIR).exists()
    assert sorted(p.name for p in run.out.iterdir()) == sorted(
        [run_record.FILE, *HASHED, run_folder.MARKER]
        + ([run_record.SNAPSHOTS_DIR] if snapshots else [])
    )


# -- a checkpoint's refusals say what is wrong ---------------------------------------


@pytest.mark.parametrize("case", ["truncated", "empty"])
def test_a_checkpoint_that_is_not_whole_is_refused_with_the_readers_reason(
    tmp_path, case
):
    path = tmp_path / "c.pt"
    checkpoint.save(path, {"w": torch.ones(100)})
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2] if case == "truncated" else b"")
    try:
        torch.load(path, weights_only=True)
    except Exception as e:  # what the reader itself says, as the message must
        first = str(e).strip().splitlines()[0] if str(e).strip() else ""
        reason = f"{type(e).__name__}: {first}"
    with pytest.raises(checkpoint.CheckpointError) as refused:
        checkpoint.load(path)
    assert str(refused.value) == f"not a readable checkpoint ({reason})"


def test_a_checkpoint_holding_an_object_says_so_and_why(tmp_path):
    torch.save({"x": Path("/")}, tmp_path / "c.pt")
    with pytest.raises(checkpoint.CheckpointError) as refused:
        checkpoint.load(tmp_path / "c.pt")
    message = str(refused.value)
    assert message.startswith("not a readable checkpoint (UnpicklingError: ")
    assert "holds Python objects" in message and "\n" not in message


def test_numpy_scalars_ride_as_plain_numbers_and_look_alike_dicts_stay_dicts(tmp_path):
    blob = {
        "f": np.float32(1.5),
        "i": np.int64(7),
        "tagged_but_not_a_tensor": {checkpoint.NDARRAY: [1, 2]},
        "tagged_and_more": {checkpoint.NDARRAY: torch.zeros(2), "other": 1},
    }
    checkpoint.save(tmp_path / "c.pt", blob)
    back = checkpoint.load(tmp_path / "c.pt")
    assert type(back["f"]) is float and back["f"] == 1.5
    assert type(back["i"]) is int and back["i"] == 7
    assert back["tagged_but_not_a_tensor"] == {checkpoint.NDARRAY: [1, 2]}
    assert set(back["tagged_and_more"]) == {checkpoint.NDARRAY, "other"}


def test_a_swap_cut_short_can_be_swapped_again(tmp_path):
    """An interruption after the old snapshots were set aside leaves them in --out;
    the resumed run's swap (its checkpoint resumes straight into it) must go through."""
    run = run_folder.claim(tmp_path / "r", tmp_path, resume=False, fresh=False)
    stage_a_run(run, "old", snapshots=True)
    run_folder.swap_in(run, HASHED)
    run = run_folder.claim(run.out, tmp_path, resume=False, fresh=False)
    stage_a_run(run, "new", snapshots=True)
    set_aside = run.out / ".snapshots-old"
    (run.out / run_record.SNAPSHOTS_DIR).rename(set_aside)
    (run.out / run_record.SNAPSHOTS_DIR).mkdir()
    run_folder.swap_in(run, HASHED)
    assert not set_aside.exists()
    snapshot = run.out / run_record.snapshot_dir(100) / "actor.onnx"
    assert snapshot.read_text() == "new"


GPU_TAGGING = []
"""While non-empty, torch.save tags each tensor's storage as a GPU's (below)."""


def tag_as_a_gpus(storage):
    return "cuda:0" if GPU_TAGGING else None


torch.serialization.register_package(1, tag_as_a_gpus, lambda storage, where: None)


def test_a_checkpoint_written_on_a_gpu_loads_onto_the_cpu(tmp_path):
    """A run trained with --device cuda is resumed or read where there is none: every
    tensor comes back on the CPU. (torch.save is made to tag the storages as a GPU's,
    so this runs on any machine.)"""
    GPU_TAGGING.append(True)
    try:
        checkpoint.save(tmp_path / "c.pt", {"w": torch.arange(3.0)})
    finally:
        GPU_TAGGING.clear()
    back = checkpoint.load(tmp_path / "c.pt")
    assert back["w"].device == torch.device("cpu")
    assert torch.equal(back["w"], torch.arange(3.0))
