"""What the page needs to check a reader's own files (static/player-yours.js): the
contracts the builder checks, emitted as data, and the reference run they are compared
with.

A reader who trained their own run drops its ONNX actor, its run.json, its
training_curve.csv or the whole folder onto the player; nothing is uploaded. The page
checks each file against the same definitions the builder checks the committed
artifacts with (common/formats/actor_onnx.py, common/formats/run_record.py), read from
this data, never restated in JavaScript: the actor's input and output names, widths and
element type, its env fingerprint; the run record's format; the curve's columns.
"""

from __future__ import annotations

from common.envs import robot_for_spec
from common.formats import actor_onnx, run_record

MAX_ACTOR_BYTES = 64 * 2**20
"""The largest ONNX the page reads: a walk.py actor of hidden_dim 256 is under 1 MB, one
eight times as wide about 17 MB; beyond this the tab would stall on a file that is not
a policy of this course."""
MAX_TEXT_BYTES = 16 * 2**20
"""The largest run.json or training_curve.csv the page reads (a million-step run
evaluated every 1,000 steps has a curve of about 300 KB)."""


def manifest(spec: dict, run: dict | None) -> dict:
    """The player manifest's `yours` entry for env `spec` and the reference `run`
    (its run.json, or None): a dropped run is judged by the robot's Outcome, the
    same measure the builder reads the committed run by."""
    outcome = robot_for_spec(spec).outcome
    return {
        "actor": actor_onnx.contract(spec),
        "run": run_record.contract(outcome.measure),
        "outcome": {"noun": outcome.noun, "unit": outcome.unit},
        "max_bytes": {"actor": MAX_ACTOR_BYTES, "text": MAX_TEXT_BYTES},
        "reference": None
        if run is None
        else {
            "seed": run.get("seed"),
            "args": run.get("args") or {},
            "total_steps": run.get("total_steps"),
        },
    }
