"""PendulumEnv: a torque-limited pole to swing up and balance; a 3-number observation,
one torque, two reward terms.

State is read by name (the joint and the actuator from the MJCF), and the observation is
computed from qpos and qvel alone, so a second implementation (the browser's player)
can build the same numbers from the same state.
"""

from __future__ import annotations

import math
import numbers

import mujoco
import numpy as np

from . import config as C

OBS_LAYOUT = (
    ("angle_cos", 0, 1, "", "cos of the hinge angle: 1 straight up, -1 hanging"),
    ("angle_sin", 1, 2, "", "sin of the hinge angle: its sign says which side"),
    ("angular_velocity", 2, 3, "rad/s", "the hinge's angular velocity"),
)
"""(name, start, stop, unit, meaning) of each observation block; `stop` is exclusive.
An angle itself would jump from +pi to -pi at the bottom; its cos and sin do not."""
OBS = {name: slice(start, stop) for name, start, stop, _, _ in OBS_LAYOUT}


class EpisodeOver(RuntimeError):
    """`step` was called after the episode ended and before `reset`."""


class PendulumEnv:
    """The chapter's pendulum. `reset(seed)` then `step(action)` until truncated."""

    OBS_DIM = C.OBS_DIM
    ACT_DIM = C.ACT_DIM
    control_period = C.CONTROL_PERIOD

    def __init__(self) -> None:
        self.model = mujoco.MjModel.from_xml_path(str(C.MJCF_PATH))
        self.data = mujoco.MjData(self.model)
        joint = self.model.joint(C.JOINT)
        self._qpos = int(self.model.jnt_qposadr[joint.id])
        self._qvel = int(self.model.jnt_dofadr[joint.id])
        self._ctrl = self.model.actuator(C.ACTUATOR).id
        self._obs = np.zeros(C.OBS_DIM)
        self._t = 0
        self._done = True

    @property
    def angle(self) -> float:
        """The hinge angle wrapped into [-pi, pi): 0 is straight up."""
        return _wrap(float(self.data.qpos[self._qpos]))

    def reset(self, seed: int) -> np.ndarray:
        """Start an episode at a seeded angle anywhere on the circle, turning at a
        seeded speed within +-RESET_MAX_SPEED. `seed` is an integer >= 0."""
        if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
            raise TypeError(
                f"reset: seed must be an integer >= 0, got {seed!r} "
                f"({type(seed).__name__})"
            )
        if seed < 0:
            raise ValueError(f"reset: seed must be an integer >= 0, got {seed}")
        rng = np.random.default_rng(seed)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qpos] = rng.uniform(-math.pi, math.pi)
        self.data.qvel[self._qvel] = rng.uniform(-C.RESET_MAX_SPEED, C.RESET_MAX_SPEED)
        mujoco.mj_forward(self.model, self.data)
        self._t, self._done = 0, False
        self._obs = self.observe()
        return self._obs.copy()

    def step(self, action):
        """Apply torque action * 2 N m (clipped to [-1, 1]) for one control period."""
        if self._done:
            raise EpisodeOver(
                "the episode has ended (truncated): call reset(seed) before step"
            )
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (C.ACT_DIM,):
            raise ValueError(f"action must have shape ({C.ACT_DIM},), got {a.shape}")
        if not np.isfinite(a).all():
            raise ValueError(f"action must be finite, got {a.tolist()}")
        a = a.clip(-1.0, 1.0)
        self.data.ctrl[self._ctrl] = a[0]
        mujoco.mj_step(self.model, self.data, nstep=C.SUBSTEPS)
        self._t += 1
        self._obs = self.observe()
        cos = self._obs[OBS["angle_cos"]][0]
        terms = {"upright": (1.0 + cos) / 2.0, "effort": float(a[0] ** 2)}
        weighted = {k: C.REWARD_WEIGHTS[k] * v for k, v in terms.items()}
        terminated = False  # nothing ends the task early: a pole cannot fall off
        truncated = self._t >= C.EPISODE_STEPS
        self._done = truncated
        info = {
            "reward_terms": weighted,
            "angle": self.angle,
            "upright": abs(self.angle) <= C.UPRIGHT_WITHIN,
            "step": self._t,
        }
        return (
            self._obs.copy(),
            float(sum(weighted.values())),
            terminated,
            truncated,
            info,
        )

    def snapshot(self) -> dict:
        """The whole state mid-episode, so an interrupted run continues bit for bit."""
        kind = mujoco.mjtState.mjSTATE_INTEGRATION
        physics = np.empty(mujoco.mj_stateSize(self.model, kind))
        mujoco.mj_getState(self.model, self.data, physics, kind)
        return {"physics": physics, "t": self._t, "done": self._done}

    def restore(self, snap: dict) -> None:
        kind = mujoco.mjtState.mjSTATE_INTEGRATION
        mujoco.mj_setState(self.model, self.data, snap["physics"], kind)
        mujoco.mj_forward(self.model, self.data)
        self._t, self._done = snap["t"], snap["done"]
        self._obs = self.observe()

    def observe(self) -> np.ndarray:
        """The observation of the current state, from qpos and qvel alone."""
        theta = float(self.data.qpos[self._qpos])
        return np.array([math.cos(theta), math.sin(theta), self.data.qvel[self._qvel]])


def _wrap(theta: float) -> float:
    return (theta + math.pi) % (2.0 * math.pi) - math.pi
