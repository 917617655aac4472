"""What the quadruped's body changes cost: the servos' history of past targets (the
MJCF's `nsample`, which lets chapter 2.7 give every servo a latency) and the floor's
contact priority, against the same MJCF without them, and one mj_setConst (each torso
mass change) against one control step.

    python benchmarks/bench_body_changes.py              # 7 interleaved repeats
    python benchmarks/bench_body_changes.py --repeats 15 --steps 5000

Both envs step the same trot from the same reset, on one core; the repeats alternate
between them, so a noisy machine slows both alike, and the ratio is what to read.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before numpy / mujoco load

import argparse
import re
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # a plain script

import mujoco  # noqa: E402

from common.envs.quadruped import QuadrupedEnv  # noqa: E402
from common.envs.quadruped import config as C  # noqa: E402
from common.envs.quadruped.baselines import make_trot  # noqa: E402


def without_body_changes() -> QuadrupedEnv:
    """The env on the MJCF minus the history and the priority (what it was before)."""
    xml = re.sub(r' (priority|nsample|interp)="[^"]*"', "", C.MJCF_PATH.read_text())
    env = QuadrupedEnv()
    env.model = mujoco.MjModel.from_xml_string(xml)
    env.data = mujoco.MjData(env.model)
    return env


def steps_per_second(env: QuadrupedEnv, steps: int) -> float:
    policy, obs, t = make_trot(), env.reset(0), 0
    start = time.perf_counter()
    for _ in range(steps):
        obs, _, terminated, truncated, _ = env.step(policy(obs, t))
        t += 1
        if terminated or truncated:
            obs, t = env.reset(0), 0
    return steps / (time.perf_counter() - start)


def set_const_seconds(env: QuadrupedEnv, calls: int) -> float:
    env.reset(0)
    start = time.perf_counter()
    for i in range(calls):
        env.set_torso_mass_scale(1.0 + 0.1 * (i % 3))
    return (time.perf_counter() - start) / calls


def steal_share(before: list[int], after: list[int]) -> float:
    total = sum(after) - sum(before)
    return (after[7] - before[7]) / total if total else 0.0


def cpu_times() -> list[int]:
    with open("/proc/stat", encoding="ascii") as f:
        return [int(x) for x in f.readline().split()[1:]]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--steps", type=int, default=3000)
    a = p.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    now, before = QuadrupedEnv(), without_body_changes()
    ticks = cpu_times()
    rates = {"with": [], "without": []}
    for _ in range(a.repeats):
        rates["with"].append(steps_per_second(now, a.steps))
        rates["without"].append(steps_per_second(before, a.steps))
    set_const = statistics.median(set_const_seconds(now, 200) for _ in range(a.repeats))
    steal = steal_share(ticks, cpu_times())
    with_, without = (statistics.median(rates[k]) for k in ("with", "without"))
    print(f"env.step with the body changes     {with_:9.0f} control steps/s")
    print(f"env.step without (the old MJCF)    {without:9.0f} control steps/s")
    print(f"ratio with / without               {with_ / without:9.3f}")
    print(
        f"one set_torso_mass_scale (mj_setConst) {set_const * 1e6:7.0f} us = "
        f"{set_const * with_:.2f} control steps"
    )
    print(f"CPU steal during the run: {steal:.2%} (median of {a.repeats} repeats)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
