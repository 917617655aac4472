"""tools/sweep.py: the plan, the spec forms, and real tiny walk.py runs through the
sweep (locally, interrupted and resumed) against the same commands run alone, artifact
by artifact. The same on a local Ray instance: tests/test_sweep_ray.py."""

from __future__ import annotations

import hashlib
import json
import signal
import subprocess
import sys

import pytest
from sweep_helpers import (
    BOTH,
    REPO,
    assert_same_artifacts,
    planned_commands,
    run_alone,
    run_sweep,
    start_sweep,
)

from common.formats.run_record import hashed_artifacts
from tools import sweep


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> dict:
    """The two runs through the sweep once: Ctrl-C once both are past their first
    evaluation (mid-training), --resume to the end, and --resume again (nothing left
    to train). Then the printed commands alone. Each set is moved aside after, so that
    the next writes to the same --out (which run.json records)."""
    top = tmp_path_factory.mktemp("sweep")
    root = top / "runs"
    proc, head, seen = start_sweep(root), [], set()
    for line in proc.stdout:
        head.append(line)
        if "] step    200/600" in line:
            seen.add(line.split("]")[0])
            if len(seen) == 2:
                proc.send_signal(signal.SIGINT)
                break
    rest, _ = proc.communicate(timeout=300)
    stopped = {"code": proc.returncode, "rest": rest, "out": "".join(head) + rest}
    stopped["checkpoints"] = len(list(root.rglob("checkpoint.pt")))
    resumed = run_sweep(root, "--resume", timeout=600)
    again = run_sweep(root, "--resume", timeout=300)
    root.rename(top / "via_sweep")
    commands = planned_commands(stopped["out"])
    run_alone(commands)
    root.rename(top / "alone")
    return {
        "top": top,
        "root": root,
        "stopped": stopped,
        "resumed": resumed,
        "again": again,
        "commands": commands,
    }


def test_plan_fills_the_cores():
    assert sweep.plan(3, cores=2) == (2, 1)
    assert sweep.plan(3, cores=8) == (3, 2)
    assert sweep.plan(6, cores=8) == (6, 1)
    assert sweep.plan(1, cores=2) == (1, 2)
    assert sweep.plan(3, cores=8, jobs=2) == (2, 4)
    assert sweep.plan(6, cores=8, threads=4) == (2, 4)
    with pytest.raises(sweep.SpecError):
        sweep.plan(3, cores=2, jobs=0)


def test_file_and_command_line_give_the_same_runs(tmp_path):
    spec = tmp_path / "ex2.yaml"
    spec.write_text(
        "seeds: [0, 1]\nset:\n  total_steps: 15000\n"
        "grid:\n  blind_velocity: [false, true]\n"
    )
    from_file = sweep.specs_from_args(sweep.parse_args([str(spec)]))[0].runs()
    [cli] = sweep.specs_from_args(
        sweep.parse_args(
            [
                "--name",
                "ex2",
                "--seeds",
                "0",
                "1",
                "--set",
                "total_steps=15000",
                "--grid",
                "blind_velocity=false,true",
            ]
        )
    )
    from_cli = cli.runs()
    assert from_file == from_cli
    assert [r.out for r in from_file] == [
        "runs/ex2/blind_velocity=false/seed0",
        "runs/ex2/blind_velocity=false/seed1",
        "runs/ex2/blind_velocity=true/seed0",
        "runs/ex2/blind_velocity=true/seed1",
    ]
    assert from_file[3].argv(2) == [
        "chapters/ch2.5_walk/walk.py",
        "--seed",
        "1",
        "--total_steps",
        "15000",
        "--blind_velocity",
        "--threads",
        "2",
        "--out",
        "runs/ex2/blind_velocity=true/seed1",
    ]
    [unnamed] = sweep.specs_from_args(sweep.parse_args(["--set", "total_steps=15000"]))
    assert [r.out for r in unnamed.runs()] == ["runs/total_steps=15000/seed0"]
    placed = sweep.grid_runs("seeds", [1], out="policies/ch2.5_walk/seeds/seed{seed}")
    assert [r.out for r in placed] == ["policies/ch2.5_walk/seeds/seed1"]


