"""What every robot package's spec, baselines and rollout modules do alike, written
once.

A robot package (common/envs/<robot>/) says what is its own: its spec's constants, its
baseline policies, the traces its hero rollout keeps. The parts here are the same for
every robot: the spec's common head and its command line, running the baselines on the
held-out starts and printing them, and recording one episode in the rollout format.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from common.atomic import atomic_write_text
from common.flags import SEED
from common.formats.rollout import FORMAT

SPEC_VERSION = 1


def spec_head(name: str, config, obs_layout) -> dict:
    """The spec's entries every robot has: its name, MJCF, sizes, observation layout,
    action range and clock (`config` is the robot's config module)."""
    return {
        "spec_version": SPEC_VERSION,
        "name": name,
        "mjcf": config.MJCF_PATH.name,
        "obs_dim": config.OBS_DIM,
        "act_dim": config.ACT_DIM,
        "observation": [
            {"name": n, "start": start, "stop": stop, "unit": unit, "meaning": text}
            for n, start, stop, unit, text in obs_layout
        ],
        "action_low": -1.0,
        "action_high": 1.0,
        "control_period": config.CONTROL_PERIOD,
        "substeps": config.SUBSTEPS,
        "episode_steps": config.EPISODE_STEPS,
    }


def spec_main(robot: str, env_spec: Callable[[], dict], argv=None) -> int:
    """`python -m common.envs.<robot>.spec [-o FILE]`: the spec as JSON."""
    p = argparse.ArgumentParser(description=f"Print or write the {robot} env spec.")
    p.add_argument("-o", "--out", help="write to this file instead of standard output")
    args = p.parse_args(argv)
    text = json.dumps(env_spec(), indent=2) + "\n"
    if args.out:
        atomic_write_text(args.out, text)
    else:
        sys.stdout.write(text)
    return 0


def baseline_summaries(baselines: dict, evaluate, seeds: list[int], env) -> dict:
    """Every baseline (name -> factory(seed) -> policy) from each of `seeds`, the
    held-out starts a learned policy is measured on, in one env: name -> one
    EpisodeStats.summary() per seed."""
    return {
        name: [evaluate(factory(seed), seed, env).summary() for seed in seeds]
        for name, factory in baselines.items()
    }


def baselines_main(robot: str, run_baselines, format_table, argv=None) -> int:
    """`python -m common.envs.<robot>.baselines [--seed S] [--json]`."""
    p = argparse.ArgumentParser(
        description=f"Measure the {robot}'s baselines.", allow_abbrev=False
    )
    p.add_argument("--seed", type=int, default=0, help=f"reset seed, {SEED[1]}")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = p.parse_args(argv)
    if not SEED[0](args.seed):  # the env's reset would say so in a traceback
        p.error(f"--seed must be {SEED[1]} (got {args.seed})")
    results = run_baselines(args.seed)
    if args.json:
        print(json.dumps({k: v.summary() for k, v in results.items()}, indent=2))
    else:
        print(format_table(results))
    return 0


def record_episode(
    evaluate,
    policy,
    seed: int,
    env,
    spec: dict,
    state_traces: dict[str, Callable] | None = None,
    step_traces: dict[str, Callable] | None = None,
) -> dict:
    """Run `evaluate(policy, seed, env)` and keep, as the rollout format has it, the
    state after reset and after every control step (qpos, qvel and each
    `state_traces` entry: env -> value), and each step's clipped action, reward and
    `step_traces` entries (info -> value)."""
    state_traces, step_traces = state_traces or {}, step_traces or {}
    states = {name: [] for name in ("qpos", "qvel", *state_traces)}
    steps = {name: [] for name in ("action", *step_traces, "reward")}

    def keep_state(e) -> None:
        states["qpos"].append(e.data.qpos.tolist())
        states["qvel"].append(e.data.qvel.tolist())
        for name, trace in state_traces.items():
            states[name].append(trace(e))

    def on_step(e, action: np.ndarray, info: dict) -> None:
        keep_state(e)
        steps["action"].append(np.clip(action, -1.0, 1.0).tolist())
        for name, trace in step_traces.items():
            steps[name].append(trace(info))
        steps["reward"].append(sum(info["reward_terms"].values()))

    def first(obs, t):
        if t == 0:  # the state after reset, before the first action
            keep_state(env)
        return policy(obs, t)

    stats = evaluate(first, seed, env=env, on_step=on_step)
    return {
        "format": FORMAT,
        "seed": seed,
        "spec": spec,
        "steps": stats.length,
        **states,
        **steps,
        "summary": stats.summary(),
    }


def save_rollout(rollout: dict, path: Path) -> None:
    """Compact JSON, written atomically."""
    atomic_write_text(path, json.dumps(rollout, separators=(",", ":")))


def load_rollout(path: Path) -> dict:
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"{path}: not a readable rollout JSON file: {e}") from None
    if data.get("format") != FORMAT:
        raise ValueError(
            f"{path}: not a {FORMAT} file (format is {data.get('format')!r})"
        )
    return data
