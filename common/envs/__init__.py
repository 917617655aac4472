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

from common.outcome import Outcome


@dataclass(frozen=True)
class Robot:
    spec_name: str
    """The `name` of the env spec the env exports."""
    package: str
    """The folder under common/envs/ that holds its MJCF and env."""
    env_class: str
    outcome: Outcome


ROBOTS = (
    Robot(
        "zero2robot-quadruped",
        "quadruped",
        "QuadrupedEnv",
        Outcome("forward_distance", "m", "fwd_dist", 0.5, "walks"),
    ),
    Robot(
        "zero2robot-pendulum",
        "pendulum",
        "PendulumEnv",
        Outcome("upright_time", "s", "upright", 5.0, "balances"),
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
