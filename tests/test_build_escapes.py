"""Every path an author writes (and every link in the course) resolves inside the
course, or is a `path-escapes` error at its line: nothing from elsewhere on the machine
is read or published (issue 25)."""

from __future__ import annotations

import os
import shutil

from test_build_support import (
    ARTIFACTS,
    CHAPTER,
    edit,
    line_of,
    report_lines,
)

META = f"{CHAPTER}/meta.yaml"
WALLCLOCK = f"{CHAPTER}/wallclock.csv"


def test_a_seed_run_outside_the_course_is_not_read(course, tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    shutil.copy(course / ARTIFACTS / "seeds" / "seed1" / "run.json", outside)
    rel = os.path.relpath(outside / "run.json", course / ARTIFACTS)
    edit(course / META, "seeds/seed1/run.json", rel)
    line = line_of(course / META, "seed_runs")
    assert (
        f"{META}:{line}: error[path-escapes]: seed_runs[1]: {rel} is outside the course"
    ) in report_lines(course)


def test_a_seed_run_at_an_absolute_path_is_not_read(course):
    edit(course / META, "seeds/seed1/run.json", "/etc/passwd")
    line = line_of(course / META, "seed_runs")
    found = report_lines(course)
    assert (
        f"{META}:{line}: error[path-escapes]: seed_runs[1]: /etc/passwd is outside "
        "the course"
    ) in found
    assert not any("passwd:" in d for d in found), found


def test_a_wallclock_record_outside_the_course_is_not_published(course, tmp_path):
    record = tmp_path / "elsewhere.json"
    shutil.copy(course / ARTIFACTS / "run.json", record)
    edit(course / WALLCLOCK, "policies/ch0_fixture/run.json", str(record))
    line = line_of(course / WALLCLOCK, str(record))
    assert (
        f"{WALLCLOCK}:{line}: error[path-escapes]: run_record {record} is outside "
        "the course"
    ) in report_lines(course)


def test_an_artifact_linked_to_a_file_outside_the_course_is_refused(course, tmp_path):
    actor = course / ARTIFACTS / "walk_actor.onnx"
    target = tmp_path / "walk_actor.onnx"
    shutil.move(actor, target)
    actor.symlink_to(target)
    assert (
        f"{ARTIFACTS}/walk_actor.onnx:1: error[path-escapes]: walk_actor.onnx links to "
        f"{target.resolve()}, outside the course"
    ) in report_lines(course)
