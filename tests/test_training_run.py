"""A training run's plumbing (common/training_run.py) held to its public contract, on
chapter 2.2's real pendulum, learner and measures (a quadruped where one can fall): a
loop of a few random steps (no gradient step, no training) through every call a
chapter's loop makes, then the pieces one by one. What is checked is what the docstrings
promise: the held-out starts, the snapshots and the record that vouches for them, the
log, Ctrl-C (in the loop and in the final evaluation), a crash or a non-finite loss, a
resume that continues bit for bit or refuses other flags, what a checkpoint keeps of
each part, and the clock and the CPU steal share across a resume (on a scripted clock
and /proc/stat)."""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import hashlib
import io
import json
import math
import os
import re
import signal
import sys
import time
import types
from pathlib import Path

import numpy as np
import onnx
import onnx.numpy_helper
import pytest
import torch
from sac_helpers import load_sac

from common import checkpoint, run_folder, training_run
from common.envs import robot_for_dir
from common.envs.pendulum import PendulumEnv
from common.formats import run_record
from common.training_run import (
    RESUME_MAY_CHANGE,
    Interrupted,
    RunError,
    TrainingRun,
    check_observations,
    command_line,
    curve_row,
    describe,
    emergence_line,
    eval_line,
    first_start,
    load_state,
    state_of,
    stays_up,
    write_csv,
)

REPO = Path(__file__).resolve().parents[1]
TOTAL, EVERY = 6, 3
"""Six env steps, an evaluation (and snapshot) at step 3, the final one at 6."""


@pytest.fixture(scope="module")
def sac():
    return load_sac()


def config(sac, out: Path, **changes):
    tiny = {
        "total_steps": TOTAL,
        "learning_starts": TOTAL - 1,
        "eval_every": EVERY,
        "eval_episodes": 2,
        "final_eval_episodes": 3,
        "hidden_dim": 8,
        "batch_size": 4,
        "device": "cpu",
    }
    return sac.Config(**{**tiny, "out": str(out), **changes})


def parts(sac, cfg):
    """A chapter's parts, as its loop tracks them, seeded by the config."""
    torch.manual_seed(cfg.seed)
    learner = sac.Learner(
        sac.OBS_DIM, sac.ACT_DIM, cfg.hidden_dim, cfg.lr, cfg.alpha, True, "cpu"
    )
    buffer = sac.ReplayBuffer(TOTAL, sac.OBS_DIM, sac.ACT_DIM, "cpu", cfg.seed)
    env, rng = PendulumEnv(), np.random.default_rng(cfg.seed)
    return {"learner": learner, "buffer": buffer, "env": env, "rng": rng}


def loop(
    sac, cfg, stop_at=None, nan_at=None, measures=None, tracked=None, each_step=None
):
    """A chapter's loop, minus the learning: random actions stored, an evaluation every
    EVERY steps; Ctrl-C (a real SIGINT to this process) after step `stop_at`, a
    non-finite critic loss at step `nan_at`. The parts it tracks land in `tracked`;
    `each_step(step)` is called as each step begins."""
    program, measures = Path(sac.__file__), measures or sac.measures(cfg)
    with TrainingRun(cfg, program, REPO, measures, "a test's header") as run:
        made = parts(sac, cfg)
        if tracked is not None:
            tracked.update(made)
        run.track(**made)
        env, rng, buffer = made["env"], made["rng"], made["buffer"]
        obs = run.start(env.reset(seed=int(rng.integers(2**31, 2**32))))
        for step in run.steps():
            if each_step is not None:
                each_step(step)
            action = rng.uniform(-1.0, 1.0, sac.ACT_DIM)
            next_obs, reward, terminated, _, _ = env.step(action)
            buffer.add(obs, action, reward, next_obs, terminated)
            obs = next_obs
            run.check_loss(torch.tensor(math.nan if step == nan_at else 0.0), step)
            if step % EVERY == 0 and step < cfg.total_steps:
                run.evaluate(step, obs)
            if step == stop_at:
                os.kill(os.getpid(), signal.SIGINT)
            run.end_step(step, obs)
        return run.finish()


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def whole_run(sac, tmp_path_factory):
    """A run never stopped: its config, folder, record, printed log and how long the
    call took. (Its first user is the test of it: mutmut credits a fixture's work to
    the first test that asks for it.)"""
    out = tmp_path_factory.mktemp("whole") / "run"
    cfg, printed, tracked = config(sac, out), io.StringIO(), {}
    began = time.perf_counter()
    with contextlib.redirect_stdout(printed):
        record = loop(sac, cfg, tracked=tracked)
    took = time.perf_counter() - began
    return cfg, out, record, printed.getvalue(), took, tracked


def onnx_step(path: Path) -> str:
    return {p.key: p.value for p in onnx.load(str(path)).metadata_props}["step"]


