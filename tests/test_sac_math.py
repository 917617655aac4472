"""SAC's update checked against a hand computation, and the training loop's bookkeeping.

sac_update runs on a Learner assembled here from networks whose outputs are known in
closed form: a twin critic linear in the action, Q_i(s, a) = a . W_i + C_i[row], and an
actor that returns fixed actions and log-probabilities. The expected critic target,
gradients, temperature step and Polyak step are then written out with numpy from the SAC
equations (Haarnoja et al. 2018), not taken from walk.py. The loop's bookkeeping is
checked on a real (in-process, tiny) training run of the real env.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import torch
import torch.nn as nn
from torch.distributions import Normal, TanhTransform, TransformedDistribution
from walk_helpers import (
    TINY_NETWORKS,
    ignores_velocity,
    onnx_actions,
    onnx_metadata,
)

from common.envs.quadruped import QuadrupedEnv

B, OBS_DIM, ACT_DIM = 6, 23, 8
GAMMA, TAU, ALPHA = 0.9, 0.1, 0.3
CRITIC_LR, ACTOR_LR = 0.5, 0.1
TARGET_ENTROPY = -8.0
NEXT = 1.0
"""obs[:, 0] of the next observations; the current ones carry 0 there, so the stub actor
can tell which of the two it is asked about."""


class LinearTwinQ(nn.Module):
    """Twin critics with known outputs: Q_i(obs, a) = a . W_i + C_i[row], behind
    TwinQ's interface (a pair of [B, 1] values); autograd differentiates them."""

    def __init__(self, w: np.ndarray, c: np.ndarray):
        super().__init__()
        self.weights = nn.ParameterList(
            [
                nn.Parameter(torch.tensor(w, dtype=torch.float64)),
                nn.Parameter(torch.tensor(c, dtype=torch.float64)),
            ]
        )

    def forward(self, obs, action):
        w, c = self.weights
        return action @ w[0] + c[0], action @ w[1] + c[1]


class FixedActor(nn.Module):
    """An actor whose samples are given: (action, log_prob) as parameters for the
    current observations, as constants for the next ones, so autograd hands the
    parameters the gradients of the actor's loss."""

    def __init__(self, action, log_prob, next_action, next_log_prob):
        super().__init__()
        self.action = nn.Parameter(torch.tensor(action))
        self.log_prob = nn.Parameter(torch.tensor(log_prob))
        self.register_buffer("next_action", torch.tensor(next_action))
        self.register_buffer("next_log_prob", torch.tensor(next_log_prob))

    def sample(self, obs):
        if bool(torch.all(obs[:, 0] == NEXT)):
            return self.next_action, self.next_log_prob
        assert bool(torch.all(obs[:, 0] == 0.0)), "asked about neither obs nor next_obs"
        # copies, as a real actor computes them: the actor's step must not move them
        return self.action.clone(), self.log_prob.clone()


def make_case(walk, seed: int = 0, log_prob_shift: float = 0.0, autotune: bool = True):
    """A Learner of known networks and a batch: (learner, batch, numpy values)."""
    rng = np.random.default_rng(seed)
    v = {
        "obs": rng.normal(size=(B, OBS_DIM)),
        "next_obs": rng.normal(size=(B, OBS_DIM)),
        "a": rng.uniform(-0.9, 0.9, (B, ACT_DIM)),
        "r": rng.normal(size=(B, 1)),
        "d": np.array([[1.0], [0.0], [1.0], [0.0], [0.0], [1.0]]),
        "a_next": rng.uniform(-0.9, 0.9, (B, ACT_DIM)),
        "lp_next": rng.normal(size=(B, 1)),
        "a_new": rng.uniform(-0.9, 0.9, (B, ACT_DIM)),
        "lp_new": rng.normal(size=(B, 1)) + log_prob_shift,
        "w": rng.normal(size=(2, ACT_DIM, 1)),
        "c": rng.normal(size=(2, B, 1)),
        "w_targ": rng.normal(size=(2, ACT_DIM, 1)),
        "c_targ": rng.normal(size=(2, B, 1)),
    }
    v["obs"][:, 0], v["next_obs"][:, 0] = 0.0, NEXT
    learner = walk.Learner(OBS_DIM, ACT_DIM, 8, 1e-3, ALPHA, autotune, "cpu")
    learner.actor = FixedActor(v["a_new"], v["lp_new"], v["a_next"], v["lp_next"])
    learner.critic = LinearTwinQ(v["w"], v["c"])
    learner.critic_target = LinearTwinQ(v["w_targ"], v["c_targ"]).requires_grad_(False)
    learner.log_alpha = torch.tensor(
        math.log(ALPHA), dtype=torch.float64, requires_grad=autotune
    )
    learner.critic_opt = torch.optim.SGD(learner.critic.parameters(), lr=CRITIC_LR)
    learner.actor_opt = torch.optim.SGD(learner.actor.parameters(), lr=ACTOR_LR)
    learner.alpha_opt = (
        torch.optim.SGD([learner.log_alpha], lr=ACTOR_LR) if autotune else None
    )
    learner.target_entropy = TARGET_ENTROPY
    batch = [torch.tensor(v[k]) for k in ("obs", "a", "r", "next_obs", "d")]
    return learner, batch, v


