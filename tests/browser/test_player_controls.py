"""Live under its controls: the torso mass slider and the shove against Python's
`QuadrupedEnv.set_torso_mass_scale` and `QuadrupedEnv.shove`.

test_player.py checks that the browser steps the nominal body as Python does. A reader
who moves the slider or shoves the robot gets another body or another force; here each
control is worked the way a reader works it (the slider's input event, the Shove button,
a click on the drawing) and the browser's trajectory from the hero's recorded initial
state is compared with Python's under the same change, at several masses and shove
strengths, as the parity tests do for the nominal body:

- open loop (Python's actions replayed): qpos and observations within 1e-9 over the
  first steps, where the only difference is the last-bit sin/cos rounding of the two
  libms (docs/player.md: 5e-15 by step 100 on the nominal body);
- closed loop (the actor in the loop): torso x within 1e-4 m, test_player.py's bound for
  the nominal body's first 100 steps.
A slider that scaled the mass but not the inertia, or a shove one step late, on the
wrong body, axis or sign, moves the torso by millimetres within these steps.
"""

from __future__ import annotations

import re

import mujoco
import numpy as np
import pytest

from common.envs.quadruped import QuadrupedEnv
from common.envs.quadruped.spec import env_spec

from . import fixtures
from .conftest import CHAPTER
from .test_player import go_live, open_player, python_obs

pytestmark = pytest.mark.browser

STEPS = 60
"""Control steps compared per case: the shove (5 steps from SHOVE_AT) and what it does
to the gait after, well inside the 100 steps the nominal parity tests hold tight."""
SHOVE_AT = 10

CASES = [
    # (torso mass scale, shove: None or (how the reader shoves, strength))
    (0.5, None),
    (2.0, None),
    (0.75, ("button", 1.0)),
    (1.35, ("drawing-left", 1.0)),
    (1.0, ("drawing-right", 0.5)),
    (1.5, ("button", 2.0)),
]
"""The slider's range is 0.5x to 2x. The Shove button pushes back (-x), a click on the
drawing pushes away from the click (left half: +x). The page's shove is the env spec's
`force_n`; a strength s stands for a spec whose force is s times the env's, which the
test sets on the page's shove rule and Python gets as `shove(direction, scale=s)`."""
DIRECTION = {"button": -1, "drawing-left": 1, "drawing-right": -1}


def python_run(rollout: dict, policy, mass: float, shove) -> dict:
    """Python's closed loop from the hero's reset: actions, qpos, observations, torso x
    and contacts per step, with the torso mass scaled and the shove given before step
    SHOVE_AT."""
    env = QuadrupedEnv()
    env.set_torso_mass_scale(mass)
    obs = env.reset(rollout["seed"])
    out = {"action": [], "qpos": [], "obs": [], "x": [], "contacts": []}
    for t in range(STEPS):
        if shove and t == SHOVE_AT:
            env.shove(DIRECTION[shove[0]], scale=shove[1])
        a = np.clip(policy(obs, t), -1.0, 1.0)
        obs, _, terminated, truncated, info = env.step(a)
        out["action"].append(a.tolist())
        out["qpos"].append(env.data.qpos.tolist())
        out["obs"].append(obs.tolist())
        out["x"].append(info["torso_x"])
        out["contacts"].append(list(info["foot_contact"].values()))
        if terminated or truncated:
            break
    return out


def move_slider(page, mass: float) -> None:
    page.fill('[data-act="mass"]', f"{mass:g}")
    page.dispatch_event('[data-act="mass"]', "input")


def set_strength(page, strength: float) -> None:
    """The page's shove rule at `strength` times the spec's force (a spec whose
    force_n is that)."""
    page.evaluate(
        "(k) => { const s = Z2RPlayer.players[0].sim; "
        "s.shoveRule.force = k * s.spec.shove.force_n; }",
        strength,
    )


def reader_shoves(page, how: str) -> None:
    if how == "button":
        page.click('[data-act="shove"]')
        return
    drawing = page.locator(".z2r-stage svg")
    box = drawing.bounding_box()
    x = (0.1 if how == "drawing-left" else 0.9) * box["width"]
    drawing.click(position={"x": x, "y": 0.5 * box["height"]})