def test_a_run_measures_the_held_out_starts_and_vouches_for_every_file(sac, whole_run):
    cfg, out, record, printed, took, _ = whole_run
    outcome = robot_for_dir(sac.ENV_DIR).outcome
    assert record == json.loads((out / run_record.FILE).read_text())
    assert not (out / ".unfinished").exists() and not (out / "checkpoint.pt").exists()
    assert record["total_steps"] == TOTAL and record["seed"] == cfg.seed
    assert record["args"] == dataclasses.asdict(cfg)
    assert record["sha256"] == sac.file_hashes()  # the code that made it
    assert record["command"].startswith("python chapters/ch2.2_sac/sac.py")
    assert 0 < record["wall_clock_s"] <= took
    # every file it names is there, as written
    for name, digest in record["artifact_sha256"].items():
        assert sha256(out / name) == digest
    (snap,) = record["snapshots"]
    assert snap["step"] == EVERY
    for kind in ("onnx", "rollout"):
        assert sha256(out / snap[kind]) == snap["sha256"][kind]
    assert onnx_step(out / snap["onnx"]) == str(EVERY)
    assert onnx_step(out / "sac_actor.onnx") == str(TOTAL)

    # the fixed held-out starts: the curve's are the first of the final evaluation's
    seeds = [cfg.eval_seed + i for i in range(cfg.final_eval_episodes)]
    final = record["final"]
    assert [s["seed"] for s in final["per_start"]] == seeds
    with (out / run_record.CURVE_FILE).open() as f:
        curve = list(csv.DictReader(f))
    assert [int(r["step"]) for r in curve] == [EVERY, TOTAL]
    assert [int(r["episodes"]) for r in curve] == [2, 3]
    with (out / run_record.EVALS_FILE).open() as f:
        evals = list(csv.DictReader(f))
    at = {s: [int(r["seed"]) for r in evals if int(r["step"]) == s] for s in (3, 6)}
    assert at[EVERY] == seeds[:2] and at[TOTAL] == seeds
    assert [int(r["start"]) for r in evals if int(r["step"]) == EVERY] == [0, 1]
    assert set(record["baselines"]) == set(sac.measures(cfg).baselines(seeds))
    assert all(b["episodes"] == len(seeds) for b in record["baselines"].values())

    # the hero: the chapter's rule among the curve's starts, ranked among the final's
    index, rule = sac.lowest_start(seeds[: cfg.eval_episodes])
    hero = record["hero"]
    assert hero["seed"] == seeds[index] == record["evaluation"]["hero_seed"]
    assert record["evaluation"]["hero_rule"] == f"{rule}, fixed before training"
    assert hero["summary"] == final["per_start"][index]
    values = [s[outcome.measure] for s in final["per_start"]]
    assert hero["rank"] == 1 + sum(v > values[index] for v in values) and hero[
        "of"
    ] == len(seeds)

    # train.log is the log as printed, its lines as the record's numbers say
    log = (out / run_record.LOG_FILE).read_text().splitlines()
    assert log == printed.splitlines() and log[0] == "a test's header"
    assert eval_line(TOTAL, TOTAL, final, outcome) + "  (final: " in "\n".join(log)
    assert log[1].startswith(f"step {EVERY:>6}/{TOTAL}  ")
    (hero_line,) = [line for line in log if line.startswith("hero (")]
    assert f"seed {hero['seed']})" in hero_line
    assert f"{hero['rank']} of {len(seeds)} by" in hero_line
    for name in (*record["baselines"], "learned"):
        assert any(line.startswith(f"  {name} ") for line in log)
    assert emergence_line(record["emergence_step"], TOTAL, outcome) in log
    learned = [
        int(r["step"])
        for r in curve
        if float(r[f"{outcome.measure}_mean"]) > outcome.learned_above
    ]
    assert record["emergence_step"] == (learned[0] if learned else None)
    assert not any("stays up" in line for line in log)  # a pendulum cannot fall
    # the machine it ran on, and how long it took, as the record and the log say
    assert (
        run_record.validate(record, outcome.measures, tuple(record["baselines"])) == []
    )
    assert set(record["versions"]) == {  # docs/artifacts.md's run.json
        *("python", "torch", "mujoco", "onnx", "onnxruntime", "numpy", "scipy")
    }
    assert set(record["machine"]) == {
        *("platform", "processor", "cpu_count", "torch_threads", "device"),
        "cpu_steal_frac",
    }
    assert record["machine"]["device"] == "cpu"
    steal = record["machine"]["cpu_steal_frac"]
    assert 0.0 <= steal <= 1.0  # Linux counts CPU ticks (/proc/stat)
    minutes, rate = re.fullmatch(
        rf"wall clock: (\S+) min \((\d+) env steps/s\), CPU steal {steal:.1%}", log[-1]
    ).groups()
    assert float(minutes) == pytest.approx(record["wall_clock_s"] / 60, abs=0.051)
    assert abs(int(rate) - TOTAL / record["wall_clock_s"]) <= 1


def same_parts(a: dict, b: dict) -> None:
    """Two runs' parts hold the same state: learner, replay rows, env, generator."""
    for net in ("actor", "critic", "critic_target"):
        pairs = zip(
            getattr(a["learner"], net).parameters(),
            getattr(b["learner"], net).parameters(),
        )
        assert all(torch.equal(x, y) for x, y in pairs)
    assert a["buffer"].size == b["buffer"].size
    np.testing.assert_array_equal(a["buffer"].table, b["buffer"].table)
    np.testing.assert_array_equal(a["env"].data.qpos, b["env"].data.qpos)
    assert a["rng"].bit_generator.state == b["rng"].bit_generator.state


