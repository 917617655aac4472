"""Training snapshots in the player: the curve's points choose the policy the player
shows.

In real headless Chromium, over a 127.0.0.1 server and over file://, on the SNAP chapter
(a v2 run with snapshots: the tiny real walk.py run where this machine has it, else the
fixture course's; see conftest.snapshot_run). Choosing a point must fetch only that
snapshot's playback script, show its recorded episode (and say which step), run its own
ONNX when Live is pressed, and follow its recorded episode over the first 100 steps."""

from __future__ import annotations

import json

import pytest

from common.envs.quadruped.rollout import load_rollout

from .conftest import SNAP
from .test_player import LIVE_TIMEOUT_MS, go_live, open_player

pytestmark = pytest.mark.browser

PLAYER = "document.querySelector('.z2r-player')"


def run_of(artifacts) -> tuple[dict, list[dict]]:
    """run.json of the SNAP chapter and its snapshots, each with its rollout loaded."""
    d = artifacts[SNAP]["dir"]
    run = json.loads((d / "run.json").read_text(encoding="utf-8"))
    snaps = [
        {**s, "recorded": load_rollout(d / s["rollout"])} for s in run["snapshots"]
    ]
    assert len(snaps) >= 2, "the snapshot tests need a run with at least two snapshots"
    return run, snaps


def choose(page, step: int) -> None:
    page.click(f'#training-curve-svg .tc-point[data-step="{step}"]')
    wait_shown(page, step)


def wait_shown(page, step: int) -> None:
    page.wait_for_function(
        f"() => {PLAYER}.dataset.policy === '{step}' && "
        f"{PLAYER}.dataset.policyState === 'ready'",
        timeout=LIVE_TIMEOUT_MS,
    )


def recorded_end(page) -> tuple[int, float]:
    """Seek the recording to its last frame: (step, distance) the player then shows."""
    page.evaluate(
        "() => { const p = Z2RPlayer.players[0]; p.pause();"
        " p.seek(p.source.length - 1); }"
    )
    return int(page.get_attribute(".z2r-player", "data-step")), float(
        page.get_attribute(".z2r-player", "data-distance")
    )


def test_choosing_a_point_shows_that_snapshots_episode_and_only_it_is_fetched(
    new_page, url_of, artifacts
):
    run, snaps = run_of(artifacts)
    page, _ = new_page(reduced_motion="reduce")
    fetched = []
    page.on(
        "request", lambda r: "/assets/snapshots/" in r.url and fetched.append(r.url)
    )
    open_player(page, url_of(SNAP))
    points = page.locator('#training-curve-svg [role="radio"]')
    assert points.count() == len(snaps) + 1  # every curve point, the final one included
    assert page.get_attribute("#training-curve-svg", "role") == "group"
    assert page.locator('#training-curve-svg [role="radiogroup"]').count() == 1
    assert (
        page.get_attribute(
            f'.tc-point[data-step="{run["total_steps"]}"]', "aria-checked"
        )
        == "true"
    )
    hero = artifacts[SNAP]["rollout"]
    assert recorded_end(page) == (
        hero["steps"],
        pytest.approx(hero["summary"]["forward_distance"], abs=1e-12),
    )
    assert page.locator('[data-act="final"]').is_hidden()
    assert fetched == []  # nothing of any snapshot before one is chosen

    first, second = snaps[0], snaps[1]
    choose(page, first["step"])
    assert len(fetched) == 1 and f"playback-{first['step']}-" in fetched[0]
    want = first["recorded"]
    assert recorded_end(page) == (
        want["steps"],
        pytest.approx(want["summary"]["forward_distance"], abs=1e-12),
    )
    assert page.inner_text('[data-readout="policy"]') == (
        f"the snapshot after {first['step']:,} of {run['total_steps']:,} env steps"
    )
    assert (
        page.get_attribute(f'.tc-point[data-step="{first["step"]}"]', "aria-checked")
        == "true"
    )
    assert (
        page.get_attribute(
            f'.tc-point[data-step="{run["total_steps"]}"]', "aria-checked"
        )
        == "false"
    )
    torso_first = page.get_attribute("#hero-geom-torso", "transform")

    choose(page, second["step"])
    assert len(fetched) == 2 and f"playback-{second['step']}-" in fetched[1]
    want = second["recorded"]
    assert recorded_end(page) == (
        want["steps"],
        pytest.approx(want["summary"]["forward_distance"], abs=1e-12),
    )
    if want["torso_x"][-1] != first["recorded"]["torso_x"][-1]:
        assert page.get_attribute("#hero-geom-torso", "transform") != torso_first

    page.click('[data-act="final"]')
    wait_shown(page, run["total_steps"])
    assert page.inner_text('[data-readout="policy"]') == (
        f"the final policy, after {run['total_steps']:,} env steps"
    )
    assert recorded_end(page)[0] == hero["steps"]
    assert page.locator('[data-act="final"]').is_hidden()
    assert len(fetched) == 2  # the final policy's episode is in the page
    assert int(page.get_attribute(".z2r-player", "data-policy-ready-ms")) >= 0


