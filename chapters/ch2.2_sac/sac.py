r"""sac.py: soft actor-critic, from scratch, swings a pendulum up and balances it.

The pendulum's motor is too weak to lift it straight up, so the policy must learn to
pump energy with a few swings and then catch and hold the pole at the top, from a
reward that only says "be upright, and don't waste torque". Every `--eval_every` steps
the policy is exported and measured on many held-out starts, and that moment is kept
as a snapshot the page can replay.

    python chapters/ch2.2_sac/sac.py --seed 0 --device cpu  # the reference run
    python chapters/ch2.2_sac/sac.py --seed 0 --device cpu --resume  # after Ctrl-C
    python chapters/ch2.2_sac/sac.py --no-autotune --alpha 0.2  # a fixed temperature

Writes into --out the same artifacts as chapter 2.5's walk.py (formats in
docs/artifacts.md), swapped in together at the end. The networks, the replay buffer
and the update below are the ones chapter 2.5 teaches a quadruped to walk with, byte for
byte; the run's plumbing lives in common/training_run.py.
"""

import signal
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))  # run as a plain script from a checkout, no install

from common.run_output import quiet_ctrl_c

signal.signal(signal.SIGINT, quiet_ctrl_c("sac.py"))  # Ctrl-C while importing torch

import copy
import functools
import json
import math
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
from torch.distributions import Normal

from common import flags
from common.atomic import atomic_write_text
from common.envs.pendulum import (
    ACT_DIM,
    OBS_DIM,
    PendulumEnv,
    env_spec,
    evaluate_many,
    lowest_start,
)
from common.envs.pendulum.baselines import baseline_summaries
from common.envs.pendulum.rollout import record_rollout
from common.flags import AT_LEAST_0, AT_LEAST_1, POSITIVE, SEED, UNIT, flag
from common.memory import check_fits
from common.onnx_export import DeterministicMLP, export_actor
from common.onnx_policy import one_by_one
from common.provenance import code_hashes
from common.training_run import Measures, TrainingRun
from common.training_script import pick_device, run_script, set_threads

ENV_DIR = REPO / "common" / "envs" / "pendulum"
TRAINING_SEEDS = (2**31, 2**32)
"""Training resets draw their seeds from here; held-out starts live below 2**31."""


@dataclass
class Config:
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
    gamma: float = flag(0.99, "discount per control step (0.05 s)", UNIT)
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
        "torch CPU threads, capped at the cores present (0: one per core); "
        "128-wide networks gain nothing from a second thread",
        AT_LEAST_0,
    )
    out: str = flag(
        "policies/ch2.2_sac",
        "folder for the artifacts (relative paths are relative to the repository)",
    )
    resume: bool = flag(False, "continue from --out's checkpoint.pt")
    fresh: bool = flag(
        False, "discard an unfinished run's checkpoint in --out and start over"
    )


def check_config(cfg: Config) -> None:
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
        obs_dim=OBS_DIM,
        act_dim=ACT_DIM,
        hidden=cfg.hidden_dim,
        batch=cfg.batch_size,
        replay_rows=min(cfg.buffer_size, cfg.total_steps),
        eval_envs=cfg.final_eval_episodes,
    )


def parse_config(argv: list[str] | None = None) -> Config:
    description = __doc__.splitlines()[0]
    return flags.parse_flags(Config, argv, "sac.py", description, check_config)


# ANCHOR: model
LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0


def mlp(in_dim: int, hidden: int, out_dim: int) -> nn.Sequential:
    """Two hidden layers of ReLU units: every network of SAC here."""
    return nn.Sequential(
        nn.Linear(in_dim, hidden),
        nn.ReLU(),
        nn.Linear(hidden, hidden),
        nn.ReLU(),
        nn.Linear(hidden, out_dim),
    )


class Actor(nn.Module):
    """The policy, a squashed Gaussian: the network gives a mean and a log-std per
    action, a sample is drawn from that Gaussian, and tanh squashes it into [-1, 1]."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int):
        super().__init__()
        self.net = mlp(obs_dim, hidden, 2 * act_dim)

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        mean, log_std = self.net(obs).chunk(2, dim=-1)
        return mean, log_std.clamp(LOG_STD_MIN, LOG_STD_MAX)

    def sample(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """A reparameterised sample and its log-probability log pi(a | obs)."""
        mean, log_std = self(obs)
        gaussian = Normal(mean, log_std.exp())
        u = gaussian.rsample()  # mean + std * noise: gradients flow through u
        action = torch.tanh(u)
        # tanh's change of variables: log pi(a) = log N(u) - log(1 - tanh(u)^2)
        log_prob = gaussian.log_prob(u) - torch.log(1.0 - action.square() + 1e-6)
        return action, log_prob.sum(dim=-1, keepdim=True)

    def act(self, obs: torch.Tensor) -> torch.Tensor:
        """The deterministic policy, for evaluation and export: tanh of the mean."""
        return torch.tanh(self(obs)[0])


class TwinQ(nn.Module):
    """Two Q-networks, each its own MLP from (obs, action) to one value."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int):
        super().__init__()
        self.q1 = mlp(obs_dim + act_dim, hidden, 1)
        self.q2 = mlp(obs_dim + act_dim, hidden, 1)

    def forward(self, obs: torch.Tensor, action: torch.Tensor):
        x = torch.cat([obs, action], dim=-1)
        return self.q1(x), self.q2(x)


