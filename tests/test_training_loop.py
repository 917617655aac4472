"""The training loop every chapter shows (sac.py's `train` region; walk.py's and
randomize.py's are the same bytes, which the build checks), held to what its comments
and the pages say: warm-up acts at random from the run's generator and never asks the
actor; after it the action is the actor's sample; each transition is stored with
`terminated`, never `truncated`; an episode that ends either way is reset before the
next step; one SAC update per step after learning_starts; an evaluation at every
multiple of eval_every before the last step; the same seed, the same run.

Each run is a real tiny one on the pendulum (real networks, real updates, real
evaluations) with spies around the pieces the loop calls: the env reports `truncated`
and `terminated` at steps the test picks, and every call is recorded in order."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
import torch
from sac_helpers import load_sac

from common.formats import run_record

TOTAL, STARTS, EVERY = 60, 20, 15
"""Sixty env steps, the first twenty at random, evaluations at 15, 30 and 45 (60 is
the final one: a multiple of eval_every that is the last step)."""
ENDS = {12: "truncated", 33: "terminated"}
"""The env steps at which the spied env ends its episode, one each way (the pendulum
itself only truncates, after 200 steps)."""


@pytest.fixture(scope="module")
def sac():
    return load_sac()


def config(sac, out: Path, **changes):
    tiny = {
        "total_steps": TOTAL,
        "learning_starts": STARTS,
        "eval_every": EVERY,
        "eval_episodes": 1,
        "final_eval_episodes": 1,
        "hidden_dim": 8,
        "batch_size": 8,
        "gamma": 0.9,  # not the defaults, so a default in their place shows
        "tau": 0.05,
        "lr": 0.002,
        "alpha": 0.3,
        "device": "cpu",
    }
    return sac.Config(**{**tiny, "out": str(out), **changes})


class Stop(Exception):
    """Raised by a spy to end a run early, once what it checks has happened."""


class Spied:
    """One run of sac.train with every call the loop makes recorded in `events`, in
    order, around the real pieces."""

    def __init__(self, sac, monkeypatch, ends=ENDS, stop="", nan_at=None, device=None):
        self.events: list[tuple] = []
        self.parts: dict = {}
        self.calls: dict[str, list] = {
            "training_env": [],
            "reset": [],
            "pick_device": [],
            "set_threads": [],
            "act_device": [],
        }
        spy = self
        real_update, real_env = sac.sac_update, sac.training_env
        real_reset = sac.reset_training_episode
        real_pick, real_threads = sac.pick_device, sac.set_threads

        def pick_device(name):
            spy.calls["pick_device"].append(name)
            picked = real_pick(name)
            return picked if device is None else torch.device(device)

        def set_threads(threads):
            spy.calls["set_threads"].append(threads)
            return real_threads(threads)

        class Env:
            """The real env, but ending its episode at the steps in `ends`."""

            def __init__(self, env):
                self.env, self.steps = env, 0

            def __getattr__(self, name):  # reset, snapshot, restore...
                return getattr(self.env, name)

            def step(self, action):
                self.steps += 1
                obs, reward, terminated, truncated, info = self.env.step(action)
                end = ends.get(self.steps)
                terminated = terminated or end == "terminated"
                truncated = truncated or end == "truncated"
                spy.events.append(
                    (
                        "step",
                        np.array(action),
                        obs.copy(),
                        reward,
                        terminated,
                        truncated,
                    )
                )
                return obs, reward, terminated, truncated, info

        def training_env(cfg, rng):
            spy.calls["training_env"].append((cfg, rng))
            spy.env = Env(real_env(cfg, rng))
            return spy.env

        def reset_training_episode(env, cfg, rng):
            spy.calls["reset"].append((env, cfg, rng))
            obs = real_reset(env, cfg, rng)
            spy.events.append(("reset", obs.copy()))
            return obs

        def sac_update(learner, batch, gamma, tau):
            log_alpha = learner.log_alpha.item()
            loss = real_update(learner, batch, gamma, tau)
            rows = torch.cat(batch, dim=1).numpy().copy()
            if nan_at is not None and spy.steps_ended() + 1 == nan_at:
                loss = torch.tensor(math.nan)
            spy.events.append(("update", rows, gamma, tau, loss, log_alpha))
            return loss

        class Run(sac.TrainingRun):
            def track(self, **parts):
                spy.parts = parts
                if stop == "after track":
                    raise Stop
                actor = parts["learner"].actor
                real_sample = actor.sample

                def sample(obs):
                    if obs.dim() == 1 and stop == "at the first action":
                        spy.calls["act_device"].append(obs.device)
                        raise Stop
                    out = real_sample(obs)
                    if obs.dim() == 1:  # the loop's own call, one observation
                        spy.events.append(("act", obs.clone(), out[0].clone()))
                    return out

                actor.sample = sample
                super().track(**parts)

            def check_loss(self, loss, step):
                spy.events.append(("check_loss", loss, step))
                super().check_loss(loss, step)

            def evaluate(self, step, obs):
                spy.events.append(("evaluate", step, np.array(obs)))
                super().evaluate(step, obs)

            def end_step(self, step, obs):
                spy.events.append(("end_step", step, np.array(obs)))
                super().end_step(step, obs)

        monkeypatch.setattr(sac, "TrainingRun", Run)
        monkeypatch.setattr(sac, "pick_device", pick_device)
        monkeypatch.setattr(sac, "set_threads", set_threads)
        monkeypatch.setattr(sac, "training_env", training_env)
        monkeypatch.setattr(sac, "reset_training_episode", reset_training_episode)
        monkeypatch.setattr(sac, "sac_update", sac_update)

    def steps_ended(self) -> int:
        return sum(e[0] == "end_step" for e in self.events)

    def of(self, kind: str) -> list[tuple]:
        return [e for e in self.events if e[0] == kind]

    def by_step(self) -> dict[int, list[tuple]]:
        """The events of each env step (1-based), from its action to its end_step."""
        steps, current = {}, []
        for e in self.events:
            current.append(e)
            if e[0] == "end_step":
                steps[e[1]] = current
                current = []
        return steps


def spied_run(sac, out: Path, ends=ENDS, stop="", nan_at=None, device=None, **flags):
    """A spied run of sac.train at `config` with `flags` changed; stopped "after
    track" (its parts built, no step taken) or "at the first action" when asked."""
    with pytest.MonkeyPatch.context() as mp:
        spy = Spied(sac, mp, ends, stop, nan_at, device)
        spy.out = out
        try:
            spy.record = sac.train(config(sac, out, **flags))
        except Stop:
            pass
    return spy


