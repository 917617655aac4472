"""The real course (course.yaml at the repository root) builds with --strict, as CI
requires."""

from __future__ import annotations

import pytest
from test_build_support import REPO_ROOT, parse_html, run_cli

from build_site.course import COURSE_FILE

CHAPTERS = REPO_ROOT / "chapters"


def _ready() -> bool:
    """The chapter's prose and artifacts have landed (until then there is nothing to
    build)."""
    import yaml

    course = yaml.safe_load((REPO_ROOT / COURSE_FILE).read_text())
    return all(
        (CHAPTERS / ch / "chapter.md").is_file()
        and (CHAPTERS / ch / "meta.yaml").is_file()
        for ch in course["chapters"]
    )


@pytest.mark.skipif(
    not _ready(), reason="the real chapter (chapter.md, meta.yaml) has not landed yet"
)
def test_the_real_course_builds_strict(tmp_path):
    site = tmp_path / "site"
    result = run_cli(
        "build",
        "--strict",
        "--root",
        str(REPO_ROOT),
        "--site-dir",
        str(site),
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    page = (site / "ch2.5_walk" / "index.html").read_text(encoding="utf-8")
    svgs = {el.attrs.get("id") for el in parse_html(page).iter("svg")}
    assert {"hero-svg", "gait-svg", "training-curve-svg", "baselines-svg"} <= svgs
    pendulum = parse_html((site / "ch2.2_sac" / "index.html").read_text("utf-8"))
    curve = next(
        el for el in pendulum.iter("svg") if el.attrs.get("id") == "training-curve-svg"
    )
    ticks = [
        float(t.text())
        for t in curve.iter("text")
        if t.attrs.get("class") == "tick-label" and t.attrs.get("text-anchor") == "end"
    ]
    # its first evaluations' band (0.02 s +- 0.06 s) stops at no time at all
    assert ticks and min(ticks) == 0.0, ticks
