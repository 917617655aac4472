"""Live play of the pendulum: player-sim.js's LiveSim, driven by the pendulum's live
rules (common/envs/__init__.py `Live`: torque action, angle draw, truncation only, the
angle trace), steps common/envs/pendulum's PendulumEnv in real headless Chromium.

The pendulum's run is the tiny real sac.py run of the pendulum fixture course
(tests/test_build_pendulum_chapter.py). The runtimes (MuJoCo's wasm build and
onnxruntime-web) come from the quadruped chapter's player, pressed Live: until the
pendulum page has its own `::: player`, the test hands the same LiveSim the pendulum's
env data, exactly as build_site/player.py writes it for a pendulum chapter."""

from __future__ import annotations

import base64
import json
import math

import numpy as np
import onnxruntime as ort
import pytest
from test_build_pendulum_chapter import CHAPTER as PENDULUM
from test_build_pendulum_chapter import make_course

from build_site import player
from common.envs.pendulum import PendulumEnv
from common.envs.pendulum.config import MJCF_PATH
from common.formats import actor_onnx

from .conftest import CHAPTER
from .test_player import go_live, open_player
from .test_player_controls import mulberry32

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def pendulum(tmp_path_factory) -> dict:
    """The tiny run's env data (as the builder ships it: player.env_payload), its hero
    rollout and ONNX."""
    root = make_course(tmp_path_factory.mktemp("pendulum-live") / "course")
    art = root / "policies" / PENDULUM
    rollout = json.loads((art / "hero_rollout.json").read_text())
    # as JSON, which is how the page gets it (player.data_script)
    env_data = json.loads(
        json.dumps(player.env_payload(rollout["spec"], MJCF_PATH.read_text()))
    )
    onnx = (art / actor_onnx.FILE).read_bytes()
    return {"env": env_data, "rollout": rollout, "onnx": onnx}


def pendulum_sim(page, pendulum) -> None:
    """Replace the live player's sim with a pendulum LiveSim running the tiny run's
    actor from its hero's recorded start (window.pend)."""
    rollout = pendulum["rollout"]
    page.evaluate(
        """async ([env, onnx, initial]) => {
        const p = Z2RPlayer.players[0], rt = await p.runtimes;
        const bytes = Uint8Array.from(atob(onnx), (c) => c.charCodeAt(0));
        const session = await rt.ort.InferenceSession.create(bytes);
        window.pend = new rt.live.LiveSim(Object.assign({}, rt, {env}), ["pole"]);
        window.pend.usePolicy({session, initial, step: null}); }""",
        [
            pendulum["env"],
            base64.b64encode(pendulum["onnx"]).decode(),
            {
                "seed": rollout["seed"],
                "qpos": rollout["qpos"][0],
                "qvel": rollout["qvel"][0],
            },
        ],
    )


@pytest.fixture
def live_page(new_page, server, pendulum):
    page, _ = new_page()
    open_player(page, f"{server}/{CHAPTER}/index.html")
    go_live(page)
    pendulum_sim(page, pendulum)
    return page


def python_obs(env: PendulumEnv, qpos, qvel) -> np.ndarray:
    env.data.qpos[:] = qpos
    env.data.qvel[:] = qvel
    return env.observe()


def test_the_builder_ships_the_pendulums_live_rules(pendulum):
    assert pendulum["env"]["live"] == {
        "action": "torque",
        "reset": "angle_draw",
        "ending": "truncation",
        "trace": "angle",
        "controls": [],
    }


def test_open_loop_replays_pythons_pendulum(live_page, pendulum):
    """Python's recorded actions drive the browser's pendulum: qpos, qvel, the
    observation and the angle trace are Python's to rounding over the whole episode
    (a hinge without contacts: the only difference is the libm's sin and cos in the
    observation), the episode is truncated at episode_steps, never terminated."""
    rollout = pendulum["rollout"]
    got = live_page.evaluate(
        """(actions) => { const s = window.pend; s.reset(s.policy.initial.seed);
        const out = {qpos: [], qvel: [], obs: [], trace: [], ctrl: []};
        for (const a of actions) { const info = s.applyAndStep(a);
            out.qpos.push(Array.from(s.data.qpos));
            out.qvel.push(Array.from(s.data.qvel));
            out.obs.push(Array.from(s.obs)); out.trace.push(info.trace);
            out.ctrl.push(Array.from(s.data.ctrl)); if (s.done) break; }
        out.steps = s.t; out.fellAt = s.fellAt; out.done = s.done; return out; }""",
        rollout["action"],
    )
    assert got["steps"] == rollout["steps"] == 200
    assert got["done"] and got["fellAt"] is None
    assert [c[0] for c in got["ctrl"]] == [a[0] for a in rollout["action"]]
    clipped = live_page.evaluate(
        """() => { const s = window.pend, out = [];
        for (const a of [5, -5]) {
            s.reset(0); s.applyAndStep([a]); out.push(s.data.ctrl[0]); }
        return out; }"""
    )
    assert clipped == [1.0, -1.0], (
        "an action beyond [-1, 1] must be clipped as the env does"
    )
    env = PendulumEnv()
    want_obs = [
        python_obs(env, q, v) for q, v in zip(rollout["qpos"][1:], rollout["qvel"][1:])
    ]
    qpos_err = np.abs(np.array(got["qpos"]) - np.array(rollout["qpos"][1:])).max()
    qvel_err = np.abs(np.array(got["qvel"]) - np.array(rollout["qvel"][1:])).max()
    obs_err = np.abs(np.array(got["obs"]) - np.array(want_obs)).max()
    trace_err = np.abs(np.array(got["trace"]) - np.array(rollout["angle"][1:])).max()
    assert max(qpos_err, qvel_err, obs_err, trace_err) < 1e-9, (
        qpos_err,
        qvel_err,
        obs_err,
        trace_err,
    )


