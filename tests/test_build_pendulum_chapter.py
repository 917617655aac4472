"""A chapter whose robot is the pendulum builds into a page with no change to the
builder: a course made here from three tiny real sac.py runs (the reference and two
more seeds) builds --strict, and its posters, tables and prose read the pendulum's
Outcome (time upright, in seconds), its own baselines (zero, random, swing_up) and its
page data (a filmstrip of moments side by side, the pole's colours)."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest
from shared_runs import shared_run
from test_build_support import parse_html, phone_filmstrip_problems
from test_sac_chapter import SAC, TINY

from build_site import write
from build_site.values import format_kind
from common.formats import kinds
from common.formats import run_record as R

REPO = Path(__file__).resolve().parents[1]
CHAPTER = "ch2.2_sac"
SEEDS = (1, 2)
"""The seeds run besides the reference run's (sac.py's default seed)."""

COURSE_YAML = f"""\
title: a pendulum course
description: One chapter on the pendulum, made by the tests from tiny sac.py runs.
repository: github.com/zero2robot/zero2robot
chapters:
  - {CHAPTER}
"""
META_YAML = """\
artifacts: policies/ch2.2_sac
seed_runs: [run.json, seeds/seed1/run.json, seeds/seed2/run.json]
claims:
- id: swing-up-beats-zero
  text: the energy pump keeps the pole up longer than no torque
  expr: >-
    reference_run.baselines.swing_up.upright_time.mean
    > reference_run.baselines.zero.upright_time.mean
- id: balances-is-the-outcome
  text: a seed balances exactly when its mean time upright passes five seconds
  expr: all(s.balances == (s.final.upright_time.mean > 5.0) for s in seeds)
"""
CHAPTER_MD = """\
---
title: The Pendulum Swings
number: "2.2"
phase: Testing
summary: A pendulum chapter built from tiny real sac.py runs.
headline:
  value: reference_run.final.upright_time.mean
  label: upright on average over the held-out starts
objectives:
  - read a pendulum's numbers
---

## What it learned

The learned policy keeps the pole up for {{ reference_run.final.upright_time.mean }} on
average; the energy pump manages
{{ reference_run.baselines.swing_up.upright_time.mean }}.

::: player

::: figure training-curve

::: figure baselines

::: table baselines

::: table seeds

::: table observation
"""


def make_course(root: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The pendulum course at `root`: its chapter, and its artifacts from three tiny
    sac.py runs, trained once per session (about 40 s) and copied in: tests change
    their course."""
    chapter = root / "chapters" / CHAPTER
    chapter.mkdir(parents=True)
    (root / "common").symlink_to(REPO / "common")
    shutil.copy(SAC, chapter / SAC.name)  # the trainer run.json hashes
    (root / "course.yaml").write_text(COURSE_YAML)
    (chapter / "meta.yaml").write_text(META_YAML)
    (chapter / "chapter.md").write_text(CHAPTER_MD)
    out = root / "policies" / CHAPTER
    shutil.copytree(shared_run(tmp_path_factory, SAC, TINY), out)
    for seed in SEEDS:
        run = shared_run(tmp_path_factory, SAC, [*TINY, "--seed", str(seed)])
        shutil.copytree(run, out / "seeds" / f"seed{seed}")
    return root


COMMITTED = REPO / "policies" / CHAPTER
"""Chapter 2.2's committed reference run (its seeds beside it), where it has landed."""


def committed_run_landed() -> bool:
    return (COMMITTED / R.FILE).is_file()


def make_committed_course(root: Path) -> Path:
    """The pendulum course at `root` over chapter 2.2's committed artifacts (copied:
    a link out of a course is an error) instead of tiny runs: a policy that swings up
    and balances, for what only such an episode shows. No training."""
    chapter = root / "chapters" / CHAPTER
    chapter.mkdir(parents=True)
    (root / "common").symlink_to(REPO / "common")
    shutil.copy(SAC, chapter / SAC.name)
    (root / "course.yaml").write_text(COURSE_YAML)
    (chapter / "meta.yaml").write_text(META_YAML)
    (chapter / "chapter.md").write_text(CHAPTER_MD)
    shutil.copytree(COMMITTED, root / "policies" / CHAPTER)
    return root


