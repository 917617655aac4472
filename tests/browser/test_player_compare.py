"""The actor switch (meta.yaml `compare`) in a real page: the fixture course built by
the real builder, its chapter comparing with chapter 2.5's run (policies/ch2.5_walk,
copied into the course), served from 127.0.0.1.

Switching must change which ONNX runs Live, and nothing else: the first action from
the same start is each actor's own Python onnxruntime output for that observation
(and the two differ), the switch restarts from the same seed's start, every slider's
body change holds across it, and the compare actor's closed loop is Python's under
the same changes. The recording stays the chapter's own hero; with JS off nothing of
the switch shows.
"""

from __future__ import annotations

import functools
import http.server
import json
import shutil
import threading

import numpy as np
import pytest
from test_build_support import ARTIFACTS, CHAPTER, REPO_ROOT, copy_course

from build_site import vendor, write
from common.formats.rollout import FILE as ROLLOUT

from . import fixtures
from .conftest import _QuietHandler
from .test_player import go_live, open_player
from .test_player_body import READ_MODEL, RESET, RUN, move, python_env, python_model

pytestmark = pytest.mark.browser

EARLIER = "policies/ch2.5_walk"
LABEL = "chapter 2.5's gait"
PAGE = "ch0_fixture/index.html"
BODY = {"mass": 1.3, "friction": 0.6, "strength": 0.8, "latency": 2}
"""The sliders a reader has moved before switching."""
STEPS = 30
"""Closed-loop control steps of the compare actor checked against Python's."""


@pytest.fixture(scope="module")
def course(tmp_path_factory, warm_cache):
    vendor.ensure()
    top = tmp_path_factory.mktemp("compare")
    root = copy_course(top / "course", warm_cache)
    shutil.copytree(
        REPO_ROOT / EARLIER, root / EARLIER, ignore=shutil.ignore_patterns("seeds")
    )
    meta = root / CHAPTER / "meta.yaml"
    meta.write_text(
        meta.read_text(encoding="utf-8")
        + f'compare: {{artifacts: {EARLIER}, label: "{LABEL}"}}\n',
        encoding="utf-8",
    )
    diags = write.build(root, top / "site", strict=False)
    # chapter 2.5's walk.py is not in this course: its run cannot be dated, only that
    assert {d.code for d in diags.items} == {"artifacts-stale"}, diags.report()
    return root, top / "site"


@pytest.fixture(scope="module")
def url(course):
    handler = functools.partial(_QuietHandler, directory=str(course[1]))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}/{PAGE}"
    httpd.shutdown()
    httpd.server_close()


WATCH_RESETS = """() => { const s = Z2RPlayer.players[0].sim, reset = s.reset;
    window.resets = [];
    s.reset = function (seed) { reset.call(this, seed);
        window.resets.push({seed, qpos: Array.from(this.data.qpos)}); }; }"""
FIRST_ACTION = """async () => { const s = Z2RPlayer.players[0].sim;
    s.reset(s.policy.initial.seed);
    return {obs: Array.from(s.obs), action: Array.from(await s.act(s.obs))}; }"""
"""The current actor's action at the start of the recorded seed."""
PAUSE = "async () => { const p = Z2RPlayer.players[0]; p.pause(); await p.whenIdle(); }"


def switch(page, which: str) -> None:
    page.click(f'[data-act="actor"][data-actor="{which}"]')
    page.wait_for_function(
        "(w) => document.querySelector('.z2r-player').dataset.liveActor === w",
        arg=which,
        timeout=60_000,
    )
    page.evaluate(PAUSE)


def pressed(page) -> dict:
    return page.evaluate(
        """() => Object.fromEntries([...document.querySelectorAll('[data-act="actor"]')]
        .map(b => [b.dataset.actor, b.getAttribute('aria-pressed')]))"""
    )


