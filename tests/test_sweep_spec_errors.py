"""tools/sweep.py reads a spec or says in one line why it cannot: a missing file, a
folder, bytes that are not UTF-8, a flag named by a number (issue 25)."""

from __future__ import annotations

import pytest

from tools import sweep


def _sweep_error(capsys, *argv: str) -> str:
    assert sweep.main([*argv, "--dry-run"]) == 2
    return capsys.readouterr().err


@pytest.mark.parametrize(
    "name,content,expected",
    [
        (
            "numbers.yaml",
            b"seeds: [0]\nset: {1: 600}\n",
            "numbers.yaml:2: error[sweep-set]: set has the key 1: a key is a walk.py "
            "flag's name, e.g. total_steps",
        ),
        (
            "latin1.yaml",
            b"seeds: [0]\nname: caf\xe9\n",
            "latin1.yaml:2: error[sweep-encoding]: not UTF-8: byte 0xe9 at offset 20; "
            "save the file as UTF-8",
        ),
        (
            "nope.yaml",
            None,
            "nope.yaml:1: error[sweep-file]: cannot read the sweep file: No such file "
            "or directory",
        ),
        (
            "folder.yaml",
            "dir",
            "folder.yaml:1: error[sweep-file]: cannot read the sweep file: Is a "
            "directory",
        ),
    ],
)
def test_a_spec_that_cannot_be_read_is_one_line(
    tmp_path, capsys, name, content, expected
):
    path = tmp_path / name
    if content == "dir":
        path.mkdir()
    elif content is not None:
        path.write_bytes(content)
    assert _sweep_error(capsys, str(path)) == f"sweep: error: {tmp_path}/{expected}\n"


@pytest.mark.parametrize(
    "argv",
    [
        ["--set", "se=5"],
        ["--set", "total_step=300"],
    ],
    ids=["W08-seed-prefix", "a-flag-prefix"],
)
def test_a_prefix_of_a_flag_is_no_flag(capsys, argv):
    """`--se 5` is not `--seed 5` (issue 38, W08): a sweep's `set: {se: 7}` would
    otherwise train seed 7 in the folder of seed 0. No trainer flag answers to a
    prefix (common/flags.py)."""
    key = argv[1].partition("=")[0]
    err = _sweep_error(capsys, *argv)
    assert err.startswith(
        f"sweep: error: run {key}={argv[1].partition('=')[2]}/seed0: walk.py rejects "
        f"its flags: unrecognized arguments: --{key} "
    ), err


def test_a_sweep_file_setting_a_seed_prefix_is_refused(tmp_path, capsys):
    spec = tmp_path / "w08.yaml"
    spec.write_text(
        "name: w08\nscript: chapters/ch2.2_sac/sac.py\nset:\n  se: 7\n",
        encoding="utf-8",
    )
    assert _sweep_error(capsys, str(spec)) == (
        "sweep: error: run w08/seed0: sac.py rejects its flags: unrecognized "
        "arguments: --se 7\n"
    )
