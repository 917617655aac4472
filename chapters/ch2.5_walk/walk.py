r"""walk.py: soft actor-critic teaches a from-scratch quadruped to walk.

Nobody scripts the gait. The env pays for five things (go forward, stay upright, hold
ride height, don't fall, don't thrash) and SAC finds a way of moving that earns them.
Every `--eval_every` steps the policy is exported and measured on many held-out starts
of the nominal body, and that moment is kept as a snapshot the page can replay.

    python chapters/ch2.5_walk/walk.py --seed 0 --device cpu  # the reference run
    python chapters/ch2.5_walk/walk.py --seed 0 --device cpu --resume  # after Ctrl-C
    python chapters/ch2.5_walk/walk.py --hidden_dim 512 --total_steps 500000 \
        --device cuda

Writes into --out: walk_actor.onnx, hero_rollout.json, training_curve.csv,
training_evals.csv, train.log, run.json and snapshots/ (formats in docs/artifacts.md),
all swapped in together at the end; checkpoint.pt and .unfinished/ while a run is
unfinished. The run's plumbing (the folder, checkpoints, the log, the run record) lives
in common/training_run.py; this file is the algorithm and the loop.
"""

import signal
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))  # run as a plain script from a checkout, no install

from common.run_output import quiet_ctrl_c

signal.signal(signal.SIGINT, quiet_ctrl_c("walk.py"))  # Ctrl-C while importing torch

import copy
import functools
import json
import math
import os
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
from torch.distributions import Normal

from common import flags
from common.envs.quadruped import ACT_DIM, OBS_DIM, QuadrupedEnv, env_spec
from common.envs.quadruped.baselines import baseline_summaries
from common.envs.quadruped.env import OBS
from common.envs.quadruped.evaluate import evaluate_many
from common.envs.quadruped.rollout import record_rollout, save_rollout
from common.flags import AT_LEAST_0, AT_LEAST_1, FRACTION, POSITIVE, SEED, UNIT, flag
from common.memory import check_fits
from common.onnx_export import DeterministicMLP, export_actor
from common.onnx_policy import one_by_one
from common.provenance import code_hashes
from common.training_run import Interrupted, Measures, RunError, TrainingRun

ENV_DIR = REPO / "common" / "envs" / "quadruped"
TRAINING_SEEDS = (2**31, 2**32)
"""Training resets draw their seeds from here; held-out starts live below 2**31."""


