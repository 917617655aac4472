r"""walk.py: soft actor-critic teaches a from-scratch quadruped to walk.

Nobody scripts the gait. The env pays for five things (go forward, stay upright, hold
ride height, don't fall, don't thrash) and SAC, unchanged from the earlier chapter,
finds a way of moving that earns them. Every `--eval_every` steps the policy is exported
and measured on many held-out starts of the nominal body, and that moment is kept as a
snapshot the page can replay.

    python chapters/ch2.5_walk/walk.py --seed 0 --device cpu  # the reference run
    python chapters/ch2.5_walk/walk.py --seed 0 --device cpu --resume  # after Ctrl-C
    python chapters/ch2.5_walk/walk.py --hidden_dim 512 --total_steps 500000 \
        --device cuda

Writes into --out: walk_actor.onnx, hero_rollout.json, training_curve.csv,
training_evals.csv, train.log, run.json and snapshots/ (formats in docs/artifacts.md),
all swapped in together at the end; checkpoint.pt and .unfinished/ while a run is
unfinished.
"""

import argparse
import copy
import csv
import hashlib
import io
import json
import math
import os
import platform
import shutil
import signal
import sys
import time
import warnings
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(
    0, str(REPO)
)  # run as a plain script from a checkout, no install needed

from common.atomic import atomic_write_bytes, atomic_write_text  # noqa: E402
from common.envs.quadruped import QuadrupedEnv, env_spec  # noqa: E402
from common.envs.quadruped.baselines import baseline_summaries  # noqa: E402
from common.envs.quadruped.env import OBS  # noqa: E402
from common.envs.quadruped.evaluate import evaluate_many  # noqa: E402
from common.envs.quadruped.rollout import record_rollout, save_rollout  # noqa: E402
from common.formats import actor_onnx, run_record  # noqa: E402
from common.formats import rollout as rollout_format  # noqa: E402
from common.onnx_policy import one_by_one, onnx_policy  # noqa: E402
from common.run_output import Log, ProgressLine, cpu_ticks  # noqa: E402
from common.stats import aggregate, rank_of  # noqa: E402

WALKS_AT = 0.5
"""Metres: an evaluation whose mean forward distance is beyond this counts as
walking."""
TRAINING_SEEDS = (2**31, 2**32)
"""Training resets draw their seeds from here; held-out starts live below 2**31."""


def flag(default, help: str, valid=None):
    """A config field with its --help line and, optionally, its valid range as
    (predicate, "what it must be"): parse_config rejects anything else before any
    work."""
    return field(default=default, metadata={"help": help, "valid": valid})


AT_LEAST_1 = (lambda v: v >= 1, "at least 1")
POSITIVE = (lambda v: v > 0, "greater than 0")
UNIT = (lambda v: 0 < v <= 1, "in (0, 1]")


@dataclass
class Config:
    seed: int = flag(
        0, "seeds torch, the replay sampling, every training reset and the DR"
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
        (lambda v: v >= 0, "at least 0"),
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
        0.15,
        "torso mass factor is drawn uniformly from [1 - f, 1 + f]",
        (lambda v: 0 <= v < 1, "in [0, 1)"),
    )
    blind_velocity: bool = flag(
        False,
        "zero the torso-velocity observation entries for the policy and the critics",
    )
    threads: int = flag(
        2,
        "torch CPU threads, capped at the cores present (0: one per "
        "core). 2 measured fastest on a quiet 2-core machine (1.5x over 1); "
        "these 256-wide matmuls gain little from more",
        (lambda v: v >= 0, "at least 0"),
    )
    out: str = flag(
        "policies/ch2.5_walk",
        "folder for the artifacts (relative paths are relative to the repository)",
    )
    resume: bool = flag(False, "continue from --out's checkpoint.pt")
    fresh: bool = flag(
        False, "discard an unfinished run's checkpoint in --out and start over"
    )


class ConfigError(ValueError):
    """A flag is out of its range; the message names the flag and the range."""


def check_config(cfg: Config) -> None:
    for f in fields(cfg):
        valid = f.metadata["valid"]
        value = getattr(cfg, f.name)
        if valid is not None and not valid[0](value):
            raise ConfigError(f"--{f.name} must be {valid[1]} (got {value!r})")
    if cfg.learning_starts >= cfg.total_steps:
        raise ConfigError(
            f"--learning_starts ({cfg.learning_starts}) must be less than "
            f"--total_steps ({cfg.total_steps}), or no gradient step is taken"
        )
    if cfg.final_eval_episodes < cfg.eval_episodes:
        raise ConfigError(
            f"--final_eval_episodes ({cfg.final_eval_episodes}) must be at "
            f"least --eval_episodes ({cfg.eval_episodes})"
        )
    if cfg.resume and cfg.fresh:
        raise ConfigError("--resume and --fresh contradict each other: choose one")


