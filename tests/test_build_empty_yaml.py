"""An empty or comment-only YAML file (or front matter) is an error at that file, not an
empty course, an empty chapter or a page named by its folder: YAML reads an empty
document as null, which no file of a course may be (issue 25)."""

from __future__ import annotations

import pytest
from test_build_support import CHAPTER, report_lines, run_cli

from build_site import write

MD = f"{CHAPTER}/chapter.md"
META = f"{CHAPTER}/meta.yaml"
EXERCISES = f"{CHAPTER}/exercises/exercises.yaml"


@pytest.mark.parametrize(
    "rel,text,expected",
    [
        (
            "course.yaml",
            "",
            "course.yaml:1: error[schema]: course.yaml is empty: it must be a mapping "
            "with title, description, repository and chapters",
        ),
        (
            "course.yaml",
            "# only a comment\n",
            "course.yaml:1: error[schema]: course.yaml is empty: it must be a mapping "
            "with title, description, repository and chapters",
        ),
        (
            META,
            "# nothing here\n",
            f"{META}:1: error[schema]: meta.yaml is empty: it must be a mapping "
            "(artifacts, seed_runs, claims)",
        ),
        (
            EXERCISES,
            "",
            f"{EXERCISES}:1: error[schema]: exercises.yaml is empty: it must be a list "
            "of exercises",
        ),
    ],
)
def test_an_empty_yaml_file_is_an_error_at_that_file(course, rel, text, expected):
    (course / rel).write_text(text, encoding="utf-8")
    assert expected in report_lines(course)


def test_empty_course_yaml_fails_the_build_and_keeps_the_site(course):
    assert write.build(course, course / "site", strict=False).items == []
    (course / "course.yaml").write_text("", encoding="utf-8")
    result = run_cli("build", "--root", str(course), "--strict")
    assert result.returncode == 1
    assert "build failed: 1 error(s), 0 warning(s); nothing was written" in (
        result.stderr
    )
    assert (course / "site" / "index.html").is_file()
    assert run_cli("check", "--root", str(course)).returncode == 1


def test_empty_front_matter_is_an_error_not_a_page_named_by_its_folder(course):
    text = (course / MD).read_text(encoding="utf-8")
    body = text.split("\n---\n", 1)[1]
    (course / MD).write_text("---\n---\n" + body, encoding="utf-8")
    assert (
        f"{MD}:1: error[front-matter]: the front matter is empty: it must be a "
        "mapping (title, number, ...)"
    ) in report_lines(course)