def test_the_points_are_a_keyboard_radio_group_with_visible_focus(
    new_page, server, artifacts
):
    run, snaps = run_of(artifacts)
    page, _ = new_page(reduced_motion="reduce")
    open_player(page, f"{server}/{SNAP}/index.html")
    final = f'.tc-point[data-step="{run["total_steps"]}"]'
    assert page.get_attribute(final, "tabindex") == "0"
    assert {
        page.get_attribute(f'.tc-point[data-step="{s["step"]}"]', "tabindex")
        for s in snaps
    } == {"-1"}
    page.focus(final)
    page.keyboard.press("ArrowLeft")
    last_snap = snaps[-1]["step"]
    wait_shown(page, last_snap)
    focused = page.evaluate("() => document.activeElement.dataset.step")
    assert focused == str(last_snap)
    ring = page.evaluate(
        "() => getComputedStyle("
        "document.activeElement.querySelector('.tc-ring')).visibility"
    )
    assert ring == "visible"
    assert page.get_attribute(f'.tc-point[data-step="{last_snap}"]', "tabindex") == "0"
    page.keyboard.press("Home")
    wait_shown(page, snaps[0]["step"])
    page.keyboard.press("End")
    wait_shown(page, run["total_steps"])
    label = page.get_attribute(final, "aria-label")
    assert (
        label.startswith(f"step {run['total_steps']:,}: mean forward distance")
        and "final policy" in label
    )


def test_live_runs_the_chosen_snapshots_onnx_and_follows_its_recorded_episode(
    new_page, url_of, artifacts
):
    """The snapshot's ONNX in the browser's closed loop from its recorded initial state:
    torso x within 1e-4 m of its recorded episode over the first 100 steps (as for the
    hero)."""
    _, snaps = run_of(artifacts)
    snap = snaps[0]
    want = snap["recorded"]
    page, _ = new_page(reduced_motion="reduce")
    open_player(page, url_of(SNAP))
    choose(page, snap["step"])
    go_live(page)
    got = page.evaluate(
        """async (n) => { const s = Z2RPlayer.players[0].sim;
        s.reset(s.policy.initial.seed);
        const xs = await s.run(n); return {xs, x0: s.x0, step: s.policy.step}; }""",
        100,
    )
    assert got["step"] == snap["step"]
    assert got["x0"] == want["torso_x"][0]
    n = min(100, want["steps"])
    xs = got["xs"][:n]
    assert len(xs) == n
    err = max(abs(a - b) for a, b in zip(xs, want["torso_x"][1 : n + 1]))
    assert err < 1e-4, (
        f"torso x parts from the recorded snapshot episode by {err:.2e} m "
        f"within {n} steps"
    )

    # back to the final policy: Live now runs the final ONNX (its own state and step)
    page.click('[data-act="recorded"]')
    page.click('[data-act="final"]')
    wait_shown(
        page,
        json.loads((artifacts[SNAP]["dir"] / "run.json").read_text())["total_steps"],
    )
    go_live(page)
    hero = artifacts[SNAP]["rollout"]
    first = page.evaluate("""async () => { const s = Z2RPlayer.players[0].sim;
        s.reset(s.policy.initial.seed);
        return {xs: await s.run(5), step: s.policy.step}; }""")
    assert first["step"] is not None and first["step"] != snap["step"]
    assert max(abs(a - b) for a, b in zip(first["xs"], hero["torso_x"][1:6])) < 1e-4


def test_with_js_off_the_snapshots_poster_shows_a_row_per_evaluation(
    new_page, url_of, artifacts
):
    run, snaps = run_of(artifacts)
    page, _ = new_page(java_script_enabled=False)
    page.goto(url_of(SNAP))
    poster = page.locator(".z2r-snapshots-poster svg:visible")  # wide or narrow
    assert poster.count() == 1
    rows = poster.locator(".snapshot-row")
    assert [rows.nth(i).get_attribute("data-step") for i in range(rows.count())] == (
        [str(s["step"]) for s in snaps] + [str(run["total_steps"])]
    )
    assert (
        rows.first.locator(".snapshot-step").text_content()
        == f"step {snaps[0]['step']:,}"
    )
    assert page.locator("#training-curve-svg").is_visible()
    assert page.locator('#training-curve-svg [role="radio"]').count() == 0
    assert page.locator(".z2r-policy").is_hidden()