def test_ctrl_c_checkpoints_and_a_resume_ends_as_a_run_never_stopped(
    sac, whole_run, tmp_path
):
    """Ctrl-C after step 4, then --resume (with another thread count, which a resume
    may change): the parts and every file but the log (its wall-clock line differs run
    to run) are the same as the run's that was never stopped."""
    out = tmp_path / "run"
    handler = signal.getsignal(signal.SIGINT)
    with pytest.raises(Interrupted) as stopped:
        loop(sac, config(sac, out), stop_at=4)
    assert signal.getsignal(signal.SIGINT) == handler  # the run gives Ctrl-C back
    assert str(stopped.value) == (
        f"interrupted at step 4/6: checkpoint written to {out / 'checkpoint.pt'}; "
        "continue with the same flags plus --resume"
    )
    assert checkpoint.load(out / "checkpoint.pt")["state"]["step"] == 4
    resumed = {}
    record = loop(sac, config(sac, out, resume=True, threads=2), tracked=resumed)
    same_parts(resumed, whole_run[5])
    whole = whole_run[2]
    hashed = [
        n
        for n in run_record.hashed_artifacts("sac_actor.onnx")
        if n != run_record.LOG_FILE
    ]
    for name in hashed:
        assert record["artifact_sha256"][name] == whole["artifact_sha256"][name]
    assert record["snapshots"] == whole["snapshots"]
    assert record["final"] == whole["final"]
    assert record["args"]["resume"] is False  # the run's flags, not its resume's
    log = (out / run_record.LOG_FILE).read_text().splitlines()
    assert f"resumed from {out / 'checkpoint.pt'} at step 4" in log


class Gpus:
    """A machine's CUDA generators, as torch.cuda shows them to common/training_run.py
    (one state per device), on a machine that has none: what a checkpoint must keep
    of them, and a resume give back, is then known exactly. Setting the states
    iterates over them, as torch.cuda.set_rng_state_all does, so None is a
    TypeError."""

    def __init__(self, monkeypatch, *seeds: int):
        self.seed(*seeds)
        cuda = types.SimpleNamespace(
            is_available=lambda: True,
            get_rng_state_all=lambda: [s.clone() for s in self.states],
            set_rng_state_all=self.set_all,
        )
        monkeypatch.setattr(training_run, "torch", WithCuda(cuda=cuda))

    def seed(self, *seeds: int) -> None:
        """Each device's generator at a state of its own, one device per seed."""
        self.states = [torch.Generator().manual_seed(s).get_state() for s in seeds]

    def set_all(self, states) -> None:
        self.states = [torch.as_tensor(s).clone() for s in states]

    def are(self, states) -> bool:
        return len(states) == len(self.states) and all(
            torch.equal(a, b) for a, b in zip(states, self.states)
        )


class WithCuda(types.SimpleNamespace):
    """torch, but for its `cuda` namespace."""

    def __getattr__(self, name):
        return getattr(torch, name)


def test_where_cuda_is_a_checkpoint_keeps_its_generators_and_a_resume_restores_them(
    sac, tmp_path, monkeypatch
):
    """A resume continues bit for bit only if the GPU's generators continue too: the
    checkpoint holds each device's state, and a resume sets exactly those states back,
    whatever the generators drew in between."""
    gpus, out = Gpus(monkeypatch, 1, 2), tmp_path / "run"
    with pytest.raises(Interrupted):
        loop(sac, config(sac, out), stop_at=4)
    saved = list(gpus.states)
    assert gpus.are(checkpoint.load(out / "checkpoint.pt")["cuda_rng"])
    gpus.seed(7, 8)  # the generators moved on meanwhile
    loop(sac, config(sac, out, resume=True))
    assert gpus.are(saved)


def test_a_checkpoint_made_without_cuda_resumes_where_cuda_is_and_leaves_it_be(
    sac, tmp_path, monkeypatch
):
    """A run stopped on a CPU machine has no GPU generators to give back: resumed on a
    machine with CUDA it continues, and the GPU's generators stay as they were."""
    out = tmp_path / "run"
    with pytest.raises(Interrupted):
        loop(sac, config(sac, out), stop_at=4)
    assert checkpoint.load(out / "checkpoint.pt")["cuda_rng"] is None
    gpus = Gpus(monkeypatch, 3)
    before = list(gpus.states)
    loop(sac, config(sac, out, resume=True))
    assert gpus.are(before)


class Machine:
    """The run's clock and the kernel's CPU ticks, as a script: seconds and ticks pass
    only when a test says, so what a run must count of them is known exactly. It
    stands in for time.perf_counter and common.run_output.cpu_ticks (a reading of
    /proc/stat) inside common/training_run.py alone."""

    def __init__(self, monkeypatch):
        self.seconds, self.steal, self.total = 5000.0, 0, 0
        self.readable = True
        clock = types.SimpleNamespace(perf_counter=lambda: self.seconds)
        monkeypatch.setattr(training_run, "time", clock)
        monkeypatch.setattr(training_run, "cpu_ticks", self.cpu_ticks)

    def cpu_ticks(self) -> tuple[int, int] | None:
        """(stolen, all) ticks so far, as cpu_ticks() reads them; None where /proc/stat
        cannot be read."""
        return (self.steal, self.total) if self.readable else None

    def passes(self, seconds: float, steal: int, total: int) -> None:
        self.seconds += seconds
        self.steal += steal
        self.total += total


