"""One size and depth limit (common/input_limits.py) for every YAML file the builder
and the sweeps read and every format string a sweep fills in: a file of aliases that
expands to 10^9 values, a 3-million-item list or a `{seed:>3000000000}` is one line
naming the file, at once, not a hang or a MemoryError (issue 38: C06, C07, W09b, W10,
W18b, W18c), and a sweep's duplicate key or listed name is refused (W13, W22)."""

from __future__ import annotations

import pytest
from test_build_support import report_lines

from common.input_limits import MAX_YAML_BYTES, MAX_YAML_VALUES
from tools import sweep


def laughs(first: str, indent: str = "") -> list[str]:
    """Nine lists, each of ten aliases of the one before: 10^9 values once expanded."""
    lines = [f"{indent}{first}: &a0 [z,z,z,z,z,z,z,z,z,z]"]
    lines += [
        f"{indent}x{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * 10) + "]"
        for i in range(1, 9)
    ]
    return lines


def test_a_course_yaml_of_aliases_is_refused_at_once(course):
    text = (course / "course.yaml").read_text(encoding="utf-8")
    lines = [*laughs("x0"), "more: [*a8]"]
    (course / "course.yaml").write_text(
        text + "\n".join(lines) + "\n", encoding="utf-8"
    )
    found = report_lines(course)
    assert len(found) == 1 and found[0].startswith("course.yaml:"), found
    assert found[0].endswith(
        f"error[yaml]: YAML too large: expands to more than {MAX_YAML_VALUES} "
        "values (aliases counted at each use): write the values out, fewer of them"
    )


def test_a_course_yaml_too_big_is_refused_before_it_is_parsed(course):
    with (course / "course.yaml").open("a", encoding="utf-8") as f:
        f.write("pad: [" + "0," * 600_000 + "0]\n")
    [found] = report_lines(course)
    assert found.startswith("course.yaml:1: error[yaml]: YAML too large: the file is ")
    assert found.endswith(f"bytes; a YAML file here is at most {MAX_YAML_BYTES}")


def _sweep_error(capsys, tmp_path, text: str, *argv: str) -> str:
    path = tmp_path / "s.yaml"
    path.write_text(text, encoding="utf-8")
    assert sweep.main([str(path), *argv, "--dry-run"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    return err.removeprefix("sweep: error: ").removeprefix(f"{path}:").rstrip("\n")


def test_a_sweep_grid_of_aliases_is_refused_at_once(tmp_path, capsys):
    text = "\n".join(["name: bomb", "grid:", *laughs("total_steps", "  ")]) + "\n"
    line, _, said = _sweep_error(capsys, tmp_path, text).partition(": ")
    assert 3 <= int(line) <= 11  # the first list whose expansion is over the limit
    assert said.startswith("error[sweep-yaml]: YAML too large: expands to more than")


@pytest.mark.parametrize("width", ["99999999999", "3000000000", "1001"])
def test_an_out_template_asking_for_a_huge_width_is_one_line(tmp_path, capsys, width):
    err = _sweep_error(capsys, tmp_path, f'out: "runs/{{seed:>{width}}}"\n')
    assert err == (
        f"out template 'runs/{{seed:>{width}}}': {{seed:>{width}}} asks for a width "
        "over 1000"
    )


def test_a_grid_of_too_many_runs_is_refused_before_it_is_expanded(tmp_path, capsys):
    keys = "".join(
        f"  k{i}: [{', '.join(str(v) for v in range(40))}]\n" for i in range(5)
    )
    err = _sweep_error(capsys, tmp_path, "grid:\n" + keys)
    assert err == (
        "the sweep has 102400000 runs (its grid's values crossed, times its seeds); "
        "a sweep here has at most 1000: split it into several files"
    )


def test_a_key_given_twice_is_refused(tmp_path, capsys):
    assert _sweep_error(capsys, tmp_path, "name: a\nname: b\n") == (
        "2: error[sweep-key]: duplicate key 'name': YAML would silently keep only the "
        "last one"
    )


def test_a_name_that_is_no_folder_name_is_refused(tmp_path, capsys):
    assert _sweep_error(capsys, tmp_path, "name: [a, b]\n") == (
        "1: error[sweep-name]: name is the sweep's folder under runs/: letters, "
        "digits, _ . - and =, got \"['a', 'b']\""
    )