def q_values(a: np.ndarray, w: np.ndarray, c: np.ndarray) -> np.ndarray:
    """[2, B, 1]: Q_i of each row, by hand."""
    return np.stack([a @ w[i] + c[i] for i in range(2)])


def expected_target(v: dict) -> np.ndarray:
    """y = r + gamma * (1 - terminated) * (min_i Q'_i(s', a') - alpha * log pi(a'|s')),
    from the TARGET critics."""
    q_next = q_values(v["a_next"], v["w_targ"], v["c_targ"]).min(axis=0)
    return v["r"] + GAMMA * (1.0 - v["d"]) * (q_next - ALPHA * v["lp_next"])


def test_the_case_can_tell_min_from_max_and_target_from_online(walk):
    _, _, v = make_case(walk)
    q_next = q_values(v["a_next"], v["w_targ"], v["c_targ"])
    assert (q_next[0] < q_next[1]).any() and (q_next[0] > q_next[1]).any()
    online = q_values(v["a_next"], v["w"], v["c"])
    assert not np.allclose(online, q_next)


def test_critic_target_is_r_at_a_fall_and_bootstraps_from_the_target_critics(walk):
    learner, batch, v = make_case(walk)
    q_loss = walk.sac_update(learner, batch, GAMMA, TAU)
    y = expected_target(v)
    assert np.array_equal(
        y[v["d"] == 1.0], v["r"][v["d"] == 1.0]
    )  # no future after a fall
    q = q_values(v["a"], v["w"], v["c"])
    assert q_loss.item() == pytest.approx(
        ((q - y) ** 2).mean(axis=(1, 2)).sum(), abs=1e-9
    )
    # d q_loss / d C_i[row] = 2 (Q_i - y) / B: the critics regressed onto y, row by row
    grad_c = learner.critic.weights[1].grad.numpy()
    np.testing.assert_allclose(
        q - grad_c * B / 2.0, np.stack([y, y]), rtol=0, atol=1e-9
    )
    grad_w = learner.critic.weights[0].grad.numpy()
    want_w = np.stack([v["a"].T @ (2.0 * (q[i] - y) / B) for i in range(2)])
    np.testing.assert_allclose(grad_w, want_w, rtol=0, atol=1e-9)