def scripted(sac, cfg, machine: Machine, ran: list, readable_from=1):
    """What a step and the final evaluation take on the scripted machine, each step's
    steal share its own (a quarter second each; step n loses n of its 100 ticks), kept
    in `ran`; /proc/stat readable from step `readable_from` on (None: never).
    Returns (each_step, measures) for loop()."""

    def each_step(step):
        machine.readable = readable_from is not None and step >= readable_from
        ran.append((step, (0.25, step, 100)))
        machine.passes(*ran[-1][1])

    measures = sac.measures(cfg)

    def baselines(seeds):
        ran.append(("final", (0.75, 50, 100)))
        machine.passes(*ran[-1][1])
        return measures.baselines(seeds)

    return each_step, dataclasses.replace(measures, baselines=baselines)


def wall_line(seconds: float, steal: float | None) -> str:
    """The log's last line, as finish() promises it: minutes, env steps per second,
    and the steal share where the ticks were read."""
    line = f"wall clock: {seconds / 60:.1f} min ({TOTAL / seconds:.0f} env steps/s)"
    return line + (f", CPU steal {steal:.1%}" if steal is not None else "")


def test_a_resumed_runs_clock_and_steal_share_count_its_running_not_its_pause(
    sac, tmp_path, monkeypatch
):
    """Ctrl-C after step 4, a long pause (while other machines steal most of the CPU),
    then --resume: the record's wall_clock_s and cpu_steal_frac (docs/artifacts.md: the
    steal share of the run's CPU time) and the log's last line count the steps before
    the stop, those after the resume and the final evaluation; not the pause."""
    machine, ran, out = Machine(monkeypatch), [], tmp_path / "run"
    cfg = config(sac, out)
    each_step, measures = scripted(sac, cfg, machine, ran)
    with pytest.raises(Interrupted):
        loop(sac, cfg, stop_at=4, each_step=each_step, measures=measures)
    machine.passes(600.0, 540, 600)  # stopped: the machine's clock and ticks go on
    resumed = config(sac, out, resume=True)
    each_step, measures = scripted(sac, resumed, machine, ran)
    record = loop(sac, resumed, each_step=each_step, measures=measures)
    assert [when for when, _ in ran] == [*range(1, TOTAL + 1), "final"]
    seconds, steal, total = (sum(x) for x in zip(*(took for _, took in ran)))
    assert record["wall_clock_s"] == seconds
    assert record["machine"]["cpu_steal_frac"] == steal / total
    log = (out / run_record.LOG_FILE).read_text().splitlines()
    assert log[-1] == wall_line(seconds, steal / total)


@pytest.mark.parametrize("readable_from", [None, 1])
def test_ticks_that_cannot_be_read_give_no_steal_share_or_leave_their_stretch_out(
    sac, tmp_path, monkeypatch, readable_from
):
    """Where /proc/stat cannot be read (off Linux) the record's cpu_steal_frac is null
    and the log's last line names no steal. Where it cannot be read as the run starts,
    the stretch that reading begins (the steps up to the first evaluation's
    checkpoint) is left out and the rest still counts."""
    machine, ran = Machine(monkeypatch), []
    machine.readable = False
    cfg = config(sac, tmp_path / "run")
    each_step, measures = scripted(sac, cfg, machine, ran, readable_from)
    record = loop(sac, cfg, each_step=each_step, measures=measures)
    seconds = sum(took[0] for _, took in ran)
    if readable_from is None:
        share = None
    else:
        read = [took for when, took in ran if when == "final" or when > EVERY]
        share = sum(t[1] for t in read) / sum(t[2] for t in read)
    assert record["machine"]["cpu_steal_frac"] == share
    assert record["wall_clock_s"] == seconds
    log = (tmp_path / "run" / run_record.LOG_FILE).read_text().splitlines()
    assert log[-1] == wall_line(seconds, share)


def test_a_non_finite_loss_leaves_the_last_evaluations_checkpoint(sac, tmp_path):
    out = tmp_path / "run"
    with pytest.raises(FloatingPointError, match="critic loss is nan at step 4;"):
        loop(sac, config(sac, out), nan_at=4)
    saved = checkpoint.load(out / "checkpoint.pt")
    assert saved["state"]["step"] == EVERY
    assert saved["obs"].shape == (sac.OBS_DIM,)


