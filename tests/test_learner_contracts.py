"""The learner the SAC chapters teach, held to what its docstrings and the pages say.

These are sac.py's `model`, `replay` and `update` regions (chapter 2.5's walk.py shows
the same bytes; the build checks that). Each check runs small real torch networks on a
case small enough to work out by hand: one update is compared with the SAC equations
(Haarnoja et al. 2018) computed here from copies of the networks, with the same noise,
so each loss is seen moving the parameters it should and no others. No training run.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import torch
import torch.nn as nn
from sac_helpers import load_sac
from torch.distributions import Normal, TanhTransform, TransformedDistribution

OBS_DIM, ACT_DIM, HIDDEN, B = 5, 3, 16, 8
GAMMA, TAU, LR, ALPHA = 0.9, 0.1, 0.05, 0.3


@pytest.fixture(scope="module")
def sac():
    return load_sac()


def linears(net: nn.Module) -> list[nn.Linear]:
    return [m for m in net if isinstance(m, nn.Linear)]


def by_hand(net: nn.Sequential, x: torch.Tensor) -> torch.Tensor:
    """Linear, ReLU, Linear, ReLU, Linear, from the layers' own weights."""
    first, middle, last = linears(net)
    h = torch.relu(x @ first.weight.T + first.bias)
    h = torch.relu(h @ middle.weight.T + middle.bias)
    return h @ last.weight.T + last.bias


def textbook_sample(actor, obs: torch.Tensor, noise: torch.Tensor):
    """a = tanh(mean + std * noise) and log pi(a | obs), by torch.distributions' own
    tanh transform (not sac.py's formula)."""
    mean, log_std = actor(obs)
    tanh = TanhTransform(cache_size=1)
    u = mean + log_std.exp() * noise
    a = tanh(u)
    dist = TransformedDistribution(Normal(mean, log_std.exp()), [tanh])
    return a, dist.log_prob(a).sum(dim=-1, keepdim=True)


# -- model -----------------------------------------------------------------------------


def test_every_network_is_two_hidden_layers_of_relu_units(sac):
    torch.manual_seed(0)
    net = sac.mlp(4, 6, 2)
    shapes = [tuple(layer.weight.shape) for layer in linears(net)]
    assert shapes == [(6, 4), (6, 6), (2, 6)]
    x = torch.randn(64, 4)
    first = linears(net)[0]
    assert ((x @ first.weight.T + first.bias) < 0).any()  # the ReLUs have work to do
    torch.testing.assert_close(net(x), by_hand(net, x), rtol=0, atol=1e-6)


def test_the_actor_gives_a_mean_and_a_clamped_log_std_per_action(sac):
    torch.manual_seed(0)
    actor = sac.Actor(OBS_DIM, ACT_DIM, HIDDEN)
    assert [layer.in_features for layer in linears(actor.net)][0] == OBS_DIM
    assert linears(actor.net)[-1].out_features == 2 * ACT_DIM
    with torch.no_grad():  # log-std heads far above, far below, and inside the clamp
        linears(actor.net)[-1].bias[ACT_DIM:] = torch.tensor([50.0, -50.0, 0.0])
    obs = torch.randn(B, OBS_DIM)
    mean, log_std = actor(obs)
    raw = by_hand(actor.net, obs)
    torch.testing.assert_close(mean, raw[:, :ACT_DIM], rtol=0, atol=1e-6)
    assert sac.LOG_STD_MIN < sac.LOG_STD_MAX
    assert torch.all(log_std[:, 0] == sac.LOG_STD_MAX)
    assert torch.all(log_std[:, 1] == sac.LOG_STD_MIN)
    torch.testing.assert_close(log_std[:, 2], raw[:, ACT_DIM + 2], rtol=0, atol=1e-6)


def test_a_sample_is_tanh_of_a_reparameterised_draw_with_its_log_probability(sac):
    torch.manual_seed(1)
    actor = sac.Actor(OBS_DIM, ACT_DIM, HIDDEN)
    with torch.no_grad():  # std e^-1: away from tanh's saturation
        linears(actor.net)[-1].bias[ACT_DIM:] = -1.0
    obs = torch.randn(256, OBS_DIM)
    torch.manual_seed(7)
    action, log_prob = actor.sample(obs)
    torch.manual_seed(7)
    want_a, want_log_prob = textbook_sample(actor, obs, torch.randn(256, ACT_DIM))
    assert action.shape == (256, ACT_DIM) and log_prob.shape == (256, 1)
    torch.testing.assert_close(action, want_a, rtol=0, atol=1e-6)
    assert (log_prob - want_log_prob).abs().max().item() <= 1e-4
    assert want_log_prob.std().item() > 0.5  # varied samples, not one repeated value
    # reparameterised: the draw's gradient reaches the mean's and the log-std's heads
    action.sum().backward()
    head = linears(actor.net)[-1].weight.grad
    assert head[:ACT_DIM].abs().sum() > 0 and head[ACT_DIM:].abs().sum() > 0