@pytest.fixture(scope="module")
def course(tmp_path_factory) -> Path:
    return make_course(tmp_path_factory.mktemp("pendulum") / "course", tmp_path_factory)


@pytest.fixture(scope="module")
def built(course) -> Path:
    site = course / "site"
    diags = write.build(course, site, strict=True)
    assert not diags.items, diags.report()
    return site


@pytest.fixture(scope="module")
def run(course) -> dict:
    return json.loads((course / "policies" / CHAPTER / R.FILE).read_text())


@pytest.fixture(scope="module")
def dom(built):
    return parse_html((built / CHAPTER / "index.html").read_text(encoding="utf-8"))


def seconds(value: float) -> str:
    return format_kind(kinds.DURATION, value)


def by_id(dom, id_: str):
    return next(e for e in dom.iter() if e.attrs.get("id") == id_)


def with_class(el, name: str) -> list:
    return [e for e in el.iter() if name in (e.attrs.get("class") or "").split()]


def test_the_prose_reads_the_pendulums_measure_in_seconds(dom, run):
    text = dom.text()
    assert seconds(run["final"]["upright_time"]["mean"]) in text
    assert seconds(run["baselines"]["swing_up"]["upright_time"]["mean"]) in text


def test_the_baselines_poster_has_the_pendulums_baselines_then_the_learned(dom, run):
    svg = by_id(dom, "baselines-svg")
    rows = with_class(svg, "bar-row")
    names = ["zero", "random", "swing_up", "learned"]
    assert [r.attrs.get("data-policy") for r in rows] == names
    values = [with_class(r, "bar-value")[0].text() for r in rows]
    aggs = [run["baselines"][n] for n in names[:-1]] + [run["final"]]
    assert values == [f"{seconds(a['upright_time']['mean'])} mean" for a in aggs]
    scripted = [r for r in rows if with_class(r, "bar-scripted")]
    assert [r.attrs["data-policy"] for r in scripted] == ["swing_up"]


def test_the_training_curve_plots_time_upright_with_the_pendulums_lines(dom, run):
    svg = by_id(dom, "training-curve-svg")
    labels = [t.text() for t in svg.iter("text")]
    assert "time upright (s)" in labels
    assert {"no torque", "swing-up"} <= set(labels)
    points = with_class(svg, "tc-point")
    assert [int(p.attrs["data-step"]) for p in points] == [200, 400]
    title = next(points[-1].iter("title")).text()
    final = run["final"]["upright_time"]["mean"]
    assert title.startswith(f"step 400: mean time upright {seconds(final)}")


def test_the_tables_name_the_measure_and_the_pendulums_rows(dom, run):
    tables = list(dom.iter("table"))
    assert len(tables) == 3
    headers = [[th.text() for th in next(t.iter("tr")).iter("th")] for t in tables]
    assert headers[0][:2] == ["policy", "time upright, mean ± sd"]
    assert headers[1][-1] == "first balances at step"
    body = tables[0].text()
    assert all(name in body for name in ("zero", "random", "swing_up", "learned"))
    assert "angular_velocity" in tables[2].text()


def test_the_filmstrip_lays_the_pendulums_moments_side_by_side(dom, course):
    svg = by_id(dom, "hero-svg")
    rollout = json.loads(
        (course / "policies" / CHAPTER / "hero_rollout.json").read_text()
    )
    assert {e.attrs.get("id") for e in by_id(dom, "hero-body").iter()} >= {
        "hero-geom-pole",
        "hero-geom-mount",
    }
    labels = with_class(svg, "frame-label")
    xs = sorted(float(t.attrs["x"]) for t in labels)
    assert len(xs) == 6 and min(b - a for a, b in zip(xs, xs[1:])) > 100
    view_width = float(svg.attrs["viewbox"].split()[2])  # html.parser lowercases
    assert 0 < xs[0] and xs[-1] < view_width  # every moment's label in the picture
    assert by_id(svg, "hero-distance").text() == (
        f"time upright {seconds(rollout['summary']['upright_time'])}"
    )
    assert not [e for e in svg.iter() if e.attrs.get("id") == "hero-progress"]
    styles = "".join(style.text() for style in svg.iter("style"))
    assert "geom-pole{stroke:var(--z2r-learned" in styles


