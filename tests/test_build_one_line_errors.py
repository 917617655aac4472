"""A user's mistake is one line, never a traceback: a malformed seed record, a claim
nested too deep, `lock` over another error, a Ctrl-C while the builder loads, a port
that is not one or is taken (issue 25)."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys

import pytest
from test_build_support import (
    ARTIFACTS,
    CHAPTER,
    REPO_ROOT,
    edit,
    line_of,
    report_lines,
    run_cli,
)

from build_site import __main__ as cli

MD = f"{CHAPTER}/chapter.md"
META = f"{CHAPTER}/meta.yaml"


@pytest.mark.parametrize(
    "change,message",
    [
        (lambda run: [], "a run record is a JSON object, got list"),
        (
            lambda run: {k: v for k, v in run.items() if k != "seed"},
            "seed must be an integer, got None",
        ),
    ],
    ids=["list", "no-seed"],
)
def test_a_malformed_seed_record_is_an_error_at_it(course, change, message):
    path = course / ARTIFACTS / "seeds" / "seed1" / "run.json"
    path.write_text(json.dumps(change(json.loads(path.read_text()))))
    rel = f"{ARTIFACTS}/seeds/seed1/run.json"
    assert f"{rel}:1: error[artifact-malformed]: {message}" in report_lines(course)


def test_a_claim_nested_a_thousand_deep_is_invalid_not_a_crash(course):
    edit(course / META, "all(s.walks for s in seeds)", "not " * 1000 + "True")
    line = line_of(course / META, "not not")
    assert (
        f"{META}:{line}: error[claim-invalid]: claim every-seed-walks: nested too "
        "deeply to evaluate: write the claim with fewer levels"
    ) in report_lines(course)


# -- lock ----------------------------------------------------------------------


def test_lock_refuses_while_a_directive_is_unknown(course):
    edit(course / MD, "::: log", "::: figur")
    edit(course / f"{CHAPTER}/walk.py", "TOTAL_STEPS = 6000", "TOTAL_STEPS = 7000")
    lock = course / f"{CHAPTER}/regions.lock"
    before = lock.read_text()
    result = run_cli("lock", "--root", str(course))
    assert result.returncode == 1, result.stdout
    line = (course / MD).read_text().split("\n").index("::: figur") + 1
    assert f"{MD}:{line}: error[directive-unknown]: unknown directive `::: figur`" in (
        result.stderr
    )
    assert "lock-stale" not in result.stderr
    assert lock.read_text() == before


def test_ctrl_c_while_the_builder_imports_is_one_line(tmp_path):
    """SIGINT as the first thing `python -m build_site` does: a sitecustomize raises
    KeyboardInterrupt at the builder's first import of jinja2, as a Ctrl-C then
    would."""
    (tmp_path / "sitecustomize.py").write_text(
        "import builtins\n"
        "real = builtins.__import__\n"
        "def interrupt(name, *a, **k):\n"
        "    if name == 'jinja2':\n"
        "        raise KeyboardInterrupt\n"
        "    return real(name, *a, **k)\n"
        "builtins.__import__ = interrupt\n"
    )
    env = {**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{REPO_ROOT}"}
    result = subprocess.run(
        [sys.executable, "-m", "build_site", "build", "--root", str(tmp_path)],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=60,
    )
    assert (result.returncode, result.stderr) == (
        130,
        "build_site: interrupted; site/ left as it was\n",
    )


# -- serve's port --------------------------------------------------------------


@pytest.mark.parametrize("port", ["70000", "-1", "eighty"])
def test_serve_refuses_a_port_that_is_not_one(port, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["serve", "--port", port])
    assert e.value.code == 2
    assert (
        f"argument --port: a port is 0 to 65535, got '{port}'"
        in capsys.readouterr().err
    )


def test_serve_on_a_taken_port_says_so_in_one_line(course, capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert cli.main(["serve", "--root", str(course), "--port", str(port)]) == 1
    assert capsys.readouterr().err == (
        f"serve: error: cannot listen on 127.0.0.1:{port}: Address already in use; "
        "choose another --port\n"
    )
    assert not (course / "site").exists()
