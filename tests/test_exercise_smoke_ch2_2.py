"""Chapter 2.2's exercise checks run end to end on a smoke budget: the project's
promise that CI proves each exercise's pipeline (tests/exercise_smoke.py)."""

from __future__ import annotations

from exercise_smoke import run_exercise_checks


def test_exercise_checks_run_end_to_end_on_a_smoke_budget(tmp_path):
    out = run_exercise_checks("ch2.2_sac", tmp_path)
    assert "1 passed" in out
    assert "tuned - fixed:" in out, out
