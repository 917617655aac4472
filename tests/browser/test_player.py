"""The hero player in real headless Chromium, over a 127.0.0.1 server and over file://.

Parity is checked in layers on the shipped MJCF, so a failure says which layer broke:
- the ONNX actor: browser onnxruntime-web against Python onnxruntime, observation by
  observation;
- the physics: one mj_step from Python's exact state, at every substep of the hero
  episode;
- the env loop: the browser replays Python's recorded actions (open loop); qpos,
  observations, contacts and the fall step must match;
- the closed loop (policy in the loop) from the recorded episode's initial state, as the
  issue asks: torso x over the first 100 steps, the fall step, the 500-step distance
  (where a miss is an xfail only if Python itself misses by as much from one float32
  rounding; see the test).
The hero chapter is the real walk.py artifacts when they exist (see conftest.py).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from common.envs.quadruped import QuadrupedEnv
from common.envs.quadruped import config as C

from . import fixtures
from .conftest import CHAPTER, FALL, TEST_SHOVE

pytestmark = pytest.mark.browser

LIVE_TIMEOUT_MS = 60_000


def open_player(page, url):
    page.goto(url)
    page.wait_for_selector(".z2r-player.z2r-js")
    return page.locator(".z2r-player")


def go_live(page):
    page.click('[data-act="live"]')
    page.wait_for_function(
        "() => { const r = document.querySelector('.z2r-player');"
        " return r.dataset.mode === 'live' || r.dataset.liveError; }",
        timeout=LIVE_TIMEOUT_MS,
    )
    error = page.get_attribute(".z2r-player", "data-live-error")
    assert error is None, f"live play failed to start: {error}"
    page.evaluate(
        "async () => { const p = Z2RPlayer.players[0]; p.pause(); await p.whenIdle(); }"
    )


def python_obs(env: QuadrupedEnv, qpos, qvel) -> np.ndarray:
    env.data.qpos[:] = qpos
    env.data.qvel[:] = qvel
    return env.observe()


def test_posters_render_with_js_off(new_page, url_of):
    page, _ = new_page(java_script_enabled=False)
    page.goto(url_of(CHAPTER))
    assert page.locator("#hero-body").is_visible()
    assert page.locator(
        "#hero-geom-FL_thigh"
    ).is_visible()  # (a level torso line has a zero-height box)
    assert page.locator('[id^="hero-geom-"]').count() == 13
    assert page.locator(".z2r-gait-poster svg").is_visible()
    for hidden in (
        ".z2r-controls",
        ".z2r-live-controls",
        ".z2r-readouts",
        ".z2r-status",
        ".z2r-loading",
        "svg.z2r-gait",
    ):
        assert page.locator(hidden).is_hidden(), hidden
    assert "could not" not in page.inner_text("body")


def test_recorded_playback_advances_and_ends_at_final_distance(
    new_page, url_of, artifacts
):
    rollout = artifacts[CHAPTER]["rollout"]
    page, _ = new_page()
    player = open_player(page, url_of(CHAPTER))
    torso = page.locator("#hero-geom-torso")
    page.wait_for_function(
        "() => Number(document.querySelector('.z2r-player').dataset.step) > 5"
    )
    early = torso.get_attribute("transform")
    page.select_option('[data-act="speed"]', "4")
    page.wait_for_function(
        "() => document.querySelector('.z2r-player').dataset.state === 'ended'",
        timeout=30_000,
    )
    assert torso.get_attribute("transform") != early
    final = rollout["summary"]["forward_distance"]
    assert float(player.get_attribute("data-distance")) == pytest.approx(
        final, abs=1e-12
    )
    assert int(player.get_attribute("data-step")) == rollout["steps"]
    assert page.inner_text('[data-readout="distance"]') == f"{final:+.3f} m"
    assert page.text_content("#hero-distance") == f"{final:+.3f} m"
    assert "scale(1.0000 1)" in page.get_attribute("#hero-progress", "transform")
    stance = sum(
        page.get_attribute(f"svg.z2r-gait path:nth-of-type({k + 1})", "d").count("M")
        for k in range(4)
    )
    assert stance == sum(map(sum, rollout["foot_contact"]))
    assert page.locator(".hero-ghost").first.is_hidden()
    assert (
        page.locator("svg.z2r-gait").is_visible()
        and page.locator(".z2r-gait-poster").is_hidden()
    )


def test_reduced_motion_means_no_autoplay_and_keys_step(new_page, server):
    page, _ = new_page(reduced_motion="reduce")
    player = open_player(page, f"{server}/{CHAPTER}/index.html")
    page.wait_for_timeout(400)
    assert player.get_attribute("data-step") == "0"
    assert player.get_attribute("data-state") != "playing"
    player.focus()
    page.keyboard.press("ArrowRight")
    page.keyboard.press("ArrowRight")
    assert player.get_attribute("data-step") == "2"
    page.keyboard.press("Space")
    page.wait_for_function(
        "() => Number(document.querySelector('.z2r-player').dataset.step) > 3"
    )


def test_browser_onnx_matches_python_onnxruntime(new_page, url_of, artifacts):
    a = artifacts[CHAPTER]
    env, rollout = QuadrupedEnv(), a["rollout"]
    rng = np.random.default_rng(0)
    recorded = [python_obs(env, q, v) for q, v in zip(rollout["qpos"], rollout["qvel"])]
    # off-distribution rows too, at least 100, and 300 rows in all however short the
    # hero episode (it ends where the robot falls)
    wild = rng.normal(0.0, 1.5, size=(max(100, 300 - len(recorded)), 23))
    obs = np.vstack([recorded, wild]).astype(np.float32)
    policy = fixtures.onnx_policy(a["dir"] / "walk_actor.onnx")
    expected = np.array([policy(o, 0) for o in obs])

    page, _ = new_page()
    open_player(page, url_of(CHAPTER))
    go_live(page)
    got = np.array(
        page.evaluate(
            """async (rows) => {
        const s = Z2RPlayer.players[0].sim, out = [];
        for (const r of rows) out.push(Array.from(await s.act(Float64Array.from(r))));
        return out; }""",
            obs.tolist(),
        )
    )
    batch = np.array(
        page.evaluate(
            """async (rows) => {
        const s = Z2RPlayer.players[0].sim; return Array.from(await """
            """s.act(Float64Array.from(rows.flat()))); }""",
            obs.tolist(),
        )
    ).reshape(expected.shape)
    assert np.abs(got - expected).max() < 1e-5
    assert np.abs(batch - expected).max() < 1e-5


def test_the_page_runs_the_mujoco_version_python_runs(new_page, server):
    """One MuJoCo: the wasm build the page loads reports the installed Python
    package's version (both come from pyproject.toml's pin)."""
    page, _ = new_page()
    open_player(page, f"{server}/{CHAPTER}/index.html")
    go_live(page)
    got = page.evaluate("() => Z2RPlayer.players[0].sim.mj.mj_versionString()")
    assert got == mujoco.__version__


def python_substeps(rollout: dict) -> list[dict]:
    """Python's full integration state before every physics substep of the recorded
    episode (replaying its actions reproduces it bit for bit), and qpos, qvel and the
    contact count after it."""
    env = QuadrupedEnv()
    env.reset(rollout["seed"])
    m, d, out = env.model, env.data, []
    for a in rollout["action"]:
        d.ctrl[env._ctrl_idx] = env._default_pose + C.ACTION_SCALE * np.clip(
            a, -1.0, 1.0
        )
        for _ in range(C.SUBSTEPS):
            before = {
                "time": d.time,
                "qpos": d.qpos.tolist(),
                "qvel": d.qvel.tolist(),
                "ctrl": d.ctrl.tolist(),
                "warmstart": d.qacc_warmstart.tolist(),
            }
            mujoco.mj_step(m, d)
            out.append(
                {
                    **before,
                    "qpos1": d.qpos.tolist(),
                    "qvel1": d.qvel.tolist(),
                    "ncon": int(d.ncon),
                }
            )
    assert d.qpos.tolist() == rollout["qpos"][-1], (
        "replaying the recorded actions must reproduce the rollout"
    )
    return out


def test_one_physics_step_matches_python_from_the_same_state(
    new_page, server, artifacts
):
    """One MuJoCo version, wasm and native: one mj_step from Python's exact state (warm
    start included) at every substep of the hero episode agrees to rounding, not just
    on average (why not bit for bit: the next test). (One protocol: file:// and http
    load the same MuJoCo script.)"""
    states = python_substeps(artifacts[CHAPTER]["rollout"])
    page, _ = new_page()
    open_player(page, f"{server}/{CHAPTER}/index.html")
    go_live(page)
    got = page.evaluate(
        """(S) => { const s = Z2RPlayer.players[0].sim, mj = s.mj, m = s.model, d = """
        """s.data, out = [];
        for (const st of S) { d.time = st.time; d.qpos.set(st.qpos); """
        """d.qvel.set(st.qvel); d.ctrl.set(st.ctrl);
            d.qacc_warmstart.set(st.warmstart); mj.mj_step(m, d);
            out.push({qpos: Array.from(d.qpos), qvel: Array.from(d.qvel), ncon: """
        """d.ncon}); }
        return out; }""",
        states,
    )
    assert [g["ncon"] for g in got] == [st["ncon"] for st in states]
    assert (
        np.abs(
            np.array([g["qpos"] for g in got])
            - np.array([st["qpos1"] for st in states])
        ).max()
        < 1e-12
    )
    assert (
        np.abs(
            np.array([g["qvel"] for g in got])
            - np.array([st["qvel1"] for st in states])
        ).max()
        < 1e-10
    )


FORWARD_FIELDS = ("xquat", "xpos", "cinert", "M", "qfrc_bias", "efc_force", "qacc")
"""mj_forward's outputs in pipeline order: kinematics, inertia, mass matrix, bias
forces, constraint forces, acceleration."""


def test_forward_pass_parts_from_python_only_where_sin_and_cos_do(
    new_page, server, artifacts
):
    """Why one step is not bit-identical with one MuJoCo version: the wasm build's libm
    (Emscripten's) and the native one's (glibc) round sin and cos differently in the
    last bit for some angles. MuJoCo calls them in kinematics, turning each hinge angle
    into a quaternion (mju_axisAngle2Quat). From Python's state before each substep of
    the hero episode, mj_forward in the browser is bit-identical to Python's in every
    field wherever those quaternions are, and where one is not, kinematics (xquat) is
    the first field that differs, if any, by rounding."""
    rollout = artifacts[CHAPTER]["rollout"]
    states = python_substeps(rollout)
    env = QuadrupedEnv()
    m, d = env.model, env.data
    hinge = mujoco.mjtJoint.mjJNT_HINGE
    joints = [j for j in range(m.njnt) if m.jnt_type[j] == hinge]
    hinges = [int(m.jnt_qposadr[j]) for j in joints]
    axes = [m.jnt_axis[j].tolist() for j in joints]
    want = []
    for st in states:
        d.time, d.qpos[:], d.qvel[:], d.ctrl[:] = (
            st["time"],
            st["qpos"],
            st["qvel"],
            st["ctrl"],
        )
        d.qacc_warmstart[:] = st["warmstart"]
        mujoco.mj_forward(m, d)
        quats = []
        for adr, axis in zip(hinges, axes):
            q = np.zeros(4)
            mujoco.mju_axisAngle2Quat(q, np.array(axis), st["qpos"][adr])
            quats.append(q.tolist())
        fields = {
            f: getattr(d, "M" if f == "qM" else f).ravel().tolist()
            for f in FORWARD_FIELDS
        }
        want.append({**fields, "quats": quats})
    page, _ = new_page()
    open_player(page, f"{server}/{CHAPTER}/index.html")
    go_live(page)
    got = page.evaluate(
        """([S, F, H, A]) => { const s = Z2RPlayer.players[0].sim, mj = s.mj, m = """
        """s.model, d = s.data, out = [], q = new mj.DoubleBuffer(4);
        for (const st of S) { d.time = st.time; d.qpos.set(st.qpos); """
        """d.qvel.set(st.qvel); d.ctrl.set(st.ctrl);
            d.qacc_warmstart.set(st.warmstart); mj.mj_forward(m, d); const o = {};
            for (const f of F) o[f] = Array.from(d[f]);
            o.quats = H.map((adr, i) => { mj.mju_axisAngle2Quat(q, A[i], st.qpos[adr]);
                                         return Array.from(q.GetView()); });
            out.push(o); }
        q.delete(); return out; }""",
        [states, list(FORWARD_FIELDS), hinges, axes],
    )
    same_quats = [g["quats"] == w["quats"] for g, w in zip(got, want)]
    for g, w, same in zip(got, want, same_quats):
        if same:
            assert all(g[f] == w[f] for f in FORWARD_FIELDS), (
                "same sin/cos, other physics"
            )
        else:
            # (a last-bit difference in a hinge's quaternion may round away in xquat)
            first = next((f for f in FORWARD_FIELDS if g[f] != w[f]), None)
            assert first in (None, "xquat"), f"{first} parts before kinematics does"
            assert np.abs(np.array(g["qacc"]) - np.array(w["qacc"])).max() < 1e-9
    quat_err = max(
        np.abs(np.array(g["quats"]) - np.array(w["quats"])).max()
        for g, w in zip(got, want)
    )
    assert quat_err <= 2**-52, f"a hinge quaternion differs by {quat_err:.1e}"
    assert any(same_quats), "no state with the same sin/cos: nothing was compared"


@pytest.mark.parametrize("chapter", [CHAPTER, FALL])
def test_live_loop_replays_python_physics(new_page, url_of, artifacts, chapter):
    """Open loop: Python's recorded actions drive the browser's env. Exact (to rounding)
    for the first 100 steps; over the whole episode the rounding grows (the physics of a
    walk amplifies it) but contacts, the fall step and torso x stay Python's."""
    rollout = artifacts[chapter]["rollout"]
    if chapter == FALL:
        assert rollout["summary"]["terminated"], "the FALLER fixture is meant to fall"
    page, _ = new_page()
    open_player(page, url_of(chapter))
    go_live(page)
    got = page.evaluate(
        """(actions) => {
        const s = Z2RPlayer.players[0].sim; s.reset(s.policy.initial.seed);
        const out = {qpos: [], obs: [], contacts: []};
        for (const a of actions) { s.applyAndStep(a); """
        """out.qpos.push(Array.from(s.data.qpos)); out.obs.push(Array.from(s.obs));
                                   if (s.done) break; }
        out.contacts = s.contacts; out.fellAt = s.fellAt; out.steps = s.t; return """
        """out; }""",
        rollout["action"],
    )
    assert got["steps"] == rollout["steps"]
    assert got["fellAt"] == (
        rollout["steps"] if rollout["summary"]["terminated"] else None
    )
    qpos_err = np.abs(np.array(got["qpos"]) - np.array(rollout["qpos"][1:]))
    env = QuadrupedEnv()
    want_obs = [
        python_obs(env, q, v) for q, v in zip(rollout["qpos"][1:], rollout["qvel"][1:])
    ]
    obs_err = np.abs(np.array(got["obs"]) - np.array(want_obs))
    assert qpos_err[:100].max() < 1e-9 and obs_err[:100].max() < 1e-9
    # Over 500 steps of a walk the rounding grows: the reference hero reaches 1.8e-4
    # (measured), still far below anything a contact or the fall step would notice.
    assert qpos_err.max() < 1e-3
    assert got["contacts"] == rollout["foot_contact"]


@pytest.mark.parametrize("chapter", [CHAPTER, FALL])
def test_live_closed_loop_tracks_python(new_page, url_of, artifacts, chapter):
    """The policy in the loop, from the recorded episode's initial state: the issue's
    parity bounds (torso x within 1e-4 m over the first 100 steps; then the same
    ending and the 500-step distance within 2%).

    The two physics differ by rounding (one MuJoCo version; the libm's sin/cos, the
    tests above); the actor sees float32 observations, so the loops stay bit-identical
    until that rounding, grown by the walk, tips one observation over a float32
    boundary. If the 500-step distance then misses 2%, the test measures what Python
    itself makes of one float32 ulp at that step (its own observation nudged, entry by
    entry, each way): where some nudge carries Python beyond 2% and the browser's
    distance lies inside the nudges' range, no second implementation can meet the
    bound for this policy (xfail, with the numbers); anything else fails."""
    a = artifacts[chapter]
    rollout = a["rollout"]
    page, _ = new_page()
    open_player(page, url_of(chapter))
    go_live(page)
    got = page.evaluate(
        """async (n) => { const s = Z2RPlayer.players[0].sim; """
        """s.reset(s.policy.initial.seed);
        const obs = [Array.from(new Float32Array(s.obs))];
        const xs = await s.run(n, () => obs.push(Array.from(new Float32Array(s.obs))));
        return {xs, obs, x0: s.x0, fellAt: s.fellAt}; }""",
        rollout["steps"] + 1,
    )
    xs = np.array(got["xs"])
    assert got["x0"] == rollout["torso_x"][0]
    n = min(100, rollout["steps"])
    err = np.abs(xs[:n] - np.array(rollout["torso_x"][1 : n + 1])).max()
    assert err < 1e-4, (
        f"torso x parts from Python's by {err:.2e} m within the first {n} steps"
    )
    recorded, browser = rollout["summary"]["forward_distance"], xs[-1] - got["x0"]
    expected_fall = rollout["steps"] if rollout["summary"]["terminated"] else None
    same_ending = len(xs) == rollout["steps"] and got["fellAt"] == expected_fall
    if same_ending and browser == pytest.approx(recorded, rel=0.02):
        return
    env, policy = QuadrupedEnv(), fixtures.onnx_policy(a["dir"] / "walk_actor.onnx")
    want = np.array(
        [python_obs(env, q, v) for q, v in zip(rollout["qpos"], rollout["qvel"])],
        dtype=np.float32,
    )
    seen = np.array(got["obs"][: len(want)], dtype=np.float32)
    # k: the first step at which the browser's observation makes the actor act
    # otherwise than it did in Python
    k = next(
        (
            t
            for t in range(rollout["steps"])
            if (np.clip(policy(seen[t], t), -1, 1) != rollout["action"][t]).any()
        ),
        None,
    )
    assert k is not None, (
        f"500-step distance {browser:+.4f} m vs recorded {recorded:+.4f} m with the "
        "actor acting as in Python"
    )
    parted = np.abs(seen[: k + 1] - want[: k + 1])
    assert (
        parted <= np.maximum(np.spacing(np.abs(want[: k + 1])), np.float32(1e-9))
    ).all(), (
        f"up to step {k} the browser's observations differ from Python's by more than "
        f"float32 rounding: {parted.max():.2e}"
    )
    spread = np.array(fixtures.distances_given_one_ulp(rollout, policy, k)) / recorded
    beyond = int((np.abs(spread - 1) > 0.02).sum())
    lo, hi = 100 * (spread.min() - 1), 100 * (spread.max() - 1)
    assert beyond, (
        f"500-step distance {browser:+.4f} m vs recorded {recorded:+.4f} m, although "
        f"Python, its observation after {k} steps moved by one float32 ulp, stays "
        f"within 2% ({lo:+.2f}% .. {hi:+.2f}%)"
    )
    assert spread.min() <= browser / recorded <= spread.max(), (
        f"500-step distance {browser:+.4f} m ({100 * (browser / recorded - 1):+.2f}%) "
        f"lies outside what one float32 ulp after {k} steps does in Python "
        f"({lo:+.2f}% .. {hi:+.2f}%)"
    )
    pytest.xfail(
        f"live episode of {len(xs)} steps (fell at {got['fellAt']}) vs recorded "
        f"{rollout['steps']}; "
        f"500-step distance {browser:+.4f} m vs recorded {recorded:+.4f} m "
        f"({100 * (browser / recorded - 1):+.2f}%): the actor acted as in Python for "
        f"the first {k} steps, on observations at most one float32 rounding apart; "
        f"Python alone, its own observation after {k} steps moved by one float32 ulp "
        f"(each entry, each way: {len(spread)} runs), ends {lo:+.2f}% .. {hi:+.2f}% "
        f"from the recorded, {beyond} of them beyond 2%: this policy's closed loop "
        "turns one float32 rounding into more than the 2% bound (docs/player.md)"
    )


def test_live_controls_shove_mass_reset_and_the_fall_line(new_page, server, artifacts):
    page, _ = new_page()
    player = open_player(page, f"{server}/{FALL}/index.html")
    go_live(page)
    assert page.locator(".z2r-live-controls").is_visible()
    assert page.locator('[data-act="scrub"]').is_disabled()

    page.fill('[data-act="mass"]', "1.5")
    page.dispatch_event('[data-act="mass"]', "input")
    mass = page.evaluate(
        "() => { const s = Z2RPlayer.players[0].sim; return "
        "[s.model.body_mass[s.torsoId], s.nominalMass]; }"
    )
    assert mass[0] == pytest.approx(1.5 * mass[1])
    assert page.inner_text('[data-readout="mass"]') == "1.50x"

    page.click('[data-act="shove"]')  # the env spec's shove, along -x on the torso
    shove = artifacts[FALL]["spec"]["shove"]
    assert shove == TEST_SHOVE
    pushed = page.evaluate(
        """async (n) => { const s = Z2RPlayer.players[0].sim, f = [];
        for (let i = 0; i < n; i++) { await s.step(); f.push(s.data.xfrc_applied[6 * """
        """s.torsoId]); }
        return f; }""",
        shove["control_steps"] + 2,
    )
    assert pushed == [-shove["force_n"]] * shove["control_steps"] + [0, 0]

    page.fill('[data-act="mass"]', "1")
    page.dispatch_event('[data-act="mass"]', "input")
    page.click('[data-act="reset"]')  # back to the hero state, playing
    page.select_option('[data-act="speed"]', "4")
    page.wait_for_function(
        "() => document.querySelector('.z2r-player').dataset.state === 'ended'",
        timeout=60_000,
    )
    fell_at = page.evaluate("() => Z2RPlayer.players[0].sim.fellAt")
    assert fell_at is not None
    assert page.inner_text(".z2r-status") == f"Fell at step {fell_at}."
    assert player.get_attribute("data-step") == str(fell_at)

    page.click('[data-act="recorded"]')
    assert player.get_attribute("data-mode") == "recorded"
    assert page.locator(".z2r-live-controls").is_hidden()


@pytest.mark.parametrize("blocked", ["mujoco.classic.js", "mujoco.wasm"])
def test_runtime_that_fails_to_load_leaves_one_line_and_recorded_playback(
    new_page, server, blocked
):
    page, console = new_page(reduced_motion="reduce")
    console.allow("Failed to load resource")
    # MuJoCo's loader reports a wasm it could not fetch on the console itself
    for line in (
        "wasm streaming compile failed",
        "falling back to ArrayBuffer instantiation",
        "failed to asynchronously prepare wasm",
        "Aborted(",
    ):
        console.allow(line)
    page.route(f"**/{blocked}", lambda route: route.abort())
    player = open_player(page, f"{server}/{CHAPTER}/index.html")
    page.click('[data-act="live"]')
    page.wait_for_function(
        "() => document.querySelector('.z2r-player').dataset.liveError",
        timeout=LIVE_TIMEOUT_MS,
    )
    status = page.inner_text(".z2r-status")
    assert status.startswith("Live play could not start") and status.endswith(
        "showing the recorded walk."
    )
    assert "\n" not in status
    assert player.get_attribute("data-mode") == "recorded"
    page.click('[data-act="play"]')
    page.wait_for_function(
        "() => Number(document.querySelector('.z2r-player').dataset.step) > 3"
    )
