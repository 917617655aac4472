"""Run a sweep of training runs (seeds x flags of walk.py, or of any chapter's trainer)
as parallel processes.

    python tools/sweep.py --seeds 0 1 2 --set total_steps=15000    # 3 runs
    python tools/sweep.py --seeds 0 1 2 --grid blind_velocity=false,true   # 2 x 3
    python tools/sweep.py sweeps/ex2.yaml                  # the same, from a file
    python tools/sweep.py sweeps/ex2.yaml --resume         # after Ctrl-C
    python tools/sweep.py sweeps/ex2.yaml --ray-address auto   # on a Ray cluster
    python tools/sweep.py sweeps/ex2.yaml --dry-run        # print the plan only
    python tools/sweep.py sweeps/*.yaml --ray-address auto     # every run of the course

Every run is a plain subprocess, `python chapters/ch2.5_walk/walk.py <flags> --threads T
--out <dir>`, started from the repository root: it writes exactly what that command
typed alone would (tests/test_sweep.py checks it byte for byte). The sweep chooses only
`--threads` and `--out`, and schedules: `--jobs` runs at a time (default: one per core,
at most one per run), each with `--threads` = cores // jobs, so jobs x threads fills the
cores. It prints the plan (jobs, threads each, every command), then each run's lines
prefixed with its name, then a summary line per run (status, exit code, wall time, out
dir) and each failed run's stderr tail. Exit code: 0 when every run finished, 130 after
Ctrl-C, 1 when a run failed, 2 for a bad spec.

The spec, like a W&B sweep's grid or Hydra's multirun, is a grid times seeds:

    name: ex2              # runs/ex2/...; default: the file's stem
    script: chapters/ch2.2_sac/sac.py   # the trainer; default: walk.py
    seeds: [0, 1, 2]       # each becomes --seed S; default [0]
    set:                   # flags every run gets: key: value
      total_steps: 15000
    grid:                  # one run per combination of these lists (and per seed)
      blind_velocity: [false, true]
    out: "{root}/{name}/{grid}/seed{seed}"   # each run's --out: this is the default

On the command line: `--name`, `--seeds`, `--set key=value` and `--grid key=v1,v2` (both
repeatable), `--out`; they add to, or override, each file's. Several files run as one
sweep. A key becomes `--key value`, and a true or false value `--key` or `--no-key`
(walk.py's two spellings of a boolean). Flags pass through untouched: the sweep knows
none but `--seed`, `--threads`, `--out` and `--resume`, and checks every run's flags
with walk.py's own parser before starting any.
A run's folder is by default `<root>/<name>/<grid combination>/seed<S>`, e.g.
`runs/ex2/blind_velocity=true/seed0` (no grid: `runs/ex1/seed0`; --root defaults to
runs); a command-line sweep without --name is named by its --set pairs, e.g.
`runs/total_steps=15000/seed0`. `out` places runs elsewhere, as Hydra's sweep.dir does
(sweeps/ch2.5_seeds.yaml: `policies/ch2.5_walk/seeds/seed{seed}`).

Ctrl-C (or SIGTERM) forwards SIGINT to every running walk.py, which writes its
checkpoint and exits; no new run starts, and the sweep prints how to go on: the same
command plus `--resume`, which passes `--resume` to each run that has a checkpoint,
reuses each finished one (a run.json with the same flags, made by today's walk.py and
env, whose every recorded artifact is there with its recorded sha256) and starts the
rest afresh.
A second Ctrl-C kills.

`--ray-address auto|host:port` sends the same commands to an existing Ray cluster
(`pip install -e '.[ray]'`; nothing on the local path imports Ray). Each run is one Ray
task with num_cpus = its threads that runs the same subprocess, from the same repository
path, with the worker's Python: every node needs the repository at the same absolute
path (a shared filesystem, or the same checkout on each) and the project installed in
the Python Ray runs on. The task sends its out dir's files back by value and the driver
writes those that differ from its own copy, so the artifacts land in the driver's out
dirs with or without a shared filesystem (`--resume` sends each checkpoint out). A
run's lines are printed when it ends. See docs/sweeps.md.

Python API (what the exercise checks call):

    from tools.sweep import grid_runs, load_spec, run_sweep
    runs = load_spec(REPO / "sweeps/ex2.yaml").runs()     # the file's runs, or:
    runs = grid_runs("ex2", seeds=[0, 1, 2], fixed={"total_steps": 15000},
                     grid={"blind_velocity": [False, True]}, root="runs")
    results = run_sweep(runs, jobs=None, threads=None, ray_address=None,
                        resume=False, stream=None)   # list[Result], in runs' order
    assert all(r.ok for r in results), [r.summary() for r in results]
    records = [json.loads((r.out_dir / "run.json").read_text()) for r in results]

A `Run` is a name, walk.py flags (without --threads and --out) and an out dir (relative
paths are relative to the repository, as walk.py reads them). A `Result` has the run,
the argv it ran, its exit code (None: never started), wall seconds, its stderr tail,
`status` and `ok`. Pass a text stream (sys.stdout) as `stream` to see the plan and the
runs' lines. run_sweep raises SpecError for runs it cannot start (bad flags, a clash of
out dirs), never for a run that fails: look at `Result.ok`.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import functools
import hashlib
import importlib.util
import io
import itertools
import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections import deque
from dataclasses import asdict, dataclass, field
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
WALK = "chapters/ch2.5_walk/walk.py"
"""The training script a sweep runs unless its file names another (`script:`), relative
to the repository root."""
OWN_FLAGS = {"seed", "threads", "out", "resume"}
"""walk.py flags the sweep sets itself; a spec may not set them."""
TAIL_LINES = 20
INTERRUPTED = 130
"""walk.py's exit code after SIGINT or SIGTERM, once its checkpoint is written."""
SPEC_KEYS = ("name", "script", "seeds", "set", "grid", "out")
SCRIPT_CALLS = ("parse_config", "file_hashes")
"""What a training script defines for the sweep: its flag parser, its code's hashes."""
MAX_RUNS = 1000
"""The most runs one sweep expands to: a grid of 40 values in 5 keys is 10^8 runs,
never meant."""
NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.,=-]{0,99}$")
"""A sweep's name: one folder under runs/."""
OUT_TEMPLATE = "{root}/{name}/{grid}/seed{seed}"
"""Where each run writes (relative: to the repository); {grid}: blind_velocity=true."""

