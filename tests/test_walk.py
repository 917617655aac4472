"""walk.py end to end: tiny-budget runs as subprocesses (like CleanRL's tests), the
v2 artifact set they write (docs/artifacts.md), determinism, resume mid-learning, the
staged swap, and the committed reference run in policies/ch2.5_walk.

One module fixture makes every run, in order, in the same --out path (so run.json's
`command` can be compared byte for byte): A a plain run, B the same command piped into
`head -2`, C the same command interrupted mid-learning, refused a fresh start, resumed
and interrupted in the final phase, and resumed to the end. Every test reads what they
left.
"""

from __future__ import annotations

import copy
import csv
import hashlib
import json
import shutil
import signal
import subprocess
import time
from pathlib import Path

import mujoco
import numpy as np
import onnx
import onnxruntime as ort
import pytest
import torch
from onnx import numpy_helper
from walk_helpers import (
    ARTIFACTS,
    REPO,
    TINY,
    load_walk,
    onnx_actions,
    onnx_metadata,
    run_walk,
    start_as_from_a_terminal,
    walk_command,
)

from common.envs.quadruped import QuadrupedEnv, env_spec
from common.envs.quadruped.evaluate import evaluate_many
from common.envs.quadruped.rollout import load_rollout, record_rollout
from common.run_folder import MARKER
from common.stats import aggregate, rank_of

POLICIES = REPO / "policies" / "ch2.5_walk"
CURVE_HEADER = (
    "step,episodes,forward_distance_mean,forward_distance_sd,forward_distance_iqm,"
    "forward_distance_iqm_low,forward_distance_iqm_high,episode_return_mean,"
    "episode_return_sd,stays_up_frac,length_mean,hero_forward_distance,"
    "hero_length,hero_terminated"
)
EVALS_HEADER = (
    "step,start,seed,forward_distance,mean_forward_velocity,episode_return,"
    "length,terminated,return_forward,return_upright,return_height,"
    "return_alive,return_action"
)
WALL_CLOCK = ("wall_clock_s",)
"""run.json fields that measure time; with machine.cpu_steal_frac and the log's
'wall clock:' line they are all a rerun may change."""


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def artifact_files(folder: Path) -> dict[str, Path]:
    """The run's artifact set in `folder`: top-level files and snapshots/, by relative
    path (the checkpoint, the stage and the folder's marker are not members)."""
    top = [
        p
        for p in folder.iterdir()
        if p.is_file() and p.name not in ("checkpoint.pt", MARKER)
    ]
    snaps = (
        list((folder / "snapshots").rglob("*"))
        if (folder / "snapshots").exists()
        else []
    )
    return {p.relative_to(folder).as_posix(): p for p in top + snaps if p.is_file()}


def fingerprint(folder: Path) -> dict[str, tuple[int, str]]:
    """(inode, sha256) of each member: a swap changes the inode, even of equal bytes."""
    return {k: (p.stat().st_ino, sha256(p)) for k, p in artifact_files(folder).items()}


def without_wall_clock(record: dict) -> dict:
    r = copy.deepcopy(record)
    for k in WALL_CLOCK:
        r.pop(k)
    r["machine"].pop("cpu_steal_frac")
    r["artifact_sha256"].pop("train.log")  # the log's wall-clock line differs
    return r


def log_without_wall_clock(folder: Path) -> list[str]:
    lines = (folder / "train.log").read_text().splitlines()
    return [line for line in lines if not line.startswith("wall clock:")]


def read_csv(path: Path) -> tuple[str, list[dict]]:
    text = path.read_text()
    with open(path, newline="") as f:
        return text.splitlines()[0], list(csv.DictReader(f))


def interrupt_when(command: list[str], seen: str) -> subprocess.CompletedProcess:
    """Run `command`, send SIGINT (Ctrl-C) as soon as a stdout line contains `seen`."""
    proc = start_as_from_a_terminal(command)
    lines = []
    for line in proc.stdout:
        lines.append(line)
        if seen in line:
            proc.send_signal(signal.SIGINT)
            break
    out, err = proc.communicate(timeout=300)
    return subprocess.CompletedProcess(
        command, proc.returncode, "".join(lines) + out, err
    )


