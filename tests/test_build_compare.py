"""meta.yaml `compare`: an earlier run whose actor the player's switch runs Live in
place of the chapter's. A usable one puts its actor on the page (from the chapter's
own hero start); each way of getting it wrong is one error at its line of meta.yaml.

The earlier run is a copy of a whole, valid run folder: the fixture's own (for the
errors), chapter 2.5's (the same env spec, another actor), or chapter 2.2's pendulum
run (another env spec)."""

from __future__ import annotations

import base64
import json
import re
import shutil
from pathlib import Path

import pytest
from test_build_support import ARTIFACTS, CHAPTER, REPO_ROOT, line_of

from build_site import course as course_module
from build_site import write
from build_site.course import COMPARE_LABEL_MAX

META = f"{CHAPTER}/meta.yaml"
OTHER = "policies/ch0_earlier"
"""Where each test puts its earlier run, inside the course."""


def _with_compare(root: Path, entry: str, run_from: Path | None = None) -> int:
    """meta.yaml with `entry` (YAML text after `compare:`) appended, and a copy of
    `run_from` (default: the fixture's own run) at OTHER; returns the line of
    `compare:`."""
    shutil.copytree(run_from or root / ARTIFACTS, root / OTHER)
    path = root / META
    text = path.read_text(encoding="utf-8")
    path.write_text(text + f"compare:{entry}\n", encoding="utf-8")
    return text.count("\n") + 1


def _errors(root: Path) -> list[tuple[str, int, str]]:
    return [(d.path, d.line, d.code) for d in write.check(root).errors()]


def _messages(root: Path) -> list[str]:
    return [d.format() for d in write.check(root).errors()]


def test_a_compare_run_puts_its_actor_on_the_page_from_the_chapters_start(
    course, tmp_path
):
    """Chapter 2.5's run, under the fixture's env spec: its actor (not the chapter's)
    rides in the compare entry's data script."""
    _with_compare(
        course,
        f"\n  artifacts: {OTHER}\n  label: the earlier gait",
        run_from=REPO_ROOT / "policies" / "ch2.5_walk",
    )
    onnx = course / OTHER / "walk_actor.onnx"
    assert onnx.read_bytes() != (course / ARTIFACTS / "walk_actor.onnx").read_bytes()
    out = tmp_path / "site"
    diags = write.build(course, out, strict=False)
    # its walk.py is not in this course: the one warning is that it cannot be dated
    assert not diags.failed(False), diags.report()
    assert {d.code for d in diags.items} == {"artifacts-stale"}, diags.report()
    html = (out / "ch0_fixture" / "index.html").read_text(encoding="utf-8")
    manifest = json.loads(
        re.search(
            r'<script type="application/json" class="z2r-manifest">(.*?)</script>', html
        ).group(1)
    )
    entry = manifest["compare"]
    assert entry["label"] == "the earlier gait"
    script = (out / "assets" / entry["policy"]["path"]).read_text(encoding="utf-8")
    payload = json.loads(script.split("] = ", 1)[1].rstrip(";\n"))
    assert base64.b64decode(payload["onnx_base64"]) == onnx.read_bytes()
    hero = json.loads((course / ARTIFACTS / "hero_rollout.json").read_text())
    assert payload["initial"] == {
        "seed": hero["seed"],
        "qpos": hero["qpos"][0],
        "qvel": hero["qvel"][0],
    }
    # the switch, hidden until the player's script shows it (JS off: a poster)
    switch = re.search(r'<p class="z2r-compare" data-js-only hidden.*?</p>', html, re.S)
    assert switch, "no actor switch on the page"
    assert re.findall(r'data-actor="(\w+)"[^>]*>([^<]*)<', switch.group(0)) == [
        ("chapter", "this chapter's gait"),
        ("compare", "the earlier gait"),
    ]


def test_a_chapter_without_compare_has_no_switch(course, tmp_path):
    out = tmp_path / "site"
    write.build(course, out, strict=True)
    html = (out / "ch0_fixture" / "index.html").read_text(encoding="utf-8")
    assert "z2r-compare" not in html and '"compare"' not in html


@pytest.mark.parametrize(
    "entry,needle,code,says",
    [
        (" policies/ch2.5_walk", "compare:", "schema", "compare must be a mapping"),
        (f"\n  artifacts: {OTHER}", "compare:", "schema", "compare lacks `label`"),
        (
            f"\n  artifacts: {OTHER}\n  label: x\n  seed: 3",
            "seed: 3",
            "schema",
            "compare: unknown key `seed`",
        ),
        (
            f"\n  artifacts: {OTHER}\n  label: {'x' * (COMPARE_LABEL_MAX + 1)}",
            "  label:",
            "schema",
            f"1 to {COMPARE_LABEL_MAX} characters",
        ),
        (
            f"\n  artifacts: {OTHER}\n  label: 7",
            "  label:",
            "schema",
            "`label` must be str, got int",
        ),
        (
            "\n  artifacts: ../outside\n  label: x",
            "  artifacts:",
            "path-escapes",
            "outside the course",
        ),
        (
            "\n  artifacts: policies/nowhere\n  label: x",
            "  artifacts:",
            "artifact-missing",
            "no artifacts folder policies/nowhere",
        ),
        (
            f"\n  artifacts: {ARTIFACTS}\n  label: x",
            f"  artifacts: {ARTIFACTS}",
            "schema",
            "this chapter's own run",
        ),
    ],
    ids=[
        "not-a-mapping",
        "no-label",
        "unknown-key",
        "long-label",
        "label-not-text",
        "escapes",
        "missing",
        "itself",
    ],
)
def test_each_bad_compare_is_one_error_at_its_line(course, entry, needle, code, says):
    _with_compare(course, entry)
    line = line_of(course / META, needle)
    found = [e for e in _errors(course) if e[0] == META]
    assert found == [(META, line, code)], _messages(course)
    assert says in next(m for m in _messages(course) if m.startswith(META))


def test_a_run_of_another_env_is_refused_naming_what_differs(course):
    """Chapter 2.2's pendulum run: a whole run, but its actor sees the pendulum's
    observation, so Live could not run it on the quadruped."""
    _with_compare(
        course,
        f"\n  artifacts: {OTHER}\n  label: the swing-up",
        run_from=REPO_ROOT / "policies" / "ch2.2_sac",
    )
    line = line_of(course / META, "  artifacts:")
    assert (META, line, "meta-mismatch") in _errors(course)
    said = next(m for m in _messages(course) if "meta-mismatch" in m)
    assert "trained under another env spec" in said, said
    assert (
        "it is zero2robot-pendulum's, this chapter's is zero2robot-quadruped's" in said
    )


def test_a_run_of_another_version_of_the_env_names_what_differs(course, monkeypatch):
    """The same robot under another version of its spec (a changed constant): the
    entries that differ. A run whose files say so fails its own checks first, so the
    earlier run is read as if it had been recorded under that spec."""
    _with_compare(course, f"\n  artifacts: {OTHER}\n  label: x")
    read = course_module.load_artifacts

    def another_version(root, folder, diags):
        artifacts, run = read(root, folder, diags)
        if folder.name == Path(OTHER).name:
            artifacts.rollout = {
                **artifacts.rollout,
                "spec": {**artifacts.spec, "action_scale": 0.25},
            }
        return artifacts, run

    monkeypatch.setattr(course_module, "load_artifacts", another_version)
    line = line_of(course / META, "  artifacts:")
    assert _errors(course) == [(META, line, "meta-mismatch")], _messages(course)
    assert "(they differ in action_scale)" in _messages(course)[0]