def check_warm_up_draws_uniform_actions_from_the_runs_generator_not_the_actor(sac, run):
    steps = run.by_step()
    warm = [
        next(e for e in steps[s] if e[0] == "step")[1] for s in range(1, STARTS + 1)
    ]
    assert not any(e[0] == "act" for s in range(1, STARTS + 1) for e in steps[s])
    # the run's generator, replayed: the first reset's seed, then one uniform draw per
    # step, and a reset seed after the truncation at step 12
    rng = np.random.default_rng(0)
    rng.integers(*sac.TRAINING_SEEDS)
    for s, action in enumerate(warm, start=1):
        want = rng.uniform(-1.0, 1.0, sac.ACT_DIM)
        assert action.shape == (sac.ACT_DIM,)
        np.testing.assert_array_equal(action, want)
        if s in ENDS:
            rng.integers(*sac.TRAINING_SEEDS)
    assert min(a.min() for a in warm) < -0.5 and max(a.max() for a in warm) > 0.5


def check_after_warm_up_each_action_is_the_actors_sample_of_the_current_obs(sac, run):
    steps = run.by_step()
    assert len(run.of("act")) == TOTAL - STARTS
    current = run.of("reset")[0][1]
    resets = iter(run.of("reset")[1:])
    for s in range(1, TOTAL + 1):
        kinds = [e[0] for e in steps[s]]
        stepped = steps[s][kinds.index("step")]
        if s > STARTS:
            act = steps[s][kinds.index("act")]
            assert kinds.index("act") < kinds.index("step")
            np.testing.assert_array_equal(act[1].numpy(), current.astype(np.float32))
            np.testing.assert_array_equal(stepped[1], act[2].double().numpy())
        current = stepped[2]
        if stepped[4] or stepped[5]:
            current = next(resets)[1]


def transitions(run) -> tuple[list[tuple], list[np.ndarray]]:
    """What the loop saw: each step's (obs, action, reward, next_obs, terminated,
    truncated), and the obs it held at each step's end."""
    resets = iter(run.of("reset"))
    current, seen, held = next(resets)[1], [], []
    for e in run.events:
        if e[0] == "step":
            _, action, next_obs, reward, terminated, truncated = e
            seen.append((current, action, reward, next_obs, terminated, truncated))
            current = next_obs
        elif e[0] == "reset":
            current = e[1]
        elif e[0] == "end_step":
            held.append(current)
    return seen, held


