"""What the hero player needs from the build: baked poses for recorded playback, data
for live play, and the same for each training snapshot.

Recorded playback must work with no WebAssembly, so the pose of every body at every
control step is computed here, in Python, with MuJoCo's own forward kinematics
(`mj_kinematics` on each recorded qpos) and embedded in the page as JSON: per frame and
body the side-view pose (x, z, pitch), rounded to integers of millimetres and
milliradians to stay small.

Everything the page loads later rides in a classic data script (`data_script`), because
pages opened from file:// can neither fetch nor import: the env data (spec, MJCF and
the robot's live rules) and one script per policy (its ONNX and initial state) under
`live/`, loaded when the reader presses Live; one playback script per training
snapshot under `snapshots/`, loaded when its curve point is chosen. `player_context`
returns them as `player_assets` for the builder to write into `site/assets/`, beside
the player's own files that `assets()` lists. Nothing here writes to disk, so `check`
writes nothing.
"""

from __future__ import annotations

import base64
import hashlib
import json
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import mujoco
import numpy as np

from common import envs
from common.diagnostics import Diagnostics
from common.envs import Live, Robot, robot_for_spec
from common.formats import actor_onnx, run_record
from common.formats import rollout as rollout_format

from . import hero, vendor, yours

STATIC = Path(__file__).with_name("static")
LIVE_CODE = [
    (STATIC / "player-runtimes.js", "player-runtimes.js"),
    (STATIC / "player-sim.js", "player-sim.js"),
    (STATIC / "player-actor.js", "player-actor.js"),
]
"""The live part of the player (source, destination in site/assets/): loaded when Live
is pressed."""
POSE_FORMAT = "zero2robot-poses/2"
"""Baked playback: integer poses, each row after the first stored as its difference from
the row before (a body moves a few units a step, so a row costs a few digits), as are
`distance` and `speed`; the player sums them back once when it loads them."""
POS_UNIT = 1e-3
"""Metres per integer step of a baked position."""
ANG_UNIT = 1e-3
"""Radians per integer step of a baked pitch angle."""


class PlayerDataError(ValueError):
    """An artifact the player cannot use; `path` names the file."""

    def __init__(self, path: Path, message: str):
        super().__init__(f"{path}: {message}")
        self.path = Path(path)
        self.message = message


def _check_rollout(
    rollout: dict, spec: dict, model: mujoco.MjModel, path: Path
) -> None:
    """The rollout's one validator (common/formats/rollout.py), plus what only the
    player needs: that it was recorded under the env the live player builds."""
    try:
        problems = robot_for_spec(rollout.get("spec")).rollout_problems(
            rollout, model.nq, model.nv
        )
    except ValueError as e:
        problems = [f"spec: {e}"]
    if problems:
        raise PlayerDataError(path, problems[0])
    if rollout["spec"] != spec:
        raise PlayerDataError(
            path,
            "rollout was recorded under a different env spec than the current one; "
            "re-record it (walk.py) so recorded and live play show the same env",
        )


def _names(model: mujoco.MjModel, kind: mujoco.mjtObj, count: int) -> list[str]:
    return [mujoco.mj_id2name(model, kind, i) or "" for i in range(count)]


def bake_poses(model: mujoco.MjModel, qpos_rows) -> tuple[list[str], np.ndarray]:
    """Side-view pose of every body (world excluded) for each qpos row, from
    mj_kinematics.

    Returns body names and an int array [frames, bodies, 3] of (x / POS_UNIT, z /
    POS_UNIT, pitch / ANG_UNIT), pitch being the angle of the body's x axis in the world
    x-z plane, counter-clockwise with z up: atan2(R[2,0], R[0,0])."""
    data = mujoco.MjData(model)
    bodies = _names(model, mujoco.mjtObj.mjOBJ_BODY, model.nbody)[1:]
    out = np.empty((len(qpos_rows), model.nbody - 1, 3))
    for i, q in enumerate(qpos_rows):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        xmat = data.xmat[1:].reshape(-1, 3, 3)
        out[i, :, 0] = data.xpos[1:, 0] / POS_UNIT
        out[i, :, 1] = data.xpos[1:, 2] / POS_UNIT
        out[i, :, 2] = np.arctan2(xmat[:, 2, 0], xmat[:, 0, 0]) / ANG_UNIT
    return bodies, np.rint(out).astype(np.int64)


