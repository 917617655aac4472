"""A training run's plumbing, behind the few calls a training loop makes.

The loop a chapter shows reads like CleanRL's: reset, act, step, store, update,
evaluate. Everything else a run needs to be trustworthy lives here: the output folder
(claimed, staged, swapped in as one set), Ctrl-C (the loop stops at a step boundary and
checkpoints, and `--resume` continues bit for bit), the printed log that is also
train.log, the progress line, the CPU steal share, the held-out evaluations exported and
kept as snapshots, and the run record that vouches for every file by its sha256.

A chapter hands in what only it knows as a `Measures`: how to export its actor, how to
evaluate a policy on held-out starts, how to record the hero episode, and its baselines.
What the episodes are judged by (metres walked, seconds balanced) is its env's Outcome
(common/envs/__init__.py).
"""

from __future__ import annotations

import csv
import io
import json
import os
import platform
import signal
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import torch

from common import checkpoint as checkpoints
from common.atomic import atomic_write_text
from common.envs import robot_for_dir
from common.formats import actor_onnx, run_record
from common.formats import rollout as rollout_format
from common.onnx_policy import onnx_policy
from common.outcome import Outcome
from common.provenance import code_hashes, sha256_of, versions
from common.run_folder import RunFolderError, claim, out_path, shown, swap_in
from common.run_output import Log, ProgressLine, cpu_ticks
from common.stats import aggregate, rank_of

RESUME_MAY_CHANGE = ("resume", "fresh", "threads", "out")
"""Flags a resumed run may give differently: they do not change what it computes
(a run folder may be moved before it is resumed)."""


class RunError(Exception):
    """The run cannot start or continue, for a reason the user can fix; one line."""


class Interrupted(Exception):
    """Ctrl-C or SIGTERM arrived; the loop stopped at a step boundary and
    checkpointed."""


def first_start(seeds: list[int]) -> tuple[int, str]:
    return 0, "the first held-out start"


@dataclass
class Measures:
    """What a chapter knows that the plumbing does not."""

    export: Callable
    """(actor, path, step, check_obs) -> None: write the actor as an ONNX file."""
    evaluate: Callable
    """(policy, seeds) -> [episode summary]: a batched policy from each held-out start
    on the nominal body."""
    record: Callable
    """(policy, seed, path) -> rollout: the hero episode, one observation at a time,
    saved at path."""
    baselines: Callable
    """(seeds) -> {name: [episode summary]}: the yardsticks on the same starts."""
    env_dir: Path
    """The env's folder: its files' sha256 go into the run record."""
    hero_start: Callable = first_start
    """(the curve's held-out seeds) -> (index, rule): which start the page replays as
    the hero, chosen from the starts alone before any training, and that rule in
    words. The first start by default; a task whose first start shows little (a
    pendulum already near the top) names a rule of its own."""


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


