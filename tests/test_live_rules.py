"""The names a robot row's `Live` may hold are one list, build_site/player.py
`LIVE_RULES`, and it is the player's: each name is a key of the table in
static/player-sim.js or static/player.js that implements it (and a readout is baked
by player.py `READOUTS`, a control rendered by templates/player.html), no more and no
fewer. A row naming anything else fails the build, at the row, with the names there
are."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import jinja2

from build_site import player, write
from common import envs
from common.envs.quadruped.spec import env_spec

STATIC = Path(player.__file__).with_name("static")
TEMPLATE = Path(player.__file__).with_name("templates") / "player.html"
TABLES = {
    "action": [("player-sim.js", "ACTIONS")],
    "reset": [("player-sim.js", "RESETS")],
    "ending": [("player-sim.js", "ENDINGS")],
    "trace": [("player-sim.js", "TRACES")],
    "readouts": [("player-sim.js", "READOUTS"), ("player.js", "READOUTS")],
    "controls": [("player.js", "CONTROLS")],
}
"""Where each field's rules are written: (script, the table that holds them by name)."""


def table_keys(script: str, table: str) -> set[str]:
    """The keys of `var <table> = { ... };` in static/<script>, at its top level (its
    comments and strings blanked first, so their brackets do not count)."""
    text = (STATIC / script).read_text(encoding="utf-8")
    head = re.search(rf"\bvar {table} = {{", text)
    assert head, f"{script} has no table `var {table} = {{`"
    body = re.sub(r"/\*.*?\*/|//[^\n]*", " ", text[head.end() :], flags=re.S)
    body = re.sub(r'"(?:\\.|[^"\\])*"|\'(?:\\.|[^\'\\])*\'', '""', body)
    depth, top = 1, []
    for c in body:
        if c in "{[(":
            depth += 1
        elif c in "}])":
            depth -= 1
            if depth == 0:
                break
        elif depth == 1:
            top.append(c)
    return set(re.findall(r"(?:^|,)\s*(\w+)\s*:", "".join(top)))


def test_the_table_reader_finds_a_tables_own_keys_only():
    """What the check below stands on: the top-level keys of a table with nested
    objects, comments and strings (player-sim.js READOUTS: upright_time's `reset`,
    `step` and `value` are its entry's, not the table's)."""
    assert table_keys("player-sim.js", "READOUTS") == {
        "distance",
        "speed",
        "angle",
        "upright_time",
    }


def test_every_known_name_is_a_rule_the_scripts_implement_and_no_other():
    drift = {
        (field, script, table): (sorted(found - set(names)), sorted(set(names) - found))
        for field, names in player.LIVE_RULES.items()
        for script, table in TABLES[field]
        if (found := table_keys(script, table)) != set(names)
    }
    assert not drift, (
        "(field, script, table): (implemented but not in LIVE_RULES, in LIVE_RULES "
        f"but not implemented): {drift}"
    )
    assert set(TABLES) == set(player.LIVE_RULES)
    assert set(player.LIVE_RULES) <= {f.name for f in dataclasses.fields(envs.Live)}


def live_controls_html(controls: tuple[str, ...]) -> str:
    """templates/player.html's live controls for a robot row offering `controls`,
    with the quadruped's slider ranges (player_context's `player_sliders`)."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATE.parent), autoescape=True
    )
    sliders = {
        n: {"label": s.label, **s.range_for(env_spec())}
        for n, s in player.SLIDERS.items()
    }
    html = env.get_template(TEMPLATE.name).render(
        player_controls=list(controls), player_sliders=sliders, player_readouts=[]
    )
    return re.search(r'<div class="z2r-live-controls".*?</div>', html, re.S).group(0)


def rendered_controls(controls: tuple[str, ...]) -> set[str]:
    """The controls (data-act names) rendered for a row offering `controls`, besides
    the seed and the buttons every robot has."""
    found = set(re.findall(r'data-act="(\w+)"', live_controls_html(controls)))
    return found - {"seed", "reset", "recorded"}


def test_every_readout_is_baked_and_every_control_rendered():
    assert set(player.READOUTS) == set(player.LIVE_RULES["readouts"])
    controls = player.LIVE_RULES["controls"]
    assert rendered_controls(controls) == set(controls)
    assert rendered_controls(()) == set()
    for control in controls:  # each on its own: only the controls a row offers
        assert rendered_controls((control,)) == {control}


def test_each_slider_is_a_range_input_over_its_range():
    """SLIDERS' range is the element's (the latency's top the spec's history), which
    the browser keeps a typed value inside; the live sim gets the same ranges
    (slider_ranges) and refuses a value outside them."""
    html = live_controls_html(player.LIVE_RULES["controls"])
    for name, slider in player.SLIDERS.items():
        r = slider.range_for(env_spec())
        element = (
            f'<input type="range" data-act="{name}" min="{r["min"]}" '
            f'max="{r["max"]}" step="{r["step"]}" value="{r["value"]}">'
        )
        assert element in html, (element, html)
    latency = player.slider_ranges(env_spec())["latency"]
    assert latency["max"] == env_spec()["body_changes"]["max_latency_steps"]


def test_every_robot_row_names_only_known_rules():
    assert {r.spec_name: player.robot_problems(r) for r in envs.ROBOTS} == {
        r.spec_name: [] for r in envs.ROBOTS
    }


def misspelt(monkeypatch, **live) -> envs.Robot:
    """The pendulum's row with `live` fields replaced, in the robot table for this
    test."""
    rows = list(envs.ROBOTS)
    i = next(k for k, r in enumerate(rows) if r.package == "pendulum")
    page = rows[i].page
    rows[i] = dataclasses.replace(
        rows[i],
        page=dataclasses.replace(page, live=dataclasses.replace(page.live, **live)),
    )
    monkeypatch.setattr(envs, "ROBOTS", tuple(rows))
    return rows[i]


def row_line(robot: envs.Robot) -> int:
    lines = Path(envs.__file__).read_text(encoding="utf-8").splitlines()
    return next(i for i, t in enumerate(lines, 1) if f'"{robot.spec_name}"' in t)


def test_a_misspelt_readout_fails_the_build_at_its_row(monkeypatch, tmp_path):
    robot = misspelt(monkeypatch, readouts=("angle", "upright_tme"))
    diags = write.check(tmp_path)  # no course at all: the table is checked first
    found = [d for d in diags.errors() if d.code == "live-rule"]
    assert [(d.path, d.line) for d in found] == [
        (Path(envs.__file__).as_posix(), row_line(robot))
    ]
    assert found[0].format() == (
        f"{Path(envs.__file__).as_posix()}:{row_line(robot)}: error[live-rule]: "
        "robot zero2robot-pendulum: Live.readouts names 'upright_tme', which the "
        "player does not implement; known: distance, speed, angle, upright_time"
    )


def test_each_misspelt_rule_is_its_own_line(monkeypatch, tmp_path):
    misspelt(monkeypatch, action="torqe", ending="truncate", controls=("shove", "mas"))
    messages = [d.message for d in write.check(tmp_path).errors()]
    named = [m for m in messages if m.startswith("robot zero2robot-pendulum: ")]
    assert [m.split(": ")[1].split(" names ")[0] for m in named] == [
        "Live.action",
        "Live.ending",
        "Live.controls",
    ], messages
    assert named[0].endswith("known: servo_targets, torque")
