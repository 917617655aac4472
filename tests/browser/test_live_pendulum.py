"""The pendulum chapter's player in real headless Chromium: recorded playback, and Live,
whose LiveSim runs by the pendulum's live rules (common/envs/__init__.py `Live`: torque
action, angle draw, truncation only, the angle trace) and steps common/envs/pendulum's
PendulumEnv.

The page is the pendulum fixture course's (tests/test_build_pendulum_chapter.py: tiny
real sac.py runs, its chapter with `::: player`), opened from file://."""

from __future__ import annotations

import json
import math

import numpy as np
import onnxruntime as ort
import pytest
from test_build_pendulum_chapter import (
    CHAPTER,
    committed_run_landed,
    make_committed_course,
    make_course,
)
from test_build_support import REPO_ROOT

from build_site import player, write
from build_site.values import format_kind
from common.envs.pendulum import PendulumEnv
from common.envs.pendulum.config import MJCF_PATH
from common.formats import kinds

from .test_player import go_live, open_player
from .test_player_controls import mulberry32

pytestmark = pytest.mark.browser


def built(root) -> dict:
    """The course at `root` built --strict; its page's URL, the run's record, its hero
    rollout and ONNX."""
    diags = write.build(root, root / "site", strict=True)
    assert not diags.failed(strict=True), diags.report()
    art = root / "policies" / CHAPTER
    run = json.loads((art / "run.json").read_text())
    return {
        "url": (root / "site" / CHAPTER / "index.html").as_uri(),
        "run": run,
        "rollout": json.loads((art / "hero_rollout.json").read_text()),
        "onnx": (art / run["actor"]).read_bytes(),
    }


@pytest.fixture(scope="module")
def pendulum(tmp_path_factory) -> dict:
    """The course of tiny sac.py runs, built."""
    return built(
        make_course(
            tmp_path_factory.mktemp("pendulum-live") / "course", tmp_path_factory
        )
    )


@pytest.fixture(scope="module")
def balancing(tmp_path_factory) -> dict:
    """The course over chapter 2.2's committed run, built: its hero swings up and
    balances (the tiny runs' never do, so their time upright is always 0)."""
    if not committed_run_landed():
        pytest.skip("chapter 2.2's reference run has not landed")
    root = make_committed_course(tmp_path_factory.mktemp("pendulum-real") / "course")
    return built(root)


@pytest.fixture
def live_page(new_page, pendulum):
    """The pendulum page, Live pressed and paused; its sim as window.pend."""
    page, _ = new_page()
    open_player(page, pendulum["url"])
    go_live(page)
    page.evaluate("() => { window.pend = Z2RPlayer.players[0].sim; }")
    return page


def python_obs(env: PendulumEnv, qpos, qvel) -> np.ndarray:
    env.data.qpos[:] = qpos
    env.data.qvel[:] = qvel
    return env.observe()