class TrainingRun:
    """One run of a training script: `with TrainingRun(...) as run:` around its loop.

    Entering claims --out (after the flags and the device were checked, so a refusal
    leaves nothing behind) and turns Ctrl-C into a request the loop honours at its next
    step boundary."""

    def __init__(self, cfg, program: Path, root: Path, measures: Measures, header: str):
        self.cfg, self.program, self.root, self.measures = cfg, program, root, measures
        self.header = header
        self.outcome = robot_for_dir(measures.env_dir).outcome
        self.actor_file = actor_onnx.file_for(program.name)
        self.parts: dict[str, object] = {}
        self.state = RunState(command=command_line(program, root))
        self.stop_signal: int | None = None
        curve_seeds = self.held_out_seeds(cfg.eval_episodes)
        self.hero_index, self.hero_rule = measures.hero_start(curve_seeds)

    # -- the calls a training loop makes -------------------------------------------

    def __enter__(self) -> TrainingRun:
        self.old_handlers = {
            s: signal.signal(s, self._on_signal)
            for s in (signal.SIGINT, signal.SIGTERM)
        }
        try:
            out = out_path(self.cfg.out, self.root)
            if not (self.cfg.resume or self.cfg.fresh):
                refuse_replacing(out, self.cfg, self.root)
            self.folder = claim(out, self.root, self.cfg.resume, self.cfg.fresh)
        except RunFolderError as e:
            self._restore_handlers()
            raise RunError(str(e)) from None
        return self

    def __exit__(self, *exc) -> None:
        self._restore_handlers()

    def track(self, **parts) -> None:
        """What a checkpoint saves and a resume restores: the learner, the replay
        buffer, the env, the numpy generator (torch's global RNG always)."""
        self.parts = parts

    def start(self, obs: np.ndarray) -> np.ndarray:
        """Resume from the checkpoint when asked (returning the observation the loop
        stopped at), and start the log, the clock and the progress line."""
        if self.cfg.resume:
            obs = self._load_checkpoint()
        self.log = Log(self.state.log)
        if self.cfg.resume:
            where = shown(self.folder.checkpoint, self.root)
            self.log(f"resumed from {where} at step {self.state.step}")
        else:
            self.log(self.header)
        self.progress = ProgressLine(self.cfg.total_steps, start_step=self.state.step)
        self.t_start = time.perf_counter() - self.state.elapsed
        self.ticks = cpu_ticks()
        return obs

    def steps(self):
        """The env steps still to take, 1-based: all of them, or those after the
        checkpoint."""
        return range(self.state.step + 1, self.cfg.total_steps + 1)

    def check_loss(self, loss: torch.Tensor, step: int) -> None:
        if not torch.isfinite(loss):
            where = shown(self.folder.checkpoint, self.root)
            raise FloatingPointError(
                f"critic loss is {loss.item()} at step {step}; stopping. The last good "
                f"checkpoint (from the last evaluation) is kept at {where}"
            )

    def evaluate(self, step: int, obs: np.ndarray) -> None:
        """Export the actor as this step's snapshot, measure it on the curve's held-out
        starts, log the point and checkpoint."""
        snapshot = run_record.snapshot_dir(step)
        folder = self.folder.stage / snapshot
        folder.mkdir(parents=True, exist_ok=True)
        onnx_path, rollout_path = folder / self.actor_file, folder / rollout_format.FILE
        self._export(onnx_path, step)
        seeds = self.held_out_seeds(self.cfg.eval_episodes)
        agg, hero = self._measure(onnx_path, rollout_path, seeds)
        self._record_evaluation(step, agg, hero)
        self.state.snapshots.append(
            {
                "step": step,
                "onnx": f"{snapshot}/{self.actor_file}",
                "rollout": f"{snapshot}/{rollout_format.FILE}",
                "sha256": {
                    "onnx": sha256_of(onnx_path),
                    "rollout": sha256_of(rollout_path),
                },
            }
        )
        self.log(
            eval_line(step, self.cfg.total_steps, agg, self.outcome), self.progress
        )
        self._checkpoint(step, obs)

    def end_step(self, step: int, obs: np.ndarray) -> None:
        """Redraw the progress line; after Ctrl-C, checkpoint and stop."""
        self.progress.update(step)
        last = step == self.cfg.total_steps  # an interrupted finish resumes into it
        if last or self.stop_signal is not None:
            self.progress.clear()
            self._checkpoint(step, obs)
        if self.stop_signal is not None:
            where = shown(self.folder.checkpoint, self.root)
            raise Interrupted(
                f"interrupted at step {step}/{self.cfg.total_steps}: checkpoint "
                f"written to {where}; continue with the same flags plus --resume"
            )

    def finish(self) -> dict:
        """The final evaluation by the exported file itself, the baselines on the same
        starts, then every artifact written into the stage and swapped in as one set.
        Ctrl-C here leaves --out as it was; the checkpoint resumes into this."""
        self._restore_handlers()
        signal.signal(signal.SIGINT, signal.default_int_handler)
        cfg, state, stage, log = self.cfg, self.state, self.folder.stage, self.log
        t_finish, ticks = time.perf_counter(), cpu_ticks()
        seeds = self.held_out_seeds(cfg.final_eval_episodes)
        onnx_path = stage / self.actor_file
        self._export(onnx_path, cfg.total_steps)
        final, hero = self._measure(onnx_path, stage / rollout_format.FILE, seeds)
        self._record_evaluation(cfg.total_steps, final, hero)
        o = self.outcome
        log(
            eval_line(cfg.total_steps, cfg.total_steps, final, o)
            + f"  (final: {self.actor_file})"
        )
        rank = rank_of(hero[o.measure], [s[o.measure] for s in final["per_start"]])
        hero_seed = seeds[self.hero_index]
        log(
            f"hero ({self.hero_rule}, seed {hero_seed}): {o.label} "
            f"{hero[o.measure]:+.3f}{o.unit}, {rank} of {len(seeds)} by {o.label}"
        )
        baselines = {
            name: aggregate(s, o.measures)
            for name, s in self.measures.baselines(seeds).items()
        }
        log(
            f"baselines on the same {len(seeds)} held-out starts, by the same "
            "evaluate():"
        )
        for name, agg in {**baselines, "learned": final}.items():
            d = agg[o.measure]
            line = (
                f"  {name:<8} {o.label} {d['mean']:+.3f} ± {d['sd']:.3f}{o.unit}  "
                f"return {agg['episode_return']['mean']:6.1f}"
            )
            log(f"{line}  {stays_up(agg)}" if o.terminates else line)
        log(emergence_line(state.emergence, cfg.total_steps, o))
        wall = state.elapsed + time.perf_counter() - t_finish
        self._count_ticks(ticks)
        steal = state.steal_ticks / state.total_ticks if state.total_ticks else None
        log(
            f"wall clock: {wall / 60:.1f} min "
            f"({cfg.total_steps / wall:.0f} env steps/s)"
            + (f", CPU steal {steal:.1%}" if steal is not None else "")
        )
        curve_columns = run_record.curve_columns(o.measure)
        write_csv(stage / run_record.CURVE_FILE, curve_columns, state.curve)
        evals_columns = run_record.evals_columns(final["per_start"][0])
        write_csv(stage / run_record.EVALS_FILE, evals_columns, state.evals)
        atomic_write_text(stage / run_record.LOG_FILE, "\n".join(log.lines) + "\n")
        record = self._record(final, hero, rank, seeds, baselines, wall, steal)
        atomic_write_text(stage / run_record.FILE, json.dumps(record, indent=2) + "\n")
        swap_in(self.folder, run_record.hashed_artifacts(self.actor_file))
        return record

    def held_out_seeds(self, episodes: int) -> list[int]:
        """The fixed starts every evaluation uses; the curve's are the first of the
        final evaluation's, and the hero is one of them."""
        return [self.cfg.eval_seed + i for i in range(episodes)]

    # -- behind the calls ----------------------------------------------------------

    def _on_signal(self, signum, frame) -> None:
        self.stop_signal = signum

    def _restore_handlers(self) -> None:
        for s, h in getattr(self, "old_handlers", {}).items():
            signal.signal(s, h)
        self.old_handlers = {}

    def _export(self, path: Path, step: int) -> None:
        buffer = self.parts["buffer"]
        actor = self.parts["learner"].actor
        self.measures.export(actor, path, step, check_observations(buffer))

    def _measure(
        self, onnx_path: Path, rollout_path: Path, seeds: list[int]
    ) -> tuple[dict, dict]:
        """Evaluate an exported actor on the held-out starts and record its hero
        episode with the same file, one observation at a time, as the page replays
        it. Returns (Aggregate, the hero's summary)."""
        policy = onnx_policy(onnx_path)
        summaries = self.measures.evaluate(policy, seeds)
        i = self.hero_index
        hero = self.measures.record(policy, seeds[i], rollout_path)
        if hero["summary"] != summaries[i]:  # a batch of 1 and of K: the same episode
            raise RuntimeError(
                f"{onnx_path}: the hero start's episode differs between the "
                f"batched evaluation and the recording"
            )
        return aggregate(summaries, self.outcome.measures), hero["summary"]

    def _record_evaluation(self, step: int, agg: dict, hero: dict) -> None:
        o = self.outcome
        self.state.curve.append(curve_row(step, agg, hero, o.measure))
        self.state.evals.extend(
            {"step": step, "start": i, **s} for i, s in enumerate(agg["per_start"])
        )
        learned = agg[o.measure]["mean"] > o.learned_above
        if self.state.emergence is None and learned:
            self.state.emergence = step

    def _count_ticks(self, since) -> None:
        now = cpu_ticks()
        if now and since:
            self.state.steal_ticks += now[0] - since[0]
            self.state.total_ticks += now[1] - since[1]

    def _checkpoint(self, step: int, obs: np.ndarray) -> None:
        self._count_ticks(self.ticks)
        self.ticks = cpu_ticks()
        self.state.step = step
        self.state.elapsed = time.perf_counter() - self.t_start
        blob = {
            "parts": {name: state_of(part) for name, part in self.parts.items()},
            "torch_rng": torch.get_rng_state(),
            "cuda_rng": torch.cuda.get_rng_state_all()
            if torch.cuda.is_available()
            else None,
            "obs": obs,
            "state": asdict(self.state),
            "config": asdict(self.cfg),
        }
        checkpoints.save(self.folder.checkpoint, blob)

    def _load_checkpoint(self) -> np.ndarray:
        path = self.folder.checkpoint
        where = shown(path, self.root)
        try:
            blob = checkpoints.load(path)
            saved = blob["config"]
            if not isinstance(saved, dict):
                raise TypeError(f"its config is a {type(saved).__name__}, not a dict")
        except (checkpoints.CheckpointError, KeyError, TypeError) as e:
            raise RunError(
                f"{where} is not a checkpoint of this script ({describe(e)}); "
                "delete it and start over with --fresh"
            ) from None
        changed = {
            k: (v, getattr(self.cfg, k))
            for k, v in saved.items()
            if k not in RESUME_MAY_CHANGE and getattr(self.cfg, k, v) != v
        }
        if changed:  # a resumed run must be the same run, or its numbers mean nothing
            raise RunError(
                "--resume with other flags than the checkpoint's: "
                + ", ".join(
                    f"--{k} was {a!r}, now {b!r}" for k, (a, b) in changed.items()
                )
            )
        try:
            for name, part in self.parts.items():
                load_state(part, blob["parts"][name])
            torch.set_rng_state(blob["torch_rng"])
            if blob["cuda_rng"] is not None and torch.cuda.is_available():
                torch.cuda.set_rng_state_all(blob["cuda_rng"])
            self.state = RunState(**blob["state"])
            step = self.state.step
            if isinstance(step, bool) or not isinstance(step, int):
                raise TypeError(f"its step is {step!r}, not a whole number")
            if not 0 <= step <= self.cfg.total_steps:
                raise ValueError(
                    f"its step is {step}, outside this run's 0 to "
                    f"{self.cfg.total_steps} (--total_steps)"
                )
            obs = np.asarray(blob["obs"])
        except (KeyError, TypeError, ValueError, RuntimeError, IndexError) as e:
            raise RunError(
                f"{where} does not fit this run ({describe(e)}); "
                "delete it and start over with --fresh"
            ) from None
        self._check_staged_snapshots()
        return obs

    def _check_staged_snapshots(self) -> None:
        """The snapshots the checkpoint's record names must still be in the stage, as
        written: a record that vouches for missing files would be a lie."""
        for snap in self.state.snapshots:
            for kind in ("onnx", "rollout"):
                path = self.folder.stage / snap[kind]
                if not path.is_file() or sha256_of(path) != snap["sha256"][kind]:
                    raise RunError(
                        f"{shown(path, self.root)}, which the checkpoint's run has "
                        "written, is missing or changed; start over with --fresh"
                    )

    def _record(self, final, hero, rank, seeds, baselines, wall, steal) -> dict:
        cfg, state, stage = self.cfg, self.state, self.folder.stage
        return {
            "format": run_record.FORMAT,
            "command": state.command,
            "args": asdict(replace(cfg, resume=False, fresh=False)),  # not its resumes
            "seed": cfg.seed,
            "versions": versions(),
            "machine": {
                "platform": platform.platform(),
                "processor": platform.processor() or platform.machine(),
                "cpu_count": os.cpu_count(),
                "torch_threads": torch.get_num_threads(),
                "device": str(self.parts["learner"].log_alpha.device),
                "cpu_steal_frac": steal,
            },
            "wall_clock_s": round(wall, 2),
            "total_steps": cfg.total_steps,
            "actor": self.actor_file,
            "emergence_step": state.emergence,
            "evaluation": {
                "eval_seed": cfg.eval_seed,
                "curve_episodes": cfg.eval_episodes,
                "final_episodes": cfg.final_eval_episodes,
                "hero_seed": seeds[self.hero_index],
                "hero_rule": f"{self.hero_rule}, fixed before training",
            },
            "final": final,
            "hero": {
                "seed": seeds[self.hero_index],
                "rank": rank,
                "of": len(seeds),
                "summary": hero,
            },
            "baselines": baselines,
            "snapshots": state.snapshots,
            "artifact_sha256": {
                name: sha256_of(stage / name)
                for name in run_record.hashed_artifacts(self.actor_file)
            },
            "sha256": code_hashes(self.program, self.measures.env_dir, self.root),
        }


