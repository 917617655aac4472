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
