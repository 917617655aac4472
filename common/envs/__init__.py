"""The course's simulated robots, each an MJCF file beside the Python that loads it.

Shared code (the training plumbing, the artifact formats) meets a robot only through
this table: by the name its env spec carries, or by its package folder, it finds the env
class and the Outcome its episodes are judged by, so no shared module imports a robot
by name. A new robot is one package here and one row below.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path

from common.formats import kinds
from common.outcome import Outcome


@dataclass(frozen=True)
class Baseline:
    """One of a robot's yardstick policies (its package's `BASELINES`), as the page
    shows it."""

    name: str
    """Its key in `BASELINES` and in a run record's `baselines`."""
    described: str
    """It in a few words, for captions ("just standing")."""
    curve_line: str | None = None
    """The label of its dashed line across the training curve; None draws none."""


@dataclass(frozen=True)
class Travel:
    """How far a robot goes: a body that moves along world x, recorded per state."""

    trace: str
    """The rollout's per-state trace of that body's x (one of the Robot's traces)."""
    body: str
    """The body's name, in words ("torso")."""


@dataclass(frozen=True)
class Live:
    """How the page's player runs the robot's env live (build_site/static/player-sim.js)
    and what it shows of it, recorded and live (player.py, player.js, player.html):
    each field names rules written there after the env's own Python, so a robot whose
    env works like one already there needs only a row here, and a new kind of env one
    rule there. build_site/player.py `LIVE_RULES` lists the names there are; the build
    fails on a row that names another."""

    action: str
    """How an action becomes ctrl: "servo_targets" (the spec's default_pose plus
    action_scale times the clipped action) or "torque" (ctrl = the clipped action)."""
    reset: str
    """How a seed other than the recorded one starts (from mulberry32, not numpy):
    "crouch_jitter" (the spec's reset height and default pose, each joint jittered) or
    "angle_draw" (the first joint's angle uniform on the circle, its velocity uniform
    in +-the spec's reset max_speed)."""
    ending: str
    """What ends an episode before episode_steps: "fall" (the spec's fall rule) or
    "truncation" (nothing does)."""
    trace: str
    """The per-state trace (one of the Robot's traces) the live loop reports each step,
    as the recorded rollout has it."""
    readouts: tuple[str, ...]
    """What the player reads out beside the step, recorded and live: "distance" and
    "speed" (the root body's travel along x and its forward velocity), "angle" (the
    trace of that name, in degrees), "upright_time" (the seconds so far whose control
    steps ended with that angle within the spec's `upright_within`: the env's own
    upright rule, so it ends at the episode's `upright_time`)."""
    controls: tuple[str, ...] = ()
    """What the reader may do to the live body besides reset: "shove" (the spec's
    shove), and a slider each for "mass" (the torso's mass scale), "friction" (the
    floor's), "strength" (the servos' stiffness scale) and "latency" (control steps
    between a target sent and acted on), each as the env's setter of that meaning
    writes MuJoCo's fields (the spec's `body_changes`)."""
    gait: bool = False
    """Whether the player draws a gait strip (each of the spec's feet in stance)."""


@dataclass(frozen=True)
class RobotPage:
    """What the site shows of a robot that its env spec does not say."""

    name: str
    """The robot in a word, for captions ("quadruped")."""
    paint: tuple[tuple[str, str], ...]
    """(geom kind, site colour) pairs: the kind is a geom's name after its last `_`
    (`FL_thigh` -> `thigh`), the colour a --z2r- custom property (light and dark)."""
    thumbnail: str
    """The front page card's picture, in words ("The quadruped mid-stride")."""
    travel: Travel | None
    """What its filmstrip follows along the ground (the poses where MuJoCo puts them,
    a ruler, a progress bar to the distance covered); None for a robot that stays
    put, whose moments the filmstrip lays side by side and whose readout is its
    Outcome's measure."""
    baselines: tuple[Baseline, ...]
    """Every baseline, in the order the baselines poster and table list them (the
    learned policy comes last). The one named `scripted`, if any, is painted in the
    scripted controller's colour."""
    skill: str
    """What the learned policy does, as a noun, for captions ("gait")."""
    live: Live
    """How the player runs it live and what it reads out."""
    scripted: str | None = None
    """The baseline a person wrote by hand, which the page compares the learned policy
    with."""
    bars_from: str = "zero"
    """Where the baselines poster's bars start, in words ("the start line")."""


