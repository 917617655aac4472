"""The flags every chapter's SAC program shares: the learner's hyperparameters and the
run's own (seed, device, threads, the out folder, resuming, the evaluation cadence).

A chapter's `Config` subclasses `SACConfig`, gives its own defaults with
`flags.default(value)` (the range and --help line stay these) and adds the flags only it
has; `parse_sac_config` parses and checks them all before any work, so every chapter's
program refuses a bad command line the same way.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from common import flags
from common.flags import AT_LEAST_0, AT_LEAST_1, POSITIVE, SEED, UNIT, flag
from common.memory import check_fits

TRAINING_SEEDS = (2**31, 2**32)
"""Training resets draw their seeds from here; held-out starts (eval_seed + i) live
below 2**31, so no training episode ever starts where an evaluation does."""


@dataclass
class SACConfig:
    seed: int = flag(
        0, "seeds torch, the replay sampling and every training reset", SEED
    )
    device: str = flag("auto", "cpu, cuda, mps, or auto (the best one present)")
    total_steps: int = flag(
        12_000,
        "env steps of training (one gradient step each after learning_starts)",
        AT_LEAST_1,
    )
    hidden_dim: int = flag(
        128,
        "width of the two hidden layers of the actor and of each critic",
        AT_LEAST_1,
    )
    batch_size: int = flag(256, "transitions per gradient step", AT_LEAST_1)
    buffer_size: int = flag(
        1_000_000,
        "replay capacity in transitions (oldest overwritten first)",
        AT_LEAST_1,
    )
    lr: float = flag(
        3e-4, "Adam learning rate of actor, critics and temperature", POSITIVE
    )
    gamma: float = flag(0.99, "discount per control step", UNIT)
    tau: float = flag(0.005, "Polyak rate of the target critics", UNIT)
    alpha: float = flag(
        0.2,
        "entropy temperature: fixed with --no-autotune, else its starting value",
        POSITIVE,
    )
    autotune: bool = flag(
        True, "tune the temperature so the policy's entropy tracks -act_dim"
    )
    learning_starts: int = flag(
        1_000,
        "uniform-random warm-up steps before the first "
        "gradient step (fewer than total_steps)",
        AT_LEAST_0,
    )
    eval_every: int = flag(
        1_000,
        "env steps between held-out evaluations (each one is also a snapshot)",
        AT_LEAST_1,
    )
    eval_episodes: int = flag(
        10, "held-out starts per evaluation during training", AT_LEAST_1
    )
    final_eval_episodes: int = flag(
        20,
        "held-out starts of the final evaluation (at least "
        "eval_episodes; the curve's starts are its first)",
        AT_LEAST_1,
    )
    eval_seed: int = flag(
        1_000,
        "reset seed of the first held-out start; start i uses "
        "eval_seed + i (training never uses these)",
        (lambda v: 0 <= v < 2**30, "in [0, 2**30)"),
    )
    threads: int = flag(
        1,
        "torch CPU threads, capped at the cores present (0: one per core)",
        AT_LEAST_0,
    )
    out: str = flag(
        "policies/run",
        "folder for the artifacts (relative paths are relative to the repository)",
    )
    resume: bool = flag(False, "continue from --out's checkpoint.pt")
    fresh: bool = flag(
        False,
        "start over in --out: discard an unfinished run's checkpoint, or replace a "
        "finished run made with other flags",
    )


def check_sac_config(cfg: SACConfig, obs_dim: int, act_dim: int) -> None:
    """Each flag's range, the flags that must agree, and whether the run fits in
    memory: all before any work."""
    flags.check_ranges(cfg)
    if cfg.learning_starts >= cfg.total_steps:
        raise flags.FlagError(
            f"--learning_starts ({cfg.learning_starts}) must be less than "
            f"--total_steps ({cfg.total_steps}), or no gradient step is taken"
        )
    if cfg.final_eval_episodes < cfg.eval_episodes:
        raise flags.FlagError(
            f"--final_eval_episodes ({cfg.final_eval_episodes}) must be at "
            f"least --eval_episodes ({cfg.eval_episodes})"
        )
    if cfg.resume and cfg.fresh:
        raise flags.FlagError("--resume and --fresh contradict each other: choose one")
    check_fits(
        obs_dim=obs_dim,
        act_dim=act_dim,
        hidden=cfg.hidden_dim,
        batch=cfg.batch_size,
        replay_rows=min(cfg.buffer_size, cfg.total_steps),
        eval_envs=cfg.final_eval_episodes,
    )


def parse_sac_config(
    config_class: type[SACConfig],
    argv: list[str] | None,
    program_doc: str,
    prog: str,
    obs_dim: int,
    act_dim: int,
    check_own: Callable[[SACConfig], None] = lambda cfg: None,
) -> SACConfig:
    """A chapter's flags from the command line (its docstring's first line is the
    --help description), checked by the shared rules and then by `check_own`, which
    raises flags.FlagError for the chapter's own."""

    def check(cfg: SACConfig) -> None:
        check_sac_config(cfg, obs_dim, act_dim)
        check_own(cfg)

    description = program_doc.splitlines()[0]
    return flags.parse_flags(config_class, argv, prog, description, check)
