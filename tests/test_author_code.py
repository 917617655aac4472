"""An author's code (a chapter's figure module, a sweep's training script) is run under
one rule (common/author_code.py): under a time limit, its exits and exceptions one error
at its file and line, and a file that is not such code never run at all (issue 38:
F08, F12, F13, F19, F20, F33, W01, W02)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from test_build_support import CHAPTER, REPO_ROOT, edit, run_cli

from build_site import write
from common import author_code

META = f"{CHAPTER}/meta.yaml"
MD = f"{CHAPTER}/chapter.md"
EXTRA = f"{CHAPTER}/m.py"
HEAD = '<svg role="img"><title>t</title><desc>d</desc>'
"""A poster's opening, as build_site/svg.py's shell() writes one."""
HOOKS = 'NAME = "rob3"; FILE = "robustness.json"; MAKE = "robustness.py"; KINDS = {}\n'


def add_module(root: Path, text: str, shown: bool = False) -> None:
    """A second figure module in the fixture chapter, `::: figure rob3` on the page
    when `shown`."""
    edit(
        root / META,
        "figures: [robustness_page.py]",
        "figures: [robustness_page.py, m.py]",
    )
    (root / EXTRA).write_text(text, encoding="utf-8")
    if shown:
        with (root / MD).open("a", encoding="utf-8") as f:
            f.write("\n::: figure rob3\n")


def errors(root: Path) -> list[str]:
    return [d.format() for d in write.check(root).errors()]


@pytest.mark.parametrize(
    "text, line, says",
    [
        ("x = 1\nraise SystemExit(0)\n", 2, "running it exited (SystemExit 0)"),
        (
            "import argparse\nargparse.ArgumentParser().parse_args()\n",
            2,
            "running it exited (SystemExit 2: __main__.py: error: unrecognized "
            "arguments: ",
        ),
    ],
    ids=["F08-exit-0", "F12-argparse"],
)
def test_a_module_that_exits_is_one_error_at_its_line(
    course, capsys, monkeypatch, text, line, says
):
    """The module reads the builder's own command line, as it would under
    `python -m build_site check --strict` (not the test runner's, which differs on an
    xdist worker)."""
    builder = str(REPO_ROOT / "build_site" / "__main__.py")
    monkeypatch.setattr(sys, "argv", [builder, "check", "--strict"])
    add_module(course, text)
    [found] = errors(course)
    assert found.startswith(f"{EXTRA}:{line}: error[figure-module]: {says}")
    assert found.endswith("); a module the builder runs may not exit")
    assert "usage:" not in capsys.readouterr().err


def test_a_module_that_exits_fails_check_strict_from_the_command_line(course):
    add_module(course, "raise SystemExit(0)\n")
    done = run_cli("check", "--root", str(course), "--strict")
    assert done.returncode == 1
    assert f"{EXTRA}:1: error[figure-module]: running it exited" in done.stderr


def test_a_module_that_never_ends_is_stopped_at_the_time_limit(course, monkeypatch):
    monkeypatch.setattr(author_code, "TIME_LIMIT_S", 0.5)
    add_module(course, "x = 0\nwhile True:\n    x += 1\n")
    [found] = errors(course)
    assert found.startswith(f"{EXTRA}:")
    assert found.endswith(
        "error[figure-module]: running it was stopped after 0.5 s, its time limit"
    )


def test_an_svg_that_exits_is_one_error_at_its_line(course):
    add_module(
        course,
        HOOKS
        + "def load(p, t, d, s):\n    return {}\n"
        + "def svg(d):\n    raise SystemExit(3)\n",
        shown=True,
    )
    found = errors(course)
    assert len(found) == 1 and found[0].startswith(
        f"{EXTRA}:5: error[figure-module]: svg() of the rob3 figure exited "
        "(SystemExit 3)"
    ), found


def test_a_load_that_returns_none_without_a_word_is_an_error(course):
    add_module(
        course,
        HOOKS
        + "def load(p, t, d, s):\n    return None\ndef svg(d):\n    return '<svg/>'\n",
        shown=True,
    )
    assert errors(course)[0] == (
        f"{EXTRA}:2: error[figure-module]: load() of the rob3 figure returned None "
        "without reporting why through diags (reading "
        "policies/ch0_fixture/robustness.json)"
    )


@pytest.mark.parametrize(
    "script", ["tools/sweep.py", "chapters/ch2.5_walk/robustness.py"]
)
def test_a_sweep_script_that_is_no_training_script_is_not_run(tmp_path, script):
    spec = tmp_path / "w.yaml"
    spec.write_text(f"script: {script}\n", encoding="utf-8")
    done = subprocess.run(
        [sys.executable, "tools/sweep.py", str(spec), "--dry-run"],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    assert done.stderr == (
        f"sweep: error: {spec}:1: error[sweep-script]: script {script!r} is not a "
        "training script of the repository: give its path from the repository "
        "root, e.g. chapters/ch2.2_sac/sac.py\n"
    )


@pytest.mark.parametrize(
    "drawn, says",
    [
        (
            f"'{HEAD}<script>x()</script></svg>'",
            "returned a poster with '<script': a poster draws, it runs nothing",
        ),
        (
            f"'{HEAD}</svg><img src=x onerror=y>'",
            'returned no poster: one <svg role="img"> element with a <title> and a '
            "<desc> (build_site/svg.py shell() makes one), and nothing after it",
        ),
        (
            f"'{HEAD}' + ' ' * 2_000_000 + '</svg>'",
            "returned 2000052 characters, more than a poster's 2000000",
        ),
    ],
    ids=["F16-script", "F16-after", "F15-huge"],
)
def test_a_poster_is_checked_as_the_builders_own_are(course, drawn, says):
    """A chapter's figure draws a poster as build_site/svg.py's are: one <svg
    role="img"> with its title and desc, no script, of a poster's size (issue 38, F15,
    F16); anything else is one error at its svg(), and nothing is published."""
    add_module(
        course,
        HOOKS
        + f"def load(p, t, d, s):\n    return {{}}\ndef svg(d):\n    return {drawn}\n",
        shown=True,
    )
    assert errors(course) == [
        f"{EXTRA}:4: error[figure-module]: svg() of the rob3 figure {says} (for "
        f"`::: figure rob3` at {MD}:{len((course / MD).read_text().splitlines())})"
    ]


@pytest.mark.parametrize(
    "kinds, says",
    [
        (
            "{'mass_scales': 5}",
            "KINDS['mass_scales'] is int 5: a kind is a name of "
            "common/formats/kinds.py, a mapping of them, or a list of one",
        ),
        (
            "{'mass_scales': ['no-such-kind']}",
            "KINDS['mass_scales'][0] is 'no-such-kind', which is no kind: use one of "
            "common/formats/kinds.py's (",
        ),
    ],
    ids=["F31-a-number", "F32-unknown-kind"],
)
def test_a_modules_kinds_are_checked_at_its_kinds(course, kinds, says):
    """KINDS is checked where it is written, as a format's are (issue 38, F31, F32),
    not found wanting later as a value of no kind."""
    add_module(
        course,
        'NAME = "rob3"; FILE = "robustness.json"; MAKE = "robustness.py"\n'
        f"KINDS = {kinds}\n"
        "def load(p, t, d, s):\n    return {}\ndef svg(d):\n    return ''\n",
    )
    [found] = errors(course)
    assert found.startswith(f"{EXTRA}:2: error[figure-module]: {says}"), found


def test_a_modules_own_keyboard_interrupt_is_its_error_and_ctrl_c_still_stops(
    course, tmp_path
):
    """F09: `raise KeyboardInterrupt` in a module is the module's error at its line;
    the reader's Ctrl-C (a real SIGINT) still stops the builder."""
    add_module(course, "x = 1\nraise KeyboardInterrupt\n")
    assert errors(course) == [
        f"{EXTRA}:2: error[figure-module]: running it raised KeyboardInterrupt; only "
        "the reader's Ctrl-C stops the builder"
    ]

    def pressed():
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(5)

    with pytest.raises(KeyboardInterrupt):
        author_code.run_author_code(tmp_path / "m.py", pressed)