RESET = "() => { const s = Z2RPlayer.players[0].sim; s.reset(s.policy.initial.seed); }"
REPLAY = """(actions) => { const s = Z2RPlayer.players[0].sim,
    out = {qpos: [], obs: []};
    for (const a of actions) { s.applyAndStep(a);
        out.qpos.push(Array.from(s.data.qpos)); out.obs.push(Array.from(s.obs));
        if (s.done) break; }
    out.contacts = s.contacts.slice(); out.fellAt = s.fellAt; return out; }"""
RUN = "async (n) => Z2RPlayer.players[0].sim.run(n)"


def test_the_slider_gives_the_body_python_gives(new_page, server):
    """Every body's mass and inertia in the page's model are Python's after
    set_torso_mass_scale, to the bit, and so are the subtree masses and inverse weights
    MuJoCo derives from them, as the slider moves and after leaving Live and
    pressing it again (startLive applies the slider's value)."""
    page, _ = new_page()
    open_player(page, f"{server}/{CHAPTER}/index.html")
    go_live(page)
    read = (
        "() => { const m = Z2RPlayer.players[0].sim.model; return "
        "[Array.from(m.body_mass), Array.from(m.body_inertia), "
        "Array.from(m.body_subtreemass), Array.from(m.dof_invweight0)]; }"
    )
    for mass, again in ((0.65, False), (1.85, False), (1.0, False), (0.55, True)):
        move_slider(page, mass)
        if again:
            page.click('[data-act="recorded"]')
            go_live(page)
        env = QuadrupedEnv()
        env.set_torso_mass_scale(mass)
        got_mass, got_inertia, got_subtree, got_invweight = page.evaluate(read)
        assert got_mass == env.model.body_mass.tolist(), mass
        assert got_inertia == env.model.body_inertia.ravel().tolist(), mass
        # and what MuJoCo derives from them (mj_setConst on both sides), to the ulp
        assert np.allclose(got_subtree, env.model.body_subtreemass, rtol=4e-16, atol=0)
        assert np.allclose(got_invweight, env.model.dof_invweight0, rtol=1e-15, atol=0)
        assert page.inner_text('[data-readout="mass"]') == f"{mass:.2f}x"


NOMINAL = """async () => { const p = Z2RPlayer.players[0], s = p.sim;
    p.pause(); await p.whenIdle(); s.reset(s.policy.initial.seed);
    return {mass: Array.from(s.model.body_mass),
        inertia: Array.from(s.model.body_inertia), force: s.shoveRule.force}; }"""


def live_nominal(shared_page, server, spec: dict):
    """The module's page in Live (made once, as the other tests make theirs), back on
    the nominal body and shove: the slider at 1x, the shove rule at `spec`'s force,
    then paused and reset to the hero's start (which ends any shove). Its masses,
    inertias and shove force must then be a fresh page's, to the bit, so a case sees
    nothing of the one before."""
    url = f"{server}/{CHAPTER}/index.html"
    page, _ = shared_page(("live", url), lambda p: (open_player(p, url), go_live(p)))
    move_slider(page, 1.0)
    set_strength(page, 1.0)
    got, env = page.evaluate(NOMINAL), QuadrupedEnv()
    assert got == {
        "mass": env.model.body_mass.tolist(),
        "inertia": env.model.body_inertia.ravel().tolist(),
        "force": spec["shove"]["force_n"],
    }
    return page