def test_ctrl_c_in_the_final_evaluation_resumes_straight_into_it(sac, tmp_path):
    """The last step is checkpointed before finish(), so an interrupted finish leaves
    --out as it was and a resume takes no step: it goes straight to the final
    evaluation. A flag the checkpoint names that this script no longer has is no
    difference."""
    out, cfg = tmp_path / "run", config(sac, tmp_path / "run")
    measures = sac.measures(cfg)

    def interrupted(seeds):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        loop(sac, cfg, measures=dataclasses.replace(measures, baselines=interrupted))
    assert not (out / run_record.FILE).exists()
    saved = checkpoint.load(out / "checkpoint.pt")
    assert saved["state"]["step"] == TOTAL
    saved["config"]["a_flag_since_removed"] = 1
    checkpoint.save(out / "checkpoint.pt", saved)
    record = loop(sac, config(sac, out, resume=True))
    assert record["total_steps"] == TOTAL and (out / run_record.FILE).is_file()


def test_emergence_is_the_first_evaluation_past_the_outcomes_level(sac, tmp_path):
    """The reference run's trained actor (policies/ch2.2_sac, which balances: the
    chapter's claim) put into the learner: every evaluation is past the level, and
    emergence is the first of them."""
    reference = REPO / "policies" / "ch2.2_sac"
    actor = json.loads((reference / run_record.FILE).read_text())["actor"]
    trained = onnx.load(str(reference / actor))
    weights = {t.name: onnx.numpy_helper.to_array(t) for t in trained.graph.initializer}
    cfg = config(sac, tmp_path / "run", hidden_dim=weights["w0"].shape[0])

    def export(actor, path, step, obs):
        layers = [m for m in actor.net if isinstance(m, torch.nn.Linear)]
        with torch.no_grad():
            for i, layer in enumerate(layers):
                w, b = (torch.tensor(weights[f"{x}{i}"]) for x in "wb")
                layer.weight[: len(w)], layer.bias[: len(b)] = w, b
        run_export(actor, path, step, obs)

    run_export = sac.measures(cfg).export
    measures = dataclasses.replace(sac.measures(cfg), export=export)
    record = loop(sac, cfg, measures=measures)
    outcome = robot_for_dir(sac.ENV_DIR).outcome
    assert record["final"][outcome.measure]["mean"] > outcome.learned_above
    assert record["emergence_step"] == EVERY


def test_a_run_that_crashed_in_an_evaluation_resumes_and_redoes_it(sac, tmp_path):
    """A crash after the evaluation made its snapshot folder (an export that failed)
    resumes from the checkpoint before it, and the evaluation runs again."""
    out = tmp_path / "run"
    with pytest.raises(Interrupted):
        loop(sac, config(sac, out), stop_at=1)
    cfg = config(sac, out, resume=True)
    measures = sac.measures(cfg)

    def failing_export(actor, path, step, obs):
        raise OSError("the disk is full")

    with pytest.raises(OSError, match="the disk is full"):
        loop(sac, cfg, measures=dataclasses.replace(measures, export=failing_export))
    assert (out / ".unfinished" / run_record.snapshot_dir(EVERY)).is_dir()
    record = loop(sac, cfg)
    assert [s["step"] for s in record["snapshots"]] == [EVERY]


def test_a_resume_with_other_flags_is_refused_naming_each(sac, tmp_path):
    """Only the flags that change what a run computes count: the folder may have been
    moved, the thread count may differ."""
    with pytest.raises(Interrupted):
        loop(sac, config(sac, tmp_path / "run"), stop_at=1)
    moved = tmp_path / "moved"
    (tmp_path / "run").rename(moved)
    assert {"threads", "out"} <= set(RESUME_MAY_CHANGE)
    with pytest.raises(RunError) as refused:
        loop(sac, config(sac, moved, resume=True, seed=5, hidden_dim=4, threads=3))
    assert str(refused.value) == (
        "--resume with other flags than the checkpoint's: --seed was 0, now 5, "
        "--hidden_dim was 8, now 4"
    )


def test_a_resume_from_a_broken_checkpoint_says_start_over(sac, tmp_path):
    out = tmp_path / "run"
    with pytest.raises(Interrupted):
        loop(sac, config(sac, out), stop_at=1)
    checkpoint.save(out / "checkpoint.pt", {"config": [1]})
    with pytest.raises(RunError) as refused:
        loop(sac, config(sac, out, resume=True))
    assert str(refused.value) == (
        f"{out / 'checkpoint.pt'} is not a checkpoint of this script (its config is a "
        "list, not a dict); delete it and start over with --fresh"
    )
    checkpoint.save(out / "checkpoint.pt", {"nothing": 1})
    with pytest.raises(RunError, match=r"\(it has no 'config'\); delete it"):
        loop(sac, config(sac, out, resume=True))
    checkpoint.save(
        out / "checkpoint.pt", {"config": dataclasses.asdict(config(sac, out))}
    )
    with pytest.raises(RunError) as refused:
        loop(sac, config(sac, out, resume=True))
    assert str(refused.value) == (
        f"{out / 'checkpoint.pt'} does not fit this run (it has no 'parts'); "
        "delete it and start over with --fresh"
    )
    # --fresh starts over, and the record gives the run's flags, not the restart's
    record = loop(sac, config(sac, out, fresh=True))
    assert record["args"]["fresh"] is False and record["args"]["resume"] is False