@pytest.mark.parametrize(
    "code, line, tried",
    [
        ('open(OUT, "w").write("ran")', 2, "write {out}"),
        ("import os\nos.remove(OUT)", 3, "remove {out}"),
        (  # a write the module catches is still refused, and still its error
            'try:\n    open(OUT, "a")\nexcept OSError:\n    pass',
            3,
            "write {out}",
        ),
        ("import os\nos.close(os.open(OUT, os.O_WRONLY))", 3, "write {out}"),
        (
            'import subprocess\nsubprocess.run(["touch", OUT])',
            3,
            "run touch",
        ),
    ],
    ids=["F17-open", "remove", "caught", "os-open", "process"],
)
def test_check_lets_no_module_write_a_file(course, tmp_path, code, line, tried):
    """F17: `check` writes nothing, and neither may the modules it runs (nor a process
    they start); reading stays allowed."""
    out = tmp_path / "x"
    out.write_text("mine")
    add_module(course, f"OUT = {str(out)!r}\n{code}\nopen(OUT).read()\n")
    assert errors(course) == [
        f"{EXTRA}:{line}: error[figure-module]: running it tried to "
        f"{tried.format(out=out)}; a module the builder runs writes nothing"
    ]
    assert out.read_text() == "mine"
    (tmp_path / "y").write_text("the builder's own")  # outside a module, writes work
