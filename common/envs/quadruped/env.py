"""QuadrupedEnv: the MJCF body, a 23-number observation, 8 residual servo targets, 5
reward terms.

State is read by name (joint, body and sensor names from the MJCF), never by a magic
index into MuJoCo's arrays, and every observation is computed from qpos and qvel alone
so the browser's live player can build the same numbers from the same state.
"""

from __future__ import annotations

import numbers

import mujoco
import numpy as np

from . import config as C

OBS_LAYOUT = (
    ("joint_angle", 0, 8, "rad", "hip and knee angles, JOINT_NAMES order"),
    ("joint_velocity", 8, 16, "rad/s", "hip and knee angular velocities"),
    ("torso_height", 16, 17, "m", "torso origin above the floor"),
    ("torso_up", 17, 20, "", "torso up-vector in world coordinates; z is uprightness"),
    (
        "torso_velocity",
        20,
        23,
        "m/s",
        "torso linear velocity in world coordinates; x is forward",
    ),
)
"""(name, start, stop, unit, meaning) of each observation block; `stop` is exclusive."""
OBS = {name: slice(start, stop) for name, start, stop, _, _ in OBS_LAYOUT}
"""Observation block name -> its slice: code reads `obs[OBS["torso_height"]]`, never
obs[16]."""


def is_fall(height: float, upright: float) -> bool:
    """The one definition of a fall: torso too low, or tilted past FALL_MIN_UPRIGHT."""
    return height < C.FALL_MIN_HEIGHT or upright < C.FALL_MIN_UPRIGHT


class EpisodeOver(RuntimeError):
    """`step` was called after the episode ended and before `reset`."""