sys.path.insert(
    0, str(REPO)
)  # run as a plain script from a checkout, no install needed

from common.atomic import atomic_write_bytes  # noqa: E402
from common.formats.run_record import actor_file, hashed_artifacts  # noqa: E402
from common.input_limits import TooLarge, checked_format, yaml_node  # noqa: E402
from common.run_folder import CHECKPOINT, MARKER, STAGE  # noqa: E402


class SpecError(Exception):
    """A sweep that cannot start; the message names the file and line, if any."""


@dataclass(frozen=True)
class Run:
    """One training run: `flags` leave out --threads and --out, which the sweep adds."""

    name: str
    flags: tuple[str, ...]
    out: str
    script: str = WALK
    """The training script, relative to the repository root."""

    def argv(self, threads: int, resume: bool = False) -> list[str]:
        """The script's path and arguments, as typed after `python`."""
        tail = ["--resume"] if resume else []
        return [
            self.script,
            *self.flags,
            "--threads",
            str(threads),
            "--out",
            self.out,
            *tail,
        ]

    @property
    def out_dir(self) -> Path:
        return Path(self.out) if Path(self.out).is_absolute() else REPO / self.out


@dataclass(frozen=True)
class Result:
    run: Run
    argv: tuple[str, ...]
    returncode: int | None
    """None: the run never started (the sweep was interrupted first)."""
    wall_s: float
    stderr_tail: str = ""
    reused: bool = False
    """True: --resume found this run already finished, with the same flags."""

    @property
    def ok(self) -> bool:
        return self.returncode == 0

    @property
    def out_dir(self) -> Path:
        return self.run.out_dir

    @property
    def status(self) -> str:
        if self.reused:
            return "done"
        if self.returncode is None:
            return "not run"
        # 130: walk.py checkpointed; -SIGINT: it was still starting (or finishing)
        stopped = {INTERRUPTED: "stopped", -signal.SIGINT: "stopped"}
        return {0: "ok", **stopped}.get(self.returncode, "FAILED")

    def summary(self) -> str:
        code = "-" if self.returncode is None else str(self.returncode)
        return (
            f"{self.status:<8} exit {code:>3}  {self.wall_s:8.1f} s  {self.run.name}"
            f"  -> {self.run.out}"
        )


@dataclass
class Spec:
    """What a sweep file or the command line describes; `runs()` expands it."""

    name: str | None = None
    seeds: list[int] = field(default_factory=lambda: [0])
    fixed: dict[str, object] = field(default_factory=dict)
    grid: dict[str, list[object]] = field(default_factory=dict)

    out: str = OUT_TEMPLATE
    script: str = WALK

    def runs(self, root: str = "runs") -> list[Run]:
        name = self.name or ",".join(
            f"{k}={value_text(v)}" for k, v in self.fixed.items()
        )
        return grid_runs(
            name or "sweep",
            self.seeds,
            self.fixed,
            self.grid,
            root,
            self.out,
            self.script,
        )


def value_text(value: object) -> str:
    """A spec value as it appears in a folder name: YAML's true/false, else str()."""
    return str(value).lower() if isinstance(value, bool) else str(value)


def flag_args(key: str, value: object) -> list[str]:
    """`key: value` as walk.py flags: a boolean --key or --no-key, else --key value."""
    text = value_text(value)
    if text.lower() in ("true", "false"):
        return [f"--{key}"] if text.lower() == "true" else [f"--no-{key}"]
    return [f"--{key}", text]


