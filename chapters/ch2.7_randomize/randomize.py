r"""randomize.py: the same soft actor-critic learns to walk on a new body every episode.

Chapter 2.5's gait was trained on one body and measured on it. Here every training
episode draws its floor friction, torso mass, motor strength and action latency from a
seeded generator, writes them into MuJoCo's model, and shoves the torso at random
moments, so the policy never sees the same body twice. The training curve still
measures the nominal body on held-out starts; chapter 2.7's page measures both
chapters' gaits on bodies no training episode drew.

    python chapters/ch2.7_randomize/randomize.py --seed 0 --device cpu  # the reference
    python chapters/ch2.7_randomize/randomize.py --seed 0 --device cpu --resume
    python chapters/ch2.7_randomize/randomize.py --latency_max 0  # no latency

Writes into --out the same artifacts as walk.py, its actor as randomize_actor.onnx
(formats in docs/artifacts.md). The networks, the replay buffer, the update and the loop
are chapter 2.2's, byte for byte; the flags every chapter shares are
common/sac_config.py's, and the run's plumbing lives in common/training_run.py.
"""

import signal
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))  # run as a plain script from a checkout, no install

from common.run_output import quiet_ctrl_c

signal.signal(signal.SIGINT, quiet_ctrl_c("randomize.py"))  # Ctrl-C while importing

import copy
import functools
import math
from dataclasses import dataclass

import mujoco
import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
from torch.distributions import Normal

from common import flags
from common.envs import quadruped
from common.envs.quadruped import ACT_DIM, OBS_DIM, QuadrupedEnv
from common.envs.quadruped.config import CONTROL_PERIOD, MAX_LATENCY_STEPS
from common.envs.quadruped.env import servo_delay
from common.envs.quadruped.evaluate import evaluate_many
from common.flags import default, flag
from common.provenance import code_hashes
from common.sac_config import TRAINING_SEEDS, SACConfig, parse_sac_config
from common.training_run import Measures, TrainingRun
from common.training_script import (
    pick_device,
    robot_measures,
    run_header,
    run_script,
    set_threads,
)

ENV_DIR = Path(quadruped.__file__).parent
NON_NEGATIVE: flags.Valid = (
    lambda v: math.isfinite(v) and v >= 0,
    "a finite number of at least 0",
)
POSITIVE = flags.POSITIVE
LATENCY: flags.Valid = (
    lambda v: 0 <= v <= MAX_LATENCY_STEPS,
    f"0 to {MAX_LATENCY_STEPS} control steps (the servos' history)",
)


@dataclass
class Config(SACConfig):
    """The SAC and run flags every chapter shares (common/sac_config.py), at chapter
    2.5's defaults, then the randomizer's ranges: each parameter is drawn uniformly
    from [min, max] at every training reset. Defaults after Tan et al. 2018 (mass,
    motor strength, latency), legged_gym (friction, pushes of about 1 m/s)."""

    seed: int = default(
        0, "seeds torch, the replay sampling, every training reset and every draw"
    )
    hidden_dim: int = default(256)
    gamma: float = default(0.99, "discount per control step (0.02 s)")
    # chapter 2.5's budget, so the two gaits differ only in what training drew
    total_steps: int = default(60_000)
    learning_starts: int = default(5_000)
    eval_every: int = default(5_000)
    threads: int = default(2, "torch CPU threads (0: one per core); 2 on 2 cores")
    out: str = default("policies/ch2.7_randomize")
    friction_min: float = flag(0.5, "floor friction, lowest draw", POSITIVE)
    friction_max: float = flag(1.25, "floor friction, highest draw", POSITIVE)
    mass_min: float = flag(0.8, "torso mass x this, lowest draw", POSITIVE)
    mass_max: float = flag(1.2, "torso mass x this, highest draw", POSITIVE)
    strength_min: float = flag(0.8, "servo stiffness kp x this, lowest", POSITIVE)
    strength_max: float = flag(1.2, "servo stiffness kp x this, highest", POSITIVE)
    latency_max: int = flag(
        2, "action latency drawn from 0 to this many control steps (0.02 s)", LATENCY
    )
    shove_every: float = flag(
        3.0, "mean seconds between training shoves (0: none)", NON_NEGATIVE
    )
    shove_max: float = flag(
        1.0, "a shove is the env's push times U(0, this), either way", NON_NEGATIVE
    )


RANGES = (
    ("friction_min", "friction_max"),
    ("mass_min", "mass_max"),
    ("strength_min", "strength_max"),
)


def check_ranges(cfg: Config) -> None:
    """A range's low end may not be above its high end: one line naming both flags."""
    for low, high in RANGES:
        if getattr(cfg, low) > getattr(cfg, high):
            raise flags.FlagError(
                f"--{low} ({getattr(cfg, low)}) is above --{high} "
                f"({getattr(cfg, high)}): the range is empty"
            )


