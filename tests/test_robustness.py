"""The robustness grid (robustness.json), chapter 2.5's own figure
(chapters/ch2.5_walk/robustness_page.py, which the fixture chapter links to): drawn as a
JS-off poster and a table from the fixture's real measurements, refused with the file
and line of what is wrong, and flagged stale when the actor or an env file it was
measured on has changed."""

from __future__ import annotations

import hashlib
import importlib.util
import json
import re
import shutil
from pathlib import Path

import pytest
from test_build_support import (
    ARTIFACTS,
    CHAPTER,
    FIXTURE,
    REPO_ROOT,
    line_of,
    parse_html,
)

from build_site import write
from build_site.values import format_kind
from common.diagnostics import Diagnostics
from common.formats import kinds

GRID = f"{ARTIFACTS}/robustness.json"
MD = f"{CHAPTER}/chapter.md"
CHAPTER_25 = REPO_ROOT / "chapters" / "ch2.5_walk"


def chapter_module(name: str):
    """A file of chapters/ch2.5_walk/, loaded as a module (the folder is no package)."""
    spec = importlib.util.spec_from_file_location(name, CHAPTER_25 / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def stays_up(cell: dict) -> int:
    return chapter_module("robustness_page").stays_up(cell)


def grid(root: Path) -> dict:
    return json.loads((root / GRID).read_text(encoding="utf-8"))


def found(root: Path) -> list[tuple[str, int, str, str]]:
    return [(d.path, d.line, d.severity, d.code) for d in write.check(root).items]


def rewrite(root: Path, change) -> None:
    data = grid(root)
    change(data)
    (root / GRID).write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")


def test_poster_and_table_show_every_cell_of_both_policies(course, tmp_path):
    diags = write.build(course, tmp_path / "site", strict=True)
    assert not diags.items, diags.report()
    html = (tmp_path / "site" / "ch0_fixture" / "index.html").read_text(
        encoding="utf-8"
    )
    dom = parse_html(html)
    svg = next(el for el in dom.iter("svg") if el.attrs.get("id") == "robustness-svg")
    assert svg.attrs["role"] == "img" and next(svg.iter("desc")).text().strip()
    data = grid(course)
    cells = [
        el for el in svg.iter("g") if "robustness-cell" in el.attrs.get("class", "")
    ]
    expected = [
        (p, c) for p in ("learned", "trot") for row in data["policies"][p] for c in row
    ]
    assert len(cells) == len(expected)
    texts = {t.text() for t in svg.iter("text")}
    assert {"learned", "trot", "torso mass"} <= texts
    for el, (policy, c) in zip(cells, expected):
        assert el.attrs["data-policy"] == policy
        assert float(el.attrs["data-mass-scale"]) == c["mass_scale"]
        assert int(el.attrs["data-stays-up"]) == stays_up(c)
        shown = [t.text() for t in el.iter("text")]
        assert shown == [
            f"{stays_up(c)} of {c['episodes']}",
            format_kind(kinds.METRES, c["forward_distance_mean"]),
        ]
    raw = html[
        html.index('id="robustness-svg"') : html.index(
            "</svg>", html.index('id="robustness-svg"')
        )
    ]
    assert (
        "var(--z2r-shade" in raw
        and 'fill-opacity="' in raw
        and "var(--z2r-learned" in raw
    )
    assert not re.search(r"#[0-9a-fA-F]{3,8}\b", raw), (
        "a baked colour in the robustness poster"
    )
    table = next(
        t for t in dom.iter("table") if "Robustness" in next(t.iter("caption")).text()
    )
    rows = [
        [c.text().strip() for c in tr.iter() if c.tag in ("th", "td")]
        for tr in next(table.iter("tbody")).iter("tr")
    ]
    # a row per cell, the two policies side by side: stay up, then distance
    by_cell = list(zip(*(sum(data["policies"][p], []) for p in ("learned", "trot"))))
    assert len(rows) == len(by_cell) == len(expected) // 2
    for row, (learned, trot) in zip(rows, by_cell):
        row = [text.replace("\u00a0", " ") for text in row]  # a cell's unbroken spaces
        assert row[0] == format_kind(kinds.MULTIPLE, learned["mass_scale"])
        assert row[2:4] == [
            f"{stays_up(c)} of {c['episodes']}" for c in (learned, trot)
        ]
        for shown, c in zip(row[4:6], (learned, trot)):
            mean = format_kind(kinds.METRES, c["forward_distance_mean"])
            assert shown.startswith(f"{mean} ± ")


def test_missing_grid_names_the_file_and_the_command_that_makes_it(course):
    (course / GRID).unlink()
    diags = write.check(course)
    errors = [d for d in diags.items if d.code == "artifact-missing"]
    assert [(d.path, d.line) for d in errors] == [
        (MD, line_of(course / MD, "::: figure robustness")),
        (MD, line_of(course / MD, "::: table robustness")),
    ]
    assert GRID in errors[0].message
    assert f"python {CHAPTER}/robustness.py" in errors[0].message


def _cell_line(root: Path, policy: str, i: int, j: int) -> int:
    """Line of the `{` of policies[policy][i][j] as the test wrote it (indent=1)."""
    lines = (root / GRID).read_text(encoding="utf-8").split("\n")
    start = next(k for k, line in enumerate(lines) if line.strip() == f'"{policy}": [')
    opens = [k for k in range(start, len(lines)) if lines[k].strip() == "{"]
    shoves = len(grid(root)["shove_scales"])
    return opens[i * shoves + j] + 1


@pytest.mark.parametrize(
    "case", ["nan", "wrong-place", "frac", "row", "format", "mass", "json"]
)
def test_malformed_grid_is_refused_at_its_line(course, case):
    changes = {
        "nan": lambda d: d["policies"]["trot"][1][0].update(
            forward_distance_mean=float("nan")
        ),
        "wrong-place": lambda d: d["policies"]["learned"][0][1].update(mass_scale=9.0),
        "frac": lambda d: d["policies"]["trot"][0][1].update(stays_up_frac=0.3),
        "row": lambda d: d["policies"]["learned"][1].pop(),
        "format": lambda d: d.update(format="zero2robot-robustness/0"),
        "mass": lambda d: d.update(mass_scales=d["mass_scales"][::-1]),
    }
    if case == "json":
        text = (course / GRID).read_text(encoding="utf-8")
        (course / GRID).write_text(
            text.replace('"episodes_per_cell": ', '"episodes_per_cell" ')
        )
        line = line_of(course / GRID, '"episodes_per_cell"')
    else:
        rewrite(course, changes[case])
        line = {
            "nan": lambda: _cell_line(course, "trot", 1, 0),
            "wrong-place": lambda: _cell_line(course, "learned", 0, 1),
            "frac": lambda: _cell_line(course, "trot", 0, 1),
            "row": lambda: _row_line(course, "learned", 1),
            "format": lambda: 1,
            "mass": lambda: line_of(course / GRID, '"mass_scales"'),
        }[case]()
    problems = [f for f in found(course) if f[0] == GRID]
    assert problems == [(GRID, line, "error", "robustness-malformed")], problems


def _row_line(root: Path, policy: str, i: int) -> int:
    """Line of the `[` of policies[policy][i] as the test wrote the file (indent=1)."""
    lines = (root / GRID).read_text(encoding="utf-8").split("\n")
    start = line_of(root / GRID, f'"{policy}": [')
    return [k for k in range(start, len(lines)) if lines[k].strip() == "["][i] + 1


def test_grid_is_stale_when_the_actor_or_an_env_file_differs(course):
    rewrite(course, lambda d: d.update(policy_sha256="0" * 64))
    [d] = [d for d in write.check(course).items if d.code == "robustness-stale"]
    assert (d.path, d.line, d.severity) == (GRID, 1, "warning")
    assert (
        f"{ARTIFACTS}/walk_actor.onnx" in d.message
        and "robustness.py --artifacts tests/fixtures/course/policies/ch0_fixture"
        in d.message
    )
    assert write.check(course).failed(strict=True) and not write.check(course).failed()
    rewrite(course, lambda d: d.update(policy_sha256=grid(FIXTURE)["policy_sha256"]))
    env_file = sorted(grid(course)["sha256"])[0]
    rewrite(course, lambda d: d["sha256"].update({env_file: "f" * 64}))
    [d] = [d for d in write.check(course).items if d.code == "robustness-stale"]
    assert f"changed since: {env_file}. Measure it again" in d.message


SEED_GRID = f"{ARTIFACTS}/seeds/seed1/robustness.json"


def add_seed_grid(root: Path, claim_expr: str) -> None:
    """A grid for the fixture's seed 1 (its actor stays out of git, as a seed run's
    does: the run record's hash of it stands in), and a claim that reads it."""
    record = json.loads(
        (root / ARTIFACTS / "seeds" / "seed1" / "run.json").read_text(encoding="utf-8")
    )
    data = grid(root)
    data["policy_sha256"] = record["artifact_sha256"]["walk_actor.onnx"]
    (root / SEED_GRID).write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    meta = root / CHAPTER / "meta.yaml"
    meta.write_text(
        meta.read_text(encoding="utf-8")
        + f"- id: reads-seed-grid\n  text: the seed's grid is read\n"
        f"  expr: {claim_expr}\n",
        encoding="utf-8",
    )


def test_a_seed_runs_grid_is_read_beside_its_record_and_checked(course):
    cell = "policies.learned[0][0].stays_up_frac"
    add_seed_grid(course, f"seeds[1].robustness.{cell} == robustness.{cell}")
    diags = write.check(course)
    assert not diags.failed(strict=True), diags.report()
    claims = [d for d in diags.items if d.code.startswith("claim")]
    assert claims == []


def test_a_claim_on_a_seed_runs_grid_can_be_false(course):
    cell = "policies.learned[0][0].stays_up_frac"
    add_seed_grid(course, f"seeds[1].robustness.{cell} != robustness.{cell}")
    codes = [d.code for d in write.check(course).items]
    assert "claim-false" in codes


def test_a_seed_runs_grid_is_stale_against_its_records_actor_hash(course):
    add_seed_grid(course, "len(seeds) == 3")
    data = json.loads((course / SEED_GRID).read_text(encoding="utf-8"))
    data["policy_sha256"] = "0" * 64
    (course / SEED_GRID).write_text(json.dumps(data), encoding="utf-8")
    [d] = [d for d in write.check(course).items if d.code == "robustness-stale"]
    assert (d.path, d.line, d.severity) == (SEED_GRID, 1, "warning")
    assert f"{ARTIFACTS}/seeds/seed1/walk_actor.onnx" in d.message


def robustness_script():
    """chapters/ch2.5_walk/robustness.py, loaded as a module."""
    return chapter_module("robustness")


def a_run_folder(dest: Path) -> Path:
    dest.mkdir(parents=True)
    for name in ("walk_actor.onnx", "run.json"):
        shutil.copy(FIXTURE / ARTIFACTS / name, dest / name)
    return dest


def test_the_script_measures_each_folder_into_its_own_grid(tmp_path):
    """Two runs' folders, a one-cell grid of one start: a robustness.json in each,
    one the page module reads without a complaint (fresh against the repo's env),
    naming that folder's actor."""
    script = robustness_script()
    folders = [a_run_folder(tmp_path / name) for name in ("ref", "seed1")]
    args = ["--episodes", "1", "--mass_scales", "1.0", "--shove_scales", "0"]
    assert script.main(["--artifacts", *map(str, folders), *args]) == 0
    page = chapter_module("robustness_page")
    for folder in folders:
        diags = Diagnostics(REPO_ROOT)
        path = folder / "robustness.json"
        measured = page.load(path, path.read_text(encoding="utf-8"), diags, None)
        assert measured is not None and not diags.items, diags.report()
        actor = (folder / "walk_actor.onnx").read_bytes()
        assert measured["policy_sha256"] == hashlib.sha256(actor).hexdigest()
        assert len(measured["policies"]["learned"]) == 1


def test_by_default_the_script_measures_the_reference_and_its_seeds(tmp_path):
    script = robustness_script()
    reference = a_run_folder(tmp_path / "ref")
    for name in ("seed10", "seed2"):
        a_run_folder(reference / "seeds" / name)
    (reference / "seeds" / "seed3").mkdir()  # no actor: not trained here
    assert script.seed_folders(reference) == [
        reference,
        reference / "seeds" / "seed2",
        reference / "seeds" / "seed10",
    ]


def a_chapter_25_copy(dest: Path) -> Path:
    """A run folder holding chapter 2.5's reference actor and record (seed 0)."""
    dest.mkdir(parents=True)
    for name in ("walk_actor.onnx", "run.json"):
        shutil.copy(CHAPTER_25_RUN / name, dest / name)
    return dest


CHAPTER_25_RUN = REPO_ROOT / "policies" / "ch2.5_walk"


def test_before_adds_the_same_seeds_earlier_actor_as_a_third_grid(tmp_path):
    """--before measures an earlier run's actor beside the folder's own: the same actor
    on both sides gives the same cells, and the page draws three panels, the earlier
    one named by its chapter."""
    script = robustness_script()
    folder = a_chapter_25_copy(tmp_path / "after")
    args = ["--episodes", "2", "--mass_scales", "1.0", "--shove_scales", "0", "2"]
    before = str(CHAPTER_25_RUN)
    assert script.main(["--artifacts", str(folder), "--before", before, *args]) == 0
    path = folder / "robustness.json"
    page = chapter_module("robustness_page")
    diags = Diagnostics(REPO_ROOT)
    measured = page.load(path, path.read_text(encoding="utf-8"), diags, None)
    assert measured is not None and not diags.items, diags.report()
    assert measured["policies"]["before"] == measured["policies"]["learned"]
    assert measured["before_actor"]["path"] == "policies/ch2.5_walk/walk_actor.onnx"
    svg = page.svg(measured)
    assert svg.count('class="robustness-panel"') == 3
    assert "learned in ch2.5_walk" in svg and "learned here" in svg
    table = page.table(measured)
    stay_up = [h.removeprefix("stay up, ") for h in table.headers if "stay up" in h]
    assert set(stay_up) == {"learned here", "learned in ch2.5_walk", "trot"}
    assert len(table.rows) == 2  # a row per cell, every policy side by side in it
    mine, theirs = (stay_up.index(t) for t in ("learned here", "learned in ch2.5_walk"))
    for row in table.rows:  # the same actor on both sides: the same cells
        assert row[2 + mine] == row[2 + theirs]
        assert row[2 + 3 + mine] == row[2 + 3 + theirs]


def test_before_must_pair_each_folder_with_the_same_seeds_run(tmp_path, capsys):
    script = robustness_script()
    seed2 = a_run_folder(tmp_path / "seed2")  # the fixture's run is seed 2's
    with pytest.raises(SystemExit) as e:
        script.main(["--artifacts", str(seed2), "--before", str(CHAPTER_25_RUN)])
    assert e.value.code == 2
    assert "is seed 0's run, but" in capsys.readouterr().err
    assert not (seed2 / "robustness.json").exists()
    with pytest.raises(SystemExit):
        script.main(["--artifacts", str(seed2), "--before", str(seed2), str(seed2)])
    assert "give one per folder" in capsys.readouterr().err


def test_a_grid_whose_before_actor_changed_is_stale(tmp_path):
    folder = a_chapter_25_copy(tmp_path / "after")
    script = robustness_script()
    args = ["--episodes", "1", "--mass_scales", "1.0", "--shove_scales", "0"]
    script.main(["--artifacts", str(folder), "--before", str(CHAPTER_25_RUN), *args])
    path = folder / "robustness.json"
    data = json.loads(path.read_text(encoding="utf-8"))
    data["before_actor"]["sha256"] = "0" * 64
    text = json.dumps(data, indent=1)
    diags = Diagnostics(REPO_ROOT)
    assert chapter_module("robustness_page").load(path, text, diags, None) is not None
    (warning,) = diags.items
    assert warning.code == "robustness-stale"
    assert "policies/ch2.5_walk/walk_actor.onnx" in warning.message