class Learner:
    """Everything SAC learns: the actor, the twin critics and their slowly trailing
    targets, the temperature (log alpha), and an Adam optimizer for each."""

    def __init__(self, obs_dim, act_dim, hidden, lr, alpha, autotune, device):
        self.actor = Actor(obs_dim, act_dim, hidden).to(device)
        self.critic = TwinQ(obs_dim, act_dim, hidden).to(device)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.log_alpha = torch.tensor(
            math.log(alpha), device=device, requires_grad=autotune
        )
        adam = functools.partial(torch.optim.Adam, lr=lr, fused=True)  # fused: speed
        self.actor_opt = adam(self.actor.parameters())
        self.critic_opt = adam(self.critic.parameters())
        self.alpha_opt = adam([self.log_alpha]) if autotune else None
        self.target_entropy = -float(act_dim)  # a common rule: minus the action size


# ANCHOR_END: model


# ANCHOR: replay
class ReplayBuffer:
    """A ring of transitions in one float32 table, so a batch is a single row gather.

    It stores `terminated`, not `done`: a fall ends the future (no bootstrap), while a
    time limit is not part of the task, so a truncated episode still bootstraps."""

    def __init__(
        self, capacity: int, obs_dim: int, act_dim: int, device: torch.device, seed: int
    ):
        # columns: obs | action | reward | next_obs | terminated
        self.cols = np.cumsum([0, obs_dim, act_dim, 1, obs_dim, 1])
        self.table = np.zeros((capacity, int(self.cols[-1])), dtype=np.float32)
        self.rows = torch.from_numpy(self.table)  # shares memory with the numpy table
        self.capacity, self.size, self.next, self.device = capacity, 0, 0, device
        self.generator = torch.Generator().manual_seed(seed)

    def add(self, obs, action, reward: float, next_obs, terminated: bool) -> None:
        row, c = self.table[self.next], self.cols
        row[c[0] : c[1]], row[c[1] : c[2]], row[c[2]] = obs, action, reward
        row[c[3] : c[4]], row[c[4]] = next_obs, float(terminated)
        self.next = (self.next + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int) -> list[torch.Tensor]:  # obs, action, ...
        idx = torch.randint(0, self.size, (batch_size,), generator=self.generator)
        batch = self.rows.index_select(0, idx).to(self.device)
        return list(batch.tensor_split(self.cols[1:-1].tolist(), dim=1))


# ANCHOR_END: replay


# ANCHOR: update
def sac_update(
    learner: Learner, batch: list[torch.Tensor], gamma: float, tau: float
) -> torch.Tensor:
    """One SAC gradient step: critics, actor, temperature, targets."""
    obs, action, reward, next_obs, terminated = batch
    alpha = learner.log_alpha.exp().detach()

    # The soft Bellman target: the reward, plus (unless the episode fell) the
    # discounted value of the next state, read from the smaller of the two target
    # critics and paid an entropy bonus, at an action the current policy draws there.
    with torch.no_grad():
        next_action, next_log_prob = learner.actor.sample(next_obs)
        next_q1, next_q2 = learner.critic_target(next_obs, next_action)
        next_value = torch.min(next_q1, next_q2) - alpha * next_log_prob
        target = reward + gamma * (1.0 - terminated) * next_value

    # Both critics regress onto that one target.
    q1, q2 = learner.critic(obs, action)
    critic_loss = F.mse_loss(q1, target) + F.mse_loss(q2, target)
    learner.critic_opt.zero_grad()
    critic_loss.backward()
    learner.critic_opt.step()

    # The actor climbs the smaller critic, minus the entropy cost of its action.
    learner.critic.requires_grad_(False)  # speed: no critic gradients for this loss
    new_action, log_prob = learner.actor.sample(obs)
    new_q1, new_q2 = learner.critic(obs, new_action)
    actor_loss = (alpha * log_prob - torch.min(new_q1, new_q2)).mean()
    learner.actor_opt.zero_grad()
    actor_loss.backward()
    learner.actor_opt.step()
    learner.critic.requires_grad_(True)

    # The temperature rises while the entropy -log pi is below its target, else falls.
    if learner.alpha_opt is not None:
        entropy_gap = log_prob.detach() + learner.target_entropy
        alpha_loss = -(learner.log_alpha.exp() * entropy_gap).mean()
        learner.alpha_opt.zero_grad()
        alpha_loss.backward()
        learner.alpha_opt.step()

    # The targets trail the critics: theta' <- theta' + tau (theta - theta').
    with torch.no_grad():
        online = learner.critic.parameters()
        for p_target, p in zip(learner.critic_target.parameters(), online):
            p_target.lerp_(p, tau)
    return critic_loss.detach()


# ANCHOR_END: update