# -- what a checkpoint holds of each part ------------------------------------------


def state_of(part):
    """A part's state as tensors and plain data: a module's or optimizer's state dict,
    a tensor, a numpy generator's state, an env's snapshot, a replay buffer's rows; any
    other object (the learner) as the states of its attributes."""
    if isinstance(part, torch.nn.Module | torch.optim.Optimizer):
        return part.state_dict()
    if isinstance(part, torch.Tensor):
        return part.detach().cpu().clone()
    if isinstance(part, np.random.Generator):
        return part.bit_generator.state
    if hasattr(part, "snapshot"):
        return part.snapshot()
    if hasattr(part, "table"):
        return {
            "rows": part.table[: part.size].copy(),
            "size": part.size,
            "next": part.next,
            "generator": part.generator.get_state(),
        }
    if hasattr(part, "__dict__"):
        return {name: state_of(value) for name, value in vars(part).items()}
    return part  # a number or None: fixed by the config, nothing to restore


def load_state(part, saved) -> None:
    """The inverse of state_of, into the live part (shapes must match)."""
    if isinstance(part, torch.nn.Module | torch.optim.Optimizer):
        part.load_state_dict(saved)
    elif isinstance(part, torch.Tensor):
        if part.shape != saved.shape:
            raise ValueError(
                f"a tensor of shape {tuple(saved.shape)}, not {tuple(part.shape)}"
            )
        with torch.no_grad():
            part.copy_(saved)
    elif isinstance(part, np.random.Generator):
        part.bit_generator.state = saved
    elif hasattr(part, "snapshot"):
        part.restore(saved)
    elif hasattr(part, "table"):
        rows = np.asarray(saved["rows"])
        if rows.shape[1:] != part.table.shape[1:] or len(rows) > len(part.table):
            raise ValueError(
                f"replay rows of shape {rows.shape}, not {part.table.shape}"
            )
        size, next_row = saved["size"], saved["next"]
        if not _ring_position(size, next_row, len(rows), len(part.table)):
            raise ValueError(
                f"replay size {size!r} and next row {next_row!r} do not fit its "
                f"{len(rows)} saved rows of {len(part.table)}"
            )
        part.table[: len(rows)] = rows
        part.size, part.next = size, next_row
        part.generator.set_state(saved["generator"])
    elif hasattr(part, "__dict__"):
        for name, value in vars(part).items():
            load_state(value, saved[name])