def grid_runs(
    name: str,
    seeds,
    fixed: dict | None = None,
    grid: dict | None = None,
    root: str = "runs",
    out: str = OUT_TEMPLATE,
    script: str = WALK,
) -> list[Run]:
    """Every combination of `grid`'s values, times every seed, each with `fixed` flags.

    Out dirs follow the `out` template (Hydra's sweep.dir/subdir idea): by default
    <root>/<name>/<key=value,key=value>/seed<S>, and without a grid
    <root>/<name>/seed<S> (empty parts drop out).
    """
    fixed, grid = dict(fixed or {}), dict(grid or {})
    count = len(seeds) * math.prod(len(values) for values in grid.values())
    if count > MAX_RUNS:
        raise SpecError(
            f"the sweep has {count} runs (its grid's values crossed, times its seeds); "
            f"a sweep here has at most {MAX_RUNS}: split it into several files"
        )
    for key in [*fixed, *grid]:
        if key.replace("-", "_") in OWN_FLAGS:
            raise SpecError(
                f"'{key}' is set by the sweep itself (use --seeds, --threads, "
                "--root or --resume)"
            )
    runs = []
    for combo in itertools.product(*grid.values()):
        chosen = dict(zip(grid, combo, strict=True))
        label = ",".join(f"{k}={value_text(v)}" for k, v in chosen.items())
        for seed in seeds:
            flags = ["--seed", str(int(seed))]
            for key, value in {**fixed, **chosen}.items():
                flags += flag_args(key, value)
            rel = "/".join(p for p in (name, label, f"seed{int(seed)}") if p)
            fields = {"root": root, "name": name, "grid": label, "seed": int(seed)}
            try:
                first, *rest = checked_format(out, **fields).split("/")
            except TooLarge as e:
                raise SpecError(f"out template {out[:60]!r}: {e}") from None
            except (KeyError, IndexError, ValueError) as e:
                raise SpecError(
                    f"out template {out!r}: {e!r} (it may use {{root}}, {{name}}, "
                    "{grid} and {seed})"
                ) from None
            place = "/".join([first, *filter(None, rest)])
            runs.append(Run(rel, tuple(flags), place, script))
    return runs


def load_spec(path: Path) -> Spec:
    """Read a sweep file; a bad one raises `path:line: error[code]: message`."""
    from common.diagnostics import Diagnostic

    def fail(line: int, code: str, message: str) -> SpecError:
        return SpecError(Diagnostic(str(path), line, "error", code, message).format())

    try:
        raw = path.read_bytes()
    except OSError as e:
        raise fail(
            1, "sweep-file", f"cannot read the sweep file: {e.strerror}"
        ) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise fail(
            raw.count(b"\n", 0, e.start) + 1,
            "sweep-encoding",
            f"not UTF-8: byte 0x{raw[e.start]:02x} at offset {e.start}; save the "
            "file as UTF-8",
        ) from None

    loader = yaml.SafeLoader(text)
    try:
        node = yaml_node(loader, text)
        data = None if node is None else loader.construct_document(node)
    except TooLarge as e:
        raise fail(e.line, "sweep-yaml", f"YAML too large: {e}") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        raise fail(
            mark.line + 1 if mark else 1, "sweep-yaml", f"not valid YAML: {e}"
        ) from e
    finally:
        loader.dispose()
    if not isinstance(data, dict):
        raise fail(
            1, "sweep-shape", f"a sweep file is a mapping of {', '.join(SPEC_KEYS)}"
        )
    lines = {k.value: k.start_mark.line + 1 for k, _ in node.value}
    if (twice := _duplicate_key(node)) is not None:
        raise fail(
            twice.start_mark.line + 1,
            "sweep-key",
            f"duplicate key {twice.value!r}: YAML would silently keep only the last "
            "one",
        )
    for key in data:
        if key not in SPEC_KEYS:
            raise fail(
                lines.get(str(key), 1),
                "sweep-key",
                f"unknown key '{key}' (a sweep file has {', '.join(SPEC_KEYS)})",
            )
    seeds, fixed, grid = (
        data.get("seeds", [0]),
        data.get("set") or {},
        data.get("grid") or {},
    )
    if not (isinstance(seeds, list) and seeds and all(type(s) is int for s in seeds)):
        raise fail(lines.get("seeds", 1), "sweep-seeds", "seeds is a list of integers")
    if not isinstance(fixed, dict) or any(
        isinstance(v, (list, dict)) for v in fixed.values()
    ):
        raise fail(lines["set"], "sweep-set", "set maps each flag to one value")
    if not isinstance(grid, dict) or not all(
        isinstance(v, list) and v for v in grid.values()
    ):
        raise fail(
            lines["grid"], "sweep-grid", "grid maps each flag to a list of values"
        )
    for key, flags in (("set", fixed), ("grid", grid)):
        for flag in flags:
            if not isinstance(flag, str):
                raise fail(
                    lines[key],
                    f"sweep-{key}",
                    f"{key} has the key {flag!r}: a key is a walk.py flag's name, "
                    "e.g. total_steps",
                )
    out = data.get("out", OUT_TEMPLATE)
    if not isinstance(out, str):
        raise fail(
            lines["out"],
            "sweep-out",
            "out is a path template, e.g. policies/ch2.5_walk/seeds/seed{seed}",
        )
    script = data.get("script", WALK)
    if not (
        isinstance(script, str)
        and script.endswith(".py")
        and not Path(script).is_absolute()
        and (REPO / script).resolve().is_relative_to(REPO)
        and (REPO / script).is_file()
        and is_training_script(REPO / script)
    ):
        raise fail(
            lines["script"],
            "sweep-script",
            f"script {script!r} is not a training script of the repository: give "
            "its path from the repository root, e.g. chapters/ch2.2_sac/sac.py",
        )
    name = data.get("name", path.stem)
    if not (isinstance(name, str) and NAME.match(name)):
        raise fail(
            lines.get("name", 1),
            "sweep-name",
            f"name is the sweep's folder under runs/: letters, digits, _ . - and =, "
            f"got {str(name)[:60]!r}",
        )
    return Spec(name, seeds, fixed, grid, out, script)