def parse_config(argv: list[str] | None = None) -> Config:
    """argparse from the dataclass: each field's `help` is its --help line.

    Every flag answers to both spellings (--total_steps and --total-steps), and each
    boolean also has its --no- form (--no-domain-rand)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for f in fields(Config):
        names = sorted({f"--{f.name}", f"--{f.name.replace('_', '-')}"})
        if isinstance(f.default, bool):
            p.add_argument(
                *names,
                dest=f.name,
                action=argparse.BooleanOptionalAction,
                default=f.default,
                help=f.metadata["help"],
            )
        else:
            p.add_argument(
                *names,
                dest=f.name,
                type=type(f.default),
                default=f.default,
                help=f"{f.metadata['help']} (default {f.default})",
            )
    cfg = Config(**vars(p.parse_args(argv)))
    try:
        check_config(cfg)
    except ConfigError as e:
        p.error(str(e))  # one line naming the flag, exit status 2, before any work
    return cfg


# ANCHOR: model
LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0
HALF_LOG_2PI = 0.5 * math.log(2.0 * math.pi)


class Actor(nn.Module):
    """Squashed Gaussian: an MLP gives a mean and a log-std per action; tanh squashes
    the sample."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int, obs_mask: torch.Tensor):
        super().__init__()
        self.register_buffer("obs_mask", obs_mask)  # ones, or zeros where it is blind
        self.trunk = nn.Sequential(
            nn.Linear(obs_dim, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU()
        )
        self.head = nn.Linear(hidden, 2 * act_dim)  # mean and log-std from one matmul
        self.act_dim = act_dim

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        mean, log_std = self.head(self.trunk(obs * self.obs_mask)).chunk(2, dim=-1)
        return mean, log_std.clamp(LOG_STD_MIN, LOG_STD_MAX)

    def sample(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """A reparameterised sample and its log-probability, with tanh's change of
        variables: log pi(a) = log N(u; mean, std) - sum log(1 - tanh(u)^2)."""
        action, log_prob, _ = self.sample_taped(obs)
        return action, log_prob

    def sample_taped(self, obs: torch.Tensor):
        """sample(), keeping the intermediate values its backward reads."""
        x = obs * self.obs_mask
        h1 = linear_relu(x, self.trunk[0])
        h2 = linear_relu(h1, self.trunk[2])
        mean, raw_log_std = F.linear(h2, self.head.weight, self.head.bias).chunk(2, -1)
        log_std = raw_log_std.clamp(LOG_STD_MIN, LOG_STD_MAX)
        in_range = log_std == raw_log_std  # where the clamp lets the gradient through
        eps = torch.randn_like(mean)
        noise = log_std.exp() * eps  # std * eps
        action = torch.tanh(mean + noise)
        slope = 1.0 - action.square()  # tanh'(u)
        slope_eps = slope + 1e-6
        # log N(u; mean, std) = -eps^2 / 2 - log_std - log(2 pi) / 2, less log tanh'(u)
        gaussian = torch.addcmul(-HALF_LOG_2PI - log_std, eps, eps, value=-0.5)
        log_prob = gaussian - slope_eps.log()
        tape = (x, h1, h2, in_range, noise, action, slope, slope_eps)
        return action, log_prob.sum(dim=-1, keepdim=True), tape

    def backward(self, tape, d_action: torch.Tensor, d_log_prob) -> None:
        """Set each parameter's .grad for a loss whose gradient is `d_action` [batch,
        act] through the action and `d_log_prob` (the same for every sample) through
        log pi. The chain rule, written out: the reverse of sample_taped."""
        x, h1, h2, in_range, noise, action, slope, slope_eps = tape
        # d log pi / d a = 2a / (1 - a^2 + 1e-6); a = tanh(u), u = mean + std * eps
        d_u = torch.addcdiv(d_action, action * (2.0 * d_log_prob), slope_eps)
        d_u.mul_(slope)
        # d u / d log_std = std * eps, and log pi has -log_std
        d_log_std = (d_u * noise - d_log_prob).mul_(in_range)
        d_out = torch.cat([d_u, d_log_std], dim=-1)
        head, middle, first = self.head, self.trunk[2], self.trunk[0]
        # each bias's gradient as ones^T d_y, as in TwinQ.backward
        ones = d_out.new_ones(d_out.shape[0])
        head.weight.grad, head.bias.grad = d_out.t() @ h2, ones @ d_out
        d_h2 = relu_backward(d_out @ head.weight, h2)
        middle.weight.grad, middle.bias.grad = d_h2.t() @ h1, ones @ d_h2
        d_h1 = relu_backward(d_h2 @ middle.weight, h1)
        # x^T d_h1 is a wide product, faster than the narrow d_h1^T x; .t() lays it out
        first.weight.grad = (x.t() @ d_h1).t().contiguous()
        first.bias.grad = ones @ d_h1

    def act(self, obs: torch.Tensor) -> torch.Tensor:
        """The deterministic policy used for evaluation and export: tanh of the mean."""
        return torch.tanh(self(obs)[0])


class TwinQ(nn.Module):
    """Two Q-networks as one: weights stacked on a leading axis of 2, one batched matmul
    per layer. The first layer's bias is the last row of its weight, the weight of an
    input that is always 1: its matmul adds the bias, and its weight gradient sums the
    bias's, so neither costs a pass of its own over the [2, batch, hidden]
    activations."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int):
        super().__init__()
        sizes = [obs_dim + act_dim, hidden, hidden, 1]
        self.weights = nn.ParameterList()
        for layer, (fan_in, fan_out) in enumerate(zip(sizes, sizes[1:])):
            bound = 1.0 / math.sqrt(fan_in)  # nn.Linear's default initialisation
            w, b = (
                torch.empty(shape).uniform_(-bound, bound)
                for shape in ((2, fan_in, fan_out), (2, 1, fan_out))
            )
            tensors = [torch.cat([w, b], 1)] if layer == 0 else [w, b]
            self.weights.extend(nn.Parameter(t) for t in tensors)

    def tensors(self) -> list[torch.Tensor]:
        """w1 (its last row the bias b1), w2, b2, w3, b3, read from the ParameterList's
        own dict: iterating the list calls Module.__getattr__ per entry, as slow as a
        small kernel."""
        return list(self.weights._parameters.values())

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """Q1 and Q2 of each (obs, action), shape [2, batch, 1]."""
        return self.taped(obs, action)[0]

    def taped(self, obs: torch.Tensor, action: torch.Tensor):
        """forward(), keeping the intermediate values its backward reads."""
        w1, w2, b2, w3, b3 = self.tensors()
        constant = obs.new_ones(obs.shape[0], 1)  # the input that w1's bias row weighs
        x = torch.cat([obs, action, constant], dim=-1).expand(2, -1, -1)
        h1 = torch.bmm(x, w1).relu_()
        # bias added in place: baddbmm would first copy it across the whole batch
        h2 = torch.bmm(h1, w2).add_(b2).relu_()
        return torch.bmm(h2, w3).add_(b3), (x, h1, h2)

    def backward(self, tape, d_q: torch.Tensor) -> None:
        """Set each weight's .grad for a loss whose gradient is `d_q` [2, batch, 1]."""
        x, h1, h2 = tape
        w1, w2, b2, w3, b3 = self.tensors()
        # the outer product d_q w3^T, masked: the mask first, the scale in place
        d_h2 = relu_backward(w3.transpose(1, 2), h2).mul_(d_q)
        d_h1 = relu_backward(torch.bmm(d_h2, w2.transpose(1, 2)), h1)
        # a bias's gradient sums d_y over the batch: ones^T d_y, a matmul that runs on
        # every thread, where sum() would run on one
        ones = d_q.new_ones(2, 1, d_q.shape[1])
        grads = [
            torch.bmm(x.transpose(1, 2), d_h1),  # b1's row included
            torch.bmm(h1.transpose(1, 2), d_h2),
            torch.bmm(ones, d_h2),
            # one output: d_q^T h2 is a row times a matrix, laid out as h2^T d_q
            torch.bmm(d_q.transpose(1, 2), h2).view_as(w3),
            torch.bmm(ones, d_q),
        ]
        for w, g in zip(self.tensors(), grads):
            w.grad = g

    def action_gradient_of_min(
        self, tape, q: torch.Tensor, scale: float, act_dim: int
    ) -> torch.Tensor:
        """d/d action [batch, act] of scale * min(Q1, Q2) per sample. Each sample's
        gradient flows through its smaller Q alone (Q1 on a tie), so each critic
        backpropagates only its own rows: about half the work of running both on all
        of them. The critics' weights get no gradient.

        With the rows sorted so that Q1's come first, Q1 takes the first m rows and
        Q2 the last m, m the larger of the two counts: one batched matmul serves both
        critics, and the few rows between the counts are computed by both and kept
        from their own critic."""
        x, h1, h2 = tape
        w1, w2, b2, w3, b3 = self.tensors()
        n = x.shape[1]
        q1_smaller = (q[0] <= q[1]).view(-1)
        q1_rows = q1_smaller.nonzero().view(-1)
        order = torch.cat([q1_rows, q1_smaller.logical_not().nonzero().view(-1)])
        k = len(q1_rows)
        m = max(k, n - k)
        rows = torch.cat([order[:m], order[n - m :] + n])  # in [Q1's rows; Q2's rows]

        def own_rows(t: torch.Tensor) -> torch.Tensor:
            return t.view(2 * n, -1).index_select(0, rows).view(2, m, -1)

        d_h2 = relu_backward((scale * w3).transpose(1, 2), own_rows(h2))
        d_h1 = relu_backward(torch.bmm(d_h2, w2.transpose(1, 2)), own_rows(h1))
        w1_action = w1[:, -1 - act_dim : -1]  # the rows that weigh the action
        d_x = torch.bmm(d_h1, w1_action.transpose(1, 2))  # [2, m, act]
        kept = torch.cat([d_x[0, :k], d_x[1, m - (n - k) :]])  # order's rows, in order
        return torch.empty_like(kept).index_copy_(0, order, kept)


def linear_relu(x: torch.Tensor, layer: nn.Linear) -> torch.Tensor:
    """relu(layer(x)) with the bias added in place (F.linear would first copy it
    across the whole batch)."""
    return (x @ layer.weight.t()).add_(layer.bias).relu_()


def relu_backward(d_out: torch.Tensor, out: torch.Tensor) -> torch.Tensor:
    """The gradient through out = relu(z): it passes where out > 0."""
    return torch.ops.aten.threshold_backward(d_out, out, 0.0)


class LeanAdam:
    """torch.optim.Adam(fused=True), stepped without its per-call bookkeeping.

    Adam.step regroups its tensors by device and dtype, re-checks its options, and runs
    inside a profiler record and a walk over step hooks on every call, which at these
    sizes costs about as much as the fused kernel itself (benchmarks/bench_train.py
    times the update). Once the first step has made the state, this calls that same
    kernel directly: the arithmetic, to the bit, is Adam's. The parameters of a group
    always step together, so they share one step counter, and counting a step is one
    add. It holds the Adam it steps rather than being one, so that none of Optimizer's
    wrapping reaches this step(); its state and checkpoints are that Adam's."""

    def __init__(self, params, lr: float, fused: bool):
        self.adam = torch.optim.Adam(params, lr=lr, fused=fused)

    def state_dict(self) -> dict:
        return self.adam.state_dict()

    def load_state_dict(self, state: dict) -> None:
        self.adam.load_state_dict(state)

    @torch.no_grad()
    def step(self) -> None:
        adam = self.adam
        groups = [
            [p for p in group["params"] if p.grad is not None]
            for group in adam.param_groups
        ]
        states = [[adam.state.get(p) for p in params] for params in groups]
        if not adam.defaults["fused"] or not all(map(self.share_step, states)):
            adam.step()  # unfused (mps), the first step, or counts that differ
            return
        for group, params, group_states in zip(adam.param_groups, groups, states):
            step = group_states[0]["step"]
            step.add_(1)
            beta1, beta2 = group["betas"]
            torch._fused_adam_(
                params,
                [p.grad for p in params],
                [s["exp_avg"] for s in group_states],
                [s["exp_avg_sq"] for s in group_states],
                [],
                [step] * len(params),
                amsgrad=False,
                lr=group["lr"],
                beta1=beta1,
                beta2=beta2,
                weight_decay=group["weight_decay"],
                eps=group["eps"],
                maximize=False,
            )

    @staticmethod
    def share_step(states: list) -> bool:
        """Point a group's states at one step counter where their counts agree (after
        Adam's first step, or a checkpoint's load, each has its own); False where a
        state is missing or the counts differ."""
        if not states or any(s is None or "step" not in s for s in states):
            return False
        step = states[0]["step"]
        if any(
            s["step"] is not step and not torch.equal(s["step"], step) for s in states
        ):
            return False
        for s in states:
            s["step"] = step
        return True


@dataclass
class Learner:
    """Everything SAC learns: the actor, the twin critics and their slow-moving targets,
    the temperature, and their optimizers."""

    actor: Actor
    critic: TwinQ
    critic_target: TwinQ
    log_alpha: torch.Tensor
    critic_opt: LeanAdam
    actor_opt: LeanAdam
    """Steps the actor and, with --autotune, log_alpha, in one step."""
    target_entropy: float
    autotune: bool


def build_learner(cfg: Config, obs_mask: torch.Tensor, device: torch.device) -> Learner:
    obs_dim, act_dim = QuadrupedEnv.OBS_DIM, QuadrupedEnv.ACT_DIM
    actor = Actor(obs_dim, act_dim, cfg.hidden_dim, obs_mask).to(device)
    critic = TwinQ(obs_dim, act_dim, cfg.hidden_dim).to(device)
    critic_target = copy.deepcopy(critic).requires_grad_(False)
    log_alpha = torch.tensor(
        math.log(cfg.alpha), device=device, requires_grad=cfg.autotune
    )
    adam = {"lr": cfg.lr, "fused": device.type in ("cpu", "cuda")}
    actor_params = list(actor.parameters()) + ([log_alpha] if cfg.autotune else [])
    return Learner(
        actor=actor,
        critic=critic,
        critic_target=critic_target,
        log_alpha=log_alpha,
        critic_opt=LeanAdam(critic.parameters(), **adam),
        actor_opt=LeanAdam(actor_params, **adam),
        target_entropy=-float(act_dim),
        autotune=cfg.autotune,
    )


# ANCHOR_END: model


# ANCHOR: replay
class ReplayBuffer:
    """A ring of transitions in one float32 table, so a batch is a single row gather.

    It stores `terminated`, not `done`: a fall ends the future (no bootstrap), while the
    500-step time limit is not part of the task, so a truncated episode still
    bootstraps."""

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

    def sample(self, batch_size: int) -> list[torch.Tensor]:
        idx = torch.randint(0, self.size, (batch_size,), generator=self.generator)
        batch = self.rows.index_select(0, idx).to(self.device, non_blocking=True)
        return list(batch.tensor_split(self.cols[1:-1].tolist(), dim=1))


# ANCHOR_END: replay


# ANCHOR: update
@torch.no_grad()  # the backward is written out, so autograd records nothing
def sac_update(
    learner: Learner, batch: list[torch.Tensor], gamma: float, tau: float
) -> torch.Tensor:
    """One SAC gradient step: critics, then actor and temperature, then the targets."""
    actor, critic = learner.actor, learner.critic
    obs, action, reward, next_obs, terminated = batch
    alpha, n = learner.log_alpha.exp(), obs.shape[0]

    # One actor pass draws both the next action, for the critics' target, and the new
    # action, for the actor's loss: the actor does not change before its own step.
    actions, log_probs, actor_tape = actor.sample_taped(torch.cat([next_obs, obs]))
    next_action, new_action = actions.split(n)
    next_log_prob, log_prob = log_probs.split(n)

    # Critics regress onto r + gamma * (1 - terminated) * (min target Q - alpha log pi)
    # at the next state, with the next action drawn from the current policy.
    next_q = learner.critic_target(next_obs, next_action).amin(dim=0)
    next_value = next_q - alpha * next_log_prob
    target = torch.addcmul(reward, 1.0 - terminated, next_value, value=gamma)
    # The mean squared error of Q1 plus that of Q2: dL/dQ = 2 (Q - target) / n.
    q, tape = critic.taped(obs, action)
    error = q - target
    q_loss = error.flatten().dot(error.flatten()) / n  # sum of squares / n: both MSEs
    critic.backward(tape, error * (2.0 / n))
    learner.critic_opt.step()

    # The actor maximises min Q - alpha log pi through the freshly updated critics:
    # L = mean(alpha log pi - min(Q1, Q2)), so dL/d min Q is -1/n and dL/d log pi is
    # alpha/n, on the second half of the actor's pass (its rows at obs).
    q_new, tape = critic.taped(obs, new_action)
    d_action = critic.action_gradient_of_min(tape, q_new, -1.0 / n, actor.act_dim)
    actor.backward([t[n:] for t in actor_tape], d_action, alpha / n)
    if learner.autotune:  # L_alpha = -mean(alpha (log pi + target entropy)): raise
        # alpha when the entropy is below its target, lower it when above
        entropy_gap = log_prob + learner.target_entropy
        learner.log_alpha.grad = -(alpha * entropy_gap).mean()
    learner.actor_opt.step()

    # Targets trail the critics: theta_targ <- theta_targ + tau * (theta - theta_targ).
    torch._foreach_lerp_(learner.critic_target.tensors(), critic.tensors(), tau)
    return q_loss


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
    mask = np.ones(QuadrupedEnv.OBS_DIM)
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


def held_out_seeds(cfg: Config, episodes: int) -> list[int]:
    """The fixed starts every evaluation uses; the first one is the hero's."""
    return [cfg.eval_seed + i for i in range(episodes)]


def evaluate_held_out(policy, seeds: list[int], envs: list[QuadrupedEnv]) -> list[dict]:
    """The starts in lockstep on the nominal body (one batched actor call per control
    step), so every point of the curve measures the same task. The exported actor
    carries the observation mask inside it, so it is fed the raw observation."""
    for env in envs:
        env.set_torso_mass_scale(1.0)
    return [s.summary() for s in evaluate_many(policy, seeds, envs)]


# ANCHOR_END: env


# -- the exported actor ----------------------------------------------------------------
ONNX_NAME, ROLLOUT_NAME = actor_onnx.FILE, rollout_format.FILE


class DeterministicActor(nn.Module):
    """What gets exported: tanh of the mean, float32 weights and float32 in and out,
    float64 inside. Python's onnxruntime and the browser's then agree to ~1e-16 instead
    of ~1e-7, so the page's live rollout can follow the recorded one step for step: a
    walking policy amplifies a 1e-7 difference in its actions to centimetres."""

    def __init__(self, actor: Actor):
        super().__init__()
        act_dim = actor.head.out_features // 2
        trunk, head = actor.trunk, actor.head
        tensors = {  # float32 copies, on the CPU; the head's log-std half is not needed
            "obs_mask": actor.obs_mask,
            "w1": trunk[0].weight,
            "b1": trunk[0].bias,
            "w2": trunk[2].weight,
            "b2": trunk[2].bias,
            "w_mean": head.weight[:act_dim],
            "b_mean": head.bias[:act_dim],
        }
        for name, t in tensors.items():
            self.register_buffer(name, t.detach().cpu().float().clone())

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        x = obs.double() * self.obs_mask.double()
        x = torch.relu(F.linear(x, self.w1.double(), self.b1.double()))
        x = torch.relu(F.linear(x, self.w2.double(), self.b2.double()))
        return torch.tanh(
            F.linear(x, self.w_mean.double(), self.b_mean.double())
        ).float()


def export_onnx(
    actor: Actor, path: Path, cfg: Config, step: int, check_obs: np.ndarray
) -> None:
    """Export the deterministic actor with embedded weights; fail loudly (and write
    nothing) if onnxruntime disagrees with the torch actor as trained."""
    import onnx
    import onnxruntime as ort

    module = DeterministicActor(actor)
    buf = io.BytesIO()
    with warnings.catch_warnings():  # the TorchScript exporter is deprecated, but it is
        warnings.simplefilter("ignore")  # the one that writes the plain opset-17 graph
        torch.onnx.export(
            module,
            (torch.zeros(1, check_obs.shape[1]),),
            buf,
            input_names=["obs"],
            output_names=["action"],
            dynamic_axes={"obs": {0: "batch"}, "action": {0: "batch"}},
            opset_version=17,
            do_constant_folding=False,  # weights stay float32, cast to float64 inside
            dynamo=False,
        )
    model = onnx.load_from_string(buf.getvalue())
    meta = {
        "env_spec": json.dumps(env_spec()),
        "blind_velocity": json.dumps(cfg.blind_velocity),
        "obs_mask": json.dumps(module.obs_mask.tolist()),
        "producer": "zero2robot walk.py",
        "seed": str(cfg.seed),
        "total_steps": str(cfg.total_steps),
        "step": str(step),
    }
    for k, v in meta.items():
        model.metadata_props.add(key=k, value=v)
    onnx.checker.check_model(model)
    data = model.SerializeToString()
    session = ort.InferenceSession(data, providers=["CPUExecutionProvider"])
    x = check_obs.astype(np.float32)
    got = session.run(None, {"obs": x})[0]
    with torch.inference_mode():
        want = copy.deepcopy(actor).cpu().act(torch.from_numpy(x)).numpy()
    err = float(np.max(np.abs(got - want)))
    if not err <= 1e-5:
        raise RuntimeError(
            f"ONNX export disagrees with the torch actor: max |diff| "
            f"{err:.3g} > 1e-5 on {len(x)} observations; {path} not written"
        )
    atomic_write_bytes(path, data)


# -- what the run keeps ----------------------------------------------------------------
@dataclass
class RunState:
    """The loop's bookkeeping: all of it goes into the checkpoint, so a resumed run ends
    with the same artifacts (and the same whole log) as one that was never stopped."""

    command: str
    step: int = 0
    elapsed: float = 0.0
    steal_ticks: int = 0
    total_ticks: int = 0
    curve: list[dict] = field(default_factory=list)
    evals: list[dict] = field(default_factory=list)
    snapshots: list[dict] = field(default_factory=list)
    log: list[str] = field(default_factory=list)
    emergence: int | None = None


EVAL_FIELDS = run_record.EVALS_COLUMNS


def curve_row(step: int, agg: dict, hero: dict) -> dict:
    d, r = agg["forward_distance"], agg["episode_return"]
    return {
        "step": step,
        "episodes": agg["episodes"],
        "forward_distance_mean": d["mean"],
        "forward_distance_sd": d["sd"],
        "forward_distance_iqm": d["iqm"],
        "forward_distance_iqm_low": d["iqm_low"],
        "forward_distance_iqm_high": d["iqm_high"],
        "episode_return_mean": r["mean"],
        "episode_return_sd": r["sd"],
        "stays_up_frac": agg["stays_up_frac"],
        "length_mean": agg["length_mean"],
        "hero_forward_distance": hero["forward_distance"],
        "hero_length": hero["length"],
        "hero_terminated": hero["terminated"],
    }


def eval_line(step: int, total: int, agg: dict) -> str:
    """One evaluation's line: mean ± sd of the distance, its IQM interval, how many
    starts stayed up, and the mean return."""
    d = agg["forward_distance"]
    return (
        f"step {step:>6}/{total}  fwd_dist {d['mean']:+.3f} ± {d['sd']:.3f}m "
        f"(IQM {d['iqm']:+.3f} [{d['iqm_low']:+.3f}, {d['iqm_high']:+.3f}])  "
        f"stays up {agg['stays_up']}/{agg['episodes']}  "
        f"return {agg['episode_return']['mean']:6.1f}"
    )


def measure_policy(
    onnx_path: Path, rollout_path: Path, seeds: list[int], envs: list[QuadrupedEnv]
) -> tuple[dict, dict]:
    """Evaluate an exported actor on the held-out starts and record its hero episode
    (the first start) with the same file, one observation at a time, as the page
    replays it. Returns (Aggregate, the hero's summary)."""
    policy = onnx_policy(onnx_path)
    summaries = evaluate_held_out(policy, seeds, envs)
    hero = record_rollout(one_by_one(policy), seeds[0], env=envs[0])
    if (
        hero["summary"] != summaries[0]
    ):  # a batch of 1 and of K must give the same episode
        raise RuntimeError(
            f"{onnx_path}: the hero start's episode differs between the "
            f"batched evaluation and the recording"
        )
    save_rollout(hero, rollout_path)
    return aggregate(summaries), hero["summary"]


def evaluate_and_snapshot(
    learner: Learner,
    cfg: Config,
    step: int,
    buffer: ReplayBuffer,
    envs: list[QuadrupedEnv],
    stage: Path,
    state: RunState,
) -> dict:
    """Export the current actor as this step's snapshot and measure it on the curve's
    held-out starts; record the point in the curve."""
    snapshot = run_record.snapshot_dir(step)
    folder = stage / snapshot
    folder.mkdir(parents=True, exist_ok=True)
    export_onnx(
        learner.actor, folder / ONNX_NAME, cfg, step, check_observations(buffer)
    )
    seeds = held_out_seeds(cfg, cfg.eval_episodes)
    agg, hero = measure_policy(folder / ONNX_NAME, folder / ROLLOUT_NAME, seeds, envs)
    record_evaluation(state, step, agg, hero)
    state.snapshots.append(
        {
            "step": step,
            "onnx": f"{snapshot}/{ONNX_NAME}",
            "rollout": f"{snapshot}/{ROLLOUT_NAME}",
            "sha256": {
                "onnx": sha256_of(folder / ONNX_NAME),
                "rollout": sha256_of(folder / ROLLOUT_NAME),
            },
        }
    )
    return agg


def record_evaluation(state: RunState, step: int, agg: dict, hero: dict) -> None:
    state.curve.append(curve_row(step, agg, hero))
    state.evals.extend(
        {
            "step": step,
            "start": i,
            **{k: s[k] for k in EVAL_FIELDS[3:]},
            "seed": s["seed"],
        }
        for i, s in enumerate(agg["per_start"])
    )
    if state.emergence is None and agg["forward_distance"]["mean"] > WALKS_AT:
        state.emergence = step


def check_observations(buffer: ReplayBuffer) -> np.ndarray:
    """Up to 300 stored observations, spread over the buffer, to check an export on."""
    rows = np.linspace(0, buffer.size - 1, min(buffer.size, 300)).astype(int)
    return buffer.table[rows, buffer.cols[0] : buffer.cols[1]]


def sha256_of(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def file_hashes() -> dict[str, str]:
    """sha256 of walk.py and of every file of the env, keyed by repository-relative
    path."""
    env_dir = REPO / "common" / "envs" / "quadruped"
    files = [Path(__file__).resolve()] + sorted(
        p for p in env_dir.iterdir() if p.suffix in (".py", ".xml")
    )
    return {p.relative_to(REPO).as_posix(): sha256_of(p) for p in files}


def versions() -> dict[str, str]:
    import mujoco
    import onnx
    import onnxruntime
    import scipy

    return {
        "python": platform.python_version(),
        "torch": torch.__version__,
        "mujoco": mujoco.__version__,
        "onnx": onnx.__version__,
        "onnxruntime": onnxruntime.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
    }


def pick_device(name: str) -> torch.device:
    if name == "auto":
        name = (
            "cuda"
            if torch.cuda.is_available()
            else "mps"
            if torch.backends.mps.is_available()
            else "cpu"
        )
    if name not in ("cpu", "cuda", "mps"):
        raise SystemExit(
            f"walk.py: error: --device must be cpu, cuda, mps or auto, not {name!r}"
        )
    available = {
        "cpu": True,
        "cuda": torch.cuda.is_available(),
        "mps": torch.backends.mps.is_available(),
    }
    if not available[name]:
        raise SystemExit(
            f"walk.py: error: --device {name} is not available on this "
            f"machine (try --device auto)"
        )
    return torch.device(name)


def set_threads(cfg: Config) -> int:
    """Threads for torch's intra-op pool, never more than the cores this process may
    use."""
    cores = (
        len(os.sched_getaffinity(0))
        if hasattr(os, "sched_getaffinity")
        else os.cpu_count() or 1
    )
    torch.set_num_threads(min(cfg.threads, cores) if cfg.threads else cores)
    return torch.get_num_threads()


class Interrupted(Exception):
    """Ctrl-C or SIGTERM arrived; the loop stops at the next step boundary and
    checkpoints."""


# ANCHOR: train
def train(cfg: Config) -> dict:
    out = Path(cfg.out) if Path(cfg.out).is_absolute() else REPO / cfg.out
    run = prepare_out(out, cfg)
    device = pick_device(cfg.device)
    threads = set_threads(cfg)
    torch.manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)

    obs_mask = observation_mask(cfg)
    env = AgentView(QuadrupedEnv(), obs_mask)
    eval_envs = [QuadrupedEnv() for _ in range(cfg.final_eval_episodes)]
    learner = build_learner(
        cfg, torch.tensor(obs_mask, dtype=torch.float32, device=device), device
    )
    obs_dim, act_dim = QuadrupedEnv.OBS_DIM, QuadrupedEnv.ACT_DIM
    buffer = ReplayBuffer(
        min(cfg.buffer_size, cfg.total_steps), obs_dim, act_dim, device, cfg.seed
    )
    state = RunState(command=command_line())
    obs = reset_training_episode(env, cfg, rng)
    if cfg.resume:
        obs, state = load_checkpoint(run.checkpoint, cfg, learner, buffer, env, rng)
    log = Log(state.log)
    if cfg.resume:
        log(f"resumed from {shown(run.checkpoint)} at step {state.step}")
    else:
        log(
            f"walk.py  seed {cfg.seed}  device {device}  threads {threads}  "
            f"total_steps {cfg.total_steps}  domain_rand {cfg.domain_rand}  "
            f"blind_velocity {cfg.blind_velocity}  eval {cfg.eval_episodes} starts "
            f"(final {cfg.final_eval_episodes}) from seed {cfg.eval_seed}"
        )

    stop = {"signal": None}

    def on_signal(signum, frame):
        stop["signal"] = signum

    old_handlers = {
        s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)
    }

    def checkpoint(step: int) -> None:
        ticks = cpu_ticks()
        if ticks and run_ticks[0]:
            state.steal_ticks += ticks[0] - run_ticks[0][0]
            state.total_ticks += ticks[1] - run_ticks[0][1]
        run_ticks[0] = ticks
        state.step, state.elapsed = step, time.perf_counter() - t_start
        save_checkpoint(run.checkpoint, cfg, learner, buffer, env, rng, state, obs)

    progress = ProgressLine(cfg.total_steps, start_step=state.step)
    t_start = time.perf_counter() - state.elapsed
    run_ticks = [cpu_ticks()]
    try:
        for step in range(state.step + 1, cfg.total_steps + 1):
            if step <= cfg.learning_starts:
                action = rng.uniform(
                    -1.0, 1.0, act_dim
                )  # warm-up: uniform random actions
            else:
                with torch.no_grad():
                    a, _ = learner.actor.sample(
                        torch.as_tensor(obs, dtype=torch.float32, device=device)
                    )
                action = a.cpu().numpy().astype(np.float64)
            next_obs, reward, terminated, truncated, info = env.step(action)
            buffer.add(obs, action, reward, next_obs, terminated)
            if terminated or truncated:
                obs = reset_training_episode(env, cfg, rng)
            else:
                obs = next_obs

            if step > cfg.learning_starts:
                q_loss = sac_update(
                    learner, buffer.sample(cfg.batch_size), cfg.gamma, cfg.tau
                )
                if not torch.isfinite(q_loss):
                    raise FloatingPointError(
                        f"critic loss is {q_loss.item()} at step {step}; stopping. "
                        "The last good checkpoint (from the last eval) is kept at "
                        f"{run.checkpoint}"
                    )

            if step % cfg.eval_every == 0 and step < cfg.total_steps:
                agg = evaluate_and_snapshot(
                    learner, cfg, step, buffer, eval_envs, run.stage, state
                )
                log(eval_line(step, cfg.total_steps, agg), progress)
                checkpoint(step)
            progress.update(step)
            if stop["signal"] is not None:
                checkpoint(step)
                progress.clear()
                raise Interrupted(
                    f"interrupted at step {step}/{cfg.total_steps}: checkpoint "
                    f"written to {shown(run.checkpoint)}; continue with the same "
                    "flags plus --resume"
                )
        progress.clear()
        checkpoint(
            cfg.total_steps
        )  # an interrupted finish resumes straight into finish
    finally:
        for s, h in old_handlers.items():
            signal.signal(s, h)
    return finish(cfg, learner, buffer, eval_envs, state, log, run, threads, device)


# ANCHOR_END: train


@dataclass
class RunFolder:
    out: Path
    checkpoint: Path
    stage: Path
    """Where snapshots and the final artifacts are written, until all of them exist and
    are swapped into `out` together."""


def prepare_out(out: Path, cfg: Config) -> RunFolder:
    """Fail before any training if --out cannot take the run: not writable, or holding
    an unfinished run that a fresh start would silently destroy."""
    run = RunFolder(
        out=out, checkpoint=out / "checkpoint.pt", stage=out / ".unfinished"
    )
    try:
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / ".write-probe", "")
        (out / ".write-probe").unlink()
    except OSError as e:
        raise SystemExit(
            f"walk.py: error: --out {shown(out)} is not writable: {e.strerror or e}"
        ) from None
    if cfg.resume:
        if not run.checkpoint.exists():
            raise SystemExit(
                f"walk.py: error: --resume, but there is no checkpoint at "
                f"{shown(run.checkpoint)}"
            )
        return run
    if run.checkpoint.exists() and not cfg.fresh:
        raise SystemExit(
            f"walk.py: error: {shown(run.checkpoint)} holds an unfinished run; "
            f"continue it with the same flags plus --resume, or discard it with --fresh"
        )
    run.checkpoint.unlink(missing_ok=True)
    shutil.rmtree(run.stage, ignore_errors=True)
    run.stage.mkdir()
    return run