def refuse_replacing(out: Path, cfg, root: Path) -> None:
    """RunFolderError when `out` holds a finished run (its run.json) of other flags
    than `cfg`'s, those that change what a run computes: a chapter's default --out is
    its committed reference run, which a trial run with a smaller budget would
    otherwise replace without a word. The same flags retrain it; --fresh replaces
    it."""
    try:
        args = json.loads((out / run_record.FILE).read_text(encoding="utf-8"))["args"]
    except (OSError, ValueError, KeyError, TypeError):
        return  # no finished run's record: nothing of a run to replace
    if not isinstance(args, dict):
        return
    changed = [
        f"--{k} was {v!r}, now {getattr(cfg, k)!r}"
        for k, v in args.items()
        if k not in RESUME_MAY_CHANGE and hasattr(cfg, k) and getattr(cfg, k) != v
    ]
    if changed:
        raise RunFolderError(
            f"--out {shown(out, root)} holds a finished run with other flags "
            f"({', '.join(changed[:4])}{', ...' if len(changed) > 4 else ''}); "
            "choose another --out, or add --fresh to replace it"
        )


def _ring_position(size, next_row, rows: int, capacity: int) -> bool:
    """Whether a ring buffer's saved `size` and `next` are a ring's: size counts the
    saved rows; next follows the last row written, which wraps only once it is full.
    A resume that believed more rows than were saved would train on zeros."""
    whole = all(
        isinstance(v, int) and not isinstance(v, bool) for v in (size, next_row)
    )
    if not whole or size != rows or not 0 <= next_row < capacity:
        return False
    return size == capacity or next_row == size