def test_actor_loss_is_alpha_log_pi_minus_min_q_through_the_updated_critics(walk):
    learner, batch, v = make_case(walk)
    walk.sac_update(learner, batch, GAMMA, TAU)
    w_new, c_new = (p.detach().numpy() for p in learner.critic.weights)
    assert not np.allclose(w_new, v["w"]), (
        "the critic step must move W for this test to bite"
    )
    # loss = mean_b(alpha * log_pi_b - min_i Q_i(s_b, a_b)), Q after the critic step
    q = q_values(v["a_new"], w_new, c_new)
    which = q.argmin(axis=0)[:, 0]  # the critic that is the min, per row
    assert 0 < which.sum() < B, "rows where each critic is the min"
    want_action_grad = -np.stack([w_new[i, :, 0] for i in which]) / B
    np.testing.assert_allclose(
        learner.actor.action.grad.numpy(), want_action_grad, rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(
        learner.actor.log_prob.grad.numpy(),
        np.full((B, 1), ALPHA / B),
        rtol=0,
        atol=1e-12,
    )
    stale = q_values(v["a_new"], v["w"], v["c"]).argmin(axis=0)[:, 0]
    stale_grad = -np.stack([v["w"][i, :, 0] for i in stale]) / B
    assert (
        np.abs(stale_grad - want_action_grad).max() > 1e-4
    )  # would tell stale critics


@pytest.mark.parametrize(
    "shift, direction",
    [(+12.0, +1), (-12.0, -1)],
    ids=["entropy_below_target_raises_alpha", "entropy_above_target_lowers_alpha"],
)
def test_temperature_moves_the_way_its_loss_says(walk, shift, direction):
    """J(alpha) = E[-alpha (log pi + target_entropy)]: d J / d log alpha =
    -alpha * mean(log pi + target_entropy). Entropy -log pi below the target (log pi > 8
    here) raises alpha."""
    learner, batch, v = make_case(walk, log_prob_shift=shift)
    before = learner.log_alpha.item()
    walk.sac_update(learner, batch, GAMMA, TAU)
    want_grad = -ALPHA * (v["lp_new"] + TARGET_ENTROPY).mean()
    assert learner.log_alpha.grad.item() == pytest.approx(want_grad, abs=1e-12)
    assert np.sign(learner.log_alpha.item() - before) == direction
    assert learner.log_alpha.item() == pytest.approx(
        before - ACTOR_LR * want_grad, abs=1e-12
    )


def test_fixed_temperature_stays_put_without_autotune(walk):
    learner, batch, _ = make_case(walk, log_prob_shift=12.0, autotune=False)
    walk.sac_update(learner, batch, GAMMA, TAU)
    assert learner.log_alpha.item() == pytest.approx(math.log(ALPHA), abs=0)


def test_polyak_moves_the_targets_by_tau_towards_the_updated_critics(walk):
    learner, batch, v = make_case(walk)
    walk.sac_update(learner, batch, GAMMA, TAU)
    for online, target, old in zip(
        learner.critic.weights,
        learner.critic_target.weights,
        (v["w_targ"], v["c_targ"]),
    ):
        want = old + TAU * (online.detach().numpy() - old)
        np.testing.assert_allclose(target.numpy(), want, rtol=0, atol=1e-12)


def test_log_prob_agrees_with_torch_distributions_normal_through_tanh(walk):
    torch.manual_seed(0)
    actor = walk.Actor(OBS_DIM, ACT_DIM, 16)
    head = actor.net[-1]
    with torch.no_grad():  # means in (-1, 1), std e^-1: away from tanh's saturation
        head.weight.mul_(0.1)
        head.bias[:ACT_DIM].uniform_(-1.0, 1.0)
        head.bias[ACT_DIM:].fill_(-1.0)
    obs = torch.randn(512, OBS_DIM)
    with torch.no_grad():
        torch.manual_seed(7)
        action, log_prob = actor.sample(obs)
        torch.manual_seed(7)
        mean, log_std = actor(obs)
        u = mean + log_std.exp() * torch.randn_like(mean)  # the same pre-tanh sample
        tanh = TanhTransform(cache_size=1)
        dist = TransformedDistribution(Normal(mean, log_std.exp()), [tanh])
        y = tanh(u)
        reference = dist.log_prob(y).sum(dim=-1, keepdim=True)
    torch.testing.assert_close(action, y, rtol=0, atol=1e-6)
    assert log_prob.shape == (512, 1)
    assert (log_prob - reference).abs().max().item() <= 1e-4
    assert reference.std().item() > 0.5  # varied samples, not one repeated value


def test_deterministic_action_is_tanh_of_the_mean(walk):
    torch.manual_seed(1)
    actor = walk.Actor(OBS_DIM, ACT_DIM, 16)
    obs = torch.randn(32, OBS_DIM)
    first, middle, head = (m for m in actor.net if isinstance(m, nn.Linear))
    with torch.no_grad():
        h = torch.relu(middle(torch.relu(first(obs))))
        want = torch.tanh(h @ head.weight[:ACT_DIM].T + head.bias[:ACT_DIM])
        torch.testing.assert_close(actor.act(obs), want, rtol=0, atol=1e-6)


# -- the loop's bookkeeping, on a real run ---------------------------------------------

LOOP = [
    "--seed",
    "2",
    "--total_steps",
    "1200",
    "--learning_starts",
    "1100",
    "--eval_every",
    "1000",
    *TINY_NETWORKS,
    "--blind_velocity",
]
"""1,100 warm-up steps (from seed 2 they hold falls and a 500-step time limit), one
evaluation and snapshot at 1,000, 100 gradient steps; finish() is left out."""


@pytest.fixture(scope="module")
def loop_run(walk, tmp_path_factory):
    """Train in-process with spies on the buffer, the agent's view of the env, the
    learner, the torso-mass draws and the evaluation; returns what they saw."""
    seen = {"steps": [], "reset_seeds": [], "scales": [], "eval_masses": []}
    mp = pytest.MonkeyPatch()

    class SpyBuffer(walk.ReplayBuffer):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            seen["buffer"] = self

    class SpyView(walk.AgentView):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            seen["view"] = self

        def reset(self, seed):
            seen["reset_seeds"].append(seed)
            return super().reset(seed)

        def step(self, action):
            result = super().step(action)
            seen["steps"].append((result[2], result[3], result[0].copy()))
            return result

    real_scale, real_evaluate_many = (
        QuadrupedEnv.set_torso_mass_scale,
        walk.evaluate_many,
    )

    class SpyLearner(walk.Learner):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            seen["learner"] = self

    def spy_scale(env, scale):
        seen["scales"].append((env, scale))
        real_scale(env, scale)

    def spy_evaluate_many(policy, seeds, envs, *a, **k):
        seen["eval_masses"] += [e.torso_mass / e.nominal_torso_mass for e in envs]
        return real_evaluate_many(policy, seeds, envs, *a, **k)

    out = tmp_path_factory.mktemp("loop")
    mp.setattr(walk, "ReplayBuffer", SpyBuffer)
    mp.setattr(walk, "AgentView", SpyView)
    mp.setattr(walk, "Learner", SpyLearner)
    mp.setattr(walk, "evaluate_many", spy_evaluate_many)
    mp.setattr(QuadrupedEnv, "set_torso_mass_scale", spy_scale)
    mp.setattr(walk.TrainingRun, "finish", lambda self: None)
    threads = torch.get_num_threads()
    try:
        walk.train(walk.parse_config([*LOOP, "--out", str(out)]))
    finally:
        mp.undo()
        torch.set_num_threads(threads)
    seen["out"] = out
    return seen


def test_buffer_stores_terminated_for_a_fall_and_not_for_the_time_limit(loop_run):
    buffer, steps = loop_run["buffer"], loop_run["steps"]
    assert buffer.size == len(steps) == 1200
    c = buffer.cols
    stored = buffer.table[: buffer.size, c[4]]
    falls = [i for i, (te, tr, _) in enumerate(steps) if te]
    limits = [i for i, (te, tr, _) in enumerate(steps) if tr]
    assert falls and limits, "the run must hold both ends of an episode to test them"
    assert all(stored[i] == 1.0 for i in falls)
    assert all(stored[i] == 0.0 for i in limits)
    np.testing.assert_array_equal(stored, [float(te) for te, _, _ in steps])
    for i in (
        limits + falls
    ):  # the transition keeps the episode's last obs, not the reset's
        np.testing.assert_array_equal(
            buffer.table[i, c[3] : c[4]], steps[i][2].astype(np.float32)
        )


def test_training_resets_never_use_a_held_out_seed(loop_run):
    seeds = loop_run["reset_seeds"]
    assert len(seeds) == 1 + sum(te or tr for te, tr, _ in loop_run["steps"])
    assert all(2**31 <= s < 2**32 for s in seeds) and len(set(seeds)) == len(seeds)


def test_blind_run_stores_and_learns_without_velocity(loop_run):
    """The agent's view zeroes obs 20..22 before the buffer, so neither the actor nor
    the critics ever see them, and their weights from those inputs never move."""
    buffer = loop_run["buffer"]
    c = buffer.cols
    rows = buffer.table[: buffer.size]
    assert np.all(rows[:, c[0] + 20 : c[0] + 23] == 0.0)
    assert np.all(rows[:, c[3] + 20 : c[3] + 23] == 0.0)
    assert np.any(rows[:, c[0] : c[0] + 20] != 0.0)
    steps = loop_run["steps"]
    assert all(np.all(obs[20:23] == 0.0) for _, _, obs in steps)


def test_blind_runs_exported_snapshot_ignores_velocity_and_says_so(loop_run):
    onnx_path = (
        loop_run["out"]
        / ".unfinished"
        / "snapshots"
        / "step_001000"
        / "walk_actor.onnx"
    )
    meta = onnx_metadata(onnx_path)
    assert meta["blind_velocity"] == "true" and meta["step"] == "1000"
    assert json.loads(meta["obs_mask"]) == [1.0] * 20 + [0.0] * 3
    unchanged, sensitive = ignores_velocity(
        lambda o: onnx_actions(onnx_path, o), np.random.default_rng(1)
    )
    assert unchanged, "the exported actor of a blind run reacts to obs 20..22"
    assert sensitive


def test_torso_mass_draw_covers_both_sides_of_nominal_and_evaluation_is_nominal(
    loop_run,
):
    train_env = loop_run["view"].env
    draws = [s for env, s in loop_run["scales"] if env is train_env]
    assert len(draws) == len(loop_run["reset_seeds"])
    assert min(draws) < 1.0 < max(draws)
    assert all(0.85 <= s <= 1.15 for s in draws)
    assert loop_run["eval_masses"] and all(m == 1.0 for m in loop_run["eval_masses"])


def test_domain_randomization_draws_spread_over_the_range_and_off_means_nominal(walk):
    view = walk.AgentView(QuadrupedEnv(), np.ones(OBS_DIM))
    nominal = view.env.nominal_torso_mass
    cfg, rng = walk.Config(), np.random.default_rng(0)
    masses = []
    for _ in range(50):
        walk.reset_training_episode(view, cfg, rng)
        masses.append(view.env.torso_mass / nominal)
    assert (
        min(masses) < 0.9 and max(masses) > 1.1
    )  # [1 - 0.15, 1 + 0.15], both sides used
    assert all(0.85 <= m <= 1.15 for m in masses) and len(set(masses)) == 50
    walk.reset_training_episode(view, walk.Config(domain_rand=False), rng)
    assert view.env.torso_mass == nominal