def test_the_committed_sweep_files_make_one_sweep_of_the_course(capsys):
    files = sorted(str(p.relative_to(REPO)) for p in (REPO / "sweeps").glob("*.yaml"))
    assert sweep.main([*files, "--dry-run"]) == 0
    outs = [
        line.split("--out ")[1]
        for line in capsys.readouterr().out.splitlines()
        if line.startswith("  python ")
    ]
    assert {
        "policies/ch2.5_walk",
        "policies/ch2.5_walk/seeds/seed1",
        "runs/ex1/seed2",
        "runs/ex2/blind_velocity=true/seed0",
        "policies/ch2.2_sac",
        "policies/ch2.2_sac/seeds/seed2",
    } <= set(outs)


def test_a_sweep_file_names_the_script_its_runs_train_with(tmp_path, capsys):
    """`script:` picks the chapter's trainer: its runs are that script's commands, and
    their flags are checked by that script's parser, not walk.py's."""
    spec = tmp_path / "pendulum.yaml"
    spec.write_text("script: chapters/ch2.2_sac/sac.py\nseeds: [3]\n")
    assert sweep.main([str(spec), "--dry-run"]) == 0
    [command] = [
        line for line in capsys.readouterr().out.splitlines() if "--out" in line
    ]
    assert command.startswith("  python chapters/ch2.2_sac/sac.py --seed 3 ")
    spec.write_text("script: chapters/ch2.2_sac/sac.py\nset:\n  blind_velocity: true\n")
    runs = sweep.load_spec(spec).runs()
    with pytest.raises(sweep.SpecError, match="sac.py rejects its flags"):
        sweep.check_flags(runs)
    for script in ("chapters/ch2.2_sac/missing.py", "/etc/passwd", "../x.py"):
        spec.write_text(f"seeds: [0]\nscript: {script}\n")
        with pytest.raises(
            sweep.SpecError, match=r"pendulum.yaml:2: error\[sweep-script\]"
        ):
            sweep.load_spec(spec)


def test_a_bad_sweep_file_names_its_line(tmp_path):
    spec = tmp_path / "bad.yaml"
    spec.write_text("seeds: [0]\nset:\n  total_steps: 10\ngrids:\n  x: [1]\n")
    with pytest.raises(
        sweep.SpecError, match=r"bad.yaml:4: error\[sweep-key\]: .*'grids'"
    ):
        sweep.load_spec(spec)
    spec.write_text("seeds: [0]\ngrid:\n  blind_velocity: true\n")
    with pytest.raises(sweep.SpecError, match=r"bad.yaml:2: error\[sweep-grid\]"):
        sweep.load_spec(spec)
    with pytest.raises(sweep.SpecError, match="set by the sweep itself"):
        sweep.grid_runs("x", [0], {"threads": 2})


def test_flags_walk_py_rejects_fail_before_any_run(tmp_path, capsys):
    code = sweep.main(["--root", str(tmp_path), "--set", "total_stepz=10"])
    assert code == 2 and not any(tmp_path.iterdir())
    assert (
        "walk.py rejects its flags: unrecognized arguments: --total_stepz"
        in capsys.readouterr().err
    )


def test_a_failing_run_fails_the_sweep_with_its_stderr(tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            "tools/sweep.py",
            "--root",
            str(tmp_path),
            "--set",
            "device=mps",
        ],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "FAILED   exit   1" in proc.stdout and "1 of 1 runs failed" in proc.stdout
    assert (
        "last lines of stderr:\n    walk.py: error: --device mps is not available"
        in proc.stdout
    )


