"""tools/sweep.py on a local Ray instance (as on a cluster): the runs write what their
commands alone write, and Ctrl-C brings every run's checkpoint back for --resume. A file
of its own, apart from tests/test_sweep.py's local runs, so that pytest-xdist's
--dist loadfile can run the two on different workers."""

from __future__ import annotations

import re
import shutil
import signal
import subprocess
import time

import pytest
from sweep_helpers import (
    BOTH,
    assert_same_artifacts,
    planned_commands,
    run_alone,
    run_sweep,
    start_sweep_command,
    sweep_cli,
)


@pytest.fixture(scope="module")
def ray_address():
    """A local Ray instance (2 CPUs) for the sweep to connect to, as to a cluster."""
    ray = pytest.importorskip(
        "ray", reason="Ray is the optional extra: pip install -e '.[ray]'"
    )
    context = ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield context.address_info["gcs_address"]
    ray.shutdown()


SHORTER = "--set=total_steps=400"
"""Evaluations at 200 and 400 only: a run on Ray must write its command's bytes at any
budget, and each of the four runs trains a third less than TINY's 600 steps."""


@pytest.fixture(scope="module")
def alone(tmp_path_factory) -> dict:
    """The two runs' commands as the sweep plans them (--dry-run, which trains
    nothing), each run alone, then moved aside so that the sweep on Ray writes to the
    same --out (which run.json records)."""
    top = tmp_path_factory.mktemp("sweep")
    root = top / "runs"
    plan = run_sweep(root, SHORTER, "--dry-run", timeout=300)
    assert plan.returncode == 0 and not root.exists(), plan.stdout + plan.stderr
    commands = planned_commands(plan.stdout)
    assert len(commands) == 2, plan.stdout
    run_alone(commands)
    root.rename(top / "alone")
    return {"top": top, "root": root}


def test_on_a_ray_cluster_the_runs_write_the_same_artifacts(ray_address, alone):
    root = alone["root"]
    shutil.rmtree(root, ignore_errors=True)
    proc = run_sweep(root, SHORTER, "--ray-address", ray_address, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f"(Ray at {ray_address}: 2 CPUs" in proc.stdout
    for rel in BOTH:
        assert_same_artifacts(root / rel, alone["top"] / "alone" / rel)
    shutil.rmtree(root)


def wait_until(condition, proc: subprocess.Popen, what: str) -> None:
    deadline = time.monotonic() + 300
    while not condition():
        assert proc.poll() is None, f"the sweep ended before {what}"
        assert time.monotonic() < deadline, f"no {what} within 300 s"
        time.sleep(0.05)


def interrupted_steps(out: str) -> dict[str, int]:
    """Each run's step at Ctrl-C, from walk.py's 'interrupted at step N/M' line."""
    found = re.findall(r"^\[(.+?)\] walk.py: interrupted at step (\d+)/", out, re.M)
    return {name: int(step) for name, step in found}


def test_ctrl_c_on_ray_brings_the_checkpoints_back_and_resume_continues_them(
    tmp_path, ray_address
):
    """Runs far too long to finish, so that Ctrl-C always lands mid-training: each
    run checkpoints, and a --resume on Ray starts each from its own checkpoint.
    (Resumed artifacts equal to the uninterrupted run's: the local test above.)"""
    root = tmp_path / "runs"
    long = sweep_cli(root, "--set=total_steps=50000", "--ray-address", ray_address)
    checkpoints = [
        root / "tiny" / f"blind_velocity={b}" / "seed0" / "checkpoint.pt"
        for b in ("false", "true")
    ]

    def stop_when(condition, what: str, command: list[str]) -> str:
        proc = start_sweep_command(command)
        try:
            wait_until(condition, proc, what)
            proc.send_signal(signal.SIGINT)
            out, _ = proc.communicate(timeout=300)
        finally:
            if proc.poll() is None:
                proc.kill()
        assert proc.returncode == 130, out
        assert out.count("checkpoint written") == 2, out
        assert out.count("stopped  exit 130") == 2, out
        return out

    first = stop_when(
        lambda: all(c.exists() for c in checkpoints), "both checkpoints", long
    )
    stopped_at = interrupted_steps(first)
    assert len(stopped_at) == 2 and min(stopped_at.values()) >= 200, first
    assert first.rstrip().endswith("--resume")
    written = [c.stat().st_mtime_ns for c in checkpoints]

    resumed = stop_when(
        lambda: all(c.stat().st_mtime_ns != w for c, w in zip(checkpoints, written)),
        "new checkpoints from the resumed runs",
        [*long, "--resume"],
    )
    for name, step in stopped_at.items():
        assert re.search(
            rf"^\[{re.escape(name)}\] resumed from .* at step {step}$", resumed, re.M
        ), (name, step, resumed)
        assert interrupted_steps(resumed)[name] > step