def _duplicate_key(node: yaml.Node) -> yaml.Node | None:
    """The first key given twice in any mapping of the file (YAML keeps the last one
    without a word: `name: a` then `name: b` would run as b)."""
    if isinstance(node, yaml.MappingNode):
        seen = set()
        for key, value in node.value:
            if isinstance(key, yaml.ScalarNode):
                if key.value in seen:
                    return key
                seen.add(key.value)
            if (inner := _duplicate_key(value)) is not None:
                return inner
    return None


def is_training_script(path: Path) -> bool:
    """Whether the file defines what a sweep calls on a training script (its flag
    parser and its code's hashes), read from its syntax: nothing of it runs until it
    is known to be one."""
    try:
        tree = ast.parse(path.read_bytes())
    except (OSError, SyntaxError, ValueError):
        return False
    defined = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    return set(SCRIPT_CALLS) <= defined


def cpu_cores() -> int:
    """The cores this process may use (a container's or taskset's share)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def plan(
    n_runs: int, cores: int, jobs: int | None = None, threads: int | None = None
) -> tuple[int, int]:
    """(jobs, threads each): by default one job per core (no more than there are runs)
    and the cores shared out between them, so that jobs x threads = cores when it
    divides."""
    if jobs is not None and jobs < 1 or threads is not None and threads < 1:
        raise SpecError("--jobs and --threads must be at least 1")
    if jobs is None:
        jobs = max(1, min(n_runs, cores // (threads or 1)))
    return jobs, threads or max(1, cores // jobs)


@functools.cache
def load_script(script: str = WALK):
    """A training script (repository-relative) as a module: its flag parser, and the
    hashes its run records carry."""
    name = Path(script).stem
    spec = importlib.util.spec_from_file_location(name, REPO / script)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses resolve string annotations through it
    spec.loader.exec_module(module)
    return module


def load_walk():
    """walk.py as a module."""
    return load_script(WALK)


def check_flags(runs: list[Run]) -> dict[str, dict]:
    """Parse every run's flags with its script's own parser before anything starts, so
    a typo fails in a second, not after the first run. Returns each run's config."""
    configs = {}
    for run in runs:
        err = io.StringIO()
        try:
            with contextlib.redirect_stderr(err):
                config = load_script(run.script).parse_config(run.argv(1)[1:])
                configs[run.name] = asdict(config)
        except SystemExit as e:
            last = (err.getvalue().strip().splitlines() or [f"exit {e.code}"])[-1]
            reason = last.partition("error: ")[2] or last
            script = Path(run.script).name
            raise SpecError(
                f"run {run.name}: {script} rejects its flags: {reason}"
            ) from None
    return configs


def code_of(runs: list[Run]) -> dict[str, dict[str, str]]:
    """Each run's script and env files by sha256, as its run record would list them."""
    return {run.name: load_script(run.script).file_hashes() for run in runs}


def finished_record(run: Run) -> tuple[dict | None, str | None]:
    """(the run record of a finished run, None), or (None, why the out dir's run.json
    does not show one; None when there is none, or a checkpoint says it is still
    going). Finished means every file the record lists by sha256 (artifact_sha256 and
    each snapshot's pair) is there with that sha256: a run.json alone proves
    nothing."""
    record_path = run.out_dir / "run.json"
    if not record_path.exists() or (run.out_dir / "checkpoint.pt").exists():
        return None, None
    try:
        record = json.loads(record_path.read_text(encoding="utf-8"))
        hashed = hashed_artifacts(actor_file(record) or "")
        named = {f: record["artifact_sha256"][f] for f in hashed}
        for snap in record["snapshots"]:
            named.update({snap[k]: snap["sha256"][k] for k in ("onnx", "rollout")})
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as e:
        return None, f"its run.json is not a readable run record ({type(e).__name__})"
    if not all(isinstance(record.get(k), dict) for k in ("args", "sha256")):
        return None, "its run.json is not a readable run record (no args or sha256)"
    bad = sorted(
        str(rel)
        for rel, digest in named.items()
        if not _inside(run.out_dir, rel)
        or not (run.out_dir / rel).is_file()
        or _sha((run.out_dir / rel).read_bytes()) != digest
    )
    if bad:
        return None, (
            f"its run.json lists {', '.join(bad)}, missing or changed since the run"
        )
    return record, None


