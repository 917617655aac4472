"""walk.py against what a careless or hostile user hands it (issue 25): a checkpoint
that would run code, an --out holding someone's files, a stage deleted under a
checkpoint, seeds and sizes out of range, a damaged checkpoint, a full disk, Ctrl-C
while it imports. Each is one line naming the flag or the file, and nothing that walk.py
did not write is touched."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest
import torch
from walk_helpers import TINY, start_as_from_a_terminal, walk_command

from common import checkpoint as checkpoints
from common.run_folder import MARKER


def refusal(walk, *argv: str) -> str:
    """walk.main's one-line SystemExit message for `argv`."""
    with pytest.raises(SystemExit) as exit_:
        walk.main(list(argv))
    return str(exit_.value.code)


def interrupted_at_first_eval(out: Path) -> subprocess.CompletedProcess:
    """A tiny run stopped by Ctrl-C right after its step-200 evaluation."""
    proc = start_as_from_a_terminal(walk_command(out))
    for line in proc.stdout:
        if "step    200/600" in line:
            proc.send_signal(signal.SIGINT)
            break
    out_text, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    return subprocess.CompletedProcess([], proc.returncode, out_text, err)


@pytest.fixture(scope="module")
def stopped_run(tmp_path_factory) -> Path:
    """A run folder holding a real checkpoint and its stage."""
    out = tmp_path_factory.mktemp("stopped") / "run"
    interrupted_at_first_eval(out)
    assert (out / "checkpoint.pt").is_file() and (out / ".unfinished").is_dir()
    return out


def copy_of(run: Path, tmp_path: Path) -> Path:
    dest = tmp_path / "run"
    shutil.copytree(run, dest)
    return dest


# -- checkpoints are data, never code ------------------------------------------------


class RunsCode:
    """Unpickling this calls os.system: what a booby-trapped checkpoint holds."""

    def __init__(self, flag: Path):
        self.flag = flag

    def __reduce__(self):
        return (os.system, (f"touch {self.flag}",))


def test_a_checkpoint_that_would_run_code_is_refused_and_runs_nothing(
    walk, tmp_path, keep_process_state
):
    flag = tmp_path / "pwned"
    out = tmp_path / "run"
    out.mkdir()
    (out / MARKER).write_text("")
    torch.save({"config": RunsCode(flag)}, out / "checkpoint.pt")
    message = refusal(walk, *TINY, "--out", str(out), "--resume")
    assert not flag.exists(), "loading the checkpoint ran its code"
    assert message.startswith("walk.py: error: ") and "\n" not in message
    assert "holds Python objects, not just tensors and plain data" in message
    assert str(out / "checkpoint.pt") in message and "--fresh" in message


def test_the_checkpoint_a_run_writes_loads_with_weights_only(stopped_run):
    blob = torch.load(stopped_run / "checkpoint.pt", weights_only=True)
    assert blob["state"]["step"] == 200 and "buffer" in blob["parts"]


@pytest.mark.parametrize(
    "damage, reason",
    [
        (lambda b: b["parts"].pop("buffer"), "it has no 'buffer'"),
        (lambda b: b.update(config=[1, 2, 3]), "its config is a list, not a dict"),
        (
            lambda b: b["parts"]["learner"].update(
                log_alpha=torch.zeros(3, dtype=torch.float32)
            ),
            "a tensor of shape (3,), not ()",
        ),
        (
            lambda b: b["parts"]["learner"]["actor"].update(
                {"net.0.weight": torch.zeros(5, 23)}
            ),
            "size mismatch for net.0.weight",
        ),
    ],
    ids=["no_buffer", "config_a_list", "alpha_of_another_size", "weights_too_small"],
)
def test_a_damaged_checkpoint_is_one_line_naming_what_is_wrong(
    walk, stopped_run, tmp_path, damage, reason, keep_process_state
):
    out = copy_of(stopped_run, tmp_path)
    blob = torch.load(out / "checkpoint.pt", weights_only=True)
    damage(blob)
    torch.save(blob, out / "checkpoint.pt")
    message = refusal(walk, *TINY, "--out", str(out), "--resume")
    assert message.startswith("walk.py: error: ") and "\n" not in message
    assert reason in message and str(out / "checkpoint.pt") in message


def test_resume_after_the_stage_was_deleted_is_refused(
    walk, stopped_run, tmp_path, keep_process_state
):
    """In this process: a SystemExit whose code is this one line is exit status 1 with
    the line on stderr and no traceback."""
    out = copy_of(stopped_run, tmp_path)
    shutil.rmtree(out / ".unfinished")
    message = refusal(walk, *TINY, "--out", str(out), "--resume")
    assert message == (
        f"walk.py: error: {out}/.unfinished/snapshots/step_000200/walk_actor.onnx, "
        "which the checkpoint's run has written, is missing or changed; start over "
        "with --fresh"
    )
    assert not (out / "run.json").exists()


# -- --out: only ever a folder that a run made ------------------------------------


