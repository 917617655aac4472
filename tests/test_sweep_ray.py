"""tools/sweep.py on a local Ray instance (as on a cluster): Ctrl-C brings every run's
checkpoint back, and --resume on Ray finishes each run from its own checkpoint with
what its command alone writes. A file of its own, apart from tests/test_sweep.py's
local runs, so that pytest-xdist's --dist loadfile can run the two on different
workers."""

from __future__ import annotations

import re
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
    start_sweep,
)

LONGER = "--set=total_steps=800"
"""The tiny runs, longer: Ctrl-C once both have their first checkpoint (step 200) must
land mid-training, and on Ray it reaches walk.py through a flag that each run's task
polls once a second (up to about 1.5 s); 600 steps (three evaluations) are left then,
some 6 s of a quiet core. The runs alone get the same flag."""


@pytest.fixture(scope="module")
def ray_address():
    """A local Ray instance (2 CPUs) for the sweep to connect to, as to a cluster."""
    ray = pytest.importorskip(
        "ray", reason="Ray is the optional extra: pip install -e '.[ray]'"
    )
    context = ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield context.address_info["gcs_address"]
    ray.shutdown()


@pytest.fixture(scope="module")
def alone(tmp_path_factory) -> dict:
    """The two runs' commands as the sweep plans them (--dry-run, which trains
    nothing), each run alone, then moved aside so that the sweep on Ray writes to the
    same --out (which run.json records)."""
    top = tmp_path_factory.mktemp("sweep")
    root = top / "runs"
    plan = run_sweep(root, LONGER, "--dry-run", timeout=300)
    assert plan.returncode == 0 and not root.exists(), plan.stdout + plan.stderr
    commands = planned_commands(plan.stdout)
    assert len(commands) == 2, plan.stdout
    run_alone(commands)
    root.rename(top / "alone")
    return {"top": top, "root": root}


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


def test_ctrl_c_on_ray_brings_the_checkpoints_back_and_resume_writes_the_same_artifacts(
    ray_address, alone
):
    """Ctrl-C once both runs have checkpointed, so mid-training: each checkpoints and
    stops. A --resume on Ray starts each from its own checkpoint and finishes it with
    what its command alone writes, artifact by artifact."""
    root = alone["root"]
    checkpoints = [root / rel / "checkpoint.pt" for rel in BOTH]
    proc = start_sweep(root, LONGER, "--ray-address", ray_address)
    try:
        wait_until(
            lambda: all(c.exists() for c in checkpoints), proc, "both checkpoints"
        )
        proc.send_signal(signal.SIGINT)
        first, _ = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, first
    assert f"(Ray at {ray_address}: 2 CPUs" in first
    assert first.count("checkpoint written") == 2, first
    assert first.count("stopped  exit 130") == 2, first
    stopped_at = interrupted_steps(first)
    assert len(stopped_at) == 2 and min(stopped_at.values()) >= 200, first
    assert first.rstrip().endswith("--resume")

    resumed = run_sweep(
        root, LONGER, "--ray-address", ray_address, "--resume", timeout=600
    )
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr
    for name, step in stopped_at.items():
        assert re.search(
            rf"^\[{re.escape(name)}\] resumed from .* at step {step}$",
            resumed.stdout,
            re.M,
        ), (name, step, resumed.stdout)
    for rel in BOTH:
        assert_same_artifacts(root / rel, alone["top"] / "alone" / rel, resumed=True)
