"""Artifacts that must never reach a page: each case damages one file of a copy of the
fixture course and asserts the diagnostic (`path:line: error[code]`) and what it says.

`reseal` records the damaged file's sha256 in run.json, as a run that wrote it would, so
a case tests the validator of that file and not only the run record's hashes."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import onnx
import pytest
from test_build_support import (
    ARTIFACTS,
    fixture_rollout,
    fixture_run,
    reseal,
)  # noqa: F401

from build_site import write
from common.formats import run_record

ROLLOUT = f"{ARTIFACTS}/hero_rollout.json"
ONNX = f"{ARTIFACTS}/walk_actor.onnx"
SNAPSHOTS = [s["step"] for s in fixture_run()["snapshots"]]


def _errors(root: Path) -> list[tuple[str, int, str, str]]:
    return [(d.path, d.line, d.code, d.message) for d in write.check(root).errors()]


def _edit_json(path: Path, change) -> None:
    data = json.loads(path.read_text(encoding="utf-8"))
    change(data)
    path.write_text(json.dumps(data), encoding="utf-8")


def _only(errors, path: str, code: str) -> str:
    """The message of the one error at `path` with `code`; nothing elsewhere."""
    assert [(p, c) for p, _, c, _ in errors] == [(path, code)], errors
    return errors[0][3]


def test_a_truncated_actor_is_onnx_invalid(course):
    p = course / ONNX
    p.write_bytes(p.read_bytes()[:1000])
    errors = _errors(course)
    assert (ONNX, 1, "artifacts-mixed") in [e[:3] for e in errors], (
        errors
    )  # and unsealed
    reseal(course)
    message = _only(_errors(course), ONNX, "onnx-invalid")
    assert "truncated or corrupt" in message


def test_an_actor_from_another_point_of_the_run_is_caught(course):
    """The 2,000-step snapshot's actor in the final's place: it does not act as
    recorded."""
    shutil.copyfile(
        course / ARTIFACTS / run_record.snapshot_dir(SNAPSHOTS[0]) / "walk_actor.onnx",
        course / ONNX,
    )
    reseal(course)
    message = _only(_errors(course), ONNX, "onnx-invalid")
    assert "not the policy that recorded this rollout" in message


def test_a_snapshot_actor_under_the_wrong_step_is_caught(course):
    first, second = (
        course / ARTIFACTS / run_record.snapshot_dir(s) / "walk_actor.onnx"
        for s in SNAPSHOTS[:2]
    )
    shutil.copyfile(first, second)
    reseal(course)
    where = f"{ARTIFACTS}/{run_record.snapshot_dir(SNAPSHOTS[1])}/walk_actor.onnx"
    errors = _errors(course)
    assert {(p, c) for p, _, c, _ in errors} == {(where, "onnx-invalid")}, errors
    assert any(f"metadata step is {SNAPSHOTS[0]}" in m for *_, m in errors), errors


def _rewrite_model(path: Path, change) -> None:
    model = onnx.load(str(path))
    change(model)
    onnx.save(model, str(path))


def _set_meta(key: str, value: str):
    def change(model):
        [prop] = [p for p in model.metadata_props if p.key == key]
        prop.value = value

    return change


def _rename_input(model):
    for node in model.graph.node:
        node.input[:] = ["observation" if i == "obs" else i for i in node.input]
    model.graph.input[0].name = "observation"


@pytest.mark.parametrize(
    "change,needle",
    [
        (
            _set_meta("blind_velocity", "true"),
            "blind_velocity is true but obs_mask shows",
        ),
        (_set_meta("obs_mask", "[1.0, 1.0]"), "obs_mask must be a list of 23 numbers"),
        (_set_meta("env_spec", json.dumps({"spec_version": 0})), "env_spec differs"),
        (_rename_input, "expected one named 'obs'"),
    ],
    ids=["blind-inconsistent", "mask-length", "spec", "input-name"],
)
def test_the_actor_contract_is_checked(course, change, needle):
    _rewrite_model(course / ONNX, change)
    reseal(course)
    assert needle in _only(_errors(course), ONNX, "onnx-invalid")


@pytest.mark.parametrize(
    "field,row,entry",
    [
        ("qvel", 3, 5),
        ("qpos", 0, 2),
        ("action", 7, 0),
        ("torso_x", 10, None),
        ("reward", 499, None),
    ],
)
@pytest.mark.parametrize("value", [float("nan"), float("inf")], ids=["nan", "inf"])
def test_a_non_finite_number_in_a_rollout_names_file_field_and_row(
    course, field, row, entry, value
):
    def poison(r):
        if entry is None:
            r[field][row] = value
        else:
            r[field][row][entry] = value

    _edit_json(course / ROLLOUT, poison)
    reseal(course)
    message = _only(_errors(course), ROLLOUT, "artifact-malformed")
    assert message.startswith(f"{field} row {row}") and "not a finite number" in message


def test_a_snapshot_rollout_is_validated_too(course):
    rel = f"{run_record.snapshot_dir(SNAPSHOTS[-1])}/hero_rollout.json"
    _edit_json(
        course / ARTIFACTS / rel, lambda r: r["qvel"][12].__setitem__(0, float("nan"))
    )
    reseal(course)
    assert "qvel row 12, entry 0" in _only(
        _errors(course), f"{ARTIFACTS}/{rel}", "artifact-malformed"
    )


@pytest.mark.parametrize("field,width", [("qpos", 7), ("qvel", 3), ("action", 9)])
def test_a_wrong_row_width_names_the_rollout_and_the_expected_width(
    course, field, width
):
    nq, nv = (len(fixture_rollout()[k][0]) for k in ("qpos", "qvel"))
    expected = {
        "qpos": f"expected {nq} (nq of",
        "qvel": f"expected {nv} (nv of",
        "action": "expected 8 (the spec's act_dim)",
    }[field]
    _edit_json(course / ROLLOUT, lambda r: r[field].__setitem__(4, [0.0] * width))
    reseal(course)
    message = _only(_errors(course), ROLLOUT, "artifact-malformed")
    assert message.startswith(f"{field} row 4 has {width} numbers, {expected}"), message
    assert "broadcast" not in message


@pytest.mark.parametrize(
    "rel",
    [
        "training_evals.csv",
        "train.log",
        "hero_rollout.json",
        f"{run_record.snapshot_dir(SNAPSHOTS[0])}/hero_rollout.json",
    ],
)
def test_a_file_from_another_run_is_artifacts_mixed(course, rel):
    with open(course / ARTIFACTS / rel, "a", encoding="utf-8") as f:
        f.write("\n")
    errors = [e for e in _errors(course) if e[2] == "artifacts-mixed"]
    assert [e[:3] for e in errors] == [(f"{ARTIFACTS}/{rel}", 1, "artifacts-mixed")], (
        errors
    )
    assert "interrupted" in errors[0][3] and "restore" in errors[0][3]


def test_a_missing_snapshot_is_artifact_missing(course):
    rel = f"{run_record.snapshot_dir(SNAPSHOTS[0])}/walk_actor.onnx"
    (course / ARTIFACTS / rel).unlink()
    assert (f"{ARTIFACTS}/{rel}", 1, "artifact-missing") in [
        e[:3] for e in _errors(course)
    ]


def test_a_v1_run_record_is_refused(course):
    _edit_json(
        course / ARTIFACTS / "run.json",
        lambda r: r.__setitem__("format", "zero2robot-run/1"),
    )
    message = _only(_errors(course), f"{ARTIFACTS}/run.json", "artifact-malformed")
    assert "not a zero2robot-run/3 record" in message