class QuadrupedEnv:
    """The chapter's quadruped. `reset(seed)` then `step(action)` until terminated or
    truncated."""

    OBS_DIM = C.OBS_DIM
    ACT_DIM = C.ACT_DIM

    def __init__(self) -> None:
        self.model = mujoco.MjModel.from_xml_path(str(C.MJCF_PATH))
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._qpos_idx = _as_slice(
            [m.jnt_qposadr[m.joint(n).id] for n in C.JOINT_NAMES], "joint qpos"
        )
        self._qvel_idx = _as_slice(
            [m.jnt_dofadr[m.joint(n).id] for n in C.JOINT_NAMES], "joint qvel"
        )
        self._ctrl_idx = _as_slice(
            [m.actuator(n).id for n in C.JOINT_NAMES], "actuator"
        )
        root = m.joint("root")
        self._root_qpos = int(m.jnt_qposadr[root.id])
        self._root_qvel = int(m.jnt_dofadr[root.id])
        self._touch_adr = [int(m.sensor_adr[m.sensor(f"{f}_touch").id]) for f in C.FEET]
        self._torso_id = m.body("torso").id
        self.nominal_torso_mass = float(m.body_mass[self._torso_id])
        self.nominal_torso_inertia = m.body_inertia[self._torso_id].copy()
        self._floor_id = m.geom("floor").id
        self.nominal_floor_friction = float(m.geom_friction[self._floor_id, 0])
        self.nominal_kp = float(m.actuator_gainprm[self._ctrl_idx.start, 0])
        self._warnings = [
            self.data.warning[getattr(mujoco.mjtWarning, w)]
            for w in C.UNSTABLE_WARNINGS
        ]
        self._default_pose = np.asarray(C.DEFAULT_POSE)
        self._obs = np.zeros(C.OBS_DIM)
        self._t = 0
        self._done = True
        self._shove_force = 0.0
        self._shove_left = 0

    control_period = C.CONTROL_PERIOD

    # -- the body ----------------------------------------------------------------------
    # Each setter writes MuJoCo's own model fields and holds until changed; call them
    # before reset(), as a randomizer does at the start of every training episode.
    @property
    def torso_mass(self) -> float:
        return float(self.model.body_mass[self._torso_id])

    def set_torso_mass_scale(self, scale: float) -> None:
        """Scale the torso's mass (domain randomization); 1.0 restores the nominal body.

        Inertia scales with it, as for a denser torso of the same shape; mj_setConst
        then recomputes what MuJoCo derives from masses (subtree masses, inverse
        weights), which would otherwise stay the nominal body's. The state is kept: a
        change mid-episode (the page's mass slider) continues from where the body is."""
        _check_positive("torso mass scale", scale)
        self.model.body_mass[self._torso_id] = scale * self.nominal_torso_mass
        self.model.body_inertia[self._torso_id] = scale * self.nominal_torso_inertia
        qpos = self.data.qpos.copy()  # mj_setConst leaves qpos0 in data.qpos
        mujoco.mj_setConst(self.model, self.data)
        self.data.qpos[:] = qpos  # so a change mid-episode keeps the body where it is
        mujoco.mj_forward(self.model, self.data)

    @property
    def floor_friction(self) -> float:
        return float(self.model.geom_friction[self._floor_id, 0])

    def set_floor_friction(self, mu: float) -> None:
        """The floor's sliding friction coefficient (nominal 1.0). The floor has contact
        priority (quadruped.xml), so its value alone rules each foot's contact."""
        _check_positive("floor friction", mu)
        self.model.geom_friction[self._floor_id, 0] = mu

    @property
    def motor_strength(self) -> float:
        return (
            float(self.model.actuator_gainprm[self._ctrl_idx.start, 0])
            / self.nominal_kp
        )

    def set_motor_strength(self, scale: float) -> None:
        """Scale every servo's stiffness kp: a position servo's force is
        kp * (target - q) - kv * qdot, so gainprm[0] and biasprm[1] (-kp) move
        together."""
        _check_positive("motor strength", scale)
        kp = scale * self.nominal_kp
        self.model.actuator_gainprm[self._ctrl_idx, 0] = kp
        self.model.actuator_biasprm[self._ctrl_idx, 1] = -kp

    @property
    def latency_steps(self) -> int:
        """The servos' latency in control steps, read back from the model's delay."""
        delay = float(self.model.actuator_delay[self._ctrl_idx.start])
        return round((delay + self.model.opt.timestep / 2) / C.CONTROL_PERIOD)

    def set_action_latency(self, steps: int) -> None:
        """Every servo acts on the target sent `steps` control steps ago, by MuJoCo's
        own actuator delay (its history of past targets lives in mjData)."""
        self.model.actuator_delay[self._ctrl_idx] = servo_delay(steps)

    # -- the episode -------------------------------------------------------------------
    def reset(self, seed: int) -> np.ndarray:
        """Start an episode in the crouch, each joint jittered by a seeded ±RESET_JITTER
        rad. `seed` is an integer >= 0 (numpy's Generator takes no other), checked
        here so that a bad one is reported by its name, not by numpy's internals."""
        if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
            raise TypeError(
                f"reset: seed must be an integer >= 0, got {seed!r} "
                f"({type(seed).__name__})"
            )
        if seed < 0:
            raise ValueError(f"reset: seed must be an integer >= 0, got {seed}")
        rng = np.random.default_rng(seed)
        mujoco.mj_resetData(self.model, self.data)
        d = self.data
        d.qpos[self._root_qpos + 2] = C.RESET_HEIGHT
        d.qpos[self._qpos_idx] = self._default_pose + rng.uniform(
            -C.RESET_JITTER, C.RESET_JITTER, C.ACT_DIM
        )
        d.ctrl[self._ctrl_idx] = self._default_pose
        for i, target in zip(
            range(self._ctrl_idx.start, self._ctrl_idx.stop), self._default_pose
        ):
            # a latent servo's past targets: the crouch, as if held since long before
            samples = int(self.model.actuator_history[i, 0])
            if samples:
                mujoco.mj_initCtrlHistory(
                    self.model, d, i, None, np.full((samples, 1), target)
                )
        mujoco.mj_forward(self.model, d)
        self._t = 0
        self._done = False
        self._shove_force, self._shove_left = 0.0, 0
        self._obs = self.observe()
        return self._obs.copy()

    def shove(self, direction: int, scale: float = 1.0) -> None:
        """Push the torso along world x (direction +1 forward, -1 back) with scale *
        SHOVE_FORCE newtons for the next SHOVE_CONTROL_STEPS control steps: the player's
        Shove button."""
        if direction not in (-1, 1) or not np.isfinite(scale) or scale < 0:
            raise ValueError(
                f"shove needs direction -1 or +1 and a scale >= 0, got "
                f"{direction!r}, {scale!r}"
            )
        self._shove_force = direction * scale * C.SHOVE_FORCE
        self._shove_left = C.SHOVE_CONTROL_STEPS

    def step(self, action):
        """Apply servo targets DEFAULT_POSE + ACTION_SCALE * action for one control
        period."""
        if self._done:
            raise EpisodeOver(
                "the episode has ended (terminated or truncated): "
                "call reset(seed) before step"
            )
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (C.ACT_DIM,):
            raise ValueError(f"action must have shape ({C.ACT_DIM},), got {a.shape}")
        if not np.isfinite(a).all():
            raise ValueError(
                f"action must be finite, got {a.tolist()} (NaN or inf at indices "
                f"{np.flatnonzero(~np.isfinite(a)).tolist()})"
            )
        a = a.clip(-1.0, 1.0)
        d = self.data
        d.ctrl[self._ctrl_idx] = self._default_pose + C.ACTION_SCALE * a
        d.xfrc_applied[self._torso_id, 0] = (
            self._shove_force if self._shove_left else 0.0
        )
        self._shove_left = max(self._shove_left - 1, 0)
        mujoco.mj_step(self.model, d, nstep=C.SUBSTEPS)
        self._t += 1

        obs = self.observe()
        unstable = any(w.number for w in self._warnings) or not np.isfinite(obs).all()
        if unstable:
            obs = (
                self._obs
            )  # the last finite observation: no NaN ever reaches the policy
            weighted = dict.fromkeys(C.REWARD_WEIGHTS, 0.0)
        else:
            self._obs = obs
        height = obs[OBS["torso_height"]][0]
        upright = obs[OBS["torso_up"]][2]
        vx = obs[OBS["torso_velocity"]][0]
        fell = unstable or is_fall(height, upright)
        if not unstable:
            terms = (
                vx,
                upright,
                float(np.exp(-(((height - C.RIDE_HEIGHT) / C.RIDE_HEIGHT_WIDTH) ** 2))),
                0.0 if fell else 1.0,
                float((a * a).mean()),
            )
            weighted = {k: w * v for (k, w), v in zip(C.REWARD_WEIGHTS.items(), terms)}
        terminated = bool(fell)
        truncated = not terminated and self._t >= C.EPISODE_STEPS
        self._done = terminated or truncated
        touch = d.sensordata
        info = {
            "reward_terms": weighted,
            "torso_x": float(d.qpos[self._root_qpos]),
            "foot_contact": {
                f: bool(touch[i] > 0.0) for f, i in zip(C.FEET, self._touch_adr)
            },
            "physics_unstable": unstable,
            "step": self._t,
        }
        return obs.copy(), float(sum(weighted.values())), terminated, truncated, info

    # -- checkpoints -------------------------------------------------------------------
    def snapshot(self) -> dict:
        """The env's whole state mid-episode (physics incl. solver warm-start, step
        count, body), so a training run interrupted between two steps can continue
        bit-for-bit."""
        kind = mujoco.mjtState.mjSTATE_INTEGRATION
        physics = np.empty(mujoco.mj_stateSize(self.model, kind))
        mujoco.mj_getState(self.model, self.data, physics, kind)
        return {
            "physics": physics,
            "t": self._t,
            "done": self._done,
            "obs": self._obs.copy(),
            "torso_mass_scale": self.torso_mass / self.nominal_torso_mass,
            "floor_friction": self.floor_friction,
            "motor_strength": self.motor_strength,
            "latency_steps": self.latency_steps,
            "shove": (self._shove_force, self._shove_left),
        }

    def restore(self, snap: dict) -> None:
        self.set_torso_mass_scale(snap["torso_mass_scale"])
        self.set_floor_friction(snap["floor_friction"])
        self.set_motor_strength(snap["motor_strength"])
        self.set_action_latency(snap["latency_steps"])
        mujoco.mj_setState(
            self.model, self.data, snap["physics"], mujoco.mjtState.mjSTATE_INTEGRATION
        )
        self._t, self._done, self._obs = snap["t"], snap["done"], snap["obs"].copy()
        self._shove_force, self._shove_left = snap["shove"]

    def observe(self) -> np.ndarray:
        """The observation of the current state, from qpos and qvel alone (no physics
        step): what the policy would see now. The builder rebuilds recorded observations
        with it."""
        d = self.data
        r, rv = self._root_qpos, self._root_qvel
        w, x, y, z = d.qpos[r + 3 : r + 7].tolist()
        obs = np.empty(C.OBS_DIM)
        obs[OBS["joint_angle"]] = d.qpos[self._qpos_idx]
        obs[OBS["joint_velocity"]] = d.qvel[self._qvel_idx]
        obs[OBS["torso_height"]] = d.qpos[r + 2]
        obs[OBS["torso_up"]] = (  # R(quat) @ ez, the torso's up-vector in the world
            2.0 * (x * z + w * y),
            2.0 * (y * z - w * x),
            1.0 - 2.0 * (x * x + y * y),
        )
        obs[OBS["torso_velocity"]] = d.qvel[rv : rv + 3]
        return obs