@pytest.mark.parametrize("mass,shove", CASES)
def test_live_under_the_slider_and_the_shove_steps_pythons_body(
    shared_page, server, artifacts, mass, shove
):
    """The cases share one page in Live (starting Live costs more than a case does),
    each from the nominal body and shove (live_nominal)."""
    a = artifacts[CHAPTER]
    rollout = a["rollout"]
    want = python_run(
        rollout, fixtures.onnx_policy(a["dir"] / "walk_actor.onnx"), mass, shove
    )
    page = live_nominal(shared_page, server, a["spec"])
    move_slider(page, mass)
    if shove:
        set_strength(page, shove[1])

    # open loop: Python's actions, the reader's shove before step SHOVE_AT
    page.evaluate(RESET)
    first = page.evaluate(REPLAY, want["action"][:SHOVE_AT])
    if shove:
        reader_shoves(page, shove[0])
    rest = page.evaluate(REPLAY, want["action"][SHOVE_AT:])
    qpos = np.array(first["qpos"] + rest["qpos"])
    obs = np.array(first["obs"] + rest["obs"])
    assert len(qpos) == len(want["qpos"])
    qpos_err = np.abs(qpos - np.array(want["qpos"])).max()
    obs_err = np.abs(obs - np.array(want["obs"])).max()
    assert qpos_err < 1e-9 and obs_err < 1e-9, (
        f"open loop parts from Python's: qpos by {qpos_err:.1e}, obs by {obs_err:.1e}"
    )
    assert rest["contacts"] == want["contacts"]

    # closed loop: the actor in the page, the reader's shove before step SHOVE_AT
    page.evaluate(RESET)
    xs = page.evaluate(RUN, SHOVE_AT)
    if shove:
        reader_shoves(page, shove[0])
    xs += page.evaluate(RUN, STEPS - SHOVE_AT)
    err = np.abs(np.array(xs) - np.array(want["x"])).max()
    assert len(xs) == len(want["x"]) and err < 1e-4, (
        f"closed loop torso x parts from Python's by {err:.1e} m"
    )


# -- the other controls a reader reaches: Seed and Reset, Shove without a spec rule,
#    loading progress, a browser without Uint8Array.fromBase64 ------------------------


def mulberry32(seed: int):
    """player-sim.js's documented reset RNG for seeds other than the recorded one,
    written again from its definition (32-bit unsigned arithmetic)."""
    state = seed & 0xFFFFFFFF
    imul = lambda a, b: (a * b) & 0xFFFFFFFF

    def draw() -> float:
        nonlocal state
        state = (state + 0x6D2B79F5) & 0xFFFFFFFF
        t = imul(state ^ (state >> 15), 1 | state)
        t = ((t + imul(t ^ (t >> 7), 61 | t)) & 0xFFFFFFFF) ^ t
        return ((t ^ (t >> 14)) & 0xFFFFFFFF) / 4294967296

    return draw


def python_reset_with(jitter_draw) -> QuadrupedEnv:
    """Python's reset (QuadrupedEnv.reset's steps) with the joint jitter drawn from
    `jitter_draw` instead of numpy: the state the page must start a non-recorded seed
    from."""
    spec = env_spec()
    env = QuadrupedEnv()
    m, d = env.model, env.data
    mujoco.mj_resetData(m, d)
    d.qpos[2] = spec["reset"]["height"]
    for name, pose in zip(spec["joint_names"], spec["default_pose"]):
        jitter = (2 * jitter_draw() - 1) * spec["reset"]["joint_jitter"]
        d.qpos[m.jnt_qposadr[m.joint(name).id]] = pose + jitter
    for name, pose in zip(spec["actuator_names"], spec["default_pose"]):
        d.ctrl[m.actuator(name).id] = pose
    mujoco.mj_forward(m, d)
    return env


WATCH_RESETS = """() => { const s = Z2RPlayer.players[0].sim, reset = s.reset,
    step = s.applyAndStep;
    window.resets = []; window.forces = [];
    s.reset = function (seed) { reset.call(this, seed); window.resets.push({seed,
        qpos: Array.from(this.data.qpos), qvel: Array.from(this.data.qvel),
        ctrl: Array.from(this.data.ctrl), obs: Array.from(this.obs)}); };
    s.applyAndStep = function (a) { const r = step.call(this, a);
        window.forces.push(this.data.xfrc_applied[6 * this.torsoId]); return r; }; }"""
"""Records the state each reset leaves and the torso's shove force at each step, around
the page's own reset and step (both still run)."""