# -- small pieces ------------------------------------------------------------------


def describe(e: Exception) -> str:
    """An exception as a few words for a one-line message."""
    if isinstance(e, KeyError):
        return f"it has no {e.args[0]!r}"
    text = " ".join(line.strip() for line in str(e).splitlines() if line.strip())
    return (text[:300] + "...") if len(text) > 300 else text or type(e).__name__


def command_line(program: Path, root: Path) -> str:
    return " ".join(["python", shown(program.resolve(), root), *sys.argv[1:]])


def check_observations(buffer) -> np.ndarray:
    """Up to 300 stored observations, spread over the buffer, to check an export on."""
    rows = np.linspace(0, buffer.size - 1, min(buffer.size, 300)).astype(int)
    return buffer.table[rows, buffer.cols[0] : buffer.cols[1]]


def write_csv(path: Path, columns, rows: list[dict]) -> None:
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, text.getvalue())


def curve_row(step: int, agg: dict, hero: dict, measure: str) -> dict:
    """One row of training_curve.csv, in run_record.curve_columns(measure)."""
    d, r = agg[measure], agg["episode_return"]
    return {
        "step": step,
        "episodes": agg["episodes"],
        **{
            f"{measure}_{k}": d[k] for k in ("mean", "sd", "iqm", "iqm_low", "iqm_high")
        },
        "episode_return_mean": r["mean"],
        "episode_return_sd": r["sd"],
        "stays_up_frac": agg["stays_up_frac"],
        "length_mean": agg["length_mean"],
        f"hero_{measure}": hero[measure],
        "hero_length": hero["length"],
        "hero_terminated": hero["terminated"],
    }