def _inside(out_dir: Path, rel: object) -> bool:
    """Whether a file the record names lies in the run's folder, links followed: a
    record naming ../../etc/hostname vouches for nothing of the run."""
    return (
        isinstance(rel, str)
        and not Path(rel).is_absolute()
        and (out_dir / rel).resolve().is_relative_to(out_dir.resolve())
    )


def same_flags(run: Run, record: dict, config: dict) -> None:
    """A finished run is reused only for the same training, threads aside; one made
    with other flags is in the way."""
    args = record["args"]
    ignore = {"threads", "resume", "out"}
    differ = {k for k in config if k not in ignore and args.get(k) != config[k]}
    if not _same_place(args.get("out"), run.out_dir):
        differ.add("out")
    if differ:
        raise SpecError(
            f"{run.out_dir / 'run.json'}: a finished run with other flags ("
            f"{', '.join(sorted(differ))}); remove it or choose another name"
        )


def _same_place(recorded: object, out_dir: Path) -> bool:
    """Whether the record's --out names `out_dir`: the Run command writes it relative
    to the repository (`runs/ex1/seed0`), a check asks with the absolute path; the
    folder is the same."""
    if not isinstance(recorded, str):
        return False
    place = Path(recorded) if Path(recorded).is_absolute() else REPO / recorded
    return place.resolve() == out_dir.resolve()


def changed_code(record: dict, code: dict[str, str]) -> list[str]:
    """The files of walk.py and its env whose sha256 differs from what the finished
    run's record says it was made with: results of other code are not reused."""
    made_with = record["sha256"]
    return sorted(
        f for f in code.keys() | made_with.keys() if made_with.get(f) != code.get(f)
    )


class Echo:
    """Lines from many runs onto one stream, whole lines, each marked with its run."""

    def __init__(self, stream):
        self.stream, self.lock = stream, threading.RLock()  # signal handlers echo too

    def __call__(self, text: str) -> None:
        if self.stream is not None:
            with self.lock:
                self.stream.write(text + "\n")
                self.stream.flush()


def pump(pipe, prefix: str, echo: Echo, tail: deque | None) -> None:
    for line in pipe:
        line = line.rstrip("\r\n")
        echo(f"[{prefix}] {line}")
        if tail is not None:
            tail.append(line)
    pipe.close()