def press_reset(page, seed: int) -> dict:
    page.fill('[data-act="seed"]', str(seed))
    page.click('[data-act="reset"]')  # Reset also plays: pause before reading
    page.evaluate(
        "async () => { const p = Z2RPlayer.players[0]; p.pause(); await p.whenIdle(); }"
    )
    return page.evaluate("() => window.resets[window.resets.length - 1]")


def test_seed_and_reset_start_pythons_reset_with_the_documented_jitter(
    new_page, server, artifacts
):
    """A seed the page has no recording for: Python's reset (crouch at the reset
    height, each joint jittered, servo targets at the crouch, mj_forward) with the
    jitter from mulberry32, to the bit; the same seed twice gives the same start, the
    recorded seed the recording's; and Reset drops a shove still under way."""
    rollout = artifacts[CHAPTER]["rollout"]
    page, _ = new_page()
    open_player(page, f"{server}/{CHAPTER}/index.html")
    go_live(page)
    page.evaluate(WATCH_RESETS)
    for seed in (7, 123456):
        got = press_reset(page, seed)
        want = python_reset_with(mulberry32(seed))
        assert got["seed"] == seed
        assert got["qpos"] == want.data.qpos.tolist(), seed
        assert got["qvel"] == want.data.qvel.tolist() and not any(got["qvel"])
        assert got["ctrl"] == want.data.ctrl.tolist()
        assert got["obs"] == want.observe().tolist()
        assert press_reset(page, seed)["qpos"] == got["qpos"]
    hero = press_reset(page, rollout["seed"])
    assert hero["qpos"] == rollout["qpos"][0] and hero["qvel"] == rollout["qvel"][0]

    page.click('[data-act="shove"]')
    page.evaluate("() => { window.forces = []; }")
    press_reset(page, 7)
    page.evaluate("async () => { const p = Z2RPlayer.players[0]; await p.sim.run(3); }")
    forces = page.evaluate("() => window.forces")
    assert forces and not any(forces), f"a shove outlived Reset: {forces}"


def test_shove_on_an_env_without_one_says_so(new_page, server):
    """A chapter whose env spec has no shove (the live player takes its shove from the
    spec only): the button leaves one line saying so, and no force is applied."""
    page, _ = new_page()
    open_player(page, f"{server}/{CHAPTER}/index.html")
    go_live(page)
    page.evaluate(
        """async () => { const p = Z2RPlayer.players[0], rt = await p.runtimes,
        env = Object.assign({}, rt.env,
               {spec: Object.assign({}, rt.env.spec, {shove: undefined})});
        const policy = p.sim.policy;
        p.sim = new rt.live.LiveSim(Object.assign({}, rt, {env}), p.rec.bodies);
        p.sim.usePolicy(policy); }"""
    )
    page.click('[data-act="shove"]')
    assert page.inner_text(".z2r-status") == (
        "Shove is unavailable: the robot's env spec has no shove "
        '(env_spec()["shove"]: its body, axis, force_n and control_steps).'
    )
    force = page.evaluate(
        "async () => { const s = Z2RPlayer.players[0].sim; await s.run(2); "
        "return Array.from(s.data.xfrc_applied); }"
    )
    assert not any(force)


LOADING = re.compile(r"^Loading the physics and the policy: (\d+\.\d) / (\d+\.\d) MB$")
WATCH_LOADING = """window.statusLines = []; window.bar = [];
document.addEventListener("DOMContentLoaded", () => {
    const el = document.querySelector(".z2r-status"),
        bar = document.querySelector(".z2r-loading");
    new MutationObserver(() => window.statusLines.push(el.textContent))
        .observe(el, {childList: true, characterData: true, subtree: true});
    new MutationObserver(() => window.bar.push([bar.value, bar.max]))
        .observe(bar, {attributes: true, attributeFilter: ["value", "max"]}); });"""
"""An init script: every text the status line shows and every (value, max) of the
progress bar, in order."""