def eval_line(step: int, total: int, agg: dict, outcome: Outcome) -> str:
    """One evaluation's line: mean ± sd of the outcome, its IQM interval, how many
    starts stayed up (where an episode can end early), and the mean return."""
    d, u = agg[outcome.measure], outcome.unit
    parts = [
        f"step {step:>6}/{total}",
        f"{outcome.label} {d['mean']:+.3f} ± {d['sd']:.3f}{u} "
        f"(IQM {d['iqm']:+.3f} [{d['iqm_low']:+.3f}, {d['iqm_high']:+.3f}])",
    ]
    if outcome.terminates:
        parts.append(stays_up(agg))
    parts.append(f"return {agg['episode_return']['mean']:6.1f}")
    return "  ".join(parts)


def stays_up(agg: dict) -> str:
    """How many of an evaluation's starts ran to the time limit, for the log; said
    only of a task whose episodes can end early (otherwise it is always all)."""
    return f"stays up {agg['stays_up']}/{agg['episodes']}"


def emergence_line(emergence: int | None, total_steps: int, outcome: Outcome) -> str:
    level = f"(mean {outcome.label} > {outcome.learned_above}{outcome.unit})"
    if emergence:
        return f"emergence: {outcome.learned} {level} at {emergence} env steps"
    return f"emergence: never {outcome.learned} {level} within {total_steps} env steps"