class Stopper:
    """SIGINT/SIGTERM while a sweep runs: the first asks every run to checkpoint and
    stop, a second kills. Installed only from the main thread, as Python requires."""

    def __init__(self, on_stop, on_kill):
        self.count, self.on_stop, self.on_kill, self.old = 0, on_stop, on_kill, {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self.old = {
                s: signal.signal(s, self.handle)
                for s in (signal.SIGINT, signal.SIGTERM)
            }
        return self

    def __exit__(self, *exc):
        for s, h in self.old.items():
            signal.signal(s, h)

    def handle(self, signum, frame):
        self.count += 1
        (self.on_stop if self.count == 1 else self.on_kill)()

    @property
    def stopped(self) -> bool:
        return self.count > 0


def run_local(
    todo: list[tuple[Run, bool]], jobs: int, threads: int, echo: Echo
) -> dict:
    """Run (run, resume) pairs as subprocesses, `jobs` at a time: name -> Result."""
    pending, running, results = deque(todo), {}, {}

    def forward(sig):
        for proc in list(running):
            with contextlib.suppress(ProcessLookupError):
                proc.send_signal(sig)

    def stop():
        echo(
            "sweep: stopping: every running walk.py writes its checkpoint "
            "(Ctrl-C again kills)"
        )
        forward(signal.SIGINT)

    with Stopper(stop, lambda: forward(signal.SIGKILL)) as stopper:
        while pending or running:
            while pending and len(running) < jobs and not stopper.stopped:
                run, resume = pending.popleft()
                argv = run.argv(threads, resume)
                proc = subprocess.Popen(
                    [sys.executable, *argv],
                    cwd=REPO,
                    text=True,
                    stdin=subprocess.DEVNULL,
                    stdout=subprocess.PIPE,
                    stderr=subprocess.PIPE,
                    bufsize=1,
                )
                tail = deque(maxlen=TAIL_LINES)
                pumps = [
                    threading.Thread(
                        target=pump, args=(proc.stdout, run.name, echo, None)
                    ),
                    threading.Thread(
                        target=pump, args=(proc.stderr, run.name, echo, tail)
                    ),
                ]
                for t in pumps:
                    t.start()
                running[proc] = (run, argv, time.perf_counter(), tail, pumps)
            for proc in [p for p in running if p.poll() is not None]:
                run, argv, t0, tail, pumps = running.pop(proc)
                for t in pumps:
                    t.join()
                results[run.name] = Result(
                    run,
                    tuple(argv),
                    proc.returncode,
                    time.perf_counter() - t0,
                    "\n".join(tail),
                )
            time.sleep(0.05)
    for run, resume in pending:
        results[run.name] = Result(run, tuple(run.argv(threads, resume)), None, 0.0)
    return results


def out_files(out_dir: Path) -> dict[str, bytes]:
    """Every file of a run's out dir (snapshots/ too), but atomic-write temps."""
    return {
        p.relative_to(out_dir).as_posix(): p.read_bytes()
        for p in sorted(out_dir.rglob("*"))
        if p.is_file() and not (p.name.startswith(".") and p.name.endswith(".tmp"))
    }


def resume_files(out_dir: Path) -> dict[str, bytes]:
    """What a resumed run needs of its folder, wherever it runs: the checkpoint, the
    folder's marker and the stage of snapshots the checkpoint vouches for."""
    return {
        rel: data
        for rel, data in out_files(out_dir).items()
        if rel in (CHECKPOINT, MARKER) or rel.startswith(f"{STAGE}/")
    }


def write_changed(out_dir: Path, files: dict[str, bytes]) -> None:
    """Write the files that differ from what is here (on a shared filesystem: none)."""
    for rel, data in files.items():
        path = out_dir / rel
        if not path.exists() or _sha(path.read_bytes()) != _sha(data):
            atomic_write_bytes(path, data)


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def ray_task(
    argv: list[str], repo: str, out: str, files_in: dict[str, bytes], stop_flag
) -> dict:
    """On a Ray worker: the run's walk.py as a subprocess from the same repository path,
    then its out dir's files back by value. Every second it asks `stop_flag` whether
    the driver got Ctrl-C, and if so forwards SIGINT, so that walk.py checkpoints and
    the checkpoint comes back like any artifact (ray.cancel would lose the result).
    Workers get this function pickled by value, so it imports from the repository."""
    import subprocess
    import sys
    import tempfile
    import time
    from pathlib import Path

    import ray

    sys.path.insert(0, repo)
    from common.atomic import atomic_write_bytes

    if ray.get(stop_flag.is_set.remote()):
        return {
            "returncode": None,
            "wall_s": 0.0,
            "files": {},
            "stderr_tail": "",
            "stdout": "",
        }
    out_dir = Path(out) if Path(out).is_absolute() else Path(repo) / out
    for rel, data in files_in.items():  # --resume: the checkpoint, wherever it runs
        path = out_dir / rel
        if not (path.is_file() and path.read_bytes() == data):  # shared: already there
            atomic_write_bytes(path, data)
    t0 = time.perf_counter()
    with tempfile.TemporaryFile() as stdout, tempfile.TemporaryFile() as stderr:
        proc = subprocess.Popen(
            [sys.executable, *argv],
            cwd=repo,
            stdout=stdout,
            stderr=stderr,
            stdin=subprocess.DEVNULL,
            preexec_fn=plain_signals,
        )
        stopping = False
        while proc.poll() is None:
            time.sleep(1.0)
            if not stopping and ray.get(stop_flag.is_set.remote()):
                proc.send_signal(signal.SIGINT)
                stopping = True
        wall = time.perf_counter() - t0
        stdout.seek(0)
        stderr.seek(0)
        out_text, err_text = (
            f.read().decode("utf-8", "replace") for f in (stdout, stderr)
        )
    return {
        "returncode": proc.returncode,
        "wall_s": wall,
        "files": out_files(out_dir) if out_dir.is_dir() else {},
        "stderr_tail": "\n".join(err_text.splitlines()[-TAIL_LINES:]),
        "stdout": out_text,
    }


def plain_signals() -> None:
    """In the child before exec: the signal state a shell gives a command. A Ray worker
    runs tasks with SIGINT blocked, and a child inherits the mask: walk.py would never
    see the SIGINT that asks it to checkpoint."""
    stops = {signal.SIGINT, signal.SIGTERM}
    signal.pthread_sigmask(signal.SIG_UNBLOCK, stops)
    for s in stops:
        signal.signal(s, signal.SIG_DFL)


def stop_flag_actor(ray):
    """A flag the driver sets on Ctrl-C and the running tasks poll (it takes no CPU)."""

    @ray.remote(num_cpus=0)
    class StopFlag:
        def __init__(self):
            self.stopped = False

        def stop(self):
            self.stopped = True

        def is_set(self) -> bool:
            return self.stopped

    return StopFlag.remote()


def ray_connect(address: str):
    """Connect to an existing cluster: (ray, its CPUs, the largest node's CPUs)."""
    try:
        import ray
        import ray.cloudpickle
    except ImportError:
        raise SpecError("--ray-address needs Ray: pip install -e '.[ray]'") from None
    if not ray.is_initialized():
        ray.init(address=address, log_to_driver=False)
    ray.cloudpickle.register_pickle_by_value(
        sys.modules[__name__]
    )  # workers need no import
    nodes = [n["Resources"].get("CPU", 0) for n in ray.nodes() if n.get("Alive")]
    return ray, int(ray.cluster_resources().get("CPU", 0)), int(max(nodes, default=0))


def run_ray(
    ray, todo: list[tuple[Run, bool]], jobs: int, threads: int, echo: Echo
) -> dict:
    """Submit (run, resume) pairs as Ray tasks, `jobs` at a time: name -> Result."""
    task = ray.remote(ray_task).options(num_cpus=threads, max_retries=0)
    flag = stop_flag_actor(ray)
    pending, running, results = deque(todo), {}, {}

    def stop():  # a signal handler: Ray's API is called from the loop below, not here
        echo(
            "sweep: stopping: every running walk.py writes its checkpoint, which "
            "comes back here (Ctrl-C again kills)"
        )

    def kill():
        for ref in running:
            ray.cancel(ref, force=True)

    with Stopper(stop, kill) as stopper:
        told = False
        while pending or running:
            if stopper.stopped and not told:
                ray.get(flag.stop.remote())
                told = True
            while pending and len(running) < jobs and not stopper.stopped:
                run, resume = pending.popleft()
                argv = run.argv(threads, resume)
                files_in = resume_files(run.out_dir) if resume else {}
                ref = task.remote(argv, str(REPO), run.out, files_in, flag)
                running[ref] = (run, argv)
            done, _ = ray.wait(list(running), num_returns=1, timeout=0.5)
            for ref in done:
                run, argv = running.pop(ref)
                try:
                    got = ray.get(ref)
                except ray.exceptions.RayError as e:  # a lost node, or a second Ctrl-C
                    tail = str(e)[-2000:]
                    results[run.name] = Result(run, tuple(argv), 1, 0.0, tail)
                    continue
                write_changed(run.out_dir, got["files"])
                for line in [
                    *got["stdout"].splitlines(),
                    *got["stderr_tail"].splitlines(),
                ]:
                    echo(f"[{run.name}] {line}")  # after the run: Ray streams nothing
                results[run.name] = Result(
                    run,
                    tuple(argv),
                    got["returncode"],
                    got["wall_s"],
                    got["stderr_tail"],
                )
    for run, resume in pending:
        results[run.name] = Result(run, tuple(run.argv(threads, resume)), None, 0.0)
    return results


@dataclass
class Prepared:
    """A sweep ready to start: what is left to run, what --resume reuses, the plan."""

    todo: list[tuple[Run, bool]]
    reused: dict[str, Result]
    jobs: int
    threads: int
    where: str
    ray: object = None
    stale: dict[str, list[str]] = field(default_factory=dict)
    """Finished runs trained again: their record names other code (these files)."""
    unfinished: dict[str, str] = field(default_factory=dict)
    """Runs with a run.json that shows no finished run, trained again: why not."""

    def plan_text(self) -> str:
        n = len(self.todo) + len(self.reused)
        head = (
            f"sweep: {n} runs ({len(self.reused)} already done), {self.jobs} at a "
            f"time, {self.threads} thread{'s' * (self.threads != 1)} each "
            f"({self.where})"
        )
        return "\n".join(
            [
                head,
                *(
                    f"  {name}: finished, but by another walk.py or env "
                    f"({', '.join(files)} changed); training it again"
                    for name, files in self.stale.items()
                ),
                *(
                    f"  {name}: not finished: {why}; training it again"
                    for name, why in self.unfinished.items()
                ),
                *(
                    "  python " + " ".join(run.argv(self.threads, resume))
                    for run, resume in self.todo
                ),
            ]
        )


def check_distinct(runs: list[Run]) -> None:
    """No two runs share a name or an out dir; out dirs are compared resolved, so
    `runs/x/../same` and `runs/same` are one folder, and two runs in it would mix
    their files."""
    names, outs = set(), {}
    for run in runs:
        if run.name in names:
            raise SpecError(f"two runs are named {run.name}: give them other names")
        names.add(run.name)
        out = run.out_dir.resolve()
        if out in outs:
            shown = out.relative_to(REPO) if out.is_relative_to(REPO) else out
            raise SpecError(
                f"runs {outs[out]} and {run.name} would both write to {shown}: give "
                "each run its own out dir"
            )
        outs[out] = run.name


def prepare(
    runs: list[Run],
    jobs: int | None = None,
    threads: int | None = None,
    ray_address: str | None = None,
    resume: bool = False,
) -> Prepared:
    """Check every run's flags, sort out what --resume reuses, and size the plan."""
    check_distinct(runs)
    configs, code = check_flags(runs), code_of(runs)
    todo, reused, stale, unfinished = [], {}, {}, {}
    for run in runs:
        record, why = finished_record(run) if resume else (None, None)
        if record is not None:
            same_flags(run, record, configs[run.name])
            changed = changed_code(record, code[run.name])
            if not changed:
                reused[run.name] = Result(run, (), 0, 0.0, reused=True)
                continue
            stale[run.name] = changed
        elif why is not None:
            unfinished[run.name] = why
        todo.append((run, resume and (run.out_dir / "checkpoint.pt").exists()))
    if ray_address is None:
        cores = cpu_cores()
        jobs, threads = plan(len(todo), cores, jobs, threads)
        where = f"{cores} cores here"
        return Prepared(todo, reused, jobs, threads, where, None, stale, unfinished)
    ray, cores, largest = ray_connect(ray_address)
    jobs, threads = plan(len(todo), cores, jobs, threads)
    threads = min(threads, max(largest, 1))  # a task no node can hold would never start
    return Prepared(
        todo,
        reused,
        jobs,
        threads,
        f"Ray at {ray_address}: {cores} CPUs, largest node {largest}",
        ray,
        stale,
        unfinished,
    )


def run_sweep(
    runs: list[Run],
    jobs: int | None = None,
    threads: int | None = None,
    ray_address: str | None = None,
    resume: bool = False,
    stream=None,
) -> list[Result]:
    """Run every run, here or on the Ray cluster at `ray_address` (module doc)."""
    echo = Echo(stream)
    p = prepare(runs, jobs, threads, ray_address, resume)
    echo(p.plan_text())
    if p.ray is None:
        done = run_local(p.todo, p.jobs, p.threads, echo)
    else:
        done = run_ray(p.ray, p.todo, p.jobs, p.threads, echo)
    done.update(p.reused)
    return [done[r.name] for r in runs]


def report(results: list[Result], resume_hint: str) -> tuple[str, int]:
    """The summary (a line per run, each failure's stderr tail) and the exit code."""
    lines = ["sweep: summary", *(r.summary() for r in results)]
    for r in results:
        if r.status == "FAILED":
            lines += [
                f"--- {r.run.name}: exit {r.returncode}, last lines of stderr:",
                *("    " + s for s in r.stderr_tail.splitlines()),
            ]
    if any(r.status in ("stopped", "not run") for r in results):
        lines.append(f"sweep: interrupted; continue with: {resume_hint}")
        return "\n".join(lines), INTERRUPTED
    failed = sum(r.status == "FAILED" for r in results)
    lines.append(
        f"sweep: {failed} of {len(results)} runs failed"
        if failed
        else f"sweep: all {len(results)} runs finished"
    )
    return "\n".join(lines), 1 if failed else 0


def key_value(text: str) -> tuple[str, str]:
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected key=value, got {text!r}")
    return key, value


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        description=__doc__.splitlines()[0],
        epilog="The spec format and the Ray setup: docs/sweeps.md",
    )
    p.add_argument(
        "specs",
        nargs="*",
        type=Path,
        metavar="SPEC",
        help="sweep files (YAML), e.g. sweeps/ex2.yaml; several run as one sweep",
    )
    p.add_argument(
        "--name",
        help="the sweep's folder under --root (default: the file's stem, "
        "else the --set pairs)",
    )
    p.add_argument(
        "--seeds",
        type=int,
        nargs="+",
        help="seeds to run (default: the file's, else 0)",
    )
    p.add_argument(
        "--set",
        dest="fixed",
        type=key_value,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a flag of the trainer every run gets (repeatable)",
    )
    p.add_argument(
        "--grid",
        type=key_value,
        action="append",
        default=[],
        metavar="KEY=V1,V2",
        help="one run per value, crossed with the other grid keys (repeatable)",
    )
    p.add_argument(
        "--root",
        default="runs",
        help="folder of the sweeps' outputs, relative to the repository (default runs)",
    )
    p.add_argument(
        "--out",
        help="each run's out dir as a template of {root}, {name}, {grid} and {seed} "
        f"(default: the file's, else {OUT_TEMPLATE})",
    )
    p.add_argument(
        "--jobs",
        type=int,
        help="runs at a time (default: one per core, at most one per run)",
    )
    p.add_argument(
        "--threads", type=int, help="--threads of each run (default: cores // jobs)"
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue an interrupted sweep: "
        "--resume to runs with a checkpoint, finished runs reused",
    )
    p.add_argument(
        "--ray-address", help="run on an existing Ray cluster: auto or host:port"
    )
    p.add_argument(
        "--dry-run", action="store_true", help="print the plan and the commands only"
    )
    return p.parse_args(argv)