def _deltas(rows: np.ndarray) -> list:
    """The first row as it is, then each row minus the one before (POSE_FORMAT)."""
    return np.concatenate([rows[:1], np.diff(rows, axis=0)]).tolist()


def _bake_distance(model: mujoco.MjModel, rollout: dict, spec: dict) -> dict:
    """The root's travel along x since reset, from its `torso_x` trace; the last
    frame reads `final_distance` unrounded, as the poster's progress bar ends."""
    torso_x = np.asarray(rollout["torso_x"], dtype=float)
    return {
        "distance": _deltas(
            np.rint((torso_x - torso_x[0]) / POS_UNIT).astype(np.int64)
        ),
        "final_distance": float(torso_x[-1] - torso_x[0]),
    }


def _bake_speed(model: mujoco.MjModel, rollout: dict, spec: dict) -> dict:
    """The root's forward velocity, as the observation has it."""
    root_dof = int(model.jnt_dofadr[model.joint(spec["root_joint"]).id])
    speed = np.asarray(rollout["qvel"], dtype=float)[:, root_dof]
    return {"speed": _deltas(np.rint(speed / POS_UNIT).astype(np.int64))}


def _bake_angle(model: mujoco.MjModel, rollout: dict, spec: dict) -> dict:
    """The rollout's `angle` trace."""
    angle = np.asarray(rollout["angle"], dtype=float)
    return {"angle": _deltas(np.rint(angle / ANG_UNIT).astype(np.int64))}


def _bake_upright_time(model: mujoco.MjModel, rollout: dict, spec: dict) -> dict:
    """How many control steps so far ended with the `angle` trace within the spec's
    `upright_within` of straight up: the env's own rule (PendulumEnv's
    info["upright"]), which its evaluation counts into `upright_time`, so the player's
    count times the control period ends exactly at the episode's measure."""
    angle = np.asarray(rollout["angle"][1:], dtype=float)  # row 0: before any step
    steps = np.concatenate([[0], np.cumsum(np.abs(angle) <= spec["upright_within"])])
    return {"upright_time": _deltas(steps.astype(np.int64))}


@dataclass(frozen=True)
class Readout:
    """One number the player reads out beside the step, recorded and live."""

    label: str
    """The word before it in the readouts line."""
    blank: str
    """What it reads before the player's first frame."""
    bake: Callable[[mujoco.MjModel, dict, dict], dict]
    """(model, rollout, spec) -> the recorded-playback data it needs, by key."""


READOUTS = {
    "distance": Readout("distance", "+0.00 m", _bake_distance),
    "speed": Readout("speed", "+0.00 m/s", _bake_speed),
    "angle": Readout("angle", "+0°", _bake_angle),
    "upright_time": Readout("time upright", "0.00 s", _bake_upright_time),
}
"""Every readout a robot's row may name (`Live.readouts`): each one is baked here,
computed live by player-sim.js `READOUTS` and shown by player.js `READOUTS`."""


@dataclass(frozen=True)
class Slider:
    """A live control that sets one parameter of the body (a `Live.controls` name), as
    a range input: templates/player.html renders it with this range, and the live sim
    (player-sim.js) refuses any value outside it, so neither a reader nor a script
    gives the body one the page does not offer."""

    label: str
    """What the input is called on the page."""
    low: float
    high: float | str
    """The top of the range, or the name of the env spec's `body_changes` entry that
    is (the latency's: the servos' history, `max_latency_steps`)."""
    step: float
    nominal: float
    """The env's own value, where the slider starts."""

    def range_for(self, spec: dict) -> dict:
        """{min, max, step, value} for the env `spec`."""
        high = (
            spec["body_changes"][self.high] if isinstance(self.high, str) else self.high
        )
        return {"min": self.low, "max": high, "step": self.step, "value": self.nominal}