def test_closed_loop_tracks_python_from_the_recorded_start(live_page, pendulum):
    """The actor in the loop from the hero's recorded start: its float32 observations
    are Python's until the libm's sin/cos rounding tips one over a float32 boundary
    (docs/player.md, the quadruped's closed loop), so the angle must follow the
    recorded one to rounding for the first 50 steps (2.5 s), and the time upright the
    episode measures must be Python's within one control period per 50 steps
    afterwards at most (a swing-up that parts by rounding late changes only how long
    it balances near the end)."""
    rollout = pendulum["rollout"]
    got = live_page.evaluate(
        """async (n) => { const s = window.pend; s.reset(s.policy.initial.seed);
        const trace = await s.run(n); return {trace, steps: s.t, done: s.done}; }""",
        rollout["steps"] + 1,
    )
    assert got["steps"] == rollout["steps"] and got["done"]
    trace = np.array(got["trace"])
    recorded = np.array(rollout["angle"][1:])
    err = np.abs(trace[:50] - recorded[:50]).max()
    assert err < 1e-6, (
        f"the live angle parts from Python's by {err:.1e} rad in 50 steps"
    )
    within = rollout["spec"]["upright_within"]
    upright = int((np.abs(trace) <= within).sum())
    want = int((np.abs(recorded) <= within).sum())
    assert abs(upright - want) <= len(trace) // 50, (upright, want)


def test_another_seed_draws_the_documented_start(live_page, pendulum):
    """A seed without a recording: the angle uniform on the circle, then the speed
    uniform in +-max_speed, both from mulberry32 in that order, ctrl zero, to the bit;
    the recorded seed starts from the recording."""
    spec = pendulum["env"]["spec"]
    for seed in (7, 123456):
        got = live_page.evaluate(
            """(seed) => { const s = window.pend; s.reset(seed);
            return {qpos: Array.from(s.data.qpos), qvel: Array.from(s.data.qvel),
                    ctrl: Array.from(s.data.ctrl), obs: Array.from(s.obs)}; }""",
            seed,
        )
        draw = mulberry32(seed)
        angle = math.pi * (2 * draw() - 1)
        speed = spec["reset"]["max_speed"] * (2 * draw() - 1)
        assert got["qpos"] == [angle] and got["qvel"] == [speed], seed
        assert got["ctrl"] == [0.0]
        assert got["obs"] == [math.cos(angle), math.sin(angle), speed]
    rollout = pendulum["rollout"]
    hero = live_page.evaluate(
        """(seed) => { const s = window.pend; s.reset(seed);
        return [Array.from(s.data.qpos), Array.from(s.data.qvel)]; }""",
        rollout["seed"],
    )
    assert hero == [rollout["qpos"][0], rollout["qvel"][0]]


def test_the_pendulum_offers_no_shove_and_no_mass(live_page):
    """Nothing in the pendulum's spec names a shove or a torso: the sim says so
    instead of pushing or scaling some body."""
    got = live_page.evaluate(
        """() => { const s = window.pend, out = {controls: s.controls};
        for (const [name, call] of [["shove", () => s.shove(1)],
                                    ["mass", () => s.setMassScale(2)]]) {
            try { call(); out[name] = null; } catch (e) { out[name] = e.message; } }
        return out; }"""
    )
    assert got["controls"] == []
    assert got["shove"].startswith("the env spec has no shove")
    assert got["mass"] == "the env spec names no torso_body whose mass could change"


def test_python_onnxruntime_and_the_page_agree_on_the_pendulum_actor(
    live_page, pendulum
):
    """The tiny run's actor on the hero's observations, browser against Python: the
    closed loop's first layer."""
    rollout = pendulum["rollout"]
    env = PendulumEnv()
    obs = np.array(
        [python_obs(env, q, v) for q, v in zip(rollout["qpos"], rollout["qvel"])],
        dtype=np.float32,
    )
    got = live_page.evaluate(
        "async (rows) => Array.from(await window.pend.act(rows.flat()))",
        obs.tolist(),
    )
    session = ort.InferenceSession(pendulum["onnx"])
    want = session.run(None, {session.get_inputs()[0].name: obs})[0]
    assert np.abs(np.array(got).reshape(want.shape) - want).max() < 1e-5