def test_the_sweep_prints_its_plan_and_a_line_per_run(tiny):
    out, resumed = tiny["stopped"]["out"], tiny["resumed"].stdout
    assert out.splitlines()[0].startswith("sweep: 2 runs (0 already done), 2 at a time")
    threads = str(max(1, sweep.cpu_cores() // 2))
    assert [c[-4:] for c in tiny["commands"]] == [
        [
            "--threads",
            threads,
            "--out",
            str(tiny["root"] / f"tiny/blind_velocity={b}/seed0"),
        ]
        for b in ("false", "true")
    ]
    assert "[tiny/blind_velocity=true/seed0] step    200/600  fwd_dist" in out
    for b in ("false", "true"):
        assert any(
            s.startswith("ok       exit   0")
            and s.endswith(f"tiny/blind_velocity={b}/seed0")
            for s in resumed.splitlines()
        )
    assert resumed.rstrip().endswith("sweep: all 2 runs finished")


def test_a_sweep_run_is_what_its_command_alone_writes(tiny):
    """Stopped by Ctrl-C and resumed, too: every artifact is the command's alone (the
    log has, besides, the line that says where it resumed)."""
    for rel in BOTH:
        assert_same_artifacts(
            tiny["top"] / "via_sweep" / rel, tiny["top"] / "alone" / rel, resumed=True
        )


def test_ctrl_c_stops_every_run_with_a_checkpoint_and_resume_finishes(tiny):
    stopped, resumed, again = tiny["stopped"], tiny["resumed"], tiny["again"]
    rest = stopped["rest"]
    assert stopped["code"] == 130, stopped["out"]
    assert (
        rest.count("checkpoint written") == 2
        and "continue with: python tools/sweep.py" in rest
        and rest.rstrip().endswith("--resume")
    )
    assert stopped["checkpoints"] == 2
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr
    assert resumed.stdout.count(" --resume\n") == 2
    for rel in BOTH:
        for name in ("training_curve.csv", "walk_actor.onnx", "hero_rollout.json"):
            assert (tiny["top"] / "via_sweep" / rel / name).read_bytes() == (
                tiny["top"] / "alone" / rel / name
            ).read_bytes(), (rel, name)
    assert again.returncode == 0 and "2 runs (2 already done)" in again.stdout
    assert again.stdout.count("done     exit   0") == 2


def test_resume_reuses_a_finished_run_only_if_this_walk_py_made_it(tmp_path):
    """A run record names, by sha256, the walk.py and env files that made it. --resume
    reuses a finished run when they are today's files, and trains it again, saying which
    file changed, when they are not: other code's results are not passed off as this
    code's."""
    runs = sweep.grid_runs("t", [0, 1], root=str(tmp_path))
    walk = sweep.load_walk()
    configs, code = sweep.check_flags(runs), walk.file_hashes()
    for run, made_with in zip(runs, (code, {**code, sweep.WALK: "0" * 64})):
        run.out_dir.mkdir(parents=True)
        named = {name: "" for name in hashed_artifacts("walk_actor.onnx")}
        for name in named:  # the files a finished run has, each as its record says
            (run.out_dir / name).write_bytes(name.encode())
            named[name] = hashlib.sha256(name.encode()).hexdigest()
        record = {
            "actor": "walk_actor.onnx",
            "args": configs[run.name],
            "sha256": made_with,
            "artifact_sha256": named,
            "snapshots": [],
        }
        (run.out_dir / "run.json").write_text(json.dumps(record), encoding="utf-8")
    prepared = sweep.prepare(runs, resume=True)
    assert list(prepared.reused) == [runs[0].name]
    assert prepared.todo == [(runs[1], False)]
    assert prepared.stale == {runs[1].name: [sweep.WALK]}
    assert (
        f"  {runs[1].name}: finished, but by another walk.py or env ({sweep.WALK} "
        "changed); training it again"
    ) in prepared.plan_text()


def test_files_sent_back_by_a_ray_task_overwrite_only_what_differs(tmp_path):
    """Without a shared filesystem the driver's out dir gets the worker's files."""
    (tmp_path / "same.txt").write_text("same")
    (tmp_path / "stale.txt").write_text("old")
    before = (tmp_path / "same.txt").stat().st_mtime_ns
    sent = {
        "same.txt": b"same",
        "stale.txt": b"new",
        "snapshots/step_000200/a.onnx": b"x",
    }
    sweep.write_changed(tmp_path, sent)
    assert sweep.out_files(tmp_path) == sent
    assert (tmp_path / "same.txt").stat().st_mtime_ns == before
