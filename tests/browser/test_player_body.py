"""Live on a changed body: the friction, strength and latency sliders against Python's
`QuadrupedEnv.set_floor_friction`, `set_motor_strength` and `set_action_latency`.

test_player_controls.py does the same for the torso mass and the shove. Each slider is
moved the way a reader moves it (its input event), and then:

- the page's model fields are Python's after the setter, to the bit (geom_friction,
  actuator_gainprm and actuator_biasprm, actuator_delay), and so is the servos' history
  of past targets that reset leaves in mjData (`history`, mj_initCtrlHistory);
- a live trajectory from the hero's recorded start is Python's `env.step` trajectory
  under the same change, qpos per step: open loop (Python's actions replayed) and
  closed loop (the actor in the page). Not bit for bit, on the nominal body either:
  the two builds link different libms, whose sines and cosines part in the last bit
  now and then (docs/player.md), and the free joint's quaternion step calls them, so
  already the first control step leaves the torso's position and quaternion a few
  ulp from Python's (measured: 1 to 3 ulp in two to four of its seven entries, on the
  nominal body as under every change here). So the first step is held to ULPS ulp in
  every entry, and qpos to 1e-9 over STEPS steps (measured: at most 3e-13); the
  nominal body is a case too, for the same numbers with no change at all.
A slider that forgot biasprm, or a reset that left the history at mj_resetData's
zeros, moves the body by far more than that within the first steps.

The parametrized cases share one page in Live (starting Live costs more than most cases
do), each starting from the nominal body it first checks is a fresh page's, to the bit
(live_nominal).
"""

from __future__ import annotations

import numpy as np
import pytest

from common.envs.quadruped import QuadrupedEnv
from common.envs.quadruped.spec import env_spec

from . import fixtures
from .conftest import CHAPTER
from .test_player import go_live, open_player

pytestmark = pytest.mark.browser

STEPS = 100
"""Control steps compared per case: where docs/player.md finds the nominal body's open
loop within 5e-15 of Python's."""
ULPS = 4
"""How far (units in the last place) the first step's qpos may be from Python's, in
each entry: a few roundings of sin and cos in the free joint's quaternion step."""
CHANGE_AT = 10
"""The control step before which a mid-episode case moves its slider."""
SPEC = env_spec()

SETTERS = {
    "mass": QuadrupedEnv.set_torso_mass_scale,
    "friction": QuadrupedEnv.set_floor_friction,
    "strength": QuadrupedEnv.set_motor_strength,
    "latency": QuadrupedEnv.set_action_latency,
}
"""Each slider's Python setter."""

READ_MODEL = """() => { const m = Z2RPlayer.players[0].sim.model; return {
    geom_friction: Array.from(m.geom_friction),
    actuator_gainprm: Array.from(m.actuator_gainprm),
    actuator_biasprm: Array.from(m.actuator_biasprm),
    actuator_delay: Array.from(m.actuator_delay),
    body_mass: Array.from(m.body_mass)}; }"""


def python_model(env: QuadrupedEnv) -> dict:
    return {k: getattr(env.model, k).ravel().tolist() for k in PYTHON_FIELDS}


PYTHON_FIELDS = (
    "geom_friction",
    "actuator_gainprm",
    "actuator_biasprm",
    "actuator_delay",
    "body_mass",
)


def move(page, name: str, value) -> float:
    """The reader moves slider `name` to `value`; returns the value the page then
    holds (the browser keeps a range input's value inside its range and step)."""
    page.fill(f'[data-act="{name}"]', f"{value:g}")
    page.dispatch_event(f'[data-act="{name}"]', "input")
    return page.evaluate(
        f"() => Number(document.querySelector('[data-act=\"{name}\"]').value)"
    )


def python_env(changes: dict) -> QuadrupedEnv:
    env = QuadrupedEnv()
    for name, value in changes.items():
        SETTERS[name](env, int(value) if name == "latency" else value)
    return env


def live(new_page, server):
    page, _ = new_page()
    open_player(page, f"{server}/{CHAPTER}/index.html")
    go_live(page)
    return page


def live_nominal(shared_page, server):
    """The module's page in Live, paused (made as `live` makes one, once), back on the
    nominal body: every slider moved to its nominal value and the sim reset to the
    hero's start. Its model must then be a fresh page's, to the bit, so a case sees
    nothing of the one before."""
    url = f"{server}/{CHAPTER}/index.html"
    page, _ = shared_page(("live", url), lambda p: (open_player(p, url), go_live(p)))
    for name, value in SPEC_NOMINAL.items():
        assert move(page, name, value) == value
    page.evaluate(RESET)
    assert page.evaluate(READ_MODEL) == python_model(QuadrupedEnv())
    return page