def test_the_log_probability_stays_finite_where_tanh_saturates(sac):
    """A mean far out (the policy pushing a motor to its limit) rounds tanh to exactly
    +-1 in float32: the log-probability must still be a number, or one such action in
    a batch makes every loss NaN."""
    torch.manual_seed(1)
    actor = sac.Actor(OBS_DIM, ACT_DIM, HIDDEN)
    with torch.no_grad():
        linears(actor.net)[-1].bias[:ACT_DIM] = torch.tensor([60.0, -60.0, 0.0])
        linears(actor.net)[-1].bias[ACT_DIM:] = -3.0
    action, log_prob = actor.sample(torch.randn(B, OBS_DIM))
    assert torch.all(action[:, 0] == 1.0) and torch.all(action[:, 1] == -1.0)
    assert torch.isfinite(log_prob).all()


def test_one_observation_is_sampled_as_the_loop_acts_on_it(sac):
    """The loop passes a single observation (1-D): its action has one entry per motor,
    its log-probability sums over them, as in a batch."""
    torch.manual_seed(2)
    actor = sac.Actor(OBS_DIM, ACT_DIM, HIDDEN)
    obs = torch.randn(OBS_DIM)
    torch.manual_seed(3)
    action, log_prob = actor.sample(obs)
    torch.manual_seed(3)
    batch_action, batch_log_prob = actor.sample(obs[None])
    assert action.shape == (ACT_DIM,) and log_prob.shape == (1,)
    torch.testing.assert_close(action, batch_action[0], rtol=0, atol=0)
    torch.testing.assert_close(log_prob, batch_log_prob[0], rtol=0, atol=0)


def test_the_deterministic_action_is_tanh_of_the_mean_whatever_the_std(sac):
    torch.manual_seed(4)
    actor = sac.Actor(OBS_DIM, ACT_DIM, HIDDEN)
    obs = torch.randn(B, OBS_DIM)
    want = torch.tanh(by_hand(actor.net, obs)[:, :ACT_DIM])
    torch.testing.assert_close(actor.act(obs), want, rtol=0, atol=1e-6)
    with torch.no_grad():
        linears(actor.net)[-1].bias[ACT_DIM:] += 1.5
    torch.testing.assert_close(actor.act(obs), want, rtol=0, atol=1e-6)


def test_the_twin_critics_are_two_networks_of_the_observation_then_the_action(sac):
    torch.manual_seed(5)
    critic = sac.TwinQ(OBS_DIM, ACT_DIM, HIDDEN)
    obs, action = torch.randn(B, OBS_DIM), torch.rand(B, ACT_DIM) * 2 - 1
    q1, q2 = critic(obs, action)
    x = torch.cat([obs, action], dim=1)
    assert q1.shape == q2.shape == (B, 1)
    torch.testing.assert_close(q1, by_hand(critic.q1, x), rtol=0, atol=1e-6)
    torch.testing.assert_close(q2, by_hand(critic.q2, x), rtol=0, atol=1e-6)
    assert not torch.allclose(q1, q2)
    ids = [{id(p) for p in net.parameters()} for net in (critic.q1, critic.q2)]
    assert not ids[0] & ids[1]  # each its own MLP


@pytest.mark.parametrize("autotune", [True, False])
def test_the_learner_holds_each_part_and_an_optimizer_for_each(sac, autotune):
    torch.manual_seed(6)
    lr, alpha = 0.01, 0.3
    learner = sac.Learner(OBS_DIM, ACT_DIM, HIDDEN, lr, alpha, autotune, "cpu")
    assert linears(learner.actor.net)[0].in_features == OBS_DIM
    assert linears(learner.actor.net)[0].out_features == HIDDEN
    assert linears(learner.critic.q1)[0].in_features == OBS_DIM + ACT_DIM
    # the targets start as copies of the critics, and no gradient ever reaches them
    online = list(learner.critic.parameters())
    target = list(learner.critic_target.parameters())
    assert len(online) == len(target) > 0
    for p, t in zip(online, target):
        assert torch.equal(p, t) and p is not t and p.requires_grad
        assert not t.requires_grad
    assert learner.log_alpha.item() == pytest.approx(math.log(alpha), abs=1e-7)
    assert learner.log_alpha.requires_grad == autotune
    for opt, params in (
        (learner.actor_opt, learner.actor.parameters()),
        (learner.critic_opt, learner.critic.parameters()),
    ):
        assert isinstance(opt, torch.optim.Adam)
        (group,) = opt.param_groups
        assert group["lr"] == lr
        assert [id(p) for p in group["params"]] == [id(p) for p in params]
    if autotune:
        (group,) = learner.alpha_opt.param_groups
        assert group["lr"] == lr and group["params"] == [learner.log_alpha]
    else:
        assert learner.alpha_opt is None
    assert learner.target_entropy == -ACT_DIM