def test_a_resume_whose_staged_snapshot_changed_is_refused(sac, tmp_path):
    out = tmp_path / "run"
    with pytest.raises(Interrupted):
        loop(sac, config(sac, out), stop_at=EVERY)
    snapshot = out / ".unfinished" / run_record.snapshot_dir(EVERY)
    rollout = next(p for p in snapshot.iterdir() if p.suffix == ".json")
    rollout.write_text("{}")
    with pytest.raises(RunError) as refused:
        loop(sac, config(sac, out, resume=True))
    assert str(refused.value) == (
        f"{rollout}, which the checkpoint's run has written, is missing or changed; "
        "start over with --fresh"
    )


@pytest.mark.parametrize(
    "edit, why",
    [
        (  # T35: more rows believed than saved: it would sample all-zero rows
            lambda blob: blob["parts"]["buffer"].update(size=5),
            "replay size 5 and next row 2 do not fit its 2 saved rows of 6",
        ),
        (
            lambda blob: blob["parts"]["buffer"].update(next=4),
            "replay size 2 and next row 4 do not fit its 2 saved rows of 6",
        ),
        (  # a full ring believed where two rows were saved
            lambda blob: blob["parts"]["buffer"].update(size=6),
            "replay size 6 and next row 2 do not fit its 2 saved rows of 6",
        ),
        (  # a count of rows is a whole number, not one that equals it
            lambda blob: blob["parts"]["buffer"].update(size=2.0),
            "replay size 2.0 and next row 2 do not fit its 2 saved rows of 6",
        ),
        (  # T36: it would train past --total_steps, and its record would not say
            lambda blob: blob["state"].update(step=-50),
            "its step is -50, outside this run's 0 to 6 (--total_steps)",
        ),
        (  # T37: it would end at once, its record claiming a whole run
            lambda blob: blob["state"].update(step=10**12),
            f"its step is {10**12}, outside this run's 0 to 6 (--total_steps)",
        ),
        (
            lambda blob: blob["state"].update(step=2.0),
            "its step is 2.0, not a whole number",
        ),
    ],
)
def test_a_checkpoint_whose_numbers_disagree_is_refused(sac, tmp_path, edit, why):
    """T35, T36, T37: a checkpoint's step lies within the run, and its replay buffer's
    size and next row are those of the rows it saved."""
    out = tmp_path / "run"
    with pytest.raises(Interrupted):
        loop(sac, config(sac, out), stop_at=2)
    blob = checkpoint.load(out / "checkpoint.pt")
    edit(blob)
    checkpoint.save(out / "checkpoint.pt", blob)
    with pytest.raises(RunError) as refused:
        loop(sac, config(sac, out, resume=True))
    assert str(refused.value) == (
        f"{out / 'checkpoint.pt'} does not fit this run ({why}); "
        "delete it and start over with --fresh"
    )


def test_a_full_rings_next_row_lies_inside_it(sac, tmp_path):
    """Stopped at the last step, the replay is a full ring (its six rows of six) and
    its next row wraps to 0: it resumes; a next row one past the ring's end is
    refused."""
    out = tmp_path / "run"
    with pytest.raises(Interrupted):
        loop(sac, config(sac, out), stop_at=TOTAL)
    blob = checkpoint.load(out / "checkpoint.pt")
    assert (blob["parts"]["buffer"]["size"], blob["parts"]["buffer"]["next"]) == (6, 0)
    blob["parts"]["buffer"]["next"] = 6
    checkpoint.save(out / "checkpoint.pt", blob)
    with pytest.raises(RunError, match="replay size 6 and next row 6 do not fit"):
        loop(sac, config(sac, out, resume=True))
    blob["parts"]["buffer"]["next"] = 0
    checkpoint.save(out / "checkpoint.pt", blob)
    assert loop(sac, config(sac, out, resume=True))["total_steps"] == TOTAL


def test_a_finished_run_of_other_flags_is_replaced_only_with_fresh(sac, tmp_path):
    """T43: a chapter's default --out is its committed reference; a trial run with
    another budget may not replace it without a word. The same flags (threads aside)
    retrain it; --fresh replaces it."""
    out = tmp_path / "run"
    first = loop(sac, config(sac, out))
    actor = (out / first["actor"]).read_bytes()
    with pytest.raises(RunError) as refused:
        loop(sac, config(sac, out, total_steps=9, batch_size=2))
    assert str(refused.value) == (
        f"--out {out} holds a finished run with other flags (--total_steps was 6, "
        "now 9, --batch_size was 4, now 2); choose another --out, or add --fresh to "
        "replace it"
    )
    assert (out / first["actor"]).read_bytes() == actor  # nothing was touched
    assert json.loads((out / "run.json").read_text()) == first
    assert loop(sac, config(sac, out, threads=2))["total_steps"] == TOTAL
    assert loop(sac, config(sac, out, total_steps=9, fresh=True))["total_steps"] == 9


def test_a_folder_the_run_cannot_claim_is_a_run_error_and_ctrl_c_is_given_back(
    sac, tmp_path
):
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    (theirs / "notes.txt").write_text("mine")
    handler = signal.getsignal(signal.SIGINT)
    with pytest.raises(RunError, match="holds files that no training run wrote"):
        loop(sac, config(sac, theirs))
    assert signal.getsignal(signal.SIGINT) == handler