def test_the_builder_ships_the_pendulums_live_rules(pendulum):
    env = json.loads(
        json.dumps(
            player.env_payload(pendulum["rollout"]["spec"], MJCF_PATH.read_text())
        )
    )  # as the page gets it, as JSON (player.data_script)
    assert env["live"] == {
        "action": "torque",
        "reset": "angle_draw",
        "ending": "truncation",
        "trace": "angle",
        "readouts": ["angle", "upright_time"],
        "controls": [],
        "gait": False,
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
    spec = pendulum["rollout"]["spec"]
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
    assert got["shove"] == (
        "the robot's env spec has no shove "
        '(env_spec()["shove"]: its body, axis, force_n and control_steps)'
    ), "the message names no robot: it is every robot's without a shove"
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


def test_recorded_playback_swings_the_pole_and_reads_out_its_angle(new_page, pendulum):
    """The recorded episode plays to its end: the pole's drawing moves, the angle
    readout ends at the recorded final angle (milliradian baking), and the page has
    none of the quadruped's parts: no distance, speed, gait strip, Shove or mass."""
    rollout = pendulum["rollout"]
    page, _ = new_page()
    root = open_player(page, pendulum["url"])
    pole = page.locator(".z2r-player #hero-geom-pole")
    page.wait_for_function(
        "() => Number(document.querySelector('.z2r-player').dataset.step) > 5"
    )
    early = pole.get_attribute("transform")
    page.select_option('[data-act="speed"]', "4")
    page.wait_for_function(
        "() => document.querySelector('.z2r-player').dataset.state === 'ended'",
        timeout=30_000,
    )
    assert pole.get_attribute("transform") != early
    assert int(root.get_attribute("data-step")) == rollout["steps"]
    final = rollout["angle"][-1]
    assert float(root.get_attribute("data-angle")) == pytest.approx(final, abs=5e-4)
    degrees = math.degrees(round(final, 3))
    assert page.inner_text('[data-readout="angle"]') == (
        f"{'-' if round(degrees) < 0 else '+'}{abs(degrees):.0f}\N{DEGREE SIGN}"
    )
    for absent in (
        '[data-readout="distance"]',
        '[data-readout="speed"]',
        '[data-act="shove"]',
        '[data-act="mass"]',
        "svg.z2r-gait",
        ".z2r-gait-poster",
    ):
        assert page.locator(f".z2r-player {absent}").count() == 0, absent


def test_live_plays_the_pendulum_and_reads_out_the_live_angle(live_page):
    """Play in Live: the sim steps, and the readout follows the sim's own angle."""
    live_page.click('[data-act="play"]')
    live_page.wait_for_function(
        "() => Number(document.querySelector('.z2r-player').dataset.step) > 10",
        timeout=30_000,
    )
    live_page.evaluate(
        "async () => { const p = Z2RPlayer.players[0]; p.pause(); await p.whenIdle(); }"
    )
    got = live_page.evaluate(
        """() => { const p = Z2RPlayer.players[0];
        return {mode: p.root.dataset.mode, step: p.sim.t,
                shown: Number(p.root.dataset.step), angle: Number(p.root.dataset.angle),
                sim: p.sim.frame().angle}; }"""
    )
    assert got["mode"] == "live" and got["shown"] == got["step"] > 10
    assert got["angle"] == got["sim"]


@pytest.fixture(scope="module")
def real_chapter(tmp_path_factory) -> dict:
    """Chapter 2.2 as the course builds it, from its committed reference run."""
    site = tmp_path_factory.mktemp("real-site")
    diags = write.build(REPO_ROOT, site, strict=True)
    assert not diags.failed(strict=True), diags.report()
    art = REPO_ROOT / "policies" / "ch2.2_sac"
    return {
        "url": (site / "ch2.2_sac" / "index.html").as_uri(),
        "rollout": json.loads((art / "hero_rollout.json").read_text()),
    }


def test_live_replays_the_real_chapters_hero_in_closed_loop(new_page, real_chapter):
    """The committed actor, in the loop on the page's MuJoCo from the hero's start,
    against the episode Python recorded: the whole swing-up, not a tiny fixture's."""
    page, _ = new_page()
    open_player(page, real_chapter["url"])
    go_live(page)
    rollout = real_chapter["rollout"]
    got = page.evaluate(
        """async (n) => { const s = Z2RPlayer.players[0].sim;
        s.reset(s.policy.initial.seed); return await s.run(n); }""",
        rollout["steps"] + 1,
    )
    trace, recorded = np.array(got), np.array(rollout["angle"][1:])
    assert trace.shape == recorded.shape
    err = np.abs(trace - recorded).max()
    print(f"\nchapter 2.2's hero, live vs recorded: worst angle error {err:.1e} rad")
    assert err < 1e-6, f"the live angle parts from Python's by {err:.1e} rad"
    within = rollout["spec"]["upright_within"]
    seconds = (np.abs(trace) <= within).sum() * rollout["spec"]["control_period"]
    assert seconds == pytest.approx(rollout["summary"]["upright_time"])


def seconds_text(value: float) -> str:
    """The readout's text for `value` seconds: the site's duration format."""
    return format_kind(kinds.DURATION, value)


def upright_so_far(rollout: dict) -> list[float]:
    """Python's time upright after each state of `rollout`: its control steps so far
    whose env info said "upright" (|angle| within the spec's upright_within, the
    angle each step left), times the control period, as evaluate.py counts."""
    within, period = (
        rollout["spec"]["upright_within"],
        rollout["spec"]["control_period"],
    )
    steps = np.cumsum([0] + [abs(a) <= within for a in rollout["angle"][1:]])
    return [int(k) * period for k in steps]


def test_recorded_playback_reads_out_the_time_upright_so_far(new_page, balancing):
    """The recorded hero ticks "time upright" as it plays: after each step it reads
    the seconds the episode has spent upright so far, and at the end exactly the run
    record's hero upright_time (what PendulumEnv measured)."""
    rollout, hero = balancing["rollout"], balancing["run"]["hero"]["summary"]
    page, _ = new_page(reduced_motion="reduce")  # no autoplay: the test scrubs
    root = open_player(page, balancing["url"])
    got = page.evaluate(
        """() => { const p = Z2RPlayer.players[0], out = [];
        for (let i = 0; i < p.source.length; i++) { p.seek(i);
            out.push(Number(p.root.dataset.uprightTime)); }
        return out; }"""
    )
    assert got == upright_so_far(rollout)
    assert got[-1] == hero["upright_time"] > 0
    assert int(root.get_attribute("data-step")) == rollout["steps"]
    assert page.inner_text('[data-readout="upright_time"]') == seconds_text(
        hero["upright_time"]
    )
    label = page.inner_text(".z2r-readouts span:has([data-readout=upright_time])")
    assert label.startswith("time upright ")


def test_live_counts_the_time_upright_as_pendulum_env_does(new_page, balancing):
    """Live from the recorded start, driven by the recorded actions: the sim's time
    upright after every step is PendulumEnv's (the env's own upright rule), and the
    page's readout shows the sim's at the end: the episode's upright_time."""
    rollout = balancing["rollout"]
    live_page, _ = new_page()
    open_player(live_page, balancing["url"])
    go_live(live_page)
    got = live_page.evaluate(
        """(actions) => { const p = Z2RPlayer.players[0], s = p.sim;
        s.reset(s.policy.initial.seed); const out = [s.frame().upright_time];
        for (const a of actions) {
            s.applyAndStep(a); out.push(s.frame().upright_time); }
        p.show(s.frame());
        return {seconds: out, shown: Number(p.root.dataset.uprightTime)}; }""",
        rollout["action"],
    )
    want = upright_so_far(rollout)
    assert got["seconds"] == want
    assert got["shown"] == want[-1] == rollout["summary"]["upright_time"]
    assert live_page.inner_text('[data-readout="upright_time"]') == seconds_text(
        want[-1]
    )


def test_a_curve_point_plays_that_snapshots_swing_up_recorded_and_live(
    new_page, real_chapter
):
    """Watching it learn on chapter 2.2: the point where the mean first balances
    shows that snapshot's recorded episode (its time upright at the end), and Live
    then runs that snapshot's own actor along the same swing-up."""
    art = REPO_ROOT / "policies" / "ch2.2_sac"
    run = json.loads((art / "run.json").read_text())
    step = run["emergence_step"]
    snap = next(s for s in run["snapshots"] if s["step"] == step)
    recorded = json.loads((art / snap["rollout"]).read_text())
    page, _ = new_page(reduced_motion="reduce")
    open_player(page, real_chapter["url"])
    page.click(f'#training-curve-svg .tc-point[data-step="{step}"]')
    page.wait_for_function(
        f"() => {{ const r = document.querySelector('.z2r-player');"
        f" return r.dataset.policy === '{step}'"
        " && r.dataset.policyState === 'ready'; }"
    )
    end = page.evaluate(
        """() => { const p = Z2RPlayer.players[0]; p.pause();
        p.seek(p.source.length - 1); return Number(p.root.dataset.uprightTime); }"""
    )
    assert end == recorded["summary"]["upright_time"]
    assert page.inner_text('[data-readout="policy"]') == (
        f"the snapshot after {step:,} of {run['total_steps']:,} env steps"
    )
    go_live(page)
    trace = page.evaluate(
        """async (n) => { const s = Z2RPlayer.players[0].sim;
        s.reset(s.policy.initial.seed); return await s.run(n); }""",
        recorded["steps"] + 1,
    )
    err = np.abs(np.array(trace) - np.array(recorded["angle"][1:])).max()
    assert err < 1e-6, f"the snapshot's live angle parts by {err:.1e} rad"


@pytest.mark.parametrize(
    "names", [["run.json", "training_curve.csv"], ["training_curve.csv"]]
)
def test_chapter_2_2s_own_run_is_drawn_on_its_page(new_page, balancing, names):
    """The page's "Your own run" judges a dropped run by the robot's Outcome, the
    measure the builder reads the committed run by (seconds upright here, not metres
    walked): chapter 2.2's own run.json and training_curve.csv are drawn on chapter
    2.2's page (issue 38, Y20, Y20b)."""
    page, _ = new_page(reduced_motion="reduce")
    open_player(page, balancing["url"])
    committed = REPO_ROOT / "policies" / "ch2.2_sac"
    page.set_input_files(
        '[data-act="yours-files"]', [str(committed / n) for n in names]
    )
    page.wait_for_function(
        "() => ['drawn', 'refused'].includes("
        "document.querySelector('.z2r-player').dataset.yoursState)"
    )
    line = page.inner_text(".z2r-yours-status")
    assert page.get_attribute(".z2r-player", "data-yours-state") == "drawn", line
    assert page.locator(".tc-yours-legend").count() == 1