def parse_config(argv: list[str] | None = None) -> Config:
    return parse_sac_config(
        Config, argv, __doc__, "randomize.py", OBS_DIM, ACT_DIM, check_ranges
    )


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


# ANCHOR: randomizer
@dataclass
class Body:
    """One draw of everything the randomizer changes: the body an episode runs on."""

    friction: float  # the floor's sliding friction coefficient
    mass_scale: float  # the torso's mass and inertia, times this
    strength: float  # every servo's stiffness kp, times this
    latency: int  # control steps between an action and the servos acting on it


def draw_body(cfg: Config, rng: np.random.Generator) -> Body:
    """Each parameter uniform over its flag's range, from the run's seeded generator."""
    return Body(
        friction=rng.uniform(cfg.friction_min, cfg.friction_max),
        mass_scale=rng.uniform(cfg.mass_min, cfg.mass_max),
        strength=rng.uniform(cfg.strength_min, cfg.strength_max),
        latency=int(rng.integers(0, cfg.latency_max + 1)),
    )


def write_body(env: QuadrupedEnv, body: Body) -> None:
    """Write one draw into MuJoCo's model, before the episode's reset."""
    model = env.model
    floor, torso = model.geom("floor").id, model.body("torso").id
    # The floor has contact priority, so its friction alone rules every foot contact
    # (without it MuJoCo takes the larger of the two geoms' frictions).
    model.geom_friction[floor, 0] = body.friction
    model.body_mass[torso] = body.mass_scale * env.nominal_torso_mass
    model.body_inertia[torso] = body.mass_scale * env.nominal_torso_inertia
    # A position servo pushes with kp * (target - q) - kv * qdot: gain and bias
    # hold kp and -kp, so a weaker motor changes both.
    kp = body.strength * env.nominal_kp
    model.actuator_gainprm[:, 0] = kp
    model.actuator_biasprm[:, 1] = -kp
    # MuJoCo's own actuator delay: each servo acts on the target of `latency` control
    # steps ago, from the history of past targets it keeps in mjData.
    model.actuator_delay[:] = servo_delay(body.latency)
    # Masses changed: recompute what MuJoCo derives from them (subtree masses,
    # inverse weights). It overwrites qpos, which the reset then sets.
    mujoco.mj_setConst(model, env.data)


class ShovedQuadruped(QuadrupedEnv):
    """The quadruped, shoved now and then during training: at each control step a
    shove starts with probability control_period / shove_every, backwards or forwards,
    at a random fraction of the env's own push (about 1 m/s at full strength)."""

    def __init__(self, cfg: Config, rng: np.random.Generator):
        super().__init__()
        self.cfg, self.rng = cfg, rng

    def step(self, action: np.ndarray):
        every = self.cfg.shove_every
        if every > 0 and self.rng.random() < CONTROL_PERIOD / every:
            direction = 1 if self.rng.random() < 0.5 else -1
            self.shove(direction, self.rng.uniform(0.0, self.cfg.shove_max))
        return super().step(action)


# ANCHOR_END: randomizer


# ANCHOR: env
def training_env(cfg: Config, rng: np.random.Generator) -> ShovedQuadruped:
    """The env the loop trains in: shoved now and then, its draws from `rng`."""
    return ShovedQuadruped(cfg, rng)


def reset_training_episode(env: ShovedQuadruped, cfg: Config, rng: np.random.Generator):
    """Each training episode: a new body, then a fresh reset seed (never a held-out
    one)."""
    write_body(env, draw_body(cfg, rng))
    return env.reset(seed=int(rng.integers(*TRAINING_SEEDS)))


def evaluate_held_out(policy, seeds: list[int], envs: list[QuadrupedEnv]) -> list[dict]:
    """The starts in lockstep on the nominal body, never shoved (one batched actor
    call per control step), so the curve measures one task, the one chapter 2.5's
    curve measures."""
    return [s.summary() for s in evaluate_many(policy, seeds, envs)]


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
    """How this chapter exports and measures an actor: chapter 2.5's way."""
    return robot_measures(quadruped, cfg, "randomize.py", evaluate_held_out)


def header(cfg: Config) -> str:
    shown = ("friction_min", "friction_max", "mass_min", "mass_max", "strength_min")
    shown += ("strength_max", "latency_max", "shove_every", "shove_max")
    return run_header("randomize.py", cfg, pick_device(cfg.device), shown)


def file_hashes() -> dict[str, str]:
    """sha256 of randomize.py and of its env's files, as its run records list them."""
    return code_hashes(Path(__file__), ENV_DIR, REPO)


def main(argv: list[str] | None = None) -> int:
    return run_script("randomize.py", train, parse_config(argv))


if __name__ == "__main__":
    raise SystemExit(main())