@dataclass(frozen=True)
class Robot:
    spec_name: str
    """The `name` of the env spec the env exports."""
    package: str
    """The folder under common/envs/ that holds its MJCF and env."""
    env_class: str
    outcome: Outcome
    page: RobotPage
    traces: tuple[str, ...]
    """The numbers its hero rollout records per state besides qpos and qvel
    (common/formats/rollout.py)."""

    def rollout_problems(self, rollout, nq: int, nv: int) -> list[str]:
        """`rollout`'s problems as this robot's hero rollout (the format's one
        validator, told this robot's traces and measures)."""
        from common.formats import rollout as rollout_format

        return rollout_format.validate(
            rollout, nq, nv, self.traces, self.outcome.measures
        )


ROBOTS = (
    Robot(
        "zero2robot-quadruped",
        "quadruped",
        "QuadrupedEnv",
        Outcome(
            "forward_distance",
            "m",
            "fwd_dist",
            0.5,
            "walks",
            kinds.METRES,
            "forward distance",
        ),
        RobotPage(
            "quadruped",
            (
                ("torso", "--z2r-learned"),
                ("thigh", "--z2r-accent"),
                ("shin", "--z2r-fg"),
                ("foot", "--z2r-fg"),
            ),
            "The quadruped mid-stride",
            Travel("torso_x", "torso"),
            (
                Baseline("random", "random actions"),
                Baseline("stand", "just standing", "just stand"),
                Baseline("trot", "the scripted trot", "scripted trot"),
            ),
            skill="gait",
            live=Live(
                "servo_targets",
                "crouch_jitter",
                "fall",
                "torso_x",
                ("distance", "speed"),
                controls=("shove", "mass", "friction", "strength", "latency"),
                gait=True,
            ),
            scripted="trot",
            bars_from="the start line",
        ),
        ("torso_x",),
    ),
    Robot(
        "zero2robot-pendulum",
        "pendulum",
        "PendulumEnv",
        Outcome(
            "upright_time",
            "s",
            "upright",
            5.0,
            "balances",
            kinds.DURATION,
            "time upright",
            lowest=0.0,
            terminates=False,
        ),
        RobotPage(
            "pendulum",
            (("pole", "--z2r-learned"), ("mount", "--z2r-fg")),
            "The pendulum mid-swing",
            None,
            (
                Baseline("zero", "no torque", "no torque"),
                Baseline("random", "random torques"),
                Baseline("swing_up", "the energy pump with a PD catch", "swing-up"),
            ),
            skill="swing-up",
            live=Live(
                "torque", "angle_draw", "truncation", "angle", ("angle", "upright_time")
            ),
            scripted="swing_up",
        ),
        ("angle",),
    ),
)
"""The quadruped's row is kept here, not in its package, because its package's files
are hashed into chapter 2.5's committed run: a new file there would be code that run
never saw."""


def robot_for_spec(spec: dict) -> Robot:
    name = spec.get("name") if isinstance(spec, dict) else None
    for robot in ROBOTS:
        if robot.spec_name == name:
            return robot
    known = ", ".join(r.spec_name for r in ROBOTS)
    raise ValueError(f"no env exports the spec {name!r}; known: {known}")


def robot_for_dir(env_dir: Path) -> Robot:
    """The robot whose package is `env_dir` (the folder a training run hashes)."""
    for robot in ROBOTS:
        if Path(env_dir).name == robot.package:
            return robot
    known = ", ".join(r.package for r in ROBOTS)
    raise ValueError(f"{env_dir} is no robot's folder; known: {known}")


def env_for_spec(spec: dict):
    """A fresh env of the kind that exported `spec`."""
    robot = robot_for_spec(spec)
    module = importlib.import_module(f"common.envs.{robot.package}")
    return getattr(module, robot.env_class)()