def shown(path: Path) -> str:
    return str(path.relative_to(REPO) if path.is_relative_to(REPO) else path)


def command_line() -> str:
    return " ".join(["python", "chapters/ch2.5_walk/walk.py", *sys.argv[1:]])


def finish(
    cfg: Config,
    learner: Learner,
    buffer: ReplayBuffer,
    envs: list[QuadrupedEnv],
    state: RunState,
    log: Log,
    run: RunFolder,
    threads: int,
    device: torch.device,
) -> dict:
    """The final evaluation by the exported file itself, the baselines on the same
    starts, then every artifact written into the stage and swapped in as one set."""
    stage, t_finish, ticks = run.stage, time.perf_counter(), cpu_ticks()
    seeds = held_out_seeds(cfg, cfg.final_eval_episodes)
    export_onnx(
        learner.actor,
        stage / ONNX_NAME,
        cfg,
        cfg.total_steps,
        check_observations(buffer),
    )
    final, hero = measure_policy(stage / ONNX_NAME, stage / ROLLOUT_NAME, seeds, envs)
    record_evaluation(state, cfg.total_steps, final, hero)
    log(eval_line(cfg.total_steps, cfg.total_steps, final) + f"  (final: {ONNX_NAME})")
    distances = [s["forward_distance"] for s in final["per_start"]]
    rank = rank_of(hero["forward_distance"], distances)
    log(
        f"hero (the first held-out start, seed {seeds[0]}): fwd_dist "
        f"{hero['forward_distance']:+.3f}m, {rank} of {len(seeds)} by distance"
    )

    baselines = {name: aggregate(s) for name, s in baseline_summaries(seeds).items()}
    log(f"baselines on the same {len(seeds)} held-out starts, by the same evaluate():")
    for name, agg in {**baselines, "learned": final}.items():
        d = agg["forward_distance"]
        log(
            f"  {name:<8} fwd_dist {d['mean']:+.3f} ± {d['sd']:.3f}m  return "
            f"{agg['episode_return']['mean']:6.1f}  stays up {agg['stays_up']}/"
            f"{agg['episodes']}"
        )
    log(
        "gait emergence: "
        + (
            f"walks (mean fwd > {WALKS_AT}m) at {state.emergence} env steps"
            if state.emergence
            else f"does not walk (mean fwd > {WALKS_AT}m) within "
            f"{cfg.total_steps} env steps"
        )
    )
    wall = state.elapsed + time.perf_counter() - t_finish
    end_ticks = cpu_ticks()
    if ticks and end_ticks:
        state.steal_ticks += end_ticks[0] - ticks[0]
        state.total_ticks += end_ticks[1] - ticks[1]
    steal = state.steal_ticks / state.total_ticks if state.total_ticks else None
    log(
        f"wall clock: {wall / 60:.1f} min ({cfg.total_steps / wall:.0f} env steps/s)"
        + (f", CPU steal {steal:.1%}" if steal is not None else "")
    )

    write_csv(stage / run_record.CURVE_FILE, run_record.CURVE_COLUMNS, state.curve)
    write_csv(stage / run_record.EVALS_FILE, EVAL_FIELDS, state.evals)
    atomic_write_text(stage / run_record.LOG_FILE, "\n".join(log.lines) + "\n")
    record = {
        "format": run_record.FORMAT,
        "command": state.command,
        "args": asdict(
            replace(cfg, resume=False, fresh=False)
        ),  # the run, not its resumes
        "seed": cfg.seed,
        "versions": versions(),
        "machine": {
            "platform": platform.platform(),
            "processor": platform.processor() or platform.machine(),
            "cpu_count": os.cpu_count(),
            "torch_threads": threads,
            "device": str(device),
            "cpu_steal_frac": steal,
        },
        "wall_clock_s": round(wall, 2),
        "total_steps": cfg.total_steps,
        "gait_emergence_step": state.emergence,
        "evaluation": {
            "eval_seed": cfg.eval_seed,
            "curve_episodes": cfg.eval_episodes,
            "final_episodes": cfg.final_eval_episodes,
            "hero_seed": seeds[0],
            "hero_rule": "the first held-out start, fixed before training",
        },
        "final": final,
        "hero": {
            "seed": seeds[0],
            "rank_by_distance": rank,
            "of": len(seeds),
            "summary": hero,
        },
        "baselines": baselines,
        "snapshots": state.snapshots,
        "artifact_sha256": {
            name: sha256_of(stage / name) for name in run_record.HASHED_ARTIFACTS
        },
        "sha256": file_hashes(),
    }
    atomic_write_text(stage / run_record.FILE, json.dumps(record, indent=2) + "\n")
    swap_in(run)
    return record


