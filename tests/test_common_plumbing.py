"""The run's plumbing that walk.py calls, on its own: flags, checkpoints, the run
folder, the memory estimate, the code hashes. Each module is shared by every chapter's
script, so each is tested without one."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import torch

from common import checkpoint, flags, memory, provenance, run_folder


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
