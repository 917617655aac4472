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

import numpy as np
import pytest

from common.envs.quadruped import QuadrupedEnv

from . import fixtures
from .conftest import CHAPTER
from .test_player import go_live, open_player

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
    set_torso_mass_scale, to the bit, as the slider moves and after leaving Live and
    pressing it again (startLive applies the slider's value)."""
    page, _ = new_page()
    open_player(page, f"{server}/{CHAPTER}/index.html")
    go_live(page)
    read = (
        "() => { const m = Z2RPlayer.players[0].sim.model; return "
        "[Array.from(m.body_mass), Array.from(m.body_inertia)]; }"
    )
    for mass, again in ((0.65, False), (1.85, False), (1.0, False), (0.55, True)):
        move_slider(page, mass)
        if again:
            page.click('[data-act="recorded"]')
            go_live(page)
        env = QuadrupedEnv()
        env.set_torso_mass_scale(mass)
        got_mass, got_inertia = page.evaluate(read)
        assert got_mass == env.model.body_mass.tolist(), mass
        assert got_inertia == env.model.body_inertia.ravel().tolist(), mass
        assert page.inner_text('[data-readout="mass"]') == f"{mass:.2f}x"


@pytest.mark.parametrize("mass,shove", CASES)
def test_live_under_the_slider_and_the_shove_steps_pythons_body(
    new_page, server, artifacts, mass, shove
):
    a = artifacts[CHAPTER]
    rollout = a["rollout"]
    want = python_run(
        rollout, fixtures.onnx_policy(a["dir"] / "walk_actor.onnx"), mass, shove
    )
    page, _ = new_page()
    open_player(page, f"{server}/{CHAPTER}/index.html")
    go_live(page)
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
