"""Bad input: each case breaks one thing in a copy of the fixture course and asserts the
diagnostic's code, file and line (`path:line: error[code]`)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml
from test_build_support import (
    ARTIFACTS,
    CHAPTER,
    FIXTURE,
    diagnostics,
    edit,
    fixture_curve,
    line_of,
    meta_value,
    run_cli,
)

from build_site import write
from build_site.regions import fingerprint

MD = f"{CHAPTER}/chapter.md"
META = f"{CHAPTER}/meta.yaml"
WALK = f"{CHAPTER}/walk.py"
LOCK = f"{CHAPTER}/regions.lock"
EXERCISES = f"{CHAPTER}/exercises/exercises.yaml"

TOTAL_STEPS = meta_value("reference_run.total_steps")
CURVE_STEP = fixture_curve()[2]["step"]
"""A row of the training curve, by its step column as the CSV writes it."""
UNREACHED = (
    math.ceil(max(s["final"]["forward_distance"]["mean"] for s in meta_value("seeds")))
    + 1
)
"""Metres no seed travels: a claim that every seed does is false."""


def _found(root: Path, strict: bool = False) -> list[tuple[str, int, str, str]]:
    diags = write.check(root)
    return [
        (d.path, d.line, "error" if strict else d.severity, d.code) for d in diags.items
    ]


def test_the_fixture_itself_is_clean(course):
    assert _found(course, strict=True) == []


# Each case: (name, mutate(root) -> expected (path, line, code), severity).
def _replace(
    rel: str,
    old: str,
    new: str,
    expect_rel: str | None = None,
    needle: str | None = None,
    offset: int = 0,
):
    def mutate(root: Path):
        edit(root / rel, old, new)
        target = expect_rel or rel
        return target, line_of(root / target, needle or new.split("\n")[0]) + offset

    return mutate


def _append(rel: str, text: str, needle: str):
    """Append `text`; the expected line is the first line of the appended text
    containing `needle`."""

    def mutate(root: Path):
        before = (root / rel).read_text(encoding="utf-8")
        with open(root / rel, "a", encoding="utf-8") as f:
            f.write(text)
        start = before.count("\n") + 1
        [offset] = [
            i
            for i, line in enumerate(text.split("\n"))
            if needle.split("\n")[-1] in line
        ][:1]
        return rel, start + offset

    return mutate


def _nesting(root: Path):
    p = root / WALK
    text = p.read_text()
    text = text.replace("    # ANCHOR_END: amplitude\n", "").replace(
        "# ANCHOR_END: policy\n", "# ANCHOR_END: policy\n# ANCHOR_END: amplitude\n"
    )
    p.write_text(text)
    return WALK, line_of(p, "# ANCHOR_END: policy")


def _unclosed(root: Path):
    edit(root / WALK, "# ANCHOR_END: config\n", "")
    return WALK, line_of(root / WALK, "# ANCHOR: config")


def _delete(rel: str, reported: str | None = None, line: int = 1):
    def mutate(root: Path):
        (root / rel).unlink()
        return reported or rel, line

    return mutate


def _bad_bytes(rel: str, needle: str):
    def mutate(root: Path):
        p = root / rel
        data = p.read_bytes()
        line = data[: data.index(needle.encode())].count(b"\n") + 1
        p.write_bytes(data.replace(needle.encode(), needle.encode() + b" caf\xe9", 1))
        return rel, line

    return mutate


def _copied_number(root: Path):
    """A measured number typed into meta.yaml: refused at its line, whatever its
    value."""
    p = root / META
    text = p.read_text(encoding="utf-8")
    p.write_text(
        text + f"reference_run:\n  total_steps: {TOTAL_STEPS}\n", encoding="utf-8"
    )
    return META, text.count("\n") + 1


def _seed_budget_mismatch(root: Path):
    """A seed record trained for another budget than the reference run."""
    record = root / ARTIFACTS / "seeds" / "seed1" / "run.json"
    run = json.loads(record.read_text(encoding="utf-8"))
    run["total_steps"] += 1
    record.write_text(json.dumps(run), encoding="utf-8")
    return META, next(
        i
        for i, line in enumerate(
            (root / META).read_text(encoding="utf-8").split("\n"), 1
        )
        if "seed_runs" in line
    )


def _json_truncated(root: Path):
    p = root / ARTIFACTS / "run.json"
    lines = p.read_text().split("\n")
    p.write_text("\n".join(lines[:5]) + "\n")
    return f"{ARTIFACTS}/run.json", 6


def _rollout_contacts(root: Path):
    p = root / ARTIFACTS / "hero_rollout.json"
    data = json.loads(p.read_text())
    data["foot_contact"][3] = [True, False]
    p.write_text(json.dumps(data))
    return f"{ARTIFACTS}/hero_rollout.json", 1


CASES = [
    (
        "front-matter",
        _replace(MD, "title: The Fixture Trots", "title: The Fixture: Trots"),
        "front-matter",
    ),
    (
        "front-matter-key",
        lambda r: (edit(r / MD, "phase: Testing\n", ""), (MD, 1))[1],
        "front-matter",
    ),
    (
        "yaml",
        _replace(
            META, "artifacts: policies/ch0_fixture", "artifacts: policies: ch0_fixture"
        ),
        "yaml",
    ),
    (
        "headline-unknown",
        _replace(
            MD,
            "value: reference_run.final.forward_distance",
            "value: reference_run.final.forward_distanse",
        ),
        "value-unknown",
    ),
    (
        "headline-shape",
        _replace(
            MD,
            "headline:\n  value:",
            "headline: 3\nheadline_was:\n  value:",
            needle="headline: 3",
        ),
        "front-matter",
    ),
    (
        "course-description",
        _replace(
            "course.yaml",
            "description: A course",
            "summary: A course",
            needle="title:",
            offset=-2,
        ),
        "schema",
    ),
    ("directive-unknown", _replace(MD, "::: log", "::: logs"), "directive-unknown"),
    (
        "directive-args",
        _replace(MD, "::: figure training-curve", "::: figure training-curves"),
        "directive-args",
    ),
    (
        "file-missing",
        _replace(MD, "::: code walk.py#config", "::: code wlak.py#config"),
        "file-missing",
    ),
    (
        "region-missing",
        _replace(MD, "::: code walk.py#config", "::: code walk.py#confg"),
        "region-missing",
    ),
    (
        "region-duplicate",
        _append(
            WALK, "# ANCHOR: config\nX = 1\n# ANCHOR_END: config\n", "# ANCHOR: config"
        ),
        "region-duplicate",
    ),
    ("region-unclosed", _unclosed, "region-unclosed"),
    ("region-nesting", _nesting, "region-nesting"),
    (
        "region-marker",
        _append(WALK, "# ANCHOR: two words\n", "two words"),
        "region-marker",
    ),
    (
        "path-escapes",
        _replace(MD, "::: code walk.py#config", "::: code ../../common/atomic.py"),
        "path-escapes",
    ),
    (
        "path-escapes-absolute",
        _replace(MD, "::: code walk.py#config", "::: code /etc/hostname"),
        "path-escapes",
    ),
    (
        "artifact-missing",
        _delete(f"{ARTIFACTS}/training_curve.csv"),
        "artifact-missing",
    ),
    (
        "artifact-missing-onnx",
        _delete(f"{ARTIFACTS}/walk_actor.onnx"),
        "artifact-missing",
    ),
    ("artifact-malformed-json", _json_truncated, "artifact-malformed"),
    ("artifact-malformed-rollout", _rollout_contacts, "artifact-malformed"),
    (
        "artifact-malformed-csv",
        _replace(
            f"{ARTIFACTS}/training_curve.csv",
            f"\n{CURVE_STEP},",
            "\nthree thousand,",
            needle="three thousand",
        ),
        "artifact-malformed",
    ),
    (
        "value-unknown",
        _replace(
            MD,
            "{{ reference_run.final.episodes }}",
            "{{ reference_run.final.episode }}",
        ),
        "value-unknown",
    ),
    (
        "value-unknown-index",
        _replace(
            MD,
            "{{ seeds[1].final.forward_distance.mean }}",
            "{{ seeds[9].final.forward_distance.mean }}",
        ),
        "value-unknown",
    ),
    (
        "value-unknown-exercise",
        _replace(
            EXERCISES,
            "{{ seeds[2].final.forward_distance.mean }}",
            "{{ seeds[2].final.forward_dist.mean }}",
        ),
        "value-unknown",
    ),
    (
        "value-unknown-claim",
        _replace(META, "all(s.walks for s in seeds)", "all(s.walk for s in seeds)"),
        "value-unknown",
    ),
    (
        "claim-false",
        _replace(
            META,
            "all(s.walks for s in seeds)",
            f"all(s.final.forward_distance.mean > {UNREACHED} for s in seeds)",
        ),
        "claim-false",
    ),
    (
        "claim-invalid",
        _replace(META, "all(s.walks for s in seeds)", "__import__('os').getcwd()"),
        "claim-invalid",
    ),
    ("meta-copied-number", _copied_number, "schema"),
    ("meta-mismatch-seed-budget", _seed_budget_mismatch, "meta-mismatch"),
    (
        "lock-stale",
        _replace(
            WALK, "TOTAL_STEPS = 6000", "TOTAL_STEPS = 7000", needle="# ANCHOR: config"
        ),
        "lock-stale",
    ),
    (
        "lock-orphan",
        _replace(
            MD,
            "::: code walk.py#amplitude\n",
            "",
            expect_rel=LOCK,
            needle="walk.py#amplitude:",
        ),
        "lock-orphan",
    ),
    (
        "lock-missing",
        lambda r: (
            (r / LOCK).unlink(),
            (MD, line_of(r / MD, "::: code walk.py#config")),
        )[1],
        "lock-missing",
    ),
    ("encoding-md", _bad_bytes(MD, "## The code"), "encoding"),
    ("encoding-code", _bad_bytes(WALK, "TOTAL_STEPS = 6000"), "encoding"),
    (
        "unsafe-link",
        _append(MD, "\nSee [this](javascript:alert(1)).\n", "javascript:"),
        "unsafe-link",
    ),
    (
        "unsafe-link-disguised",
        _append(MD, "\nSee [this]( JaVa&#x09;Script:alert(1) ).\n", "Script:"),
        "unsafe-link",
    ),
    (
        "unsafe-link-autolink",
        _append(MD, "\nSee <javascript:alert(1)>.\n", "javascript:"),
        "unsafe-link",
    ),
    (
        "unsafe-link-data",
        _append(MD, "\nSee the second line\nof [this](data:text/html,hi).\n", "data:"),
        "unsafe-link",
    ),
    (
        "chapter-missing",
        _replace(
            "course.yaml",
            "  - ch0_fixture",
            "  - ch0_fixture\n  - ch9_nowhere",
            needle="ch9_nowhere",
        ),
        "file-missing",
    ),
    (
        "wallclock",
        _replace(
            f"{CHAPTER}/wallclock.csv",
            "ch0_fixture/run.json",
            "ch0_fixture/nope.json",
            needle="nope",
        ),
        "artifact-missing",
    ),
    (
        "exercise-choices",
        _replace(EXERCISES, "    - On none of them\n", "", needle="choices:"),
        "schema",
    ),
    (
        "exercise-check-missing",
        _replace(EXERCISES, "exercises/checks.py", "exercises/chekcs.py"),
        "file-missing",
    ),
]


@pytest.mark.parametrize(
    "mutate,code", [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_each_problem_names_its_code_file_and_line(course, mutate, code):
    path, line = mutate(course)
    found = _found(course)
    assert (path, line, "error", code) in found, "\n".join(map(str, found))


def test_claim_false_names_the_claim_and_its_numbers(course):
    edit(
        course / META,
        "> reference_run.baselines.stand.forward_distance.mean",
        "< reference_run.baselines.stand.forward_distance.mean",
    )
    [d] = [d for d in write.check(course).items if d.code == "claim-false"]
    assert "trot-outwalks-stand" in d.message
    for path in (
        "reference_run.final.forward_distance.mean",
        "reference_run.baselines.stand.forward_distance.mean",
    ):
        assert f"{path} = {meta_value(path)!r}" in d.message


def test_lock_stale_shows_both_hashes_and_a_diff(course):
    edit(course / WALK, "TOTAL_STEPS = 6000", "TOTAL_STEPS = 7000")
    [d] = [d for d in write.check(course).items if d.code == "lock-stale"]
    pinned = yaml.safe_load((FIXTURE / LOCK).read_text(encoding="utf-8"))[
        "walk.py#config"
    ]
    now = fingerprint(
        pinned["text"].replace("TOTAL_STEPS = 6000", "TOTAL_STEPS = 7000")
    )
    assert (
        "walk.py#config" in d.message
        and pinned["sha256"][:10] in d.message
        and now[:10] in d.message
    )
    assert pinned["sha256"] == fingerprint(pinned["text"]) != now
    assert "-TOTAL_STEPS = 6000\n+TOTAL_STEPS = 7000" in d.message
    result = run_cli("lock", "--root", str(course))
    assert result.returncode == 0, result.stderr
    assert [d.code for d in write.check(course).items] == [
        "artifacts-stale"
    ]  # re-pinned; walk.py still changed


def test_artifacts_stale_is_a_warning_and_an_error_under_strict(course):
    edit(course / WALK, "Not a learner.", "Not a learner at all.")
    expected = (f"{ARTIFACTS}/run.json", 1, "warning", "artifacts-stale")
    assert _found(course) == [expected]
    plain = run_cli("build", "--root", str(course))
    assert plain.returncode == 0 and expected in diagnostics(plain.stderr), plain.stderr
    strict = run_cli(
        "build", "--root", str(course), "--site-dir", str(course / "site2"), "--strict"
    )
    assert strict.returncode != 0
    assert (f"{ARTIFACTS}/run.json", 1, "error", "artifacts-stale") in diagnostics(
        strict.stderr
    ), strict.stderr
    assert not (course / "site2").exists()


def test_heading_out_of_order_is_a_warning(course):
    edit(course / MD, "## Practice\n", "## Practice\n\n#### Too deep\n")
    assert (
        MD,
        line_of(course / MD, "#### Too deep"),
        "warning",
        "heading-order",
    ) in _found(course)


def test_every_problem_is_reported_in_one_run(course):
    edit(course / MD, "::: log", "::: logs")
    _copied_number(course)
    edit(course / WALK, "TOTAL_STEPS = 6000", "TOTAL_STEPS = 1")
    (course / ARTIFACTS / "train.log").unlink()
    result = run_cli("check", "--root", str(course))
    assert result.returncode == 1
    codes = {d[3] for d in diagnostics(result.stderr)}
    assert {"directive-unknown", "schema", "lock-stale", "artifact-missing"} <= codes, (
        result.stderr
    )
    assert "nothing was written" in result.stderr


def test_unsafe_link_never_reaches_the_page(course, tmp_path):
    edit(course / MD, "## Practice\n", "## Practice\n\n[x](javascript:alert(1))\n")
    result = run_cli(
        "build", "--root", str(course), "--site-dir", str(tmp_path / "out")
    )
    assert result.returncode == 1 and not (tmp_path / "out").exists()


def test_lock_refuses_while_the_course_has_other_errors(course):
    edit(course / MD, "::: code walk.py#config", "::: code walk.py#nope")
    before = (course / LOCK).read_text()
    result = run_cli("lock", "--root", str(course))
    assert result.returncode == 1 and (
        MD,
        line_of(course / MD, "walk.py#nope"),
        "error",
        "region-missing",
    ) in diagnostics(result.stderr)
    assert (course / LOCK).read_text() == before