def test_each_slider_gives_the_model_python_gives(new_page, server, artifacts):
    """The page's model fields equal Python's after each setter, to the bit, as each
    slider moves (the others held), after Reset, and after leaving Live and pressing it
    again (startLive applies every slider); the readouts say the value."""
    rollout = artifacts[CHAPTER]["rollout"]
    page = live(new_page, server)
    held = {}
    for name, value, readout in [
        ("friction", 0.35, "0.35"),
        ("strength", 1.4, "1.40x"),
        ("latency", 3, "3 steps (60 ms)"),
        ("friction", 0.1, "0.10"),
        ("strength", 0.45, "0.45x"),
        ("latency", 1, "1 step (20 ms)"),
        ("latency", SPEC["body_changes"]["max_latency_steps"], None),
        ("friction", 1.5, "1.50"),
        ("mass", 1.65, "1.65x"),
    ]:
        held[name] = move(page, name, value)
        assert held[name] == value
        want = python_model(python_env(held))
        assert page.evaluate(READ_MODEL) == want, (name, value)
        if readout:
            assert page.inner_text(f'[data-readout="{name}"]') == readout
    page.click('[data-act="reset"]')
    assert page.evaluate(READ_MODEL) == want
    page.click('[data-act="recorded"]')
    go_live(page)
    assert page.evaluate(READ_MODEL) == want
    # and Python's history of past targets after reset, under that latency
    env = python_env(held)
    env.reset(rollout["seed"])
    page.evaluate(RESET)
    assert page.evaluate(HISTORY) == env.data.history.tolist()


RESET = "() => { const s = Z2RPlayer.players[0].sim; s.reset(s.policy.initial.seed); }"
HISTORY = "() => Array.from(Z2RPlayer.players[0].sim.data.history)"


@pytest.mark.parametrize("latency", [0, 2, 4])
def test_reset_fills_each_servos_history_with_the_crouch(
    shared_page, server, artifacts, latency
):
    """After Reset (the recorded seed and another), mjData's history of past targets
    is Python's after env.reset, to the bit: every servo's samples at its default-pose
    target, and the buffer's times; also after steps under another latency, whose
    history Reset must overwrite."""
    rollout = artifacts[CHAPTER]["rollout"]
    page = live_nominal(shared_page, server)
    move(page, "latency", 1)
    page.evaluate("async () => { await Z2RPlayer.players[0].sim.run(7); }")
    move(page, "latency", latency)
    env = python_env({"latency": latency})
    env.reset(rollout["seed"])
    page.evaluate(RESET)
    got = page.evaluate(HISTORY)
    assert got == env.data.history.tolist()
    m = env.model
    for i in range(m.nu):  # what that means: the crouch, every sample
        adr, n = m.actuator_historyadr[i], m.actuator_history[i, 0]
        values = got[adr + 2 + n : adr + 2 + 2 * n]
        assert values == [SPEC["default_pose"][i]] * n, (i, values)


CASES = [
    # (changes, whether they are made mid-episode, before step CHANGE_AT)
    ({}, False),  # the nominal body: the libms' ulps with nothing changed
    ({"friction": 0.3}, False),
    ({"friction": 1.5}, False),
    ({"strength": 0.5}, False),
    ({"strength": 1.35}, False),
    ({"latency": 1}, False),
    ({"latency": 4}, False),
    ({"mass": 1.4, "friction": 0.5, "strength": 0.75, "latency": 2}, False),
    ({"friction": 0.2}, True),
    ({"strength": 0.6}, True),
    ({"latency": 3}, True),
]


def python_run(rollout: dict, policy, changes: dict, mid: bool, actions=None) -> dict:
    """Python's trajectory from the hero's reset under `changes` (made before reset, or
    before step CHANGE_AT when `mid`): the actor's actions, or `actions` replayed; qpos
    after each step."""
    env = python_env({} if mid else changes)
    obs = env.reset(rollout["seed"])
    out = {"action": [], "qpos": []}
    for t in range(STEPS):
        if mid and t == CHANGE_AT:
            for name, value in changes.items():
                SETTERS[name](env, value)
        a = actions[t] if actions is not None else np.clip(policy(obs, t), -1, 1)
        obs, _, terminated, truncated, _ = env.step(a)
        out["action"].append(list(map(float, a)))
        out["qpos"].append(env.data.qpos.tolist())
        if terminated or truncated:
            break
    return out


REPLAY = """(actions) => { const s = Z2RPlayer.players[0].sim, qpos = [];
    for (const a of actions) { s.applyAndStep(a); qpos.push(Array.from(s.data.qpos));
        if (s.done) break; }
    return qpos; }"""
RUN = """async (n) => { const s = Z2RPlayer.players[0].sim, qpos = [];
    await s.run(n, () => qpos.push(Array.from(s.data.qpos))); return qpos; }"""