SLIDERS = {
    "mass": Slider("Torso mass", 0.5, 2.0, 0.05, 1.0),
    "friction": Slider("Floor friction", 0.1, 1.5, 0.05, 1.0),
    "strength": Slider("Motor strength", 0.4, 1.4, 0.05, 1.0),
    "latency": Slider("Latency", 0, "max_latency_steps", 1, 0),
}
"""Every control that is a slider over one body parameter, each set live as the env's
setter of the same meaning (QuadrupedEnv.set_torso_mass_scale, set_floor_friction,
set_motor_strength, set_action_latency: player-sim.js setMassScale, setFloorFriction,
setMotorStrength, setLatency). Latency is in whole control steps."""

LIVE_RULES = {
    "action": ("servo_targets", "torque"),
    "reset": ("crouch_jitter", "angle_draw"),
    "ending": ("fall", "truncation"),
    "trace": ("torso_x", "angle"),
    "readouts": tuple(READOUTS),
    "controls": ("shove", *SLIDERS),
}
"""The names each field of a robot's `Live` may hold: the rules written in
static/player-sim.js (`ACTIONS`, `RESETS`, `ENDINGS`, `TRACES`, `READOUTS`) and
static/player.js (`READOUTS`, `CONTROLS`, each control an element of
templates/player.html). The build checks every robot row against this list
(`live_problems`), so a misspelt name fails there, not in a reader's browser; a test
checks the list against the scripts' tables."""


def live_problems(live: Live) -> list[str]:
    """Each name in `live` that the player has no rule for, with the names it has."""
    out = []
    for field in fields(live):
        known = LIVE_RULES.get(field.name)
        if known is None:  # not a name of a rule (gait: a flag)
            continue
        value = getattr(live, field.name)
        for name in value if isinstance(value, tuple) else (value,):
            if name not in known:
                out.append(
                    f"Live.{field.name} names {name!r}, which the player does not "
                    f"implement; known: {', '.join(known)}"
                )
    return out


def robot_problems(robot: Robot) -> list[str]:
    """`live_problems` of the robot's row, each saying which row it is."""
    return [f"robot {robot.spec_name}: {p}" for p in live_problems(robot.page.live)]


def check_robots(diags: Diagnostics) -> None:
    """Every row of the robot table (common/envs `ROBOTS`) against `LIVE_RULES`, each
    problem reported at its row: the line of common/envs/__init__.py that names the
    row's env spec."""
    table = Path(envs.__file__)
    lines = table.read_text(encoding="utf-8").splitlines()
    for robot in envs.ROBOTS:
        quoted = json.dumps(robot.spec_name)
        line = next((i for i, t in enumerate(lines, 1) if quoted in t), 1)
        for problem in robot_problems(robot):
            diags.error(table, line, "live-rule", problem)


def recorded_data(model: mujoco.MjModel, rollout: dict, spec: dict) -> dict:
    """The page's recorded-playback data: baked poses and timing, and what the robot's
    row says the player shows (common/envs `Live`): its readouts (each baked by its
    `READOUTS` entry), its gait contacts; and, only for a robot that stays put (no
    `RobotPage.travel`), `stays_put`, so the player's camera holds still around the
    episode's sweep instead of following the body."""
    bodies, poses = bake_poses(model, rollout["qpos"])
    geoms = _names(model, mujoco.mjtObj.mjOBJ_GEOM, model.ngeom)
    page = robot_for_spec(spec).page
    live = page.live
    out = {
        "format": POSE_FORMAT,
        "seed": rollout["seed"],
        "steps": rollout["steps"],
        "control_period": spec["control_period"],
        "episode_steps": spec["episode_steps"],
        "bodies": bodies,
        "geom_body": {
            g: int(model.geom_bodyid[i]) - 1
            for i, g in enumerate(geoms)
            if g and model.geom_bodyid[i] > 0
        },
        "pos_unit": POS_UNIT,
        "ang_unit": ANG_UNIT,
        "poses": _deltas(poses.reshape(len(poses), -1)),
        "readouts": list(live.readouts),
        "feet": list(spec["feet"]) if live.gait else [],
        "contacts": [
            "".join("1" if c else "0" for c in row) for row in rollout["foot_contact"]
        ]
        if live.gait
        else [],
    }
    for name in live.readouts:
        out.update(READOUTS[name].bake(model, rollout, spec))
    if page.travel is None:  # player.js frames it still
        out["stays_put"] = True
    return out


