"""course.yaml's publishing keys are checked: `site_branch` is a valid branch name,
never a default branch (pages.yml force-pushes the site there), never null or a list;
an unknown key is an error naming the nearest known one; a course lists chapters
(issue 38: C05, C08, C09, C10, C11, C18)."""

from __future__ import annotations

import pytest
from test_build_support import edit, report_lines

BRANCH_LINE = 6  # the line site_branch is added on, after `repository:` (line 5)


def set_branch(course, value: str) -> None:
    edit(
        course / "course.yaml",
        "repository: github.com/zero2robot/zero2robot\n",
        f"repository: github.com/zero2robot/zero2robot\nsite_branch: {value}\n",
    )


@pytest.mark.parametrize("branch", ["main", "master"])
def test_a_default_branch_is_refused_as_the_site_branch(course, branch):
    set_branch(course, branch)
    assert report_lines(course) == [
        f"course.yaml:{BRANCH_LINE}: error[schema]: site_branch {branch} is a default "
        "branch: the site is force-pushed there, replacing its history; use a branch "
        "of its own, e.g. gh-pages"
    ]


@pytest.mark.parametrize(
    "value, shown",
    [
        ("null", "NoneType"),
        ("[a, b]", "LineList"),
        (
            "'x\" onmouseover=\"alert(1) ../../main'",
            "'x\" onmouseover=\"alert(1) ../../main'",
        ),
        ("'-f'", "'-f'"),
        ("a..b", "'a..b'"),
    ],
    ids=["C09-null", "C18-list", "C10-quote", "option", "dots"],
)
def test_a_site_branch_that_is_no_branch_name_is_refused(course, value, shown):
    set_branch(course, value)
    assert report_lines(course) == [
        f"course.yaml:{BRANCH_LINE}: error[schema]: site_branch must be a git branch "
        f"name, e.g. gh-pages (or leave it out), got {shown}"
    ]


def test_an_unknown_key_names_the_nearest_known_one(course):
    edit(course / "course.yaml", "repository:", "repositry:")
    assert report_lines(course) == [
        "course.yaml:5: error[schema]: unknown key `repositry` in course.yaml: did you "
        "mean `repository`?"
    ]


def test_a_site_branch_of_its_own_is_used(course):
    from build_site import write

    set_branch(course, "site/pages")
    assert write.check(course).items == []


def test_a_course_of_no_chapters_is_refused(course):
    """An empty `chapters:` would publish an empty site (issue 38, C05)."""
    text = (course / "course.yaml").read_text()
    start = text.index("chapters:")
    (course / "course.yaml").write_text(text[:start] + "chapters: []\n")
    assert report_lines(course) == [
        "course.yaml:6: error[schema]: chapters is empty: list the folders under "
        "chapters/ to publish, in reading order"
    ]