def test_the_learner_and_its_batches_live_on_the_device_asked_for(sac):
    """Every tensor of the learner on `device`, and each sampled batch moved there
    (torch's meta device: a device other than the CPU that every torch build has)."""
    device = torch.device("meta")
    learner = sac.Learner(OBS_DIM, ACT_DIM, HIDDEN, 1e-3, ALPHA, True, device)
    nets = (learner.actor, learner.critic, learner.critic_target)
    assert all(p.device == device for net in nets for p in net.parameters())
    assert learner.log_alpha.device == device
    buffer = sac.ReplayBuffer(4, 3, 2, device, seed=0)
    buffer.add(*transition(0))
    assert all(t.device == device for t in buffer.sample(2))
    assert buffer.table.shape == (4, 3 + 2 + 1 + 3 + 1)  # the table itself stays in RAM


# -- replay ----------------------------------------------------------------------------


def transition(i: int, obs_dim: int = 3, act_dim: int = 2):
    """Transition i, each of its fields distinct and recognisable by i."""
    return (
        np.full(obs_dim, 10.0 + i),
        np.full(act_dim, 20.0 + i),
        30.0 + i,
        np.full(obs_dim, 40.0 + i),
        i % 2 == 1,
    )


def stored(batch) -> set[int]:
    """Which transitions a batch drew, each row checked whole: every field its own."""
    obs, action, reward, next_obs, terminated = batch
    drawn = set()
    for row in range(len(reward)):
        i = int(reward[row, 0].item()) - 30
        want = [torch.tensor(f, dtype=torch.float32) for f in transition(i)[:2]]
        assert torch.equal(obs[row], want[0]) and torch.equal(action[row], want[1])
        assert torch.equal(next_obs[row], torch.full((3,), 40.0 + i))
        assert terminated[row, 0].item() == float(i % 2 == 1)
        drawn.add(i)
    return drawn


def test_the_buffer_gives_back_whole_transitions_field_by_field(sac):
    buffer = sac.ReplayBuffer(8, 3, 2, torch.device("cpu"), seed=0)
    for i in range(3):
        buffer.add(*transition(i))
    assert buffer.size == 3
    batch = buffer.sample(64)
    assert [tuple(t.shape) for t in batch] == [
        (64, 3),
        (64, 2),
        (64, 1),
        (64, 3),
        (64, 1),
    ]
    assert all(t.dtype == torch.float32 for t in batch)
    assert stored(batch) == {0, 1, 2}  # uniform over what is stored, nothing else


def test_the_ring_overwrites_the_oldest_first_and_holds_at_most_its_capacity(sac):
    buffer = sac.ReplayBuffer(3, 3, 2, torch.device("cpu"), seed=1)
    for i in range(2):
        buffer.add(*transition(i))
    assert buffer.size == 2 and stored(buffer.sample(64)) == {0, 1}
    for i in range(2, 7):
        buffer.add(*transition(i))
    assert buffer.size == 3
    assert stored(buffer.sample(64)) == {4, 5, 6}


def test_the_same_seed_draws_the_same_batches_and_another_seed_others(sac):
    def batches(seed):
        buffer = sac.ReplayBuffer(16, 3, 2, torch.device("cpu"), seed=seed)
        for i in range(16):
            buffer.add(*transition(i))
        return [buffer.sample(8)[2] for _ in range(3)]

    first, again, other = batches(3), batches(3), batches(4)
    assert all(torch.equal(a, b) for a, b in zip(first, again))
    assert not all(torch.equal(a, b) for a, b in zip(first, other))


# -- update ----------------------------------------------------------------------------