def check_the_buffer_holds_each_transition_with_terminated_never_truncated(sac, run):
    buffer = run.parts["buffer"]
    seen, _ = transitions(run)
    assert buffer.capacity == TOTAL and buffer.size == TOTAL == len(seen)
    for row, (obs, action, reward, next_obs, terminated, _) in zip(buffer.table, seen):
        want = np.concatenate([obs, action, [reward], next_obs, [float(terminated)]])
        np.testing.assert_array_equal(row, want.astype(np.float32))
    done = buffer.table[:, -1]
    for s, how in ENDS.items():
        assert done[s - 1] == float(how == "terminated"), how
    assert done.sum() == 1.0


def check_an_episode_that_ends_either_way_is_reset_before_the_next_step(sac, run):
    steps = run.by_step()
    assert len(run.of("reset")) == 1 + len(ENDS)
    for s in ENDS:
        kinds = [e[0] for e in steps[s]]
        assert kinds.index("step") < kinds.index("reset") < kinds.index("end_step")
    seen, held = transitions(run)
    for s in ENDS:  # the next step starts from the reset, not the episode's last obs
        assert not np.array_equal(seen[s][0], seen[s - 1][3])
    for s, (_, _, _, next_obs, *_) in enumerate(seen, start=1):
        if s not in ENDS:
            np.testing.assert_array_equal(held[s - 1], next_obs)


def check_one_update_per_step_after_learning_starts_from_what_is_stored(sac, run):
    cfg = config(sac, run.out)
    steps = run.by_step()
    table = run.parts["buffer"].table
    for s in range(1, TOTAL + 1):
        kinds = [e[0] for e in steps[s]]
        assert kinds.count("update") == (s > STARTS)
        if s <= STARTS:
            continue
        assert kinds.index("step") < kinds.index("update") < kinds.index("check_loss")
        _, rows, gamma, tau, loss, _ = steps[s][kinds.index("update")]
        assert (gamma, tau) == (cfg.gamma, cfg.tau) and len(rows) == cfg.batch_size
        stored = {r.tobytes() for r in table[:s]}  # this step's transition included
        assert all(r.tobytes() in stored for r in rows)
        _, checked, at = steps[s][kinds.index("check_loss")]
        assert checked is loss and at == s and torch.isfinite(loss)
    first = run.of("update")[0][1]
    assert len({r.tobytes() for r in first}) > 1  # a batch of draws, not one row


def check_the_learner_is_built_from_the_flags(sac, run):
    cfg, learner = config(sac, run.out), run.parts["learner"]
    first = learner.actor.net[0]
    assert (first.in_features, first.out_features) == (sac.OBS_DIM, cfg.hidden_dim)
    assert learner.critic.q1[0].out_features == cfg.hidden_dim
    for opt in (learner.actor_opt, learner.critic_opt, learner.alpha_opt):
        assert opt.param_groups[0]["lr"] == cfg.lr
    assert run.of("update")[0][5] == pytest.approx(math.log(cfg.alpha))
    assert learner.log_alpha.item() != pytest.approx(math.log(cfg.alpha))  # autotuned
    assert run.parts["rng"] is run.calls["training_env"][0][1]


def check_an_evaluation_at_every_multiple_of_eval_every_before_the_last_step(sac, run):
    evaluations = run.of("evaluate")
    assert [e[1] for e in evaluations] == list(range(EVERY, TOTAL, EVERY))
    _, held = transitions(run)
    for _, step, obs in evaluations:  # the obs the loop will act on next
        np.testing.assert_array_equal(obs, held[step - 1])
    assert [e[1] for e in run.of("end_step")] == list(range(1, TOTAL + 1))
    for (_, _, obs), want in zip(run.of("end_step"), held):
        np.testing.assert_array_equal(obs, want)
    with open(run.out / run_record.CURVE_FILE, newline="") as f:
        curve = [int(r["step"]) for r in csv.DictReader(f)]
    assert curve == [*range(EVERY, TOTAL, EVERY), TOTAL]
    assert run.record["final"]["per_start"]