def test_the_loading_line_counts_every_file_to_the_whole(new_page, url_of):
    """While Live loads, the bar and the line count bytes towards the total of the
    files this protocol loads (the manifest's sizes), never backwards, and reach it."""
    page, _ = new_page()
    page.add_init_script(WATCH_LOADING)
    url = url_of(CHAPTER)
    open_player(page, url)
    manifest = page.evaluate(
        "() => JSON.parse(document.querySelector('script.z2r-manifest').textContent)"
    )
    go_live(page)
    files = (
        ["env_data", "mujoco", "mujoco_wasm_file", "ort", "ort_file"]
        if url.startswith("file:")
        else ["env_data", "mujoco", "mujoco_wasm", "ort", "ort_loader", "ort_wasm"]
    )
    total = sum(manifest[f]["bytes"] for f in files)
    bar = page.evaluate("() => window.bar")
    assert bar and all(m == total for _, m in bar), (total, bar)
    done = [v for v, _ in bar]
    assert done == sorted(done) and done[-1] == total, (total, bar)
    lines = [LOADING.match(t) for t in page.evaluate("() => window.statusLines")]
    counts = [tuple(map(float, m.groups())) for m in lines if m]
    assert counts[0] == (0.0, round(total / 1e6, 1))
    assert counts[-1] == (round(total / 1e6, 1),) * 2


def test_live_without_uint8array_frombase64(new_page, site, artifacts):
    """Browsers without Uint8Array.fromBase64 decode the base64 payloads (from file://
    all three: MuJoCo's wasm, onnxruntime's, the ONNX) with the atob fallback: Live
    starts and the actor acts as Python's onnxruntime does."""
    a = artifacts[CHAPTER]
    rollout = a["rollout"]
    page, _ = new_page()
    page.add_init_script("delete Uint8Array.fromBase64;")
    open_player(page, (site / CHAPTER / "index.html").as_uri())
    assert page.evaluate("() => typeof Uint8Array.fromBase64") == "undefined"
    go_live(page)
    env = QuadrupedEnv()
    obs = np.array(
        [python_obs(env, q, v) for q, v in zip(rollout["qpos"][:20], rollout["qvel"])],
        dtype=np.float32,
    )
    policy = fixtures.onnx_policy(a["dir"] / "walk_actor.onnx")
    got = page.evaluate(
        """async (rows) => { const s = Z2RPlayer.players[0].sim, out = [];
        for (const r of rows) out.push(Array.from(await s.act(Float64Array.from(r))));
        return out; }""",
        obs.tolist(),
    )
    assert got == [policy(o, 0).tolist() for o in obs]
    assert page.evaluate("() => Z2RPlayer.players[0].sim.mj.mj_versionString()") == (
        mujoco.__version__
    )


def test_scrub_and_restart(new_page, server, artifacts):
    """The recording's scrubber shows the step it is dragged to, paused; Restart plays
    from step 0; in Live, Restart is Reset (the seed's start, playing)."""
    rollout = artifacts[CHAPTER]["rollout"]
    step = rollout["steps"] * 2 // 3  # well inside the episode, however long it is
    page, _ = new_page(reduced_motion="reduce")
    player = open_player(page, f"{server}/{CHAPTER}/index.html")
    page.fill('[data-act="scrub"]', str(step))
    page.dispatch_event('[data-act="scrub"]', "input")
    assert player.get_attribute("data-step") == str(step)
    assert player.get_attribute("data-state") == "paused"
    want = rollout["torso_x"][step] - rollout["torso_x"][0]
    # (recorded poses are baked in millimetres)
    assert float(player.get_attribute("data-distance")) == pytest.approx(want, abs=5e-4)
    page.click('[data-act="restart"]')
    assert player.get_attribute("data-state") == "playing"
    page.wait_for_function(
        f"() => Number(document.querySelector('.z2r-player').dataset.step) < {step}"
    )

    go_live(page)
    page.evaluate(WATCH_RESETS)
    page.evaluate("async () => { await Z2RPlayer.players[0].sim.run(5); }")
    page.click('[data-act="restart"]')
    assert player.get_attribute("data-state") == "playing"
    reset = page.evaluate("() => window.resets[0]")
    assert reset["seed"] == rollout["seed"] and reset["qpos"] == rollout["qpos"][0]
