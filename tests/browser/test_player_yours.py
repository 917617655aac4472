"""The reader's own files in the player (static/player-yours.js), in real headless
Chromium over a 127.0.0.1 server and over file://, on the SNAP chapter (the reference
run with its training curve). Each file the test writes (reader_run.py): tiny actors
exported through the real export path, a run folder as walk.py lays it out, and one bad
file per refusal."""

from __future__ import annotations

import base64
import json

import numpy as np
import onnxruntime as ort
import pytest

from . import reader_run
from .conftest import SNAP
from .test_player import LIVE_TIMEOUT_MS, open_player

pytestmark = pytest.mark.browser

PLAYER = "document.querySelector('.z2r-player')"
WIDE_CURVE, NARROW_CURVE = "#training-curve-svg", "#training-curve-svg-narrow"
"""The curve poster's two drawings (at the tests' 1280 px the page shows the wide)."""


@pytest.fixture(scope="module")
def reference(artifacts) -> dict:
    d = artifacts[SNAP]["dir"]
    return json.loads((d / "run.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def files(tmp_path_factory, artifacts, reference) -> dict:
    root, spec = tmp_path_factory.mktemp("reader"), artifacts[SNAP]["spec"]
    return {
        "run": reader_run.reader_run(root / "my-run", reference, spec),
        "bad": reader_run.bad_files(root / "bad", spec),
        "hostile": reader_run.hostile_actors(root / "hostile", spec),
    }


def watch_requests(page) -> list[str]:
    urls = []
    page.on("request", lambda r: urls.append(r.url))
    return urls


def assert_nothing_left_the_page(urls: list[str], page_url: str) -> None:
    """Every request is for the page's own files: its origin, or file:, blob: and
    data: URLs of its own (the worker that runs a reader's actor starts from a blob:
    URL the page made); no byte of the reader's files goes anywhere."""
    origin = page_url.split("/")[0] + "//" + page_url.split("/")[2]
    own = (
        ("file:", "blob:", "data:")
        if page_url.startswith("file:")
        else (origin, "blob:" + origin + "/")
    )
    assert [u for u in urls if not u.startswith(own)] == []


def drop(page, path, name: str) -> None:
    """Drag-and-drop of one file onto the player, as the browser delivers it."""
    data = base64.b64encode(path.read_bytes()).decode()
    transfer = page.evaluate_handle(
        """([data, name]) => {
             const bytes = Uint8Array.from(atob(data), c => c.charCodeAt(0));
             const t = new DataTransfer();
             t.items.add(new File([bytes], name));
             return t; }""",
        [data, name],
    )
    page.dispatch_event(".z2r-stage", "drop", {"dataTransfer": transfer})


def wait_yours(page, *states: str) -> str:
    page.wait_for_function(
        f"() => {json.dumps(states)}.includes({PLAYER}.dataset.yoursState)",
        timeout=LIVE_TIMEOUT_MS,
    )
    return page.get_attribute(".z2r-player", "data-yours-state")


def wait_live(page, policy: str) -> None:
    page.wait_for_function(
        f"() => {PLAYER}.dataset.mode === 'live' && {PLAYER}.dataset.policy === "
        f"{json.dumps(policy)} || {PLAYER}.dataset.liveError",
        timeout=LIVE_TIMEOUT_MS,
    )
    assert page.get_attribute(".z2r-player", "data-live-error") is None
    page.evaluate(
        "async () => { const p = Z2RPlayer.players[0]; p.pause(); await p.whenIdle(); }"
    )


def live_actions(page) -> tuple[list[float], list[float]]:
    """The live sim's observation now and the action its policy takes on it."""
    return page.evaluate(
        "async () => { const s = Z2RPlayer.players[0].sim;"
        " return [Array.from(s.obs), Array.from(await s.act(s.obs))]; }"
    )


def python_action(onnx_path, obs) -> np.ndarray:
    session = ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    return session.run(None, {"obs": np.asarray([obs], dtype=np.float32)})[0][0]


def test_your_policy_dropped_is_checked_played_live_and_named_yours(
    new_page, url_of, files, reference, artifacts
):
    actor = files["run"] / "walk_actor.onnx"
    page, _ = new_page(reduced_motion="reduce")
    urls = watch_requests(page)
    url = url_of(SNAP)
    open_player(page, url)
    drop(page, actor, "walk_actor.onnx")
    assert wait_yours(page, "playing", "refused") == "playing", page.get_attribute(
        ".z2r-player", "data-yours-error"
    )
    wait_live(page, "yours-final")
    readout = page.inner_text('[data-readout="policy"]')
    assert readout.startswith("your policy, walk_actor.onnx")
    assert f"seed {reader_run.READER_SEED}" in readout and "15,000 env steps" in readout
    assert page.is_visible('[data-act="reference"]')
    obs, action = live_actions(page)
    assert np.abs(python_action(actor, obs) - action).max() <= 1e-6
    # the player's own controls act on it: seed, mass, shove
    qpos = "() => Array.from(Z2RPlayer.players[0].sim.data.qpos)"
    start = page.evaluate(qpos)
    page.fill('[data-act="seed"]', str(reference["hero"]["seed"] + 1))
    page.click('[data-act="reset"]')
    page.evaluate(
        "async () => { const p = Z2RPlayer.players[0]; p.pause(); await p.whenIdle(); }"
    )
    assert page.evaluate("() => Z2RPlayer.players[0].sim.seed") == (
        reference["hero"]["seed"] + 1
    )
    assert page.evaluate(qpos) != start
    page.eval_on_selector(
        '[data-act="mass"]',
        "el => { el.value = '1.5'; el.dispatchEvent(new Event('input')); }",
    )
    assert page.evaluate("() => Z2RPlayer.players[0].sim.massScale") == 1.5
    page.click('[data-act="shove"]')
    assert page.evaluate("() => Z2RPlayer.players[0].sim.shoveLeft") > 0
    # "Back to the reference" returns, and Live then runs the reference's actor again
    page.click('[data-act="reference"]')
    page.wait_for_function(f"() => {PLAYER}.dataset.policyState === 'ready'")
    assert page.get_attribute(".z2r-player", "data-mode") == "recorded"
    assert page.inner_text('[data-readout="policy"]').startswith("the final policy")
    assert not page.is_visible('[data-act="reference"]')
    page.click('[data-act="live"]')
    wait_live(page, str(reference["total_steps"]))
    obs, action = live_actions(page)
    theirs = python_action(artifacts[SNAP]["dir"] / "walk_actor.onnx", obs)
    assert np.abs(theirs - action).max() <= 1e-6
    assert_nothing_left_the_page(urls, url)


def test_bad_files_get_one_line_and_the_reference_keeps_working(
    new_page, url_of, files, reference
):
    page, _ = new_page(reduced_motion="reduce")
    urls = watch_requests(page)
    url = url_of(SNAP)
    open_player(page, url)
    expected = {
        "not an ONNX": "walk_actor.onnx: not an ONNX model (",
        "another width": (
            'walk_actor.onnx: input obs has shape ["batch",10], expected [batch, 23]'
        ),
        "another env": (
            "walk_actor.onnx: it was exported for another env (its env_spec differs "
            "from this page's at spec.episode_steps)"
        ),
        "other columns": (
            "training_curve.csv:1: header lacks forward_distance_mean, "
            "forward_distance_sd,"
        ),
        "another record format": (
            'run.json: not a zero2robot-run/3 record (format is "zero2robot-run/1")'
        ),
        "empty": "walk_actor.onnx: the file is empty",
        # a run file too large or empty is refused in one line too (issue 38: Y07,
        # Y23, Y24), not an uncaught error with no word
        # what Python's float() refuses, the page refuses (issue 38, Y12c)
        "hex number": (
            "training_curve.csv:2: forward_distance_mean must be a finite number, "
            "got '0x10'"
        ),
        "empty curve": "training_curve.csv: the file is empty",
        "empty record": "run.json: the file is empty",
        "very large curve": (
            "training_curve.csv: 17.0 MB, more than the 16.0 MB this page reads"
        ),
        "very large": "walk_actor.onnx: 65.0 MB, more than the 64.0 MB this page reads",
    }
    assert set(expected) == set(files["bad"])
    for what, path in files["bad"].items():
        page.set_input_files('[data-act="yours-files"]', str(path))
        assert wait_yours(page, "refused", "playing", "drawn") == "refused", what
        line = page.inner_text(".z2r-yours-status")
        assert "\n" not in line and line.startswith(expected[what]), (what, line)
        page.evaluate(f"() => {{ delete {PLAYER}.dataset.yoursState; }}")
        # the reference player is untouched: its policy, its recording, no overlay
        assert page.inner_text('[data-readout="policy"]').startswith("the final policy")
        assert page.get_attribute(".z2r-player", "data-mode") == "recorded"
        assert page.locator(".tc-yours").count() == 0
    page.set_input_files('[data-act="yours-files"]', str(files["run"] / "train.log"))
    wait_yours(page, "refused")
    assert page.inner_text(".z2r-yours-status").startswith(
        "train.log: not an ONNX actor (.onnx), a run.json or a training_curve.csv"
    )
    page.evaluate("() => Z2RPlayer.players[0].seek(10)")
    assert page.get_attribute(".z2r-player", "data-step") == "10"
    page.click('[data-act="live"]')
    wait_live(page, str(reference["total_steps"]))
    assert_nothing_left_the_page(urls, url)


HOSTILE = {
    "endless loop": (
        "walk_actor.onnx: on the reference's first observation, one run of it took "
        "more than 2 s, so it was stopped (a policy of this course answers in under a "
        "millisecond); Live does not play it"
    ),
    "huge allocation": (
        "walk_actor.onnx: on the reference's first observation, onnxruntime could not "
        "run it (Tensor shape is too large); Live does not play it"
    ),
    "NaN action": (
        "walk_actor.onnx: on the reference's first observation, its action is NaN or "
        "infinite (at indices 0, 1, 2, 3, 4, 5, 6, 7), which the env refuses; Live "
        "does not play it"
    ),
}
"""Issue 38, Y16, Y17b, Y18: actors of the contract's signature that misbehave only
when run. The page runs the reader's actor in a worker with a time limit, on the
observations Live feeds it, and judges what comes back."""


@pytest.mark.parametrize("what", HOSTILE)
def test_an_actor_that_hangs_overflows_or_answers_nan_is_refused_and_the_tab_answers(
    new_page, url_of, files, what
):
    page, _ = new_page(reduced_motion="reduce")
    open_player(page, url_of(SNAP))
    page.set_input_files('[data-act="yours-files"]', str(files["hostile"][what]))
    assert wait_yours(page, "refused", "playing") == "refused", page.inner_text(
        ".z2r-yours-status"
    )
    line = page.inner_text(".z2r-yours-status")
    assert "\n" not in line and line.startswith(HOSTILE[what]), line
    # one message: Live never started on it, the reference is shown as it was
    assert page.get_attribute(".z2r-player", "data-live-error") is None
    assert page.get_attribute(".z2r-player", "data-mode") == "recorded"
    assert page.inner_text('[data-readout="policy"]').startswith("the final policy")
    # the tab answers at once (a frozen one times out here), and a good actor still
    # checks and plays after it
    page.wait_for_function(
        "() => new Promise(r => requestAnimationFrame(() => r(true)))", timeout=2000
    )
    page.evaluate(f"() => {{ delete {PLAYER}.dataset.yoursState; }}")
    page.set_input_files(
        '[data-act="yours-files"]', str(files["run"] / "walk_actor.onnx")
    )
    assert wait_yours(page, "playing", "refused") == "playing", page.inner_text(
        ".z2r-yours-status"
    )
    wait_live(page, "yours-final")


def test_your_run_folder_draws_its_curve_and_its_snapshots_play(
    new_page, url_of, files, reference
):
    page, _ = new_page(reduced_motion="reduce")
    urls = watch_requests(page)
    url = url_of(SNAP)
    open_player(page, url)
    page.set_input_files('[data-act="yours-folder"]', str(files["run"]))
    assert wait_yours(page, "drawn", "refused") == "drawn", page.get_attribute(
        ".z2r-player", "data-yours-error"
    )
    legend = page.inner_text(".tc-yours-legend")
    assert f"seed {reader_run.READER_SEED}, --blind_velocity --total_steps 15000" in (
        legend
    )
    # drawn over both drawings of the curve (wide and narrow: the page shows one)
    assert page.locator(f"{WIDE_CURVE} .tc-yours-mean").count() == 1
    assert page.locator(f"{NARROW_CURVE} .tc-yours-mean").count() == 1
    assert page.locator(f"{WIDE_CURVE} .tc-yours-band").count() == 1
    rows = reader_run.curve_rows()
    xs = page.eval_on_selector(
        f"{WIDE_CURVE} .tc-yours-mean", "el => el.getAttribute('points').split(' ')"
    )
    assert len(xs) == len(rows)
    # the same mapping as the reference's poster: a reference point's own circle
    first = reference["snapshots"][0]["step"]
    cx_ref = float(page.get_attribute(f'.tc-point[data-step="{first}"] .tc-dot', "cx"))
    assert float(xs[0].split(",")[0]) == pytest.approx(cx_ref, abs=0.01)
    choosable = page.locator(f"{WIDE_CURVE} .tc-yours-choosable")
    assert choosable.count() == len(reader_run.READER_STEPS)
    # keyboard: focus the snapshot at 10,000 steps and press Enter
    point = page.locator(f'{WIDE_CURVE} .tc-yours-choosable[data-key="yours-10000"]')
    point.focus()
    page.keyboard.press("Enter")
    wait_live(page, "yours-10000")
    assert page.inner_text('[data-readout="policy"]').startswith(
        "your snapshot after 10,000 of 15,000 env steps"
    )
    obs, action = live_actions(page)
    snap = files["run"] / "snapshots" / "step_010000" / "walk_actor.onnx"
    assert np.abs(python_action(snap, obs) - action).max() <= 1e-6
    assert_nothing_left_the_page(urls, url)


def test_a_curve_alone_or_a_record_alone_is_drawn_as_far_as_it_goes(
    new_page, server, files
):
    page, _ = new_page(reduced_motion="reduce")
    open_player(page, f"{server}/{SNAP}/index.html")
    page.set_input_files(
        '[data-act="yours-files"]', str(files["run"] / "training_curve.csv")
    )
    assert wait_yours(page, "drawn", "refused") == "drawn"
    assert "seed and flags unknown" in page.inner_text(".tc-yours-legend")
    assert page.locator(".tc-yours-choosable").count() == 0
    dots = page.locator(f"{WIDE_CURVE} .tc-yours-dot")
    assert dots.count() == len(reader_run.READER_STEPS)
    page.evaluate(f"() => {{ delete {PLAYER}.dataset.yoursState; }}")
    page.set_input_files('[data-act="yours-files"]', str(files["run"] / "run.json"))
    assert wait_yours(page, "drawn", "refused") == "drawn"
    assert "only its final evaluation" in page.inner_text(".z2r-yours-status")
    assert f"seed {reader_run.READER_SEED}," in page.inner_text(".tc-yours-legend")
    assert dots.count() == 1  # the curve before it is gone
    assert page.locator(".tc-yours-legend").count() == 1


def test_a_curve_value_far_off_the_plot_is_drawn_clipped(
    new_page, server, files, tmp_path
):
    """Y11: a mean of 1e308 maps to no Infinity in the drawing (the new_page fixture
    fails on the console's `attribute d: Expected number`): its line leaves the plot
    and the clip hides it."""
    lines = (files["run"] / "training_curve.csv").read_text().splitlines()
    header = lines[0].split(",")
    row = lines[1].split(",")
    row[header.index("forward_distance_mean")] = "1e308"
    huge = tmp_path / "huge" / "training_curve.csv"
    huge.parent.mkdir()
    huge.write_text("\n".join([lines[0], ",".join(row), *lines[2:]]) + "\n")
    page, _ = new_page(reduced_motion="reduce")
    open_player(page, f"{server}/{SNAP}/index.html")
    page.set_input_files('[data-act="yours-files"]', str(huge))
    assert wait_yours(page, "drawn", "refused") == "drawn"
    drawn = page.eval_on_selector_all(
        f"{WIDE_CURVE} .tc-yours-band, {WIDE_CURVE} .tc-yours-mean",
        "els => els.map(e => e.getAttribute('d') || e.getAttribute('points'))",
    )
    assert len(drawn) == 2 and not any("Infinity" in d or "NaN" in d for d in drawn)