# ANCHOR: env
def evaluate_held_out(policy, seeds: list[int], envs: list[PendulumEnv]) -> list[dict]:
    """The starts in lockstep (one batched actor call per control step), so every
    point of the curve measures the same task from the same starts."""
    return [s.summary() for s in evaluate_many(policy, seeds, envs)]


def reset_training_episode(env: PendulumEnv, rng: np.random.Generator) -> np.ndarray:
    """Each training episode starts from a fresh seed, never a held-out one."""
    return env.reset(seed=int(rng.integers(*TRAINING_SEEDS)))


# ANCHOR_END: env


# ANCHOR: train
def train(cfg: Config) -> dict:
    """Act, step, store, update, and every eval_every steps measure the policy on
    held-out starts. `run` keeps the folder, the log, Ctrl-C and the checkpoints."""
    device = pick_device(cfg.device)
    set_threads(cfg.threads)
    with TrainingRun(cfg, Path(__file__), REPO, measures(cfg), header(cfg)) as run:
        torch.manual_seed(cfg.seed)
        rng = np.random.default_rng(cfg.seed)
        env = PendulumEnv()
        learner = Learner(
            OBS_DIM, ACT_DIM, cfg.hidden_dim, cfg.lr, cfg.alpha, cfg.autotune, device
        )
        capacity = min(cfg.buffer_size, cfg.total_steps)
        buffer = ReplayBuffer(capacity, OBS_DIM, ACT_DIM, device, cfg.seed)
        run.track(learner=learner, buffer=buffer, env=env, rng=rng)
        obs = run.start(reset_training_episode(env, rng))  # or the checkpoint's

        for step in run.steps():
            if step <= cfg.learning_starts:  # warm-up: uniform random actions
                action = rng.uniform(-1.0, 1.0, ACT_DIM)
            else:
                with torch.no_grad():
                    obs_t = torch.as_tensor(obs, dtype=torch.float32, device=device)
                    action = learner.actor.sample(obs_t)[0].cpu().double().numpy()
            next_obs, reward, terminated, truncated, _ = env.step(action)
            # A time limit is no failure: `terminated` stays False, so the critic
            # still bootstraps from the last state of a truncated episode.
            buffer.add(obs, action, reward, next_obs, terminated)
            obs = next_obs
            if terminated or truncated:
                obs = reset_training_episode(env, rng)

            if step > cfg.learning_starts:
                batch = buffer.sample(cfg.batch_size)
                critic_loss = sac_update(learner, batch, cfg.gamma, cfg.tau)
                run.check_loss(critic_loss, step)

            if step % cfg.eval_every == 0 and step < cfg.total_steps:
                run.evaluate(step, obs)  # export a snapshot, measure it, checkpoint
            run.end_step(step, obs)  # the progress line; Ctrl-C checkpoints and stops
        return run.finish()  # the final evaluation, the record, every file swapped in


# ANCHOR_END: train


def measures(cfg: Config) -> Measures:
    """How this chapter exports and measures an actor, for the run's evaluations."""
    envs = [PendulumEnv() for _ in range(cfg.final_eval_episodes)]

    def record(policy, seed: int, path: Path) -> dict:
        rollout = record_rollout(one_by_one(policy), seed, env=envs[0])
        atomic_write_text(path, json.dumps(rollout, separators=(",", ":")))
        return rollout

    return Measures(
        export=lambda actor, path, step, obs: export_onnx(actor, path, cfg, step, obs),
        evaluate=lambda policy, seeds: evaluate_held_out(policy, seeds, envs),
        record=record,
        baselines=baseline_summaries,
        env_dir=ENV_DIR,
        hero_start=lowest_start,
    )


def header(cfg: Config) -> str:
    return (
        f"sac.py  seed {cfg.seed}  device {pick_device(cfg.device)}  threads "
        f"{torch.get_num_threads()}  total_steps {cfg.total_steps}  autotune "
        f"{cfg.autotune}  alpha {cfg.alpha}  eval {cfg.eval_episodes} starts (final "
        f"{cfg.final_eval_episodes}) from seed {cfg.eval_seed}"
    )


def export_onnx(
    actor: Actor, path: Path, cfg: Config, step: int, check_obs: np.ndarray
) -> None:
    """The deterministic actor as an ONNX file; it sees every observation entry."""
    layers = [m for m in actor.net if isinstance(m, nn.Linear)]
    device = next(actor.parameters()).device
    metadata = {
        "env_spec": json.dumps(env_spec()),
        "blind_velocity": json.dumps(False),
        "producer": "zero2robot sac.py",
        "seed": str(cfg.seed),
        "total_steps": str(cfg.total_steps),
        "step": str(step),
    }
    export_actor(
        DeterministicMLP(layers, ACT_DIM, np.ones(OBS_DIM)),
        path,
        metadata,
        check_obs,
        act=lambda x: actor.act(x.to(device)),
    )


def file_hashes() -> dict[str, str]:
    """sha256 of sac.py and of its env's files, as its run records list them."""
    return code_hashes(Path(__file__), ENV_DIR, REPO)


def main(argv: list[str] | None = None) -> int:
    return run_script("sac.py", train, parse_config(argv))


if __name__ == "__main__":
    raise SystemExit(main())