def servo_delay(steps: int) -> float:
    """MuJoCo's actuator delay, in seconds, for a latency of `steps` control steps:
    half a physics step short of whole control periods, so the zero-order hold picks
    the target of exactly `steps` control steps before, whatever the rounding of
    time (0 for none)."""
    if isinstance(steps, bool) or not isinstance(steps, numbers.Integral):
        raise TypeError(
            f"latency must be a whole number of control steps, got {steps!r}"
        )
    if not 0 <= steps <= C.MAX_LATENCY_STEPS:
        raise ValueError(
            f"latency must be 0 to {C.MAX_LATENCY_STEPS} control steps (the "
            f"servos' history), got {steps}"
        )
    half_step = C.CONTROL_PERIOD / C.SUBSTEPS / 2
    return steps * C.CONTROL_PERIOD - half_step if steps else 0.0


def _check_positive(what: str, value: float) -> None:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{what} must be a number, got {value!r}")
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{what} must be a positive finite number, got {value!r}")


def _as_slice(indices: list[int], what: str) -> slice:
    """The MJCF lists the 8 joints (and actuators) in JOINT_NAMES order, so their
    addresses are consecutive: a slice reads them without a gather."""
    start = int(indices[0])
    if list(map(int, indices)) != list(range(start, start + len(indices))):
        raise ValueError(
            f"{C.MJCF_PATH.name}: {what} addresses {indices} are not consecutive in "
            "JOINT_NAMES order"
        )
    return slice(start, start + len(indices))