def parting(got: list, want: list) -> str:
    """How the page's qpos rows part from Python's: asserts the first within ULPS ulp
    in every entry and all within 1e-9; returns what was measured, in words."""
    assert len(got) == len(want), (len(got), len(want))
    got, want = np.array(got), np.array(want)
    ulps = np.abs(got[0] - want[0]) / np.spacing(np.abs(want[0]))
    err = np.abs(got - want).max(axis=1)
    same = int(np.argmax(err > 0)) if err.any() else len(err)
    said = (
        f"bit-identical for {same} steps; step 1: {int(np.count_nonzero(ulps))} "
        f"entries off, at most {ulps.max():.0f} ulp; max {err.max():.1e}"
    )
    assert ulps.max() <= ULPS, f"step 1 parts from Python's by {ulps.max():.0f} ulp"
    worst = int(err.argmax())
    assert err.max() < 1e-9, f"parts from Python's by {err.max():.1e} at step {worst}"
    return said


@pytest.mark.parametrize(
    "changes,mid",
    CASES,
    ids=[
        ("mid-" if mid else "")
        + ("-".join(f"{k}{v:g}" for k, v in c.items()) or "nominal")
        for c, mid in CASES
    ],
)
def test_live_on_a_changed_body_steps_pythons_body(
    shared_page, server, artifacts, record_property, changes, mid
):
    a = artifacts[CHAPTER]
    rollout, policy = a["rollout"], fixtures.onnx_policy(a["dir"] / "walk_actor.onnx")
    page = live_nominal(shared_page, server)

    def loop(run, first, rest):
        """The page's qpos per step: reset, `first` (steps before CHANGE_AT), the
        sliders moved there when `mid` (else before reset), then `rest`."""
        if not mid:
            for name, value in changes.items():
                assert move(page, name, value) == value
        page.evaluate(RESET)
        qpos = page.evaluate(run, first)
        if mid:
            for name, value in changes.items():
                assert move(page, name, value) == value
        return qpos + page.evaluate(run, rest)

    # open loop: Python's actions, replayed
    closed = python_run(rollout, policy, changes, mid)
    want = python_run(rollout, policy, changes, mid, actions=closed["action"])
    got = loop(REPLAY, want["action"][:CHANGE_AT], want["action"][CHANGE_AT:])
    record_property("open_loop", parting(got, want["qpos"]))

    # closed loop: the actor in the page, from the same start (the sliders held)
    for name in changes:
        move(page, name, SPEC_NOMINAL[name])
    got = loop(RUN, CHANGE_AT, STEPS - CHANGE_AT)
    record_property("closed_loop", parting(got, closed["qpos"]))


SPEC_NOMINAL = {"mass": 1.0, "friction": 1.0, "strength": 1.0, "latency": 0}
"""Each slider's nominal value: where a mid-episode case starts."""


REFUSE = """([method, value]) => { const s = Z2RPlayer.players[0].sim;
    try { s[method](value); return null; }
    catch (e) { return e.name + ": " + e.message; } }"""


@pytest.mark.parametrize(
    "method,value,says",
    [
        ("setFloorFriction", 9, "floor friction must be 0.1 to 1.5, got 9"),
        ("setFloorFriction", 0.05, "floor friction must be 0.1 to 1.5, got 0.05"),
        ("setFloorFriction", float("nan"), "got NaN"),
        ("setMotorStrength", 1.5, "motor strength must be 0.4 to 1.4, got 1.5"),
        ("setMotorStrength", "1", "motor strength must be 0.4 to 1.4, got 1"),
        ("setLatency", 5, "latency in control steps must be 0 to 4, got 5"),
        ("setLatency", -1, "got -1"),
        ("setLatency", 1.5, "a whole number of control steps, 0 to 4"),
        ("setMassScale", 2.5, "torso mass scale must be 0.5 to 2, got 2.5"),
    ],
)
def test_a_value_outside_a_sliders_range_never_reaches_the_model(
    shared_page, server, method, value, says
):
    """A script calling the sim's setter with a value the slider does not offer gets a
    RangeError and the model keeps its fields; a value typed into the slider is kept
    inside its range by the browser, so it reaches the model clamped."""
    page = live_nominal(shared_page, server)
    before = page.evaluate(READ_MODEL)
    said = page.evaluate(REFUSE, [method, value])
    assert said is not None and said.startswith("RangeError: ") and says in said, said
    assert page.evaluate(READ_MODEL) == before


def test_a_typed_value_outside_the_range_is_clamped(new_page, server):
    page = live(new_page, server)
    held = {
        "friction": move(page, "friction", 40),
        "strength": move(page, "strength", 0.01),
        "latency": move(page, "latency", 99),
    }
    assert held == {"friction": 1.5, "strength": 0.4, "latency": 4}
    assert page.evaluate(READ_MODEL) == python_model(python_env(held))