def test_the_phones_filmstrip_shows_each_moment_in_the_same_window(dom):
    """A robot that stays put: every cell frames the moments' common sweep, so the
    pole's mount is drawn at the same place in each, and there is no distance bar."""
    problems = phone_filmstrip_problems(dom)
    assert not problems, problems
    narrow = by_id(dom, "hero-svg-narrow")
    mounts = {(e.attrs["x1"], e.attrs["y1"]) for e in with_class(narrow, "geom-mount")}
    assert len(with_class(narrow, "geom-mount")) == 6 and len(mounts) == 1, mounts
    assert not [e for e in narrow.iter() if e.attrs.get("id") == "hero-progress"]


FALLS = re.compile(r"\bstay(?:s|ing)? up\b|\bfall|\bfell\b", re.IGNORECASE)
"""Words about staying up or falling, which nothing on a pendulum's page may say."""


def words(el) -> str:
    """Every text node under `el`, space-separated (a table's cells run together in
    `text()`)."""
    return " ".join(c if isinstance(c, str) else words(c) for c in el.nodes)


def test_nothing_counts_falls_for_a_robot_that_cannot_fall(dom):
    """The pendulum's Outcome does not terminate, so every start would "stay up":
    the curve, the baselines poster, the filmstrip and the tables (their titles,
    descriptions, point titles and notes too) say nothing of staying up or falling,
    and the curve draws no stays-up bars."""
    said = {
        id_: FALLS.findall(words(by_id(dom, id_)))
        for id_ in ("training-curve-svg", "baselines-svg", "hero-svg")
    }
    said.update(
        {f"table {i}": FALLS.findall(words(t)) for i, t in enumerate(dom.iter("table"))}
    )
    assert not any(said.values()), said
    curve = by_id(dom, "training-curve-svg")
    assert not with_class(curve, "tc-up") and not with_class(curve, "tc-fall")


def test_the_curve_without_its_stays_up_panel_leaves_no_empty_band(dom):
    """Without the stays-up panel the step axis sits under the measure's panel and
    the poster ends under its labels: its lowest text (the axis name) is within a
    line of the bottom, as on the quadruped's curve."""
    svg = by_id(dom, "training-curve-svg")
    height = float(svg.attrs["viewbox"].split()[3])
    lowest = max(float(t.attrs["y"]) for t in svg.iter("text") if "y" in t.attrs)
    assert height - lowest < 20, (height, lowest)  # 18, as on the quadruped's
    level = [e for e in svg.iter("line") if e.attrs.get("y1") == e.attrs.get("y2")]
    axis = [e for e in level if "class" not in e.attrs]
    grid = [
        float(e.attrs["y1"]) for e in level if "tc-grid" in e.attrs.get("class", "")
    ]
    assert [float(e.attrs["y1"]) for e in axis] == [max(grid)], (
        "one step axis, right under the measure's panel (its lowest grid line)"
    )


def test_the_front_page_card_draws_the_pendulum(built):
    home = parse_html((built / "index.html").read_text(encoding="utf-8"))
    titles = [t.text() for t in home.iter("title")]
    assert "The pendulum mid-swing" in titles, titles


def test_a_gait_poster_for_a_robot_without_feet_is_one_clear_error(course, tmp_path):
    copy = tmp_path / "course"
    shutil.copytree(course, copy, symlinks=True, ignore=shutil.ignore_patterns("site"))
    md = copy / "chapters" / CHAPTER / "chapter.md"
    md.write_text(md.read_text() + "\n::: figure gait-phases\n")
    diags = write.check(copy)
    assert [(d.code, d.message) for d in diags.errors()] == [
        (
            "artifact-malformed",
            "cannot draw the gait-phases poster: the pendulum has no feet (its env "
            "spec names none), so there is no gait to draw",
        )
    ]
