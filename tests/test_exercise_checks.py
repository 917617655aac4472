"""The exercises' Check judges the runs their Run command wrote, trains nothing, and
never writes the course's results (chapters/ch2.5_walk/exercises/measure.py)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
EXERCISES = REPO / "chapters" / "ch2.5_walk" / "exercises"
REFERENCE = REPO / "policies" / "ch2.5_walk"
sys.path.insert(0, str(EXERCISES))

import measure  # noqa: E402

from tools import exercise_runs, sweep  # noqa: E402


def results_bytes() -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(measure.RESULTS.glob("*.json"))}


def finished_reader_runs(root: Path, name: str = "ex1") -> list[Path]:
    """A reader's finished runs of the sweep under `root`: the committed reference
    run's files (every sha256 its record lists holds), its record's flags set to what
    the sweep file's Run gives each seed (walk.py's own parser)."""
    runs = measure.sweep_runs(name, root)
    configs = sweep.check_flags(runs)
    folders = []
    for run in runs:
        shutil.copytree(
            REFERENCE, run.out_dir, ignore=shutil.ignore_patterns("seeds", "robust*")
        )
        path = run.out_dir / "run.json"
        record = json.loads(path.read_text(encoding="utf-8"))
        record["args"] = configs[run.name]
        record["seed"] = record["args"]["seed"]
        path.write_text(json.dumps(record), encoding="utf-8")
        folders.append(run.out_dir)
    return folders


def test_check_judges_the_runs_the_run_command_wrote(tmp_path, monkeypatch):
    folders = finished_reader_runs(tmp_path)
    before = results_bytes()

    def no_training(*args, **kwargs):
        raise AssertionError("the check trained instead of judging the reader's runs")

    monkeypatch.setattr(exercise_runs, "run_sweep", no_training)
    records = measure.finished_runs("ex1", tmp_path)
    data = measure.measure("ex1", records)
    assert [Path(r["run_record"]) for r in data["arms"]["full"]] == folders
    assert [r["seed"] for r in data["arms"]["full"]] == [0, 1, 2]
    reference = json.loads((REFERENCE / "run.json").read_text(encoding="utf-8"))
    walking = reference["final"]["forward_distance"]["mean"] > measure.WALKS_AT
    assert data["seeds_walking"] == 3 * walking
    assert "seed1" in measure.describe("ex1", data)
    assert results_bytes() == before


def test_check_names_the_missing_runs_and_the_command_that_makes_them(tmp_path):
    folders = finished_reader_runs(tmp_path)
    shutil.rmtree(folders[1])
    (folders[2] / "training_curve.csv").write_text("changed\n", encoding="utf-8")
    with pytest.raises(exercise_runs.NoRuns) as e:
        measure.finished_runs("ex1", tmp_path)
    lines = str(e.value).splitlines()
    assert lines[0] == f"{folders[1]}: no finished run there"
    assert lines[1].startswith(f"{folders[2]}: its run.json lists training_curve.csv")
    assert lines[-1].endswith("python tools/sweep.py sweeps/ex1.yaml")


def test_check_refuses_runs_made_with_other_flags(tmp_path):
    folders = finished_reader_runs(tmp_path)
    path = folders[0] / "run.json"
    record = json.loads(path.read_text(encoding="utf-8"))
    record["args"]["total_steps"] = 60000
    path.write_text(json.dumps(record), encoding="utf-8")
    with pytest.raises(exercise_runs.NoRuns, match="a finished run with other flags"):
        measure.finished_runs("ex1", tmp_path)


@pytest.mark.skipif(
    (exercise_runs.READER_RUNS / "ex1").exists(),
    reason="this checkout holds a reader's runs/ex1: the check would judge them",
)
def test_the_check_command_without_runs_fails_at_once_and_writes_nothing(tmp_path):
    before, author_runs = results_bytes(), (measure.AUTHOR_RUNS / "ex1").exists()
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", str(EXERCISES / "checks.py"), "-k", "ex1"]
        + ["-q", "-p", "no:cacheprovider", "--basetemp", str(tmp_path)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "\nruns/ex1/seed0: no finished run there\n" in proc.stdout
    assert "During handling" not in proc.stdout
    assert "python tools/sweep.py sweeps/ex1.yaml" in proc.stdout
    # nothing trained: neither the reader's folder nor the author's appeared
    assert not (exercise_runs.READER_RUNS / "ex1").exists()
    assert (measure.AUTHOR_RUNS / "ex1").exists() == author_runs
    assert results_bytes() == before


TINY = {
    "chapters/ch2.2_sac/sac.py": "total_steps: 300\n  learning_starts: 100\n  "
    "eval_every: 150\n  eval_episodes: 2\n  final_eval_episodes: 2\n  hidden_dim: 32\n"
    "  batch_size: 32\n  device: cpu\n",
    "chapters/ch2.5_walk/walk.py": "total_steps: 300\n  learning_starts: 100\n  "
    "eval_every: 150\n  eval_episodes: 2\n  final_eval_episodes: 2\n  hidden_dim: 32\n"
    "  batch_size: 32\n  device: cpu\n",
}
"""Each script's tiny budget: small networks (what is judged is where the run was
written, not what it learned), as tests/test_walk.py's tiny runs."""