def data_script(key: str, payload: dict) -> bytes:
    """A classic script that registers `payload` under `key` in `window.Z2R_DATA`: how
    every data file reaches the page, since pages opened from file:// can neither fetch
    nor import (player.js `loadData`)."""
    return (
        "// Generated by build_site/player.py; loaded by player.js when needed.\n"
        f"(window.Z2R_DATA = window.Z2R_DATA || {{}})[{json.dumps(key)}] = "
        f"{json.dumps(payload, separators=(',', ':'))};\n"
    ).encode()


def _asset(assets: dict, folder: str, key: str, payload: dict) -> dict:
    """Add a data script to `assets` (path -> bytes) under a content-hashed name; return
    its manifest entry {path, key, bytes}."""
    script = data_script(key, payload)
    name = key.replace("/", "-")
    path = f"{folder}/{name}-{hashlib.sha256(script).hexdigest()[:12]}.js"
    assets[path] = script
    return {"path": path, "key": key, "bytes": len(script)}


def slider_ranges(spec: dict) -> dict:
    """Each slider the robot's row offers (`Live.controls`), by name: its range for
    env `spec` (`Slider.range_for`)."""
    controls = robot_for_spec(spec).page.live.controls
    return {n: SLIDERS[n].range_for(spec) for n in controls if n in SLIDERS}


def env_payload(spec: dict, mjcf_text: str) -> dict:
    """What Live needs of the env: its spec, its MJCF, its robot's live rules
    (common/envs `Live`), which name the action, reset, ending and trace rules
    static/player-sim.js runs it by, and the ranges of its sliders, outside which the
    live sim changes nothing."""
    live = asdict(robot_for_spec(spec).page.live)
    return {
        "spec": spec,
        "mjcf": mjcf_text,
        "live": live,
        "sliders": slider_ranges(spec),
    }


def policy_payload(onnx_bytes: bytes, rollout: dict, step: int | None) -> dict:
    """What Live needs of one policy: its ONNX bytes, the env step it was taken at, and
    the exact state after reset of its recorded episode (live play from the recorded
    seed starts there, so it is the Python env's episode: numpy's reset RNG is not
    re-implemented in JS)."""
    return {
        "onnx_base64": base64.b64encode(onnx_bytes).decode("ascii"),
        "step": step,
        "initial": {
            "seed": rollout["seed"],
            "qpos": rollout["qpos"][0],
            "qvel": rollout["qvel"][0],
        },
    }


@dataclass(frozen=True)
class CompareActor:
    """An earlier run's actor that Live can run in this chapter's place (meta.yaml
    `compare`, checked by build_site/course.py): from the same start, on the same body,
    so the reader sees where one gait falls and the other walks."""

    label: str
    """The switch's words for it ("chapter 2.5's gait")."""
    onnx_path: Path
    step: int | None
    """Its run's total_steps."""


@dataclass
class Snapshot:
    """One training snapshot (run.json `snapshots`, format zero2robot-run/3): the actor
    at an evaluation point and its recorded episode from the hero start."""

    step: int
    onnx_path: Path
    rollout_path: Path
    rollout: dict


def lone_actor(artifacts_dir: Path) -> str | None:
    """A folder whose run record names no actor (a test's hand-made chapter): its
    one `<program>_actor.onnx`, or None when it holds none or several."""
    names = [
        p.name
        for p in artifacts_dir.glob(f"*{actor_onnx.SUFFIX}")
        if actor_onnx.NAME_RULE.fullmatch(p.name)
    ]
    return names[0] if len(names) == 1 else None


