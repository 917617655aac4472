"""The quadruped's body changes (what chapter 2.7 randomizes and the page's controls
set): each writes MuJoCo's own model fields and does what MuJoCo's docs say it must,
checked against MuJoCo itself, on the real env."""

from __future__ import annotations

import re

import mujoco
import numpy as np
import pytest

from common.envs.quadruped import QuadrupedEnv, evaluate
from common.envs.quadruped import config as C
from common.envs.quadruped.baselines import make_trot


def trot_qpos(env: QuadrupedEnv, seed: int = 3, steps: int = 120) -> np.ndarray:
    obs, policy, rows = env.reset(seed), make_trot(), []
    for t in range(steps):
        obs, *_ = env.step(policy(obs, t))
        rows.append(env.data.qpos.copy())
    return np.array(rows)


def test_the_body_changes_leave_the_nominal_body_as_it_was():
    """The floor's priority and the servos' history of past targets change nothing
    until a change is made: the MJCF without them steps the same to the bit."""
    plain_xml = C.MJCF_PATH.read_text(encoding="utf-8")
    plain_xml = re.sub(r' (priority|nsample|interp)="[^"]*"', "", plain_xml)
    assert plain_xml != C.MJCF_PATH.read_text(encoding="utf-8")
    env, plain = QuadrupedEnv(), QuadrupedEnv()
    plain.model = mujoco.MjModel.from_xml_string(plain_xml)
    plain.data = mujoco.MjData(plain.model)
    assert plain.model.nhistory == 0 and env.model.nhistory > 0
    assert np.array_equal(trot_qpos(env), trot_qpos(plain))


def test_the_floors_friction_alone_rules_each_foot_contact():
    """With the floor's priority, a foot's contact takes the floor's friction, not the
    larger of the two (MuJoCo's default); without it, lowering the floor's alone does
    nothing."""
    env = QuadrupedEnv()
    env.set_floor_friction(0.3)
    assert env.floor_friction == 0.3
    trot_qpos(env, steps=30)
    slides = {float(c.friction[0]) for c in env.data.contact[: env.data.ncon]}
    assert env.data.ncon > 0 and slides == {0.3}
    env.model.geom_priority[env.model.geom("floor").id] = 0
    trot_qpos(env, steps=30)
    slides = {float(c.friction[0]) for c in env.data.contact[: env.data.ncon]}
    assert slides == {1.0}  # the feet's own 1.0, the larger


def test_a_heavier_torso_updates_what_mujoco_derives_from_its_mass():
    """mj_setConst after the write: the subtree masses and inverse weights are those
    of a model compiled with that torso, and the episode's state is kept."""
    env = QuadrupedEnv()
    env.reset(2)
    for _ in range(10):
        env.step(np.zeros(C.ACT_DIM))
    qpos, qvel = env.data.qpos.copy(), env.data.qvel.copy()
    env.set_torso_mass_scale(1.4)
    assert np.array_equal(env.data.qpos, qpos) and np.array_equal(env.data.qvel, qvel)
    torso = env.model.body("torso").id
    assert env.model.body_mass[torso] == pytest.approx(1.4 * env.nominal_torso_mass)
    compiled = mujoco.MjModel.from_xml_path(str(C.MJCF_PATH))
    compiled.body_mass[torso] = env.model.body_mass[torso]
    compiled.body_inertia[torso] = env.model.body_inertia[torso]
    mujoco.mj_setConst(compiled, mujoco.MjData(compiled))
    fresh = QuadrupedEnv()
    assert env.model.body_subtreemass[0] == pytest.approx(
        fresh.model.body_subtreemass[0] + 0.4 * env.nominal_torso_mass
    )
    for name in ("body_subtreemass", "dof_invweight0", "body_invweight0"):
        assert np.array_equal(getattr(env.model, name), getattr(compiled, name)), name
        assert not np.array_equal(getattr(env.model, name), getattr(fresh.model, name))