@pytest.mark.parametrize("script", sorted(TINY))
def test_check_judges_what_the_readers_run_command_wrote(tmp_path, script):
    """Exactly what a reader types, from the repository root: the Run command (which
    records the relative `--out runs/<name>/seed0`), then the Check's reading of the
    same sweep file, which asks for the folder by its absolute path (issue 38, X03).
    The sweep is the exercises' shape on a tiny budget."""
    name = f"x03-{Path(script).stem}-{tmp_path.name}"
    spec = tmp_path / f"{name}.yaml"
    spec.write_text(
        f"name: {name}\nscript: {script}\nseeds: [0]\nset:\n  {TINY[script]}",
        encoding="utf-8",
    )
    out = exercise_runs.READER_RUNS / name
    try:
        run = subprocess.run(
            [sys.executable, "tools/sweep.py", str(spec)],
            cwd=REPO,
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert run.returncode == 0, run.stdout + run.stderr
        record = json.loads((out / "seed0" / "run.json").read_text(encoding="utf-8"))
        assert (
            record["args"]["out"] == f"runs/{name}/seed0"
        )  # as the reader's Run wrote it
        [judged] = exercise_runs.finished_runs(spec)
        assert judged["out_dir"] == out / "seed0"
    finally:
        shutil.rmtree(out, ignore_errors=True)


def exercise_sweeps() -> list[Path]:
    """The sweep file of every exercise of every chapter: what its Run command runs."""
    import yaml

    found = []
    for listing in sorted((REPO / "chapters").glob("*/exercises/exercises.yaml")):
        for exercise in yaml.safe_load(listing.read_text(encoding="utf-8")):
            program, sweep_file = exercise["command"].split()[1:3]
            assert program == "tools/sweep.py", (listing, exercise["id"])
            found.append(REPO / sweep_file)
    assert found, "no chapter lists an exercise"
    return found


def test_smoke_mode_trains_each_arms_first_seed_on_the_smoke_budget():
    """CI's smoke mode (tools/exercise_runs.py's SMOKE_FLAGS) proves the pipeline, not
    the science: of every exercise's sweep it trains the runs of the first seed, every
    arm of the grid among them, each with the sweep file's flags and then the smoke
    budget's."""
    for path in exercise_sweeps():
        spec = sweep.load_spec(path)
        full = exercise_runs.sweep_runs(path, Path("/r"))
        smoke = exercise_runs.sweep_runs(path, Path("/r"), smoke=True)
        first = [r for r in full if r.flags[:2] == ("--seed", str(spec.seeds[0]))]
        assert len(spec.seeds) > 1 and 0 < len(first) < len(full)
        assert len(first) == len(full) // len(spec.seeds)  # one run per arm
        assert [r.out for r in smoke] == [r.out for r in first]
        for s, f in zip(smoke, first, strict=True):
            assert s.flags == (*f.flags, *exercise_runs.SMOKE_FLAGS)