def read_run(artifacts_dir: Path) -> dict | None:
    """The run's record, run.json, or None for a folder without one."""
    run_path = artifacts_dir / "run.json"
    if not run_path.is_file():
        return None
    return json.loads(run_path.read_text(encoding="utf-8"))


def read_snapshots(
    artifacts_dir: Path, run: dict | None, spec: dict, model: mujoco.MjModel
) -> tuple[list[Snapshot], int | None]:
    """The snapshots of `run` (none for a v1 run record) and its total_steps (the final
    policy's step), each rollout checked like the hero's."""
    if run is None:
        return [], None
    run_path = artifacts_dir / "run.json"
    out = []
    for i, entry in enumerate(run.get("snapshots") or []):
        try:
            step, onnx_rel, rollout_rel = (
                int(entry["step"]),
                entry["onnx"],
                entry["rollout"],
            )
        except (KeyError, TypeError, ValueError):
            raise PlayerDataError(
                run_path, f"snapshots[{i}] needs step, onnx and rollout"
            ) from None
        onnx_path, rollout_path = artifacts_dir / onnx_rel, artifacts_dir / rollout_rel
        for path in (onnx_path, rollout_path):
            if not path.is_file():
                raise PlayerDataError(
                    path, f"snapshot at step {step} lists this file, which is missing"
                )
        rollout = json.loads(rollout_path.read_text(encoding="utf-8"))
        _check_rollout(rollout, spec, model, rollout_path)
        out.append(Snapshot(step, onnx_path, rollout_path, rollout))
    return out, run.get("total_steps")


def _json_for_script(data) -> str:
    """JSON safe inside <script type="application/json">: no `</` can end the element
    early."""
    return json.dumps(data, separators=(",", ":")).replace("</", "<\\/")


