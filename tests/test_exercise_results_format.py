"""An exercise's results file is read only when it is of its format
(zero2robot-exercise/1): one of another format is one error at the file, not numbers
read as if they were the exercise's (issue 38, X04b)."""

from __future__ import annotations

import json

from test_build_support import CHAPTER, report_lines


def test_a_results_file_of_another_format_is_refused(course):
    results = course / CHAPTER / "exercises" / "results"
    results.mkdir()
    (results / "ex1.json").write_text(json.dumps({"format": "other/9"}))
    assert (
        f"{CHAPTER}/exercises/results/ex1.json:1: error[artifact-malformed]: not a "
        "zero2robot-exercise/1 result (format is 'other/9'): record it again with "
        "the exercise's record.py"
    ) in report_lines(course)