def write_csv(path: Path, columns: list[str], rows: list[dict]) -> None:
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, text.getvalue())


def swap_in(run: RunFolder) -> None:
    """Move the staged set into --out with Ctrl-C held off, so the folder never holds
    one run's actor beside another run's record; the checkpoint goes last."""
    held = {
        s: signal.signal(s, signal.SIG_IGN) for s in (signal.SIGINT, signal.SIGTERM)
    }
    try:
        snapshots, old = run_record.SNAPSHOTS_DIR, run.out / ".snapshots-old"
        shutil.rmtree(old, ignore_errors=True)
        if (run.out / snapshots).exists():
            os.replace(run.out / snapshots, old)
        if (run.stage / snapshots).exists():  # a run shorter than eval_every has none
            os.replace(run.stage / snapshots, run.out / snapshots)
        for name in (*run_record.HASHED_ARTIFACTS, run_record.FILE):
            os.replace(run.stage / name, run.out / name)
        shutil.rmtree(old, ignore_errors=True)
        run.stage.rmdir()
        run.checkpoint.unlink(missing_ok=True)
    finally:
        for s, h in held.items():
            signal.signal(s, h)


def save_checkpoint(
    path: Path,
    cfg: Config,
    learner: Learner,
    buffer: ReplayBuffer,
    env: AgentView,
    rng: np.random.Generator,
    state: RunState,
    obs: np.ndarray,
) -> None:
    """Everything the loop needs to continue bit-for-bit: nets, optimizers, buffer,
    RNGs, the env mid-episode and the run's bookkeeping."""
    blob = {
        "nets": {
            k: getattr(learner, k).state_dict()
            for k in ("actor", "critic", "critic_target")
        },
        "opts": {
            k: getattr(learner, k).state_dict() for k in ("actor_opt", "critic_opt")
        },
        "log_alpha": learner.log_alpha.detach().cpu(),
        "buffer": {
            "table": buffer.table[: buffer.size].copy(),
            "size": buffer.size,
            "next": buffer.next,
            "generator": buffer.generator.get_state(),
        },
        "torch_rng": torch.get_rng_state(),
        "np_rng": rng.bit_generator.state,
        "cuda_rng": torch.cuda.get_rng_state_all()
        if torch.cuda.is_available()
        else None,
        "env": env.env.snapshot(),
        "obs": obs,
        "state": asdict(state),
        "config": asdict(cfg),
    }
    f = io.BytesIO()
    torch.save(blob, f)
    atomic_write_bytes(path, f.getvalue())