def test_the_switch_runs_the_other_actor_on_the_same_body_from_the_same_start(
    new_page, url, course
):
    root, _ = course
    chapter_policy = fixtures.onnx_policy(root / ARTIFACTS / "walk_actor.onnx")
    earlier_policy = fixtures.onnx_policy(root / EARLIER / "walk_actor.onnx")
    hero = json.loads((root / ARTIFACTS / ROLLOUT).read_text(encoding="utf-8"))
    page, _ = new_page()
    player = open_player(page, url)
    assert page.locator(".z2r-compare").is_visible()
    assert page.inner_text(".z2r-compare").startswith("Live runs")
    assert pressed(page) == {"chapter": "true", "compare": "false"}
    go_live(page)
    held = {name: move(page, name, value) for name, value in BODY.items()}
    assert held == BODY
    body = page.evaluate(READ_MODEL)
    readouts = {n: page.inner_text(f'[data-readout="{n}"]') for n in BODY}
    ours = page.evaluate(FIRST_ACTION)

    page.evaluate(WATCH_RESETS)
    switch(page, "compare")
    assert pressed(page) == {"chapter": "false", "compare": "true"}
    # the switch restarted from the seed's start (the recorded one: the hero's state)
    resets = page.evaluate("() => window.resets")
    assert [r["seed"] for r in resets] == [hero["seed"]] * len(resets) and resets
    assert resets[-1]["qpos"] == hero["qpos"][0]
    # on the same body, every slider where the reader left it
    assert page.evaluate(READ_MODEL) == body == python_model(python_env(held))
    assert {n: page.inner_text(f'[data-readout="{n}"]') for n in BODY} == readouts
    theirs = page.evaluate(FIRST_ACTION)
    assert theirs["obs"] == ours["obs"]  # the same start on the same body
    obs = np.array(ours["obs"])
    assert ours["action"] == chapter_policy(obs, 0).tolist()
    assert theirs["action"] == earlier_policy(obs, 0).tolist()
    assert ours["action"] != theirs["action"]

    # the compare actor's closed loop is Python's, with that actor, on that body
    page.evaluate(RESET)
    got = np.array(page.evaluate(RUN, STEPS))
    env = python_env(held)
    o, want = env.reset(hero["seed"]), []
    for t in range(STEPS):
        o, _, terminated, truncated, _ = env.step(np.clip(earlier_policy(o, t), -1, 1))
        want.append(env.data.qpos.copy())
        if terminated or truncated:
            break
    assert got.shape == np.shape(want)
    err = np.abs(got - np.array(want)).max()
    assert err < 1e-9, f"the compare actor's loop parts from Python's by {err:.1e}"

    switch(page, "chapter")
    assert page.evaluate(FIRST_ACTION) == ours
    assert page.evaluate(READ_MODEL) == body

    # the recording is this chapter's hero, whichever actor Live last ran
    switch(page, "compare")
    page.click('[data-act="recorded"]')
    assert player.get_attribute("data-mode") == "recorded"
    assert pressed(page) == {"chapter": "true", "compare": "false"}
    recorded = page.evaluate(
        "() => { const p = Z2RPlayer.players[0]; return [p.rec === p.recordings.final,"
        " p.source.length]; }"
    )
    assert recorded == [True, hero["steps"] + 1]
    # and from the recording, the switch starts Live with the actor it names
    page.click('[data-act="actor"][data-actor="compare"]')
    page.wait_for_function(
        "() => { const r = document.querySelector('.z2r-player');"
        " return r.dataset.mode === 'live' && r.dataset.liveActor === 'compare'; }",
        timeout=60_000,
    )
    page.evaluate(PAUSE)
    assert page.evaluate(FIRST_ACTION) == theirs
    assert page.evaluate(READ_MODEL) == body


def test_with_js_off_nothing_of_the_switch_or_the_sliders_shows(new_page, url):
    page, _ = new_page(java_script_enabled=False)
    page.goto(url)
    # The filmstrip is drawn wide and narrow, and a CSS container query shows one.
    drawings = page.locator("#hero-svg, .z2r-stage svg")
    assert drawings.filter(visible=True).count() >= 1
    for hidden in (".z2r-compare", ".z2r-live-controls", '[data-act="latency"]'):
        assert page.locator(hidden).first.is_hidden(), hidden


@pytest.mark.parametrize("width", [360, 390, 1280])
def test_the_switch_fits_the_player_at_every_width(new_page, url, width):
    page, _ = new_page(viewport={"width": width, "height": 800})
    open_player(page, url)
    box = page.evaluate(
        """() => {
        const p = document.querySelector('.z2r-player').getBoundingClientRect();
        return [...document.querySelectorAll('.z2r-compare, .z2r-compare button')]
          .map(el => { const r = el.getBoundingClientRect();
            return [r.left >= p.left - 0.5 && r.right <= p.right + 0.5,
                    el.scrollWidth <= el.clientWidth + 1]; }); }"""
    )
    assert box and all(all(b) for b in box), box