# -- the calls one by one --------------------------------------------------------------


def test_the_steps_are_one_based_and_a_non_finite_loss_stops_the_run(sac, tmp_path):
    relative = os.path.relpath(tmp_path / "run", REPO)  # --out relative to the repo
    cfg = config(sac, relative)
    program = Path(sac.__file__)
    with TrainingRun(cfg, program, REPO, sac.measures(cfg), "h") as run:
        assert (tmp_path / "run" / run_folder.MARKER).is_file()
        assert list(run.steps()) == list(range(1, TOTAL + 1))
        assert run.held_out_seeds(3) == [cfg.eval_seed + i for i in range(3)]
        run.check_loss(torch.tensor(1e30), step=2)  # large is not broken
        for bad in (float("nan"), float("inf")):
            with pytest.raises(FloatingPointError) as stopped:
                run.check_loss(torch.tensor(bad), step=7)
            assert str(stopped.value).startswith(f"critic loss is {bad} at step 7;")
            where = tmp_path / "run" / "checkpoint.pt"
            assert str(stopped.value).endswith(f"is kept at {where}")


def test_a_checkpoint_keeps_each_part_and_gives_it_back(sac, tmp_path):
    cfg = config(sac, tmp_path)
    saved = parts(sac, cfg)
    learner, buffer, env, rng = (saved[k] for k in ("learner", "buffer", "env", "rng"))
    env.reset(seed=3)
    for i in range(TOTAL):  # full: a resume must take a full buffer back
        buffer.add(
            np.full(sac.OBS_DIM, i),
            np.full(sac.ACT_DIM, i),
            i,
            env.step(np.zeros(sac.ACT_DIM))[0],
            False,
        )
    batch = buffer.sample(4)
    sac.sac_update(learner, batch, 0.9, 0.1)  # the optimizers hold moments now
    checkpoint.save(tmp_path / "c.pt", {n: state_of(p) for n, p in saved.items()})
    fresh = parts(sac, dataclasses.replace(cfg, seed=1))
    blob = checkpoint.load(tmp_path / "c.pt")
    for name, part in fresh.items():
        load_state(part, blob[name])
    a, b = saved["learner"], fresh["learner"]
    for net in ("actor", "critic", "critic_target"):
        for x, y in zip(getattr(a, net).parameters(), getattr(b, net).parameters()):
            assert torch.equal(x, y)
    assert torch.equal(a.log_alpha, b.log_alpha)
    for opt in ("actor_opt", "critic_opt", "alpha_opt"):
        want, got = (getattr(x, opt).state_dict()["state"] for x in (a, b))
        assert want.keys() == got.keys() and want
        for i in want:  # Adam's moments and step count, per parameter
            assert all(torch.equal(want[i][k], got[i][k]) for k in want[i])
    assert fresh["buffer"].size == TOTAL
    assert fresh["buffer"].next == buffer.next
    np.testing.assert_array_equal(fresh["buffer"].table, buffer.table)
    for x, y in zip(fresh["buffer"].sample(4), buffer.sample(4)):
        assert torch.equal(x, y)  # the same draws from here on
    assert fresh["rng"].integers(2**62) == rng.integers(2**62)
    step = np.full(sac.ACT_DIM, 0.5)
    np.testing.assert_array_equal(fresh["env"].step(step)[0], env.step(step)[0])


def test_a_part_of_another_shape_is_refused(sac, tmp_path):
    with pytest.raises(ValueError, match=r"a tensor of shape \(3,\), not \(2,\)"):
        load_state(torch.zeros(2), torch.zeros(3))
    buffer = sac.ReplayBuffer(4, 2, 1, "cpu", 0)
    wide = sac.ReplayBuffer(4, 3, 1, "cpu", 0)
    with pytest.raises(
        ValueError, match=r"replay rows of shape \(0, 9\), not \(4, 7\)"
    ):
        load_state(buffer, state_of(wide))


def test_the_export_is_checked_on_stored_observations_spread_over_the_buffer(sac):
    buffer = sac.ReplayBuffer(1000, 2, 1, "cpu", 0)
    for i in range(700):
        buffer.add(np.array([i, -i]), np.zeros(1), 0.0, np.zeros(2), False)
    obs = check_observations(buffer)
    assert obs.shape == (300, 2)
    assert obs[0, 0] == 0 and obs[-1, 0] == 699  # the first and the last stored
    assert np.all(np.diff(obs[:, 0]) > 0) and np.all(obs[:, 1] == -obs[:, 0])
    small = sac.ReplayBuffer(10, 2, 1, "cpu", 0)
    for i in range(3):
        small.add(np.array([i, i]), np.zeros(1), 0.0, np.zeros(2), False)
    assert check_observations(small)[:, 0].tolist() == [0, 1, 2]


# -- what the log and the files say ----------------------------------------------------


def aggregate(outcome) -> dict:
    from common.stats import aggregate as aggregate_of

    summaries = [
        {outcome.measure: v, "episode_return": 10 * v, "length": 200, "terminated": t}
        for v, t in ((1.0, False), (2.0, True), (4.0, False), (5.0, True))
    ]
    return aggregate_of(summaries, outcome.measures)


