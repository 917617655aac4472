"""A chapter's own figure (meta.yaml `figures`, build_site/chapter_figures.py): the
builder names none, caches its poster under a key that covers the module's code, and
turns every mistake in it into one line at the file and line to blame. The fixture
chapter shows chapter 2.5's robustness grid through a link to its module, which a copy
of the course gets as a file of its own (the builder runs no module from outside the
course)."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_build_support import CHAPTER, REPO_ROOT, edit, line_of

from build_site import write

MD = f"{CHAPTER}/chapter.md"
META = f"{CHAPTER}/meta.yaml"
MODULE = f"{CHAPTER}/robustness_page.py"


def own_module(root: Path) -> Path:
    """The course copy's figure module as a file of its own (not the repo's, linked)."""
    path = root / MODULE
    text = path.read_text(encoding="utf-8")
    path.unlink()
    path.write_text(text, encoding="utf-8")
    return path


def errors(root: Path) -> list[str]:
    return [d.format() for d in write.check(root).errors()]


def posters(root: Path) -> set[str]:
    return {p.name for p in (root / ".cache" / "figures").glob("robustness-*.svg")}


def test_the_builder_names_no_chapters_figure():
    """Chapter 2.5's grid lives with chapter 2.5: no module of the builder names it."""
    named = [
        p.name
        for p in sorted((REPO_ROOT / "build_site").glob("*.py"))
        if "robustness" in p.read_text(encoding="utf-8")
    ]
    assert named == []


def test_an_edit_to_the_figure_module_is_a_new_cache_key(course, tmp_path):
    module = own_module(course)
    site = tmp_path / "site"
    assert not write.build(course, site, strict=True).failed(True)
    first = posters(course)
    page = (site / "ch0_fixture" / "index.html").read_bytes()
    assert len(first) == 1 and b'id="robustness-svg"' in page
    assert not write.build(course, site, strict=True).failed(True)
    assert posters(course) == first  # nothing changed: the same key, drawn once
    module.write_text(module.read_text(encoding="utf-8") + "# an edit\n")
    assert not write.build(course, site, strict=True).failed(True)
    assert len(posters(course)) == 2 and first < posters(course)
    assert (site / "ch0_fixture" / "index.html").read_bytes() == page


def _replace_in_module(old: str, new: str):
    return lambda root: edit(own_module(root), old, new)


@pytest.mark.parametrize(
    "change,expected",
    [
        (
            lambda root: edit(root / META, "[robustness_page.py]", "[robust_page.py]"),
            lambda root: (
                f"{META}:{line_of(root / META, 'figures:')}: error[file-missing]: "
                f"figures[0]: robust_page.py does not exist in {CHAPTER}/"
            ),
        ),
        (
            lambda root: edit(
                root / META, "[robustness_page.py]", "[../ch1_fixture/chapter.md]"
            ),
            lambda root: (
                f"{META}:{line_of(root / META, 'figures:')}: error[path-escapes]: "
                "figures[0]: ../ch1_fixture/chapter.md is neither in the chapter "
                "folder nor another chapter's figure module"
            ),
        ),
        (
            lambda root: edit(
                root / META, "[robustness_page.py]", "[../../common/stats.py]"
            ),
            lambda root: (
                f"{META}:{line_of(root / META, 'figures:')}: error[path-escapes]: "
                "figures[0]: ../../common/stats.py is neither in the chapter "
                "folder nor another chapter's figure module"
            ),
        ),
        (
            _replace_in_module('NAME = "robustness"', 'NAME = "robustness" + 1'),
            lambda root: (
                f"{MODULE}:{line_of(root / MODULE, 'NAME = ')}: error[figure-module]: "
                'running it raised TypeError: can only concatenate str (not "int") '
                "to str"
            ),
        ),
        (
            _replace_in_module("def svg(grid: dict)", "def draw(grid: dict)"),
            lambda root: (
                f"{MODULE}:1: error[figure-module]: a chapter's figure module defines "
                "NAME, FILE, MAKE, KINDS, load, svg and optionally table; this one "
                'lacks or mistypes svg (docs/authoring.md, "A figure of your own '
                'chapter")'
            ),
        ),
        (
            _replace_in_module(
                "    _check(path, data, diags)\n",
                "    _check(path, data, diags)\n    1 / 0\n",
            ),
            lambda root: (
                f"{MODULE}:{line_of(root / MODULE, '1 / 0')}: error[figure-module]: "
                "load() of the robustness figure raised ZeroDivisionError: division "
                "by zero (reading policies/ch0_fixture/robustness.json)"
            ),
        ),
        (
            _replace_in_module(
                "def svg(grid: dict) -> str:\n",
                "def svg(grid: dict) -> str:\n    raise ValueError('no grid')\n",
            ),
            lambda root: (
                f"{MODULE}:{line_of(root / MODULE, 'no grid')}: error[figure-module]: "
                "svg() of the robustness figure raised ValueError: no grid (for "
                f"`::: figure robustness` at {MD}:"
                f"{line_of(root / MD, '::: figure robustness')})"
            ),
        ),
        (
            _replace_in_module("    return Table(\n", "    return (\n"),
            lambda root: (
                f"{MODULE}:{line_of(root / MODULE, 'def table(')}: "
                "error[figure-module]: table() of the robustness figure returned "
                f"tuple, not Table (for `::: table robustness` at {MD}:"
                f"{line_of(root / MD, '::: table robustness')})"
            ),
        ),
        (
            lambda root: edit(
                root / MD, "::: figure robustness", "::: figure robustnes"
            ),
            lambda root: (
                f"{MD}:{line_of(root / MD, '::: figure robustnes')}: "
                "error[directive-args]: write `::: figure <name> [caption]` with a "
                "name among training-curve, baselines, gait-phases, hero, "
                "robustness; got robustnes"
            ),
        ),
    ],
    ids=[
        "module-missing",
        "module-not-a-module",
        "module-outside-chapters",
        "module-raises",
        "module-lacks-svg",
        "load-raises",
        "svg-raises",
        "table-not-a-table",
        "no-such-figure",
    ],
)
def test_a_mistake_in_a_chapters_figure_is_one_line(course, change, expected):
    change(course)
    assert errors(course) == [expected(course)]


def test_a_figures_cache_key_covers_the_common_code_it_imports():
    """A figure module that draws with shared code (common/) is redrawn when that code
    changes: its key holds each common/ module it imports, and those they import
    (relative imports included), but no module from outside common/."""
    from build_site.chapter_figures import common_sources

    repo = Path(__file__).resolve().parents[1]
    formats = repo / "common" / "formats"
    got = common_sources(b"import json\nfrom common.formats import run_record\n")
    assert (formats / "run_record.py").read_bytes() in got
    assert (formats / "episode.py").read_bytes() in got  # run_record's `from .episode`
    assert (formats / "kinds.py").read_bytes() in got  # `from . import kinds as k`
    assert (repo / "build_site" / "values.py").read_bytes() not in got
    assert common_sources(b"import json\n") == []
    assert got == common_sources(b"from common.formats import run_record\n")  # order
