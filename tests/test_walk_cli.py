"""walk.py fails early and says what to do (issue 12): flags out of range, an --out that
cannot be written, a corrupt checkpoint. Each is one line naming the flag or the file,
before any training and before anything is written."""

from __future__ import annotations

import os
import subprocess
from dataclasses import asdict

import pytest
import torch
from walk_helpers import TINY, walk_command

from common.run_folder import MARKER


def with_flag(flag: str, value: str) -> list[str]:
    args = list(TINY)
    if flag in args:
        args[args.index(flag) + 1] = value
    else:
        args += [flag, value]
    return args


BAD_FLAGS = [
    ("--total_steps", "-5", "--total_steps must be at least 1"),
    ("--total_steps", "0", "--total_steps must be at least 1"),
    ("--batch_size", "0", "--batch_size must be at least 1"),
    ("--eval_every", "0", "--eval_every must be at least 1"),
    ("--buffer_size", "0", "--buffer_size must be at least 1"),
    (
        "--learning_starts",
        "600",
        "--learning_starts (600) must be less than --total_steps",
    ),
    (
        "--learning_starts",
        "900",
        "--learning_starts (900) must be less than --total_steps",
    ),
    ("--gamma", "0", "--gamma must be in (0, 1]"),
    ("--final_eval_episodes", "1", "--final_eval_episodes (1) must be at least"),
]


@pytest.mark.parametrize(
    "flag, value, message", BAD_FLAGS, ids=[f"{f}={v}" for f, v, _ in BAD_FLAGS]
)
def test_flag_out_of_range_is_one_line_and_exit_2(
    walk, capsys, tmp_path, flag, value, message
):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exit_:
        walk.main([*with_flag(flag, value), "--out", str(out)])
    assert exit_.value.code == 2
    errors = [x for x in capsys.readouterr().err.splitlines() if "error:" in x]
    assert len(errors) == 1 and message in errors[0], errors
    assert not out.exists(), "nothing is created before the flags are checked"


def test_flag_check_comes_before_any_work_in_a_real_process(tmp_path):
    out = tmp_path / "out"
    proc = subprocess.run(
        walk_command(out, "--batch_size", "0"),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and proc.stdout == ""
    errors = [x for x in proc.stderr.splitlines() if "error:" in x]
    assert errors == ["walk.py: error: --batch_size must be at least 1 (got 0)"]
    assert not out.exists()


def test_out_under_a_regular_file_is_refused_at_start(
    walk, tmp_path, keep_process_state
):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    with pytest.raises(SystemExit) as exit_:
        walk.main([*TINY, "--out", str(blocker / "run")])
    message = str(exit_.value.code)
    assert message.startswith("walk.py: error: --out ") and "not writable" in message
    assert str(blocker / "run") in message and "\n" not in message
    assert blocker.read_text() == "not a folder"


@pytest.mark.skipif(
    os.geteuid() == 0,
    reason="root writes into a read-only folder anyway; "
    "the regular-file case above covers the check as root",
)
def test_read_only_out_is_refused_at_start(walk, tmp_path, keep_process_state):
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o555)
    try:
        with pytest.raises(SystemExit) as exit_:
            walk.main([*TINY, "--out", str(out)])
    finally:
        out.chmod(0o755)
    assert "not writable" in str(exit_.value.code) and not list(out.iterdir())


@pytest.mark.parametrize(
    "content",
    [b"", b"not a checkpoint at all\n", b"PK\x03\x04" * 64],
    ids=["empty", "text", "truncated_zip"],
)
def test_corrupt_checkpoint_on_resume_names_the_file_and_what_to_do(
    walk, tmp_path, content, keep_process_state
):
    (tmp_path / MARKER).write_text("")
    (tmp_path / "checkpoint.pt").write_bytes(content)
    with pytest.raises(SystemExit) as exit_:
        walk.main([*TINY, "--out", str(tmp_path), "--resume"])
    message = str(exit_.value.code)
    assert "\n" not in message and message.startswith("walk.py: error: ")
    assert str(tmp_path / "checkpoint.pt") in message
    assert "--fresh" in message
    assert (tmp_path / "checkpoint.pt").read_bytes() == content  # left for the user


def test_resume_without_a_checkpoint_is_a_clear_error(
    walk, tmp_path, keep_process_state
):
    with pytest.raises(SystemExit) as exit_:
        walk.main([*TINY, "--out", str(tmp_path), "--resume"])
    assert "no checkpoint" in str(exit_.value.code)
    assert str(tmp_path / "checkpoint.pt") in str(exit_.value.code)


def test_resume_with_other_flags_is_refused_by_name(walk, tmp_path, keep_process_state):
    """A checkpoint whose config differs in a flag that changes the numbers."""
    cfg = walk.parse_config([*TINY, "--out", str(tmp_path)])
    blob = {"config": {**asdict(cfg), "hidden_dim": 64}}
    (tmp_path / MARKER).write_text("")
    torch.save(blob, tmp_path / "checkpoint.pt")
    with pytest.raises(SystemExit) as exit_:
        walk.main([*TINY, "--out", str(tmp_path), "--resume"])
    assert "--hidden_dim was 64, now 32" in str(exit_.value.code)