def player_context(
    chapter_dir: Path,
    artifacts_dir: Path,
    rollout: dict,
    spec: dict,
    mjcf_path: Path,
    curve: list[dict] | None = None,
    compare: CompareActor | None = None,
) -> dict:
    """Template values for templates/player.html (merged with the builder's own
    context).

    `curve` (training_curve.csv rows, v2) gives each snapshot row of the JS-off poster
    its held-out mean distance. `compare` is the actor the switch offers beside this
    chapter's; its data script starts it from this chapter's hero start, as the final
    policy's does."""
    chapter_dir, artifacts_dir, mjcf_path = (
        Path(chapter_dir),
        Path(artifacts_dir),
        Path(mjcf_path),
    )
    rollout_path = artifacts_dir / rollout_format.FILE
    run = read_run(artifacts_dir)
    actor = (run_record.actor_file(run) if run else None) or lone_actor(artifacts_dir)
    onnx_path = artifacts_dir / (actor or f"<program>{actor_onnx.SUFFIX}")
    if not onnx_path.is_file():
        raise PlayerDataError(
            onnx_path,
            "the ONNX actor live play runs is missing (the chapter's program writes "
            "it, and run.json names it)",
        )
    mjcf_text = mjcf_path.read_text(encoding="utf-8")
    model = mujoco.MjModel.from_xml_string(mjcf_text)
    _check_rollout(rollout, spec, model, rollout_path)
    snapshots, total_steps = read_snapshots(artifacts_dir, run, spec, model)

    chapter = chapter_dir.name
    assets: dict[str, bytes] = {}
    env_data = _asset(assets, "live", f"{chapter}/env", env_payload(spec, mjcf_text))
    final = {
        "step": total_steps,
        "policy": _asset(
            assets,
            "live",
            f"{chapter}/policy/final",
            policy_payload(onnx_path.read_bytes(), rollout, total_steps),
        ),
    }
    shown = []
    for snap in snapshots:
        shown.append(
            {
                "step": snap.step,
                "playback": _asset(
                    assets,
                    "snapshots",
                    f"{chapter}/playback/{snap.step}",
                    recorded_data(model, snap.rollout, spec),
                ),
                "policy": _asset(
                    assets,
                    "live",
                    f"{chapter}/policy/{snap.step}",
                    policy_payload(
                        snap.onnx_path.read_bytes(), snap.rollout, snap.step
                    ),
                ),
            }
        )

    runtimes = {
        rel.split("/")[-1]: {
            "path": rel,
            "bytes": src.stat().st_size if src.is_file() else None,
        }
        for src, rel in vendor.shipped_files()
    }
    manifest = {
        "chapter": chapter,
        "code": [
            {"path": dest, "bytes": src.stat().st_size} for src, dest in LIVE_CODE
        ],
        "env_data": env_data,
        "final": final,
        "snapshots": shown,
        "mujoco": runtimes[vendor.MUJOCO_CLASSIC],
        "mujoco_wasm": runtimes[vendor.MUJOCO_WASM],
        "mujoco_wasm_file": runtimes[vendor.MUJOCO_WASM_FILE],
        "ort": runtimes["ort.wasm.min.js"],
        "ort_loader": runtimes["ort-wasm-simd-threaded.mjs"],
        "ort_wasm": runtimes["ort-wasm-simd-threaded.wasm"],
        "ort_file": runtimes[vendor.ORT_FILE_SCRIPT],
        "ort_script_file": runtimes[vendor.ORT_SCRIPT_FILE],
        "yours": yours.manifest(spec, run),
    }
    if compare is not None:
        manifest["compare"] = {
            "label": compare.label,
            "policy": _asset(
                assets,
                "live",
                f"{chapter}/policy/compare",
                policy_payload(compare.onnx_path.read_bytes(), rollout, compare.step),
            ),
        }
    recorded = recorded_data(model, rollout, spec)
    robot = robot_for_spec(spec)
    return {
        "player_id": f"player-{chapter}",
        "player_recorded_json": _json_for_script(recorded),
        "player_manifest_json": _json_for_script(manifest),
        "player_steps": recorded["steps"],
        "player_seed": recorded["seed"],
        "player_readouts": [
            {"name": name, "label": READOUTS[name].label, "blank": READOUTS[name].blank}
            for name in recorded["readouts"]
        ],
        "player_controls": list(robot.page.live.controls),
        "player_sliders": {
            name: {"label": SLIDERS[name].label, **r}
            for name, r in slider_ranges(spec).items()
        },
        "player_skill": robot.page.skill,
        "player_compare": compare.label if compare else None,
        "player_gait": bool(recorded["feet"]),
        "player_snapshots_svg": _snapshots_poster(
            snapshots,
            rollout,
            total_steps,
            curve,
            artifacts_dir / "training_curve.csv",
            mjcf_path,
        ),
        "player_assets": assets,  # written into site/assets/ by the builder
    }


def _snapshots_poster(
    snapshots: list[Snapshot],
    rollout: dict,
    total_steps: int | None,
    curve: list[dict] | None,
    curve_path: Path,
    mjcf_path: Path,
) -> str:
    """The JS-off poster of the snapshots (hero.snapshots_svg), or "" for a run without
    any."""
    if not snapshots:
        return ""
    column = f"{robot_for_spec(rollout['spec']).outcome.measure}_mean"
    means = {row["step"]: row.get(column) for row in curve or []}
    rows = []
    for step, episode in [
        *((s.step, s.rollout) for s in snapshots),
        (total_steps, rollout),
    ]:
        if means.get(step) is None:
            raise PlayerDataError(
                curve_path,
                f"no {column} at step {step}, the snapshot poster's mean for that row",
            )
        rows.append(hero.SnapshotRow(step, means[step], episode))
    return hero.snapshots_svg(rows, mjcf_path)


def assets() -> list[tuple[Path, str]]:
    """(source file, destination relative to site/assets/) for the viewer's own files;
    each chapter's live-data script comes with its player_context as `player_assets`."""
    return [
        (STATIC / "player.js", "player.js"),
        (STATIC / "player-yours.js", "player-yours.js"),
        (STATIC / "player.css", "player.css"),
        *LIVE_CODE,
    ]
