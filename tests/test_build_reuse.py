"""A code panel that says it is another chapter's region (`same-as=`): the builder
checks the two are byte for byte the same, fails with the diff when they are not, and
the page says where the code comes from, with the shared sha256 and a link."""

from __future__ import annotations

import re
import shutil

from test_build_support import CHAPTER, report_lines

from build_site import write

SECOND = "chapters/ch1_fixture"
PANEL = "::: code walk.py#policy same-as=ch0_fixture/walk.py#policy"


def reuse(course, directive: str = PANEL, edit=None):
    """Give the second chapter a copy of the first's walk.py (edited by `edit`) and a
    panel written as `directive`; returns the line it is on."""
    script = course / SECOND / "walk.py"
    shutil.copy(course / CHAPTER / "walk.py", script)
    if edit is not None:
        script.write_text(edit(script.read_text()))
    md = course / SECOND / "chapter.md"
    text = md.read_text()
    md.write_text(
        text.replace("## What comes next", f"{directive}\n\n## What comes next")
    )
    return md.read_text().splitlines().index(directive) + 1


def panel_sha256(html: str, anchor: str) -> str:
    """The full sha256 a code panel's caption carries."""
    caption = html[html.index(f'id="{anchor}"') :]
    return re.search(r'title="sha256 ([0-9a-f]{64})"', caption)[1]


def test_an_identical_region_is_shown_with_its_source_and_one_sha256(course):
    reuse(course)
    diags, _ = write.lock(course)
    assert not diags.failed(), diags.report()
    diags = write.build(course, course / "site", strict=True)
    assert not diags.failed(), diags.report()
    html = (course / "site" / "ch1_fixture" / "index.html").read_text()
    panel = html[html.index('id="code-walk-py-policy"') :]
    panel = panel[: panel.index("</figcaption>")]
    assert 'href="../ch0_fixture/index.html#code-walk-py-policy"' in panel
    assert "the same code as" in panel and "chapter 0" in panel
    source = (course / "site" / "ch0_fixture" / "index.html").read_text()
    shared = panel_sha256(source, "code-walk-py-policy")
    assert panel_sha256(html, "code-walk-py-policy") == shared
    assert f"sha256 {shared}" in panel


def test_a_region_that_differs_fails_the_build_with_the_diff(course):
    line = reuse(
        course,
        edit=lambda t: t.replace("# ANCHOR: policy\n", "# ANCHOR: policy\n# x\n"),
    )
    lines = report_lines(course)
    where = f"{SECOND}/chapter.md:{line}: error[reuse-differs]: "
    first = next(i for i, x in enumerate(lines) if x.startswith(where))
    assert "says it is ch0_fixture/walk.py#policy, but the two differ" in lines[first]
    assert "    +# x" in lines[first + 1 :]


def test_a_source_that_is_not_another_chapters_region_is_refused(course):
    for option in (
        "same-as=ch9_missing/walk.py#policy",
        "same-as=ch1_fixture/walk.py#policy",  # itself
        "same-as=ch0_fixture/walk.py",  # a whole file, not a region
        "same-as=ch0_fixture/walk.py#",  # nor with an empty name (issue 38, S11)
        "same-as=ch0_fixture/./walk.py#policy",  # one spelling: its anchor's (S18)
    ):
        line = reuse(course, f"::: code walk.py#policy {option}")
        assert any(
            x.startswith(f"{SECOND}/chapter.md:{line}: error[reuse-source]: ")
            and "chapters: ch0_fixture" in x
            for x in report_lines(course)
        ), option
        md = course / SECOND / "chapter.md"
        md.write_text(md.read_text().replace(f"::: code walk.py#policy {option}\n", ""))


def test_a_missing_source_region_or_a_stray_option_is_named(course):
    line = reuse(course, "::: code walk.py#policy same-as=ch0_fixture/walk.py#gone")
    assert any(
        x.startswith(f"{SECOND}/chapter.md:{line}: error[region-missing]: walk.py")
        and "'gone'" in x
        for x in report_lines(course)
    )
    md = course / SECOND / "chapter.md"
    md.write_text(md.read_text().replace("same-as=ch0_fixture/walk.py#gone", "like=x"))
    assert any(
        x.startswith(f"{SECOND}/chapter.md:{line}: error[directive-args]: ")
        for x in report_lines(course)
    )


def test_a_folder_named_as_a_file_is_called_a_folder(course):
    """A folder is not "missing" (issue 38, S14, F05): the error says what it is."""
    line = reuse(course, "::: code walk.py#policy same-as=ch0_fixture/exercises#policy")
    assert (
        f"{SECOND}/chapter.md:{line}: error[file-missing]: exercises is a folder of "
        f"{CHAPTER}/, not a file"
    ) in report_lines(course)
    meta = course / CHAPTER / "meta.yaml"
    meta.write_text(meta.read_text().replace("[robustness_page.py]", "[exercises]"))
    assert any(
        x.endswith(
            "error[file-missing]: figures[0]: exercises is a folder of "
            f"{CHAPTER}/, not a Python file"
        )
        for x in report_lines(course)
    )


def test_a_failing_same_as_leaves_its_pin_alone(course):
    """The panel is still shown: a same-as that fails is that one error, not also a
    `lock-orphan` telling the author to remove its region's pin (issue 38, S22)."""
    reuse(course)
    diags, _ = write.lock(course)
    assert not diags.failed(), diags.report()
    md = course / SECOND / "chapter.md"
    md.write_text(
        md.read_text().replace("ch0_fixture/walk.py#policy", "ch9/walk.py#policy")
    )
    found = report_lines(course)
    assert [x.split(": ")[1] for x in found if ": error[" in x] == [
        "error[reuse-source]"
    ], found


def test_a_same_as_names_the_chapter_that_introduces_the_region(course):
    """The link goes to the panel of the chapter that shows the region as its own: not
    to a page that no longer shows it (issue 38, S19), nor round a ring of chapters
    that each say the other has it (S17)."""
    line = reuse(course)
    first = course / CHAPTER / "chapter.md"
    original = first.read_text()
    refused = (
        f"{SECOND}/chapter.md:{line}: error[reuse-source]: same-as=ch0_fixture/walk.py"
        "#policy: ch0_fixture's page shows no panel of its own for walk.py#policy (a "
        "`::: code walk.py#policy` without same-as=), so this panel would link to "
        "nothing: name the chapter that introduces it"
    )
    first.write_text(original.replace("::: code walk.py#policy\n", ""))
    assert refused in report_lines(course)
    ring = "::: code walk.py#policy same-as=ch1_fixture/walk.py#policy\n"
    first.write_text(original.replace("::: code walk.py#policy\n", ring))
    found = report_lines(course)
    assert refused in found
    assert any(
        x.startswith(f"{CHAPTER}/chapter.md:")
        and "error[reuse-source]: same-as=ch1_fixture/walk.py#policy: ch1_fixture's "
        "page shows no panel of its own"
        in x
        for x in found
    ), found
    first.write_text(
        original.replace("::: code walk.py#policy\n", "::: code ./walk.py#policy\n")
    )
    assert refused not in report_lines(course)  # its own panel, in any spelling