RESUME_MAY_CHANGE = ("resume", "fresh", "threads")
"""Flags a resumed run may give differently: they do not change what it computes."""


def load_checkpoint(
    path: Path,
    cfg: Config,
    learner: Learner,
    buffer: ReplayBuffer,
    env: AgentView,
    rng: np.random.Generator,
) -> tuple[np.ndarray, RunState]:
    try:
        blob = torch.load(path, weights_only=False)
        saved = blob["config"]
    except Exception as e:  # truncated, not a checkpoint, from another version
        raise SystemExit(
            f"walk.py: error: {shown(path)} is not a readable checkpoint "
            f"({type(e).__name__}: {e}); delete it and start over with "
            f"--fresh"
        ) from None
    changed = {
        k: (v, getattr(cfg, k))
        for k, v in saved.items()
        if k not in RESUME_MAY_CHANGE and getattr(cfg, k, v) != v
    }
    if changed:  # a resumed run must be the same run, or its numbers mean nothing
        raise SystemExit(
            "walk.py: error: --resume with other flags than the checkpoint's: "
            + ", ".join(
                f"--{k} was {old!r}, now {new!r}" for k, (old, new) in changed.items()
            )
        )
    for k, sd in {**blob["nets"], **blob["opts"]}.items():
        getattr(learner, k).load_state_dict(sd)
    with torch.no_grad():
        learner.log_alpha.copy_(blob["log_alpha"])
    b = blob["buffer"]
    buffer.table[: b["size"]] = b["table"]
    buffer.size, buffer.next = b["size"], b["next"]
    buffer.generator.set_state(b["generator"])
    torch.set_rng_state(blob["torch_rng"])
    if blob["cuda_rng"] is not None and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(blob["cuda_rng"])
    rng.bit_generator.state = blob["np_rng"]
    env.env.restore(blob["env"])
    return blob["obs"], RunState(**blob["state"])


def main(argv: list[str] | None = None) -> int:
    cfg = parse_config(argv)
    try:
        train(cfg)
    except Interrupted as e:
        print(f"\nwalk.py: {e}", file=sys.stderr)
        return 130
    except FloatingPointError as e:
        print(f"\nwalk.py: error: {e}", file=sys.stderr)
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