def test_out_holding_someone_elses_files_is_refused_and_left_alone(
    walk, tmp_path, keep_process_state
):
    out = tmp_path / "u"
    (out / "snapshots").mkdir(parents=True)
    (out / "snapshots" / "holiday.txt").write_text("x")
    (out / "train.log").write_text("mine")
    message = refusal(walk, *TINY, "--out", str(out))
    assert message == (
        f"walk.py: error: --out {out} holds files that no training run wrote "
        f"(no {MARKER}); refusing to write into it: choose a new or empty folder"
    )
    assert (out / "snapshots" / "holiday.txt").read_text() == "x"
    assert (out / "train.log").read_text() == "mine"
    assert sorted(p.name for p in out.iterdir()) == ["snapshots", "train.log"]


def test_an_empty_out_is_refused(walk, keep_process_state):
    message = refusal(walk, *TINY, "--out", "")
    assert message == (
        "walk.py: error: --out is empty: name a folder for the run's artifacts"
    )


def test_a_run_folder_is_taken_again_by_the_next_run(
    walk, tmp_path, keep_process_state
):
    """The marker is what makes a folder the runs' own: a second run replaces it."""
    out = tmp_path / "run"
    out.mkdir()
    (out / MARKER).write_text("")
    (out / "train.log").write_text("an older run's log")
    assert walk.main([*TINY, "--out", str(out)]) == 0
    assert (out / "train.log").read_text().startswith("walk.py  seed 0")


# -- flags that cannot work are refused before anything exists ----------------------


@pytest.mark.parametrize(
    "flag, value, message",
    [
        ("--seed", "-1", "--seed must be in [0, 2**32) (got -1)"),
        (
            "--seed",
            "1180591620717411303424",
            "--seed must be in [0, 2**32) (got 1180591620717411303424)",
        ),
        ("--lr", "inf", "--lr must be a finite number greater than 0 (got inf)"),
        ("--lr", "nan", "--lr must be a finite number greater than 0 (got nan)"),
        ("--alpha", "inf", "--alpha must be a finite number greater than 0 (got inf)"),
        ("--tau", "nan", "--tau must be in (0, 1] (got nan)"),
    ],
)
def test_out_of_range_values_are_one_line_and_leave_no_folder(
    walk, tmp_path, flag, value, message, capsys, keep_process_state
):
    """In this process: walk.py's main handed `walk_command`'s arguments. The same
    refusal from a real process (exit 2, one line, before any work) is
    tests/test_walk_cli.py's test_flag_check_comes_before_any_work_in_a_real_process."""
    out = tmp_path / "run"
    with pytest.raises(SystemExit) as exit_:
        walk.main([*TINY, "--out", str(out), flag, value])
    assert exit_.value.code == 2
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert last == f"walk.py: error: {message}"
    assert not out.exists()


@pytest.mark.parametrize(
    "flags, part",
    [
        (["--total_steps", "100000000000", "--buffer_size", "100000000000"], "replay"),
        (["--hidden_dim", "2000000000"], "networks"),
        (["--final_eval_episodes", "100000"], "evaluation envs"),
    ],
    ids=["replay", "networks", "eval_envs"],
)
def test_sizes_that_cannot_fit_are_refused_saying_what_they_need(
    walk, tmp_path, flags, part, capsys
):
    with pytest.raises(SystemExit) as exit_:
        walk.parse_config([*TINY, *flags, "--out", str(tmp_path / "run")])
    assert exit_.value.code == 2
    message = capsys.readouterr().err.strip().splitlines()[-1]
    assert message.startswith("walk.py: error: these flags need at least ")
    assert f"{part} " in message and "GiB is available" in message
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("device", ["foo", "cuda"])
def test_a_device_that_is_not_there_leaves_no_folder(
    walk, tmp_path, device, keep_process_state
):
    if device == "cuda" and torch.cuda.is_available():
        pytest.skip("this machine has CUDA")
    out = tmp_path / "run"
    message = refusal(walk, *TINY, "--device", device, "--out", str(out))
    assert message.startswith("walk.py: error: --device ") and "\n" not in message
    assert not out.exists()


# -- the machine fails under the run ----------------------------------------------


def test_a_full_disk_names_the_file_and_keeps_the_last_checkpoint(
    walk, tmp_path, monkeypatch, capsys, keep_process_state
):
    import common.atomic

    out = tmp_path / "run"
    real_fsync = os.fsync

    def full_after_the_snapshot(fd):
        if (out / "checkpoint.pt").exists():
            raise OSError(28, "No space left on device")
        real_fsync(fd)

    monkeypatch.setattr(common.atomic.os, "fsync", full_after_the_snapshot)
    assert walk.main([*TINY, "--out", str(out)]) == 1
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert line.startswith(f"walk.py: error: cannot write {out}/")
    assert line.endswith(": No space left on device")
    assert checkpoints.load(out / "checkpoint.pt")["state"]["step"] == 200


def test_ctrl_c_while_importing_is_one_line(tmp_path):
    """SIGINT once torch's library is being loaded, long before any work."""
    out = tmp_path / "run"
    proc = start_as_from_a_terminal(walk_command(out))
    maps = Path(f"/proc/{proc.pid}/maps")
    deadline = time.monotonic() + 60
    while "libtorch" not in maps.read_text() and time.monotonic() < deadline:
        time.sleep(0.005)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130
    assert err.strip() == "walk.py: interrupted while starting; nothing was written"
    assert not out.exists()