def interrupt_when_written(
    command: list[str], path: Path
) -> subprocess.CompletedProcess:
    """Run `command`, send SIGINT (Ctrl-C) as soon as `path` exists. Its output is a
    few lines, which wait in the pipes until the end."""
    proc = start_as_from_a_terminal(command)
    while not path.exists() and proc.poll() is None:
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=300)
    return subprocess.CompletedProcess(command, proc.returncode, out, err)


def refusal(out: Path) -> str:
    """A fresh start of the same command, in-process (it must stop before any work):
    its SystemExit message, or '' when it did not stop."""
    threads = torch.get_num_threads()
    try:
        load_walk().main([*TINY, "--out", str(out)])
    except SystemExit as e:
        return str(e.code)
    finally:
        torch.set_num_threads(threads)
    return ""


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict:
    base = tmp_path_factory.mktemp("walk")
    out = base / "run"
    r: dict = {"a": base / "a", "b": base / "b", "c": out}

    r["a_proc"] = run_walk(out)
    out.rename(r["a"])

    head = subprocess.run(
        [
            "bash",
            "-c",
            '"$@" | head -2; exit "${PIPESTATUS[0]}"',
            "pipe",
            *walk_command(out),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    r["b_proc"] = head
    out.rename(r["b"])

    shutil.copytree(
        r["a"], out
    )  # an earlier finished run's set, which C must not mix into
    r["old_set"] = fingerprint(out)
    r["c_cut"] = interrupt_when(walk_command(out), "step    400/600")
    r["c_cut_set"] = fingerprint(out)
    r["c_checkpoint"] = (
        (out / "checkpoint.pt").read_bytes()
        if (out / "checkpoint.pt").exists()
        else None
    )
    r["c_fresh"] = refusal(out)
    r["c_fresh_checkpoint"] = (
        (out / "checkpoint.pt").read_bytes()
        if (out / "checkpoint.pt").exists()
        else None
    )
    r["c_fresh_set"] = fingerprint(out)
    r["c_final_cut"] = interrupt_when_written(
        walk_command(out, "--resume"), out / ".unfinished" / "walk_actor.onnx"
    )  # the final export: the whole final evaluation is still ahead
    r["c_final_cut_set"] = fingerprint(out)
    r["c_final_cut_checkpoint"] = (out / "checkpoint.pt").exists()
    r["c_proc"] = run_walk(out, "--resume", check=False)
    return r


# -- the smoke run: every v2 artifact --------------------------------------------------


def test_smoke_run_writes_the_whole_v2_set_and_nothing_else(runs):
    out = runs["a"]
    assert runs["a_proc"].returncode == 0
    names = set(artifact_files(out))
    snaps = {
        f"snapshots/step_{s:06d}/{f}"
        for s in (200, 400)
        for f in ("walk_actor.onnx", "hero_rollout.json")
    }
    assert names == {*ARTIFACTS, "run.json"} | snaps  # the final is not a snapshot
    assert (out / MARKER).is_file()  # the folder says a run made it
    assert all((out / n).stat().st_size > 0 for n in names)
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [*ARTIFACTS, "run.json", "snapshots", MARKER]
    )


def test_run_json_hashes_match_every_member_of_the_set(runs):
    out = runs["a"]
    record = json.loads((out / "run.json").read_text())
    assert record["format"] == "zero2robot-run/3"
    assert record["artifact_sha256"] == {n: sha256(out / n) for n in ARTIFACTS}
    assert [s["step"] for s in record["snapshots"]] == [200, 400]
    for s in record["snapshots"]:
        folder = f"snapshots/step_{s['step']:06d}"
        assert (s["onnx"], s["rollout"]) == (
            f"{folder}/walk_actor.onnx",
            f"{folder}/hero_rollout.json",
        )
        assert s["sha256"] == {
            "onnx": sha256(out / s["onnx"]),
            "rollout": sha256(out / s["rollout"]),
        }
    env_dir = REPO / "common" / "envs" / "quadruped"
    code = ["chapters/ch2.5_walk/walk.py"] + [
        p.relative_to(REPO).as_posix()
        for p in sorted(env_dir.iterdir())
        if p.suffix in (".py", ".xml")
    ]
    assert record["sha256"] == {k: sha256(REPO / k) for k in code}


def test_run_json_records_the_run_and_its_evaluation_protocol(runs):
    record = json.loads((runs["a"] / "run.json").read_text())
    assert record["command"] == " ".join(
        ["python", "chapters/ch2.5_walk/walk.py", *TINY, "--out", str(runs["c"])]
    )
    args = record["args"]
    assert (
        args["total_steps"],
        args["learning_starts"],
        args["eval_every"],
        args["hidden_dim"],
        args["seed"],
        args["eval_seed"],
    ) == (600, 200, 200, 32, 0, 1000)
    assert record["seed"] == 0 and record["total_steps"] == 600
    assert {
        "python",
        "torch",
        "mujoco",
        "onnx",
        "onnxruntime",
        "numpy",
        "scipy",
    } <= set(record["versions"])
    assert set(record["machine"]) == {
        "platform",
        "processor",
        "cpu_count",
        "torch_threads",
        "device",
        "cpu_steal_frac",
    }
    assert (
        record["machine"]["torch_threads"] == 1 and record["machine"]["device"] == "cpu"
    )
    ev = record["evaluation"]
    assert {
        k: ev[k] for k in ("eval_seed", "curve_episodes", "final_episodes", "hero_seed")
    } == {
        "eval_seed": 1000,
        "curve_episodes": 2,
        "final_episodes": 3,
        "hero_seed": 1000,
    }
    assert ev["hero_rule"]
    final = record["final"]
    assert [s["seed"] for s in final["per_start"]] == [1000, 1001, 1002]
    assert final == aggregate(final["per_start"])
    for name in ("stand", "random", "trot"):  # the same starts, the same Aggregate
        b = record["baselines"][name]
        assert [s["seed"] for s in b["per_start"]] == [1000, 1001, 1002]
        assert b == aggregate(b["per_start"])
    assert record["baselines"]["trot"]["forward_distance"]["mean"] > 0.5  # it does walk
    hero = record["hero"]
    distances = [s["forward_distance"] for s in final["per_start"]]
    assert hero == {
        "seed": 1000,
        "of": 3,
        "summary": final["per_start"][0],
        "rank": rank_of(distances[0], distances),
    }
    _, curve = read_csv(runs["a"] / "training_curve.csv")
    walking = [int(r["step"]) for r in curve if float(r["forward_distance_mean"]) > 0.5]
    assert record["emergence_step"] == (walking[0] if walking else None)


def test_curve_and_evals_rows_are_the_evaluations(runs):
    out = runs["a"]
    record = json.loads((out / "run.json").read_text())
    header, curve = read_csv(out / "training_curve.csv")
    assert header == CURVE_HEADER
    assert [(int(r["step"]), int(r["episodes"])) for r in curve] == [
        (200, 2),
        (400, 2),
        (600, 3),
    ]
    header, evals = read_csv(out / "training_evals.csv")
    assert header == EVALS_HEADER
    assert [(int(r["step"]), int(r["start"]), int(r["seed"])) for r in evals] == [
        (200, 0, 1000),
        (200, 1, 1001),
        (400, 0, 1000),
        (400, 1, 1001),
        (600, 0, 1000),
        (600, 1, 1001),
        (600, 2, 1002),
    ]
    for row in curve:  # each curve point recomputed from its own per-start rows
        starts = [e for e in evals if e["step"] == row["step"]]
        d = np.array([float(e["forward_distance"]) for e in starts])
        assert float(row["forward_distance_mean"]) == pytest.approx(d.mean(), abs=1e-12)
        assert float(row["forward_distance_sd"]) == pytest.approx(
            d.std(ddof=1), abs=1e-12
        )
        up = np.mean([e["terminated"] == "False" for e in starts])
        assert float(row["stays_up_frac"]) == pytest.approx(up, abs=1e-12)
        assert float(row["hero_forward_distance"]) == float(
            starts[0]["forward_distance"]
        )
    final = record["final"]
    assert float(curve[-1]["forward_distance_iqm"]) == final["forward_distance"]["iqm"]
    assert float(curve[-1]["episode_return_mean"]) == final["episode_return"]["mean"]
    for e, s in zip(evals[-3:], final["per_start"]):
        assert float(e["forward_distance"]) == s["forward_distance"]
        assert int(e["length"]) == s["length"]
        assert float(e["return_forward"]) == s["return_forward"]


def test_train_log_is_the_printed_output_whole(runs):
    out, proc = runs["a"], runs["a_proc"]
    log = (out / "train.log").read_text()
    assert log == proc.stdout and "\r" not in log
    lines = log.splitlines()
    assert lines[0].startswith(
        "walk.py  seed 0  device cpu  threads 1  total_steps 600"
    )
    assert [line.split()[1] for line in lines if line.startswith("step ")] == [
        "200/600",
        "400/600",
        "600/600",
    ]
    assert "(final: walk_actor.onnx)" in next(x for x in lines if "600/600" in x)
    assert any(
        x.startswith("hero (the first held-out start, seed 1000)") for x in lines
    )
    assert lines[-1].startswith("wall clock:")


def shape(value: onnx.ValueInfoProto) -> list:
    return [d.dim_param or d.dim_value for d in value.type.tensor_type.shape.dim]


def onnx_by_hand(path: Path, obs: np.ndarray) -> np.ndarray:
    """The exported graph evaluated with numpy, node by node, after checking it is the
    contract's actor: float32 weights cast to double, the mask, three Gemm layers (two
    with ReLU), tanh, and a Cast back to float."""
    model = onnx.load(str(path))
    ops = [n.op_type for n in model.graph.node]
    assert [op for op in ops if op != "Cast"] == [
        "Mul",
        "Gemm",
        "Relu",
        "Gemm",
        "Relu",
        "Gemm",
        "Tanh",
    ]
    init = {i.name: numpy_helper.to_array(i) for i in model.graph.initializer}
    assert all(v.dtype == np.float32 for v in init.values()), "weights are float32"
    values = {"obs": obs.astype(np.float32), **init}
    for node in model.graph.node:
        args = [values[name] for name in node.input]
        attrs = {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}
        if node.op_type == "Cast":
            out = args[0].astype(onnx.helper.tensor_dtype_to_np_dtype(attrs["to"]))
        elif node.op_type == "Mul":
            out = args[0] * args[1]
        elif node.op_type == "Gemm":
            w = args[1].T if attrs.get("transB", 0) else args[1]
            out = args[0] @ w + args[2]
        elif node.op_type == "Relu":
            out = np.maximum(args[0], 0.0)
        else:
            out = np.tanh(args[0])
        values[node.output[0]] = out
    return values[model.graph.output[0].name]


def test_exported_actor_meets_the_onnx_contract(runs):
    out = runs["a"]
    for path, step in [
        (out / "walk_actor.onnx", 600),
        (out / "snapshots/step_000200/walk_actor.onnx", 200),
        (out / "snapshots/step_000400/walk_actor.onnx", 400),
    ]:
        model = onnx.load(str(path))
        onnx.checker.check_model(model)
        (inp,), (outp,) = model.graph.input, model.graph.output
        assert (inp.name, shape(inp), inp.type.tensor_type.elem_type) == (
            "obs",
            ["batch", 23],
            onnx.TensorProto.FLOAT,
        )
        assert (outp.name, shape(outp), outp.type.tensor_type.elem_type) == (
            "action",
            ["batch", 8],
            onnx.TensorProto.FLOAT,
        )
        meta = onnx_metadata(path)
        assert json.loads(meta["env_spec"]) == env_spec()
        assert (meta["blind_velocity"], json.loads(meta["obs_mask"])) == (
            "false",
            [1.0] * 23,
        )
        assert (meta["producer"], meta["seed"], meta["total_steps"], meta["step"]) == (
            "zero2robot walk.py",
            "0",
            "600",
            str(step),
        )
        obs = np.random.default_rng(0).normal(size=(300, 23))
        got = onnx_actions(path, obs)
        assert got.shape == (300, 8) and got.dtype == np.float32
        np.testing.assert_allclose(got, onnx_by_hand(path, obs), rtol=0, atol=1e-6)
        assert np.ptp(got, axis=0).min() > 0  # every action responds to the observation
    assert not list(out.rglob("*.data")), "weights embedded, not an external data file"


def onnx_rollout(path: Path, seed: int) -> dict:
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    return record_rollout(
        lambda o, t: session.run(None, {"obs": o[None].astype(np.float32)})[0][0], seed
    )


def test_every_hero_rollout_is_its_own_onnx_files_episode_from_the_hero_start(runs):
    out = runs["a"]
    _, evals = read_csv(out / "training_evals.csv")
    for prefix, step in [
        ("", 600),
        ("snapshots/step_000200/", 200),
        ("snapshots/step_000400/", 400),
    ]:
        hero = load_rollout(out / f"{prefix}hero_rollout.json")
        assert hero["seed"] == 1000
        replay = onnx_rollout(out / f"{prefix}walk_actor.onnx", 1000)
        assert (
            replay["summary"] == hero["summary"] and replay["action"] == hero["action"]
        )
        row = next(e for e in evals if int(e["step"]) == step and e["start"] == "0")
        assert float(row["forward_distance"]) == hero["summary"]["forward_distance"]


def test_export_matches_the_torch_actor_and_fails_loudly_when_it_would_not(tmp_path):
    walk = load_walk()
    cfg = walk.Config(hidden_dim=32)
    actor = walk.Actor(23, 8, 32)
    obs = np.random.default_rng(1).normal(size=(300, 23)).astype(np.float32)
    export = walk.measures(cfg).export  # the run's export: robot_measures' for walk.py
    export(actor, tmp_path / "a.onnx", 7, obs)
    with torch.inference_mode():
        want = actor.act(torch.from_numpy(obs)).numpy()
    assert np.max(np.abs(onnx_actions(tmp_path / "a.onnx", obs) - want)) <= 1e-5
    assert onnx_metadata(tmp_path / "a.onnx")["step"] == "7"

    class Drifting(walk.Actor):  # eager output differs from the exported graph's
        def act(self, obs):
            return super().act(obs) + (0.0 if torch.onnx.is_in_onnx_export() else 1e-3)

    bad = Drifting(23, 8, 32)
    with pytest.raises(RuntimeError, match="disagrees"):
        export(bad, tmp_path / "b.onnx", 7, obs)
    assert not (tmp_path / "b.onnx").exists()


# -- determinism, and output into a closed pipe ----------------------------------------


def test_same_command_twice_gives_the_same_artifacts_even_into_a_closed_pipe(runs):
    """B ran A's command with stdout into `head -2`: the pipe closed after two lines,
    and the run still wrote everything, identical to A's apart from the clock."""
    a, b, proc = runs["a"], runs["b"], runs["b_proc"]
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines() == runs["a_proc"].stdout.splitlines()[:2]
    assert set(artifact_files(a)) == set(artifact_files(b))
    for name in artifact_files(a):
        if name not in ("run.json", "train.log"):
            assert (a / name).read_bytes() == (b / name).read_bytes(), name
    ra, rb = (json.loads((d / "run.json").read_text()) for d in (a, b))
    assert without_wall_clock(ra) == without_wall_clock(rb)
    assert log_without_wall_clock(a) == log_without_wall_clock(b)
    assert rb["artifact_sha256"]["train.log"] == sha256(b / "train.log")


# -- resume mid-learning, the refused fresh start, the final phase ---------------------


def test_ctrl_c_mid_learning_checkpoints_and_keeps_the_old_set_untouched(runs):
    cut = runs["c_cut"]
    assert cut.returncode == 130, cut.stderr
    assert "checkpoint written" in cut.stderr and "--resume" in cut.stderr
    assert runs["c_checkpoint"] is not None
    assert runs["c_cut_set"] == runs["old_set"]


def test_fresh_run_refuses_to_overwrite_an_unfinished_runs_checkpoint(runs):
    message = runs["c_fresh"]
    assert message.startswith("walk.py: error: ") and "\n" not in message
    assert "--resume" in message and "--fresh" in message
    assert str(runs["c"] / "checkpoint.pt") in message
    assert runs["c_fresh_checkpoint"] == runs["c_checkpoint"]
    assert runs["c_fresh_set"] == runs["old_set"]


def test_ctrl_c_in_the_final_phase_leaves_the_previous_set_whole(runs):
    assert runs["c_final_cut"].returncode != 0
    assert runs["c_final_cut_set"] == runs["old_set"], "a member was swapped in alone"
    assert runs["c_final_cut_checkpoint"], "the finished training must stay resumable"


def test_ctrl_c_in_the_final_phase_says_one_line_and_how_to_continue(runs):
    cut = runs["c_final_cut"]
    assert cut.returncode == 130 and "Traceback" not in cut.stderr, cut.stderr
    assert "--resume" in cut.stderr.strip().splitlines()[-1]


def test_resumed_run_ends_with_the_uninterrupted_runs_artifacts(runs):
    """Interrupted after the step-400 evaluation (200+ gradient steps in), resumed, cut
    again in the final phase and resumed: every artifact equals the uninterrupted
    run's."""
    a, c, proc = runs["a"], runs["c"], runs["c_proc"]
    assert proc.returncode == 0, proc.stderr
    assert set(artifact_files(c)) == set(artifact_files(a))
    for name in artifact_files(a):
        if name not in ("run.json", "train.log"):
            assert (a / name).read_bytes() == (c / name).read_bytes(), name
    ra, rc = (json.loads((d / "run.json").read_text()) for d in (a, c))
    assert rc["command"] == ra["command"] and "--resume" not in rc["command"]
    assert rc["artifact_sha256"] == {n: sha256(c / n) for n in ARTIFACTS}
    assert not (c / "checkpoint.pt").exists() and not (c / ".unfinished").exists()
    for key in ("final", "hero", "baselines", "snapshots", "evaluation", "sha256"):
        assert rc[key] == ra[key], key


def test_resumed_runs_record_is_the_uninterrupted_runs_but_for_the_clock(runs):
    """`args` too: they describe the run, as `command` does, not the --resume line."""
    ra, rc = (json.loads((d / "run.json").read_text()) for d in (runs["a"], runs["c"]))
    assert rc["args"] == ra["args"]
    assert without_wall_clock(ra) == without_wall_clock(rc)


def test_resumed_runs_log_keeps_its_header_and_every_eval_line(runs):
    a, c = runs["a"], runs["c"]
    lines = log_without_wall_clock(c)
    resumed = [x for x in lines if x.startswith("resumed from")]
    assert len(resumed) == 2 and all("checkpoint.pt at step" in x for x in resumed)
    assert [x for x in lines if x not in resumed] == log_without_wall_clock(a)
    assert lines.index(resumed[0]) > lines.index(
        next(x for x in lines if "400/600" in x)
    )


# -- the committed reference run (policies/ch2.5_walk, v2 once the lead retrains) ------


def committed_record() -> dict:
    return json.loads((POLICIES / "run.json").read_text())


def test_committed_run_is_one_v2_set_whose_hashes_match():
    record = committed_record()
    assert record["format"] == "zero2robot-run/3"
    assert record["artifact_sha256"] == {n: sha256(POLICIES / n) for n in ARTIFACTS}
    assert record["snapshots"], "the reference run keeps a snapshot per curve point"
    for s in record["snapshots"]:
        assert s["sha256"] == {
            "onnx": sha256(POLICIES / s["onnx"]),
            "rollout": sha256(POLICIES / s["rollout"]),
        }
        assert onnx_metadata(POLICIES / s["onnx"])["step"] == str(s["step"])
    ev = record["evaluation"]
    assert ev["hero_seed"] == ev["eval_seed"] == record["hero"]["seed"]
    _, curve = read_csv(POLICIES / "training_curve.csv")
    assert [int(r["step"]) for r in curve] == [
        s["step"] for s in record["snapshots"]
    ] + [record["total_steps"]]
    assert {int(r["episodes"]) for r in curve[:-1]} == {ev["curve_episodes"]}
    assert (
        int(curve[-1]["episodes"])
        == ev["final_episodes"]
        == record["final"]["episodes"]
    )


def test_committed_run_was_recorded_with_the_installed_mujoco():
    """The replays below rerun the committed actor with the installed MuJoCo; after a
    version bump they cannot match until walk.py has been rerun (4.0.1 and 4.1.0 part
    from the quadruped's third step: docs/player.md)."""
    recorded = committed_record()["versions"]["mujoco"]
    assert recorded == mujoco.__version__, (
        f"policies/ch2.5_walk was recorded with mujoco {recorded}, this is "
        f"{mujoco.__version__} (pyproject.toml): retrain, then commit the new artifacts"
    )


def test_committed_actor_reproduces_the_committed_hero_rollout():
    record = committed_record()
    hero = load_rollout(POLICIES / "hero_rollout.json")
    replay = onnx_rollout(POLICIES / "walk_actor.onnx", hero["seed"])
    assert replay["steps"] == hero["steps"]
    assert abs(replay["torso_x"][-1] - hero["torso_x"][-1]) <= 1e-6
    assert (
        hero["summary"] == record["hero"]["summary"] == record["final"]["per_start"][0]
    )


def test_committed_final_is_the_committed_onnx_over_the_final_starts():
    """The final Aggregate re-measured from the ONNX file alone, in lockstep."""
    record = committed_record()
    ev = record["evaluation"]
    seeds = [ev["eval_seed"] + i for i in range(ev["final_episodes"])]
    session = ort.InferenceSession(
        str(POLICIES / "walk_actor.onnx"), providers=["CPUExecutionProvider"]
    )
    stats = evaluate_many(
        lambda o, t: session.run(None, {"obs": o.astype(np.float32)})[0],
        seeds,
        [QuadrupedEnv() for _ in seeds],
    )
    per_start = record["final"]["per_start"]
    assert [s["seed"] for s in per_start] == seeds
    for got, want in zip(stats, per_start):
        assert got.length == want["length"] and got.terminated == want["terminated"]
        assert got.forward_distance == pytest.approx(want["forward_distance"], abs=1e-6)
    assert record["final"] == aggregate(per_start)
    _, evals = read_csv(POLICIES / "training_evals.csv")
    last = [e for e in evals if int(e["step"]) == record["total_steps"]]
    assert [float(e["forward_distance"]) for e in last] == [
        s["forward_distance"] for s in per_start
    ]


def test_committed_baselines_are_measured_on_the_same_starts():
    record = committed_record()
    seeds = [s["seed"] for s in record["final"]["per_start"]]
    for name in ("stand", "random", "trot"):
        b = record["baselines"][name]
        assert [s["seed"] for s in b["per_start"]] == seeds and b == aggregate(
            b["per_start"]
        )


# -- velocity blinding and flags, in-process -------------------------------------------


def test_blind_view_zeroes_entries_20_to_22_but_the_env_still_measures_them():
    walk = load_walk()
    mask = walk.observation_mask(walk.parse_config(["--blind_velocity"]))
    np.testing.assert_array_equal(mask, [1.0] * 20 + [0.0] * 3)
    np.testing.assert_array_equal(
        walk.observation_mask(walk.parse_config([])), np.ones(23)
    )
    view = walk.AgentView(QuadrupedEnv(), mask)
    obs = view.reset(0)
    for _ in range(20):
        obs, *_ = view.step(np.full(8, 0.3))
    assert np.all(obs[20:23] == 0.0) and np.any(obs[:20] != 0.0)
    assert np.any(view.env.observe()[20:23] != 0.0), (
        "the env itself still measures velocity"
    )


def test_parse_config_accepts_both_spellings_and_no_flags():
    walk = load_walk()
    cfg = walk.parse_config(
        [
            "--total-steps",
            "10",
            "--learning_starts",
            "5",
            "--hidden_dim",
            "64",
            "--no-autotune",
            "--no-domain-rand",
        ]
    )
    assert (
        cfg.total_steps,
        cfg.learning_starts,
        cfg.hidden_dim,
        cfg.autotune,
        cfg.domain_rand,
    ) == (10, 5, 64, False, False)
    with pytest.raises(SystemExit):
        walk.parse_config(["--total_steps", "many"])
