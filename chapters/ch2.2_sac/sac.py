r"""sac.py: soft actor-critic, from scratch, swings a pendulum up and balances it.

The pendulum's motor is too weak to lift it straight up, so the policy must learn to
pump energy with a few swings and then catch and hold the pole at the top, from a
reward that only says "be upright, and don't waste torque". Every `--eval_every` steps
the policy is exported and measured on many held-out starts, and that moment is kept
as a snapshot the page can replay.

    python chapters/ch2.2_sac/sac.py --seed 0 --device cpu  # the reference run
    python chapters/ch2.2_sac/sac.py --seed 0 --device cpu --resume  # after Ctrl-C
    python chapters/ch2.2_sac/sac.py --no-autotune --alpha 0.2  # a fixed temperature

Writes into --out the same artifacts as chapter 2.5's walk.py, its actor as
sac_actor.onnx (formats in docs/artifacts.md), swapped in together at the end. The
networks, the replay buffer and the update below are the ones chapter 2.5 teaches a
quadruped to walk with, byte for byte; the flags every chapter shares are
common/sac_config.py's, and the run's plumbing lives in common/training_run.py.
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
import math
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
from torch.distributions import Normal

from common.envs import pendulum
from common.envs.pendulum import ACT_DIM, OBS_DIM, PendulumEnv
from common.envs.pendulum.evaluate import evaluate_many, lowest_start
from common.flags import default
from common.provenance import code_hashes
from common.sac_config import SACConfig, parse_sac_config
from common.training_run import Measures, TrainingRun
from common.training_script import (
    pick_device,
    robot_measures,
    run_header,
    run_script,
    set_threads,
)

ENV_DIR = REPO / "common" / "envs" / "pendulum"
TRAINING_SEEDS = (2**31, 2**32)
"""Training resets draw their seeds from here; held-out starts live below 2**31."""


@dataclass
class Config(SACConfig):
    """The SAC and run flags every chapter shares (common/sac_config.py), at this
    chapter's defaults: the pendulum needs no flags of its own."""

    gamma: float = default(0.99, "discount per control step (0.05 s)")
    threads: int = default(
        1,
        "torch CPU threads, capped at the cores present (0: one per core); "
        "128-wide networks gain nothing from a second thread",
    )
    out: str = default("policies/ch2.2_sac")


def parse_config(argv: list[str] | None = None) -> Config:
    return parse_sac_config(Config, argv, __doc__, "sac.py", OBS_DIM, ACT_DIM)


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


def training_env(cfg: Config, rng: np.random.Generator) -> PendulumEnv:
    """The env the loop trains in: the pendulum as it is, one body for every episode."""
    return PendulumEnv()


def reset_training_episode(env: PendulumEnv, cfg: Config, rng: np.random.Generator):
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
        env = training_env(cfg, rng)
        learner = Learner(
            OBS_DIM, ACT_DIM, cfg.hidden_dim, cfg.lr, cfg.alpha, cfg.autotune, device
        )
        capacity = min(cfg.buffer_size, cfg.total_steps)
        buffer = ReplayBuffer(capacity, OBS_DIM, ACT_DIM, device, cfg.seed)
        run.track(learner=learner, buffer=buffer, env=env, rng=rng)
        obs = run.start(reset_training_episode(env, cfg, rng))  # or the checkpoint's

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
                obs = reset_training_episode(env, cfg, rng)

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
    """How this chapter exports and measures an actor; its hero: the lowest start."""
    return robot_measures(
        pendulum, cfg, "sac.py", evaluate_held_out, None, lowest_start
    )


def header(cfg: Config) -> str:
    return run_header("sac.py", cfg, pick_device(cfg.device), ("autotune", "alpha"))


def file_hashes() -> dict[str, str]:
    """sha256 of sac.py and of its env's files, as its run records list them."""
    return code_hashes(Path(__file__), ENV_DIR, REPO)


def main(argv: list[str] | None = None) -> int:
    return run_script("sac.py", train, parse_config(argv))


if __name__ == "__main__":
    raise SystemExit(main())