def check_the_env_pieces_get_the_runs_config_and_generator(sac, run):
    """sac.py's env ignores both, but walk.py's reset reads the config's DR flags and
    randomize.py's env draws from the generator as it steps: the loop hands each the
    run's own."""
    cfg = config(sac, run.out)
    [(env_cfg, rng)] = run.calls["training_env"]
    assert env_cfg == cfg and isinstance(rng, np.random.Generator)
    assert run.parts == {
        "learner": run.parts["learner"],
        "buffer": run.parts["buffer"],
        "env": run.env,
        "rng": rng,
    }, "a checkpoint saves the learner, the buffer, the env and the generator"
    assert run.calls["set_threads"] == [cfg.threads]
    for env, reset_cfg, reset_rng in run.calls["reset"]:
        assert env is run.parts["env"] and reset_cfg == cfg and reset_rng is rng


def check_the_same_seed_gives_the_same_run_and_another_seed_another(sac, run):
    again = spied_run(sac, run.out.with_name("again"))
    other = spied_run(sac, run.out.with_name("other"), seed=1)
    table = run.parts["buffer"].table
    np.testing.assert_array_equal(again.parts["buffer"].table, table)
    same = again.parts["learner"].actor.state_dict()
    for name, tensor in run.parts["learner"].actor.state_dict().items():
        torch.testing.assert_close(same[name], tensor, rtol=0, atol=0)
    assert not np.array_equal(other.parts["buffer"].table, table)


CHECKS = [
    check_warm_up_draws_uniform_actions_from_the_runs_generator_not_the_actor,
    check_after_warm_up_each_action_is_the_actors_sample_of_the_current_obs,
    check_the_buffer_holds_each_transition_with_terminated_never_truncated,
    check_an_episode_that_ends_either_way_is_reset_before_the_next_step,
    check_one_update_per_step_after_learning_starts_from_what_is_stored,
    check_the_learner_is_built_from_the_flags,
    check_an_evaluation_at_every_multiple_of_eval_every_before_the_last_step,
    check_the_env_pieces_get_the_runs_config_and_generator,
    check_the_same_seed_gives_the_same_run_and_another_seed_another,
]


def test_one_spied_run_keeps_every_promise_of_the_loop(sac, tmp_path):
    """Every check of one spied run, in one test: the mutation score runs, for each
    mutant of `train`, only the tests it saw call `train`, and a run shared through a
    fixture is seen by the first test that asks for it alone."""
    run = spied_run(sac, tmp_path / "run")
    for check in CHECKS:
        check(sac, run)


def test_the_learner_the_buffer_and_each_observation_go_to_the_device_asked_for(
    sac, tmp_path
):
    """torch's meta device stands in for an accelerator (a device other than the CPU
    that every torch build has): what pick_device gives for --device holds the
    learner, the buffer's batches and the observation the actor is asked about. The
    run stops at that first action, before any arithmetic on meta tensors."""
    spy = spied_run(
        sac,
        tmp_path / "meta",
        stop="at the first action",
        device="meta",
        eval_every=2 * EVERY,  # no evaluation before the first action
    )
    meta = torch.device("meta")
    assert "cpu" in spy.calls["pick_device"]
    learner = spy.parts["learner"]
    for net in (learner.actor, learner.critic, learner.critic_target):
        assert all(p.device == meta for p in net.parameters())
    assert learner.log_alpha.device == meta and spy.parts["buffer"].device == meta
    assert spy.calls["act_device"] == [meta]


def test_the_replay_capacity_is_the_buffer_size_or_the_run_whichever_is_less(
    sac, tmp_path
):
    for size, want in ((TOTAL + 100, TOTAL), (TOTAL - 10, TOTAL - 10)):
        spy = spied_run(sac, tmp_path / str(size), stop="after track", buffer_size=size)
        buffer = spy.parts["buffer"]
        assert buffer.capacity == want and buffer.table.shape[0] == want


def test_a_fixed_temperature_is_built_without_its_optimizer(sac, tmp_path):
    flags = {"autotune": False, "alpha": 0.2}
    spy = spied_run(sac, tmp_path / "fixed", stop="after track", **flags)
    learner = spy.parts["learner"]
    assert learner.alpha_opt is None and not learner.log_alpha.requires_grad
    assert learner.log_alpha.item() == pytest.approx(math.log(0.2))


def test_a_non_finite_loss_stops_the_run_naming_its_step(sac, tmp_path):
    with pytest.raises(FloatingPointError, match="at step 25;"):
        spied_run(sac, tmp_path / "nan", nan_at=25)