@dataclass
class Config:
    seed: int = flag(
        0, "seeds torch, the replay sampling, every training reset and the DR", SEED
    )
    device: str = flag("auto", "cpu, cuda, mps, or auto (the best one present)")
    total_steps: int = flag(
        60_000,
        "env steps of training (one gradient step each after learning_starts)",
        AT_LEAST_1,
    )
    hidden_dim: int = flag(
        256,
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
    gamma: float = flag(0.99, "discount per control step (0.02 s)", UNIT)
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
        5_000,
        "uniform-random warm-up steps before the first "
        "gradient step (fewer than total_steps)",
        AT_LEAST_0,
    )
    eval_every: int = flag(
        5_000,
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
    domain_rand: bool = flag(
        True,
        "scale the torso mass per training episode (evaluation keeps the nominal body)",
    )
    dr_mass_frac: float = flag(
        0.15, "torso mass factor is drawn uniformly from [1 - f, 1 + f]", FRACTION
    )
    blind_velocity: bool = flag(
        False,
        "zero the torso-velocity observation entries for the policy and the critics",
    )
    threads: int = flag(
        2,
        "torch CPU threads, capped at the cores present (0: one per "
        "core). 2 measured fastest on a quiet 2-core machine; "
        "these 256-wide matmuls gain little from more",
        AT_LEAST_0,
    )
    out: str = flag(
        "policies/ch2.5_walk",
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
    return flags.parse_flags(Config, argv, "walk.py", description, check_config)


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
class AgentView:
    """The env as the agent sees it: with --blind_velocity, the torso-velocity entries
    read zero, for the actor and the critics alike, in training and in evaluation."""

    def __init__(self, env: QuadrupedEnv, obs_mask: np.ndarray):
        self.env, self.obs_mask = env, obs_mask

    def reset(self, seed: int) -> np.ndarray:
        return self.env.reset(seed) * self.obs_mask

    def step(self, action: np.ndarray):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs * self.obs_mask, reward, terminated, truncated, info


def observation_mask(cfg: Config) -> np.ndarray:
    mask = np.ones(OBS_DIM)
    if cfg.blind_velocity:  # the policy must infer its speed from joints and posture
        mask[OBS["torso_velocity"]] = 0.0
    return mask


def reset_training_episode(view: AgentView, cfg: Config, rng: np.random.Generator):
    """Each training episode: a fresh reset seed (never a held-out one) and, with domain
    randomization, a new torso mass."""
    f = cfg.dr_mass_frac
    view.env.set_torso_mass_scale(
        rng.uniform(1.0 - f, 1.0 + f) if cfg.domain_rand else 1.0
    )
    return view.reset(seed=int(rng.integers(*TRAINING_SEEDS)))


def evaluate_held_out(policy, seeds: list[int], envs: list[QuadrupedEnv]) -> list[dict]:
    """The starts in lockstep on the nominal body (one batched actor call per control
    step), so every point of the curve measures the same task. The exported actor
    carries the observation mask inside it, so it is fed the raw observation."""
    for env in envs:
        env.set_torso_mass_scale(1.0)
    return [s.summary() for s in evaluate_many(policy, seeds, envs)]


# ANCHOR_END: env


# ANCHOR: train
def train(cfg: Config) -> dict:
    """Act, step, store, update, and every eval_every steps measure the policy on
    held-out starts. `run` keeps the folder, the log, Ctrl-C and the checkpoints."""
    device = pick_device(cfg.device)
    set_threads(cfg)
    with TrainingRun(cfg, Path(__file__), REPO, measures(cfg), header(cfg)) as run:
        torch.manual_seed(cfg.seed)
        rng = np.random.default_rng(cfg.seed)
        env = AgentView(QuadrupedEnv(), observation_mask(cfg))
        learner = Learner(
            OBS_DIM, ACT_DIM, cfg.hidden_dim, cfg.lr, cfg.alpha, cfg.autotune, device
        )
        capacity = min(cfg.buffer_size, cfg.total_steps)
        buffer = ReplayBuffer(capacity, OBS_DIM, ACT_DIM, device, cfg.seed)
        run.track(learner=learner, buffer=buffer, env=env.env, rng=rng)
        obs = run.start(reset_training_episode(env, cfg, rng))  # or the checkpoint's

        for step in run.steps():
            if step <= cfg.learning_starts:  # warm-up: uniform random actions
                action = rng.uniform(-1.0, 1.0, ACT_DIM)
            else:
                with torch.no_grad():
                    obs_t = torch.as_tensor(obs, dtype=torch.float32, device=device)
                    action = learner.actor.sample(obs_t)[0].cpu().double().numpy()
            next_obs, reward, terminated, truncated, _ = env.step(action)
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
    """How this chapter exports and measures an actor, for the run's evaluations."""
    envs = [QuadrupedEnv() for _ in range(cfg.final_eval_episodes)]

    def record(policy, seed: int, path: Path) -> dict:
        rollout = record_rollout(one_by_one(policy), seed, env=envs[0])
        save_rollout(rollout, path)
        return rollout

    return Measures(
        export=lambda actor, path, step, obs: export_onnx(actor, path, cfg, step, obs),
        evaluate=lambda policy, seeds: evaluate_held_out(policy, seeds, envs),
        record=record,
        baselines=baseline_summaries,
        env_dir=ENV_DIR,
    )


def header(cfg: Config) -> str:
    return (
        f"walk.py  seed {cfg.seed}  device {pick_device(cfg.device)}  threads "
        f"{torch.get_num_threads()}  total_steps {cfg.total_steps}  domain_rand "
        f"{cfg.domain_rand}  blind_velocity {cfg.blind_velocity}  eval "
        f"{cfg.eval_episodes} starts (final {cfg.final_eval_episodes}) from seed "
        f"{cfg.eval_seed}"
    )


def export_onnx(
    actor: Actor, path: Path, cfg: Config, step: int, check_obs: np.ndarray
) -> None:
    """The deterministic actor, its observation mask inside, as walk_actor.onnx."""
    mask = observation_mask(cfg)
    layers = [m for m in actor.net if isinstance(m, nn.Linear)]
    device = next(actor.parameters()).device
    mask_t = torch.tensor(mask, dtype=torch.float32, device=device)
    metadata = {
        "env_spec": json.dumps(env_spec()),
        "blind_velocity": json.dumps(cfg.blind_velocity),
        "producer": "zero2robot walk.py",
        "seed": str(cfg.seed),
        "total_steps": str(cfg.total_steps),
        "step": str(step),
    }
    export_actor(
        DeterministicMLP(layers, ACT_DIM, mask),
        path,
        metadata,
        check_obs,
        act=lambda x: actor.act(x.to(device) * mask_t),
    )


def file_hashes() -> dict[str, str]:
    """sha256 of walk.py and of its env's files, as its run records list them."""
    return code_hashes(Path(__file__), ENV_DIR, REPO)


def pick_device(name: str) -> torch.device:
    if name == "auto":
        cuda, mps = torch.cuda.is_available(), torch.backends.mps.is_available()
        name = "cuda" if cuda else "mps" if mps else "cpu"
    if name not in ("cpu", "cuda", "mps"):
        raise RunError(f"--device must be cpu, cuda, mps or auto, not {name!r}")
    available = {
        "cpu": True,
        "cuda": torch.cuda.is_available(),
        "mps": torch.backends.mps.is_available(),
    }
    if not available[name]:
        raise RunError(
            f"--device {name} is not available on this machine (try --device auto)"
        )
    return torch.device(name)


def set_threads(cfg: Config) -> int:
    """Threads for torch's intra-op pool, never more than the cores this process may
    use."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    cores = cores or os.cpu_count() or 1
    torch.set_num_threads(min(cfg.threads, cores) if cfg.threads else cores)
    return torch.get_num_threads()


def main(argv: list[str] | None = None) -> int:
    cfg = parse_config(argv)
    try:
        train(cfg)
    except RunError as e:
        raise SystemExit(f"walk.py: error: {e}") from None
    except Interrupted as e:
        print(f"\nwalk.py: {e}", file=sys.stderr)
        return 130
    except FloatingPointError as e:
        print(f"\nwalk.py: error: {e}", file=sys.stderr)
        return 1
    except OSError as e:  # a full disk, a folder made read-only mid-run
        where = f" {e.filename}" if e.filename else ""
        print(f"\nwalk.py: error: cannot write{where}: {e.strerror}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # Ctrl-C while the final artifacts are being made
        print(
            "\nwalk.py: interrupted while finishing: --out keeps its previous "
            "artifacts and the training is checkpointed; continue with the same flags "
            "plus --resume",
            file=sys.stderr,
        )
        return 130
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