def test_a_mass_change_mid_episode_continues_from_the_same_state():
    """Setting the nominal mass again mid-episode changes nothing at all: mj_setConst
    leaves qpos0 in qpos, which the env puts back."""
    env, again = QuadrupedEnv(), QuadrupedEnv()
    obs_a, obs_b, policy = env.reset(4), again.reset(4), make_trot()
    for t in range(80):
        if t == 40:
            again.set_torso_mass_scale(1.0)
        obs_a, *_ = env.step(policy(obs_a, t))
        obs_b, *_ = again.step(policy(obs_b, t))
    assert np.array_equal(env.data.qpos, again.data.qpos)


def test_motor_strength_scales_each_servos_stiffness():
    """A position servo pushes with kp * (target - q) - kv * qdot: at half strength,
    the same error gives half the spring force (the damping stays)."""
    env = QuadrupedEnv()
    env.set_motor_strength(0.5)
    assert env.motor_strength == 0.5
    kp = env.model.actuator_gainprm[:, 0]
    assert np.array_equal(kp, np.full(C.ACT_DIM, 0.5 * env.nominal_kp))
    assert np.array_equal(env.model.actuator_biasprm[:, 1], -kp)
    env.reset(0)
    env.data.qvel[:] = 0.0
    env.data.ctrl[:] = env.data.qpos[7:15] + 0.01  # a small error, under forcerange
    mujoco.mj_forward(env.model, env.data)
    assert np.allclose(env.data.actuator_force, 0.5 * env.nominal_kp * 0.01)


@pytest.mark.parametrize("steps", [1, 2, 3, C.MAX_LATENCY_STEPS])
def test_latency_acts_on_the_targets_of_k_control_steps_before(steps):
    """MuJoCo's actuator delay gives, to the bit, the body a buffer of past actions
    gives: the servo acts on the action sent `steps` control steps ago, the crouch
    before the first."""
    delayed, buffered = QuadrupedEnv(), QuadrupedEnv()
    delayed.set_action_latency(steps)
    rng = np.random.default_rng(7)
    actions = rng.uniform(-0.6, 0.6, (150, C.ACT_DIM))
    delayed.reset(5), buffered.reset(5)
    past = [np.zeros(C.ACT_DIM)] * steps  # action 0 is the crouch
    for a in actions:
        delayed.step(a)
        past.append(a)
        buffered.step(past.pop(0))
        assert np.array_equal(delayed.data.qpos, buffered.data.qpos)


def test_latency_is_refused_past_the_servos_history():
    env = QuadrupedEnv()
    with pytest.raises(ValueError, match="0 to 4 control steps"):
        env.set_action_latency(C.MAX_LATENCY_STEPS + 1)
    with pytest.raises(TypeError, match="whole number"):
        env.set_action_latency(1.5)
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        for setter in (env.set_floor_friction, env.set_motor_strength):
            with pytest.raises(ValueError, match="positive finite"):
                setter(bad)


def test_a_checkpoint_keeps_every_body_change():
    """snapshot/restore carries the body (mass, friction, strength, latency) and the
    servos' history, so a resumed training episode continues bit for bit."""
    env = QuadrupedEnv()
    env.set_torso_mass_scale(1.2), env.set_floor_friction(0.6)
    env.set_motor_strength(0.9), env.set_action_latency(2)
    obs, policy = env.reset(6), make_trot()
    for t in range(30):
        obs, *_ = env.step(policy(obs, t))
    snap = env.snapshot()
    later = QuadrupedEnv()
    later.restore(snap)
    assert (later.floor_friction, later.motor_strength, later.latency_steps) == (
        0.6,
        pytest.approx(0.9),
        2,
    )
    for t in range(30, 60):
        a = policy(obs, t)
        obs, *_ = env.step(a)
        later.step(a)
    assert np.array_equal(env.data.qpos, later.data.qpos)
    assert evaluate(make_trot(), 1, later).length > 0
