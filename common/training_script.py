"""What every training script does around its loop: pick the device, size the CPU
threads, hand the run its robot's measures, print its header, and end in one line and
an exit status."""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import numpy as np
import torch

from common.envs import robot_for_dir
from common.envs.robot_package import save_rollout
from common.onnx_export import export_sac_actor
from common.onnx_policy import one_by_one
from common.training_run import Interrupted, Measures, RunError, first_start


def pick_device(name: str) -> torch.device:
    """`auto` takes the best device present; a named one must be there."""
    if name == "auto":
        cuda, mps = torch.cuda.is_available(), torch.backends.mps.is_available()
        name = "cuda" if cuda else "mps" if mps else "cpu"
    available = {
        "cpu": True,
        "cuda": torch.cuda.is_available(),
        "mps": torch.backends.mps.is_available(),
    }
    if name not in available:
        raise RunError(f"--device must be cpu, cuda, mps or auto, not {name!r}")
    if not available[name]:
        raise RunError(
            f"--device {name} is not available on this machine (try --device auto)"
        )
    return torch.device(name)


def set_threads(threads: int) -> int:
    """Threads for torch's intra-op pool (0: one per core), never more than the cores
    this process may use."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    cores = cores or os.cpu_count() or 1
    torch.set_num_threads(min(threads, cores) if threads else cores)
    return torch.get_num_threads()


def run_script(prog: str, train, cfg) -> int:
    """A training script's `main`: run `train(cfg)` and turn every way it can end into
    one line and an exit status (0, 1, or 130 for Ctrl-C)."""
    try:
        train(cfg)
    except RunError as e:
        raise SystemExit(f"{prog}: error: {e}") from None
    except Interrupted as e:
        print(f"\n{prog}: {e}", file=sys.stderr)
        return 130
    except FloatingPointError as e:
        print(f"\n{prog}: error: {e}", file=sys.stderr)
        return 1
    except OSError as e:  # a full disk, a folder made read-only mid-run
        where = f" {e.filename}" if e.filename else ""
        print(f"\n{prog}: error: cannot write{where}: {e.strerror}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # Ctrl-C while the final artifacts are being made
        print(
            f"\n{prog}: interrupted while finishing: --out keeps its previous "
            "artifacts and the training is checkpointed; continue with the same flags "
            "plus --resume",
            file=sys.stderr,
        )
        return 130
    return 0


def robot_measures(
    robot: ModuleType,
    cfg,
    producer: str,
    evaluate: Callable,
    obs_mask: np.ndarray | None = None,
    hero_start: Callable = first_start,
) -> Measures:
    """A chapter's Measures from its robot's package (common/envs/<robot>/: its env,
    `env_spec`, `rollout.record_rollout` and `baselines.baseline_summaries`). The
    actor is exported with `obs_mask` inside it (none hidden by default);
    `evaluate(policy, seeds, envs)` is the chapter's own, over one env per final
    held-out start; the hero is recorded in the first of those envs, one observation
    at a time."""
    env_dir = Path(robot.__file__).parent
    rollouts = importlib.import_module(f"{robot.__name__}.rollout")
    baselines = importlib.import_module(f"{robot.__name__}.baselines")
    make_env = getattr(robot, robot_for_dir(env_dir).env_class)
    envs = [make_env() for _ in range(cfg.final_eval_episodes)]
    mask = np.ones(envs[0].OBS_DIM) if obs_mask is None else obs_mask

    def export(actor, path: Path, step: int, check_obs: np.ndarray) -> None:
        export_sac_actor(
            actor,
            path,
            spec=robot.env_spec(),
            producer=producer,
            seed=cfg.seed,
            total_steps=cfg.total_steps,
            step=step,
            check_obs=check_obs,
            obs_mask=mask,
        )

    def record(policy, seed: int, path: Path) -> dict:
        rollout = rollouts.record_rollout(one_by_one(policy), seed, env=envs[0])
        save_rollout(rollout, path)
        return rollout

    return Measures(
        export=export,
        evaluate=lambda policy, seeds: evaluate(policy, seeds, envs),
        record=record,
        baselines=baselines.baseline_summaries,
        env_dir=env_dir,
        hero_start=hero_start,
    )


def run_header(prog: str, cfg, device: torch.device, shown: tuple[str, ...]) -> str:
    """The log's first line: the run's seed, device, threads and budget, the chapter's
    `shown` flags, and the held-out starts it is measured on."""
    own = "".join(f"  {name} {getattr(cfg, name)}" for name in shown)
    return (
        f"{prog}  seed {cfg.seed}  device {device}  threads {torch.get_num_threads()}  "
        f"total_steps {cfg.total_steps}{own}  eval {cfg.eval_episodes} starts (final "
        f"{cfg.final_eval_episodes}) from seed {cfg.eval_seed}"
    )
