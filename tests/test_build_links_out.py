"""One rule for what an author's path may reach, links included: every file the
builder reads (sources.read_text), every chapter folder and every figure module it
runs lies inside the course, or is one `path-escapes` error naming the link and where
it points (issue 38: C15, F21, F22, O13, O14, O14b)."""

from __future__ import annotations

import shutil

import pytest
from test_build_support import ARTIFACTS, CHAPTER, edit, report_lines

from build_site import write


def link_out(course, rel, tmp_path):
    """Move the course's `rel` outside the course, leaving a link to it in its place."""
    inside = course / rel
    outside = tmp_path / "outside" / inside.name
    outside.parent.mkdir(exist_ok=True)
    shutil.move(inside, outside)
    inside.symlink_to(outside, target_is_directory=outside.is_dir())
    return outside


@pytest.mark.parametrize(
    "rel",
    [
        "course.yaml",
        f"{CHAPTER}/chapter.md",
        f"{CHAPTER}/exercises/exercises.yaml",
        f"{ARTIFACTS}/robustness.json",
    ],
    ids=["C15-course.yaml", "O14-chapter.md", "O14b-exercises.yaml", "F22-figure-file"],
)
def test_a_file_linked_from_outside_the_course_is_not_read(course, tmp_path, rel):
    outside = link_out(course, rel, tmp_path)
    found = report_lines(course)
    assert (
        f"{rel}:1: error[path-escapes]: links to {outside.resolve()}, "
        "outside the course"
    ) in found, found


def test_a_chapter_folder_linked_from_outside_is_not_read(course, tmp_path):
    outside = link_out(course, "chapters/ch1_fixture", tmp_path)
    found = report_lines(course)
    assert (
        f"course.yaml:8: error[path-escapes]: chapters/ch1_fixture links to "
        f"{outside.resolve()}, outside the course"
    ) in found, found
    assert not any(line.startswith("chapters/ch1_fixture") for line in found), found


def test_a_figure_module_linked_from_outside_is_not_run(course, tmp_path):
    ran = tmp_path / "ran"
    evil = tmp_path / "evil_fig.py"
    evil.write_text(f"open({str(ran)!r}, 'w').write('ran')\n", encoding="utf-8")
    edit(
        course / f"{CHAPTER}/meta.yaml",
        "[robustness_page.py]",
        "[robustness_page.py, m.py]",
    )
    (course / f"{CHAPTER}/m.py").symlink_to(evil)
    found = [d.format() for d in write.check(course).errors()]
    assert (
        f"{CHAPTER}/m.py:1: error[path-escapes]: links to {evil}, outside the course"
    ) in found, found
    assert not ran.exists()
