"""Chapter 2.7's transfer measurements (transfer.json): transfer.py measures both arms
into one file, and the chapter's two figure modules (transfer_page.py, curves_page.py)
draw it with JS off, refuse a malformed file at its line, and say when an actor it
measured has changed."""

from __future__ import annotations

import importlib.util
import json
import shutil
import sys
from pathlib import Path

import pytest

from common.diagnostics import Diagnostics
from common.formats import transfer as transfer_format

REPO = Path(__file__).resolve().parents[1]
CHAPTER = REPO / "chapters" / "ch2.7_randomize"
CHAPTER_25_RUN = REPO / "policies" / "ch2.5_walk"
CHAPTER_25_SEED2 = CHAPTER_25_RUN / "seeds" / "seed2"
"""Chapter 2.5's gait of the fixture run's seed: the arms pair seed by seed."""
FIXTURE_RUN = REPO / "tests" / "fixtures" / "course" / "policies" / "ch0_fixture"


def chapter_module(name: str):
    """A file of chapters/ch2.7_randomize/ as a module, registered so that
    transfer.py's worker processes can find its functions by name."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, CHAPTER / f"{name}.py")
    module = sys.modules[name] = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def measured(tmp_path_factory) -> Path:
    """transfer.json of two real actors of one seed, chapter 2.5's (before) and the
    fixture's (after), one start per body: every body and curve point measured once."""
    out = tmp_path_factory.mktemp("transfer") / "transfer.json"
    argv = ["--before", str(CHAPTER_25_SEED2), "--after", str(FIXTURE_RUN)]
    assert (
        chapter_module("transfer").main([*argv, "--episodes", "1", "--out", str(out)])
        == 0
    )
    return out


def load(path: Path, text: str | None = None):
    diags = Diagnostics(REPO)
    page = chapter_module("transfer_page")
    data = page.load(
        path, path.read_text("utf-8") if text is None else text, diags, None
    )
    return data, diags


def test_the_file_names_every_body_and_curve_for_each_arm(measured):
    data, diags = load(measured)
    assert data is not None and not diags.items, diags.report()
    script = chapter_module("transfer")
    assert set(data["test_bodies"]) == set(script.TEST_BODIES)
    assert [len(data["arms"][arm]) for arm in transfer_format.ARMS] == [1, 1]
    after = data["arms"]["after"][0]
    assert after["folder"] == FIXTURE_RUN.relative_to(REPO).as_posix()
    for name, values in script.PARAMETERS.items():
        assert [m["body"][name] for m in after["curves"][name]] == list(values)
    # the nominal test body is the curve's nominal point: the same starts, one body
    nominal = after["test_bodies"]["nominal"]
    assert (
        after["curves"]["friction"][script.PARAMETERS["friction"].index(1.0)][
            "per_start"
        ]
        == nominal["per_start"]
    )


def test_the_posters_draw_every_seed_of_both_arms_with_js_off(measured):
    data, _ = load(measured)
    svg = chapter_module("transfer_page").svg(data)
    assert svg.startswith("<svg") and "<script" not in svg
    bodies = len(data["test_bodies"])
    assert svg.count('<circle class="before"') == 2 * bodies + 1  # + the legend's
    assert svg.count('<circle class="after"') == 2 * bodies + 1
    curves = chapter_module("curves_page").svg(data)
    assert curves.count('class="curve-row"') == len(data["parameters"])
    # each panel: a line per seed and a mean, per arm, for both metrics
    assert curves.count('class="before seed"') == 2 * len(data["parameters"])
    assert "what training drew" in curves
    rows = chapter_module("transfer_page").table(data).rows
    assert len(rows) == bodies * len(data["arms"]["after"])  # a row per body and seed
    curve_rows = chapter_module("curves_page").table(data).rows
    assert len(curve_rows) == sum(map(len, data["parameters"].values()))


def test_a_malformed_measure_is_refused_at_its_line(measured):
    text = measured.read_text("utf-8")
    data = json.loads(text)
    data["arms"]["after"][0]["test_bodies"]["heavy"]["stays_up"] = 5
    bad = json.dumps(data, indent=1)
    got, diags = load(measured, bad)
    assert got is None
    (error,) = diags.errors()
    assert error.code == "transfer-malformed"
    assert "arms.after[0].test_bodies.heavy stays_up" in error.message
    lines = bad.splitlines()
    heavy = next(
        i
        for i, line in enumerate(lines, 1)
        if '"heavy": {' in line and i > lines.index(' "arms": {')
    )
    assert error.line > heavy - 2


def test_arms_of_other_seeds_are_refused_when_measured(tmp_path, capsys):
    argv = ["--before", str(CHAPTER_25_RUN), "--after", str(FIXTURE_RUN)]
    with pytest.raises(SystemExit) as exit_:
        chapter_module("transfer").main([*argv, "--out", str(tmp_path / "t.json")])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "the same seeds in the same order, got [0] and [2]" in err
    assert not (tmp_path / "t.json").exists()


def test_arms_of_other_seeds_are_refused_when_drawn(measured):
    data = json.loads(measured.read_text("utf-8"))
    data["arms"]["after"][0]["seed"] += 1
    got, diags = load(measured, json.dumps(data, indent=1))
    assert got is None
    (error,) = diags.errors()
    assert error.code == "transfer-malformed"
    assert "the same seeds in the same order" in error.message


def test_a_changed_actor_makes_the_measurements_stale(measured):
    data = json.loads(measured.read_text("utf-8"))
    data["arms"]["before"][0]["actor_sha256"] = "0" * 64
    got, diags = load(measured, json.dumps(data))
    assert got is not None
    (warning,) = diags.items
    assert warning.code == "transfer-stale"
    assert "policies/ch2.5_walk/seeds/seed2/walk_actor.onnx" in warning.message


def test_a_folder_outside_the_course_is_refused(tmp_path, capsys):
    folder = tmp_path / "run"
    shutil.copytree(FIXTURE_RUN, folder)
    actor = folder / "walk_actor.onnx"
    actor.write_bytes(actor.read_bytes() + b"\0")
    out = tmp_path / "transfer.json"
    with pytest.raises(SystemExit) as e:
        chapter_module("transfer").main(
            ["--before", str(CHAPTER_25_RUN), "--after", str(folder), "--out", str(out)]
        )
    assert e.value.code == 2
    assert "is outside the course" in capsys.readouterr().err
    assert not out.exists()


def test_a_folder_whose_actor_is_not_its_records_is_refused_first(tmp_path, capsys):
    """Checked before anything is measured: one line, exit 2, no file."""
    out = tmp_path / "transfer.json"
    record = json.loads((FIXTURE_RUN / "run.json").read_text("utf-8"))
    record["artifact_sha256"]["walk_actor.onnx"] = "0" * 64
    folder = REPO / "runs" / "test_transfer_mismatch"
    shutil.rmtree(folder, ignore_errors=True)
    shutil.copytree(FIXTURE_RUN, folder)
    try:
        (folder / "run.json").write_text(json.dumps(record), "utf-8")
        with pytest.raises(SystemExit) as e:
            chapter_module("transfer").main(
                [
                    "--before",
                    str(CHAPTER_25_RUN),
                    "--after",
                    str(folder),
                    "--out",
                    str(out),
                ]
            )
        assert e.value.code == 2
        assert "is not the actor" in capsys.readouterr().err
        assert not out.exists()
    finally:
        shutil.rmtree(folder)