def specs_from_args(args: argparse.Namespace) -> list[Spec]:
    """The sweep files named (or one empty spec), each with the command line's flags."""
    return [with_overrides(load_spec(path), args) for path in args.specs] or [
        with_overrides(Spec(), args)
    ]


def with_overrides(spec: Spec, args: argparse.Namespace) -> Spec:
    spec.name = args.name or spec.name
    spec.seeds = args.seeds or spec.seeds
    spec.fixed.update(dict(args.fixed))
    spec.grid.update({k: v.split(",") for k, v in args.grid})
    spec.out = args.out or spec.out
    return spec


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)
    try:
        runs = [run for spec in specs_from_args(args) for run in spec.runs(args.root)]
        if args.dry_run:
            print(
                prepare(
                    runs, args.jobs, args.threads, args.ray_address, args.resume
                ).plan_text()
            )
            return 0
        results = run_sweep(
            runs,
            args.jobs,
            args.threads,
            args.ray_address,
            args.resume,
            stream=sys.stdout,
        )
    except SpecError as e:
        print(f"sweep: error: {e}", file=sys.stderr)
        return 2
    resume_hint = " ".join(
        ["python", "tools/sweep.py", *argv, *([] if args.resume else ["--resume"])]
    )
    text, code = report(results, resume_hint)
    print(text, flush=True)
    return code


if __name__ == "__main__":
    raise SystemExit(main())