def make_learner(sac, autotune: bool = True, seed: int = 0):
    """A small real Learner whose targets differ from its critics (so the test can tell
    which one a loss reads) and whose twin outputs cross (so it can tell min from max),
    stepped by plain SGD (so a step is -LR x gradient)."""
    torch.manual_seed(seed)
    learner = sac.Learner(OBS_DIM, ACT_DIM, HIDDEN, 1e-3, ALPHA, autotune, "cpu")
    obs, action, _, next_obs, _ = make_batch()
    x = torch.cat([torch.cat([obs, next_obs]), torch.cat([action, -action])], dim=1)
    with torch.no_grad():
        for p in learner.critic_target.parameters():
            p.add_(0.2 * torch.randn_like(p))
        for twins in (learner.critic, learner.critic_target):
            linears(twins.q2)[-1].bias += (twins.q1(x) - twins.q2(x)).mean()
    learner.actor_opt = torch.optim.SGD(learner.actor.parameters(), lr=LR)
    learner.critic_opt = torch.optim.SGD(learner.critic.parameters(), lr=LR)
    learner.alpha_opt = (
        torch.optim.SGD([learner.log_alpha], lr=LR) if autotune else None
    )
    return learner


def make_batch(seed: int = 0) -> list[torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    obs = torch.randn(B, OBS_DIM, generator=g)
    action = torch.rand(B, ACT_DIM, generator=g) * 2 - 1
    reward = torch.randn(B, 1, generator=g)
    next_obs = torch.randn(B, OBS_DIM, generator=g)
    terminated = torch.tensor([[1.0], [0.0], [0.0], [1.0], [0.0], [0.0], [1.0], [0.0]])
    return [obs, action, reward, next_obs, terminated]


def textbook_update(learner, batch, seed: int) -> dict:
    """What one SAC step must leave, from the equations, on copies of the networks: the
    critics' step on J_Q, then the actor's on J_pi through the stepped critics, then the
    temperature's on J(alpha), then the Polyak step. The noise is the update's own: the
    next observations' draw first, then the current ones'."""
    obs, action, reward, next_obs, terminated = batch
    actor, critic = copy.deepcopy(learner.actor), copy.deepcopy(learner.critic)
    target = copy.deepcopy(learner.critic_target)
    log_alpha = learner.log_alpha.detach().clone().requires_grad_(True)
    alpha = math.exp(log_alpha.item())
    torch.manual_seed(seed)
    noise_next, noise_now = torch.randn(B, ACT_DIM), torch.randn(B, ACT_DIM)
    out = {}

    with torch.no_grad():
        a_next, log_pi_next = textbook_sample(actor, next_obs, noise_next)
        q_next = torch.min(*target(next_obs, a_next))
        y = reward + GAMMA * (1 - terminated) * (q_next - alpha * log_pi_next)
    out["y"] = y
    j_q = sum(((q - y) ** 2).mean() for q in critic(obs, action))
    out["critic_loss"] = j_q.detach()
    grads = torch.autograd.grad(j_q, list(critic.parameters()))
    with torch.no_grad():
        for p, g in zip(critic.parameters(), grads):
            p.sub_(LR * g)
    out["critic"] = [p.detach().clone() for p in critic.parameters()]

    a_now, log_pi_now = textbook_sample(actor, obs, noise_now)
    j_pi = (alpha * log_pi_now - torch.min(*critic(obs, a_now))).mean()
    grads = torch.autograd.grad(j_pi, list(actor.parameters()))
    out["actor"] = [(p - LR * g).detach() for p, g in zip(actor.parameters(), grads)]

    gap = log_pi_now.detach() + learner.target_entropy
    j_alpha = -(log_alpha.exp() * gap).mean()
    (g,) = torch.autograd.grad(j_alpha, [log_alpha])
    out["log_alpha"] = (log_alpha - LR * g).item()
    out["log_alpha_step"] = -LR * g.item()

    out["target"] = [
        t + TAU * (c - t) for t, c in zip(target.parameters(), out["critic"])
    ]
    return out


def updated(sac, learner, batch, seed: int) -> torch.Tensor:
    torch.manual_seed(seed)
    return sac.sac_update(learner, batch, GAMMA, TAU)


def assert_params(got, want, atol=2e-5):
    got = [p.detach() for p in got]
    assert len(got) == len(want)
    for g, w in zip(got, want):
        torch.testing.assert_close(g, w, rtol=0, atol=atol)


def moved(before, after) -> float:
    return max((a - b).abs().max().item() for a, b in zip(before, after))


def test_the_case_can_tell_min_from_max_and_the_targets_from_the_critics(sac):
    learner, (obs, action, _, next_obs, _) = make_learner(sac), make_batch()
    with torch.no_grad():
        for critic in (learner.critic, learner.critic_target):
            for x in (obs, next_obs):
                q1, q2 = critic(x, action)
                assert (q1 < q2).any() and (q1 > q2).any()
        assert not torch.allclose(
            learner.critic(next_obs, action)[0],
            learner.critic_target(next_obs, action)[0],
            atol=1e-2,
        )


def test_the_critics_step_onto_the_soft_bellman_target_of_the_target_critics(sac):
    learner, batch = make_learner(sac), make_batch()
    want = textbook_update(learner, batch, seed=11)
    before = [p.detach().clone() for p in learner.critic.parameters()]
    loss = updated(sac, learner, batch, seed=11)
    assert not loss.requires_grad  # the loss is handed back for the log, detached
    assert loss.item() == pytest.approx(want["critic_loss"].item(), abs=1e-5)
    assert_params(learner.critic.parameters(), want["critic"])
    assert moved(before, want["critic"]) > 100 * 2e-5  # a step the check can see
    fell = batch[4][:, 0] == 1.0  # no future after a fall: the target is the reward
    assert torch.equal(want["y"][fell], batch[2][fell])


def test_the_actor_steps_along_alpha_log_pi_minus_the_smaller_stepped_critic(sac):
    learner, batch = make_learner(sac), make_batch()
    want = textbook_update(learner, batch, seed=12)
    before = [p.detach().clone() for p in learner.actor.parameters()]
    updated(sac, learner, batch, seed=12)
    assert_params(learner.actor.parameters(), want["actor"])
    assert moved(before, want["actor"]) > 100 * 2e-5


def test_the_temperature_steps_along_its_loss(sac):
    learner, batch = make_learner(sac), make_batch()
    want = textbook_update(learner, batch, seed=13)
    updated(sac, learner, batch, seed=13)
    assert abs(want["log_alpha_step"]) > 1e-3
    assert learner.log_alpha.item() == pytest.approx(want["log_alpha"], abs=1e-6)


@pytest.mark.parametrize(
    "target_entropy, direction",
    [(+30.0, +1), (-30.0, -1)],
    ids=["entropy_below_target_raises_alpha", "entropy_above_target_lowers_alpha"],
)
def test_the_temperature_rises_while_the_entropy_is_below_its_target(
    sac, target_entropy, direction
):
    """The policy's entropy -log pi (a few nats here) is far below a target of +30
    nats and far above one of -30."""
    learner, batch = make_learner(sac), make_batch()
    learner.target_entropy = target_entropy
    before = learner.log_alpha.item()
    updated(sac, learner, batch, seed=14)
    assert np.sign(learner.log_alpha.item() - before) == direction


def test_a_fixed_temperature_stays_put_and_the_rest_steps_the_same(sac):
    learner, batch = make_learner(sac, autotune=False), make_batch()
    want = textbook_update(learner, batch, seed=15)
    before = learner.log_alpha.item()
    updated(sac, learner, batch, seed=15)
    assert learner.log_alpha.item() == before
    assert_params(learner.critic.parameters(), want["critic"])
    assert_params(learner.actor.parameters(), want["actor"])


def test_the_targets_move_tau_of_the_way_to_the_stepped_critics(sac):
    learner, batch = make_learner(sac), make_batch()
    want = textbook_update(learner, batch, seed=16)
    updated(sac, learner, batch, seed=16)
    assert_params(learner.critic_target.parameters(), want["target"], atol=1e-6)
    assert all(not p.requires_grad for p in learner.critic_target.parameters())


def test_each_loss_moves_only_its_own_parameters(sac):
    """The critics' loss reaches neither the actor nor the temperature, the actor's
    leaves the critics where their own step put them, and no gradient reaches the
    targets: each group ends where its own loss alone sends it."""
    learner, batch = make_learner(sac), make_batch()
    want = textbook_update(learner, batch, seed=17)
    updated(sac, learner, batch, seed=17)
    assert_params(learner.critic.parameters(), want["critic"])
    assert_params(learner.actor.parameters(), want["actor"])
    assert_params(learner.critic_target.parameters(), want["target"], atol=1e-6)
    assert learner.log_alpha.item() == pytest.approx(want["log_alpha"], abs=1e-6)
    assert all(p.grad is None for p in learner.critic_target.parameters())


def test_the_critics_keep_learning_update_after_update(sac):
    """The actor's loss freezes the critics only while it runs: a second update (its
    own textbook step from where the first left off) moves them again."""
    learner = make_learner(sac)
    updated(sac, learner, make_batch(0), seed=18)
    batch = make_batch(1)
    want = textbook_update(learner, batch, seed=19)
    updated(sac, learner, batch, seed=19)
    assert all(p.requires_grad for p in learner.critic.parameters())
    assert_params(learner.critic.parameters(), want["critic"])
    assert_params(learner.actor.parameters(), want["actor"])