@pytest.mark.parametrize("env", ["quadruped", "pendulum"])
def test_a_curve_row_has_the_curves_columns_from_the_evaluation(env):
    outcome = robot_for_dir(REPO / "common" / "envs" / env).outcome
    agg = aggregate(outcome)
    hero = agg["per_start"][2]
    row = curve_row(9, agg, hero, outcome.measure)
    assert tuple(row) == run_record.curve_columns(outcome.measure)
    m = outcome.measure
    assert row["step"] == 9 and row["episodes"] == 4
    assert row[f"{m}_mean"] == 3.0 and row[f"{m}_iqm"] == agg[m]["iqm"]
    assert row[f"{m}_sd"] == agg[m]["sd"] and row[f"{m}_iqm_low"] == agg[m]["iqm_low"]
    assert row[f"{m}_iqm_high"] == agg[m]["iqm_high"]
    assert row["episode_return_mean"] == 30.0
    assert row["episode_return_sd"] == agg["episode_return"]["sd"]
    assert row["stays_up_frac"] == 0.5 and row["length_mean"] == 200
    assert (row[f"hero_{m}"], row["hero_length"], row["hero_terminated"]) == (
        4.0,
        200,
        False,
    )


@pytest.mark.parametrize("env", ["quadruped", "pendulum"])
def test_an_evaluation_line_leads_with_the_outcome_and_counts_falls_where_they_happen(
    env,
):
    outcome = robot_for_dir(REPO / "common" / "envs" / env).outcome
    agg = aggregate(outcome)
    d, u = agg[outcome.measure], outcome.unit
    line = eval_line(40, 100, agg, outcome)
    assert line.startswith(
        f"step     40/100  {outcome.label} +3.000 ± {d['sd']:.3f}{u} "
    )
    assert f"(IQM {d['iqm']:+.3f} [{d['iqm_low']:+.3f}, {d['iqm_high']:+.3f}])" in line
    assert line.endswith("return   30.0")
    assert ("stays up 2/4" in line) == outcome.terminates
    assert stays_up(agg) == "stays up 2/4"


def test_where_episodes_can_end_early_each_baseline_line_counts_the_starts_kept_up(
    walk, keep_process_state, tmp_path
):
    """A quadruped can fall: finish()'s line for each baseline and for the learned
    actor ends with how many of the held-out starts stayed up, as the record counts
    them. (Chapter 2.5's walk.py for two env steps, no evaluation before the final.)"""
    cfg = walk.Config(
        total_steps=2,
        learning_starts=1,
        eval_every=2,
        eval_episodes=2,
        final_eval_episodes=3,
        hidden_dim=8,
        batch_size=2,
        threads=1,
        device="cpu",
        out=str(tmp_path / "run"),
    )
    with contextlib.redirect_stdout(io.StringIO()):
        record = walk.train(cfg)
    assert robot_for_dir(walk.ENV_DIR).outcome.terminates
    log = (tmp_path / "run" / run_record.LOG_FILE).read_text().splitlines()
    for name, agg in {**record["baselines"], "learned": record["final"]}.items():
        (line,) = [line for line in log if line.startswith(f"  {name} ")]
        assert line.endswith(
            f"return {agg['episode_return']['mean']:6.1f}  {stays_up(agg)}"
        )


def test_the_emergence_line_says_when_or_that_it_never_happened():
    outcome = robot_for_dir(REPO / "common" / "envs" / "pendulum").outcome
    level = f"(mean {outcome.label} > {outcome.learned_above}{outcome.unit})"
    assert emergence_line(1200, 5000, outcome) == (
        f"emergence: {outcome.learned} {level} at 1200 env steps"
    )
    assert emergence_line(None, 5000, outcome) == (
        f"emergence: never {outcome.learned} {level} within 5000 env steps"
    )


def test_an_exception_is_described_in_one_line_of_at_most_300_characters():
    assert describe(KeyError("config")) == "it has no 'config'"
    assert describe(ValueError("one\n  two\n\nthree")) == "one two three"
    assert describe(ValueError("")) == "ValueError"
    long = describe(ValueError("x" * 400))
    assert long == "x" * 300 + "..."
    assert describe(ValueError("y" * 300)) == "y" * 300
    assert describe(ValueError("z" * 301)) == "z" * 300 + "..."


def test_the_command_line_is_the_script_as_run_from_the_repository(monkeypatch):
    monkeypatch.setattr(sys, "argv", ["ignored", "--seed", "3"])
    program = REPO / "chapters" / "ch2.2_sac" / "sac.py"
    assert command_line(program, REPO) == "python chapters/ch2.2_sac/sac.py --seed 3"


def test_a_csv_is_its_header_then_its_rows(tmp_path):
    write_csv(tmp_path / "t.csv", ("a", "b"), [{"a": 1, "b": 2.5}, {"a": 3, "b": 4}])
    assert (tmp_path / "t.csv").read_bytes() == b"a,b\n1,2.5\n3,4\n"  # \n, not \r\n


def test_the_hero_is_the_first_start_unless_a_chapter_says_otherwise():
    index, rule = first_start([7, 8, 9])
    assert index == 0 and rule
