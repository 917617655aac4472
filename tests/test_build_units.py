"""The builder's small parts on their own: value formatting, claims, regions, YAML
lines, markdown."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from build_site.claims import ClaimInvalid, evaluate_claim
from build_site.derived import KINDS, kinds_with
from build_site.hero import CELL_GAP, PHONE_H, PHONE_W, SCALE, phone_grid
from build_site.markdown import SHORT_CODE, make_markdown, scan
from build_site.regions import fingerprint, lock_text, parse_regions, read_lock
from build_site.sources import load_yaml, read_text
from build_site.svg import suffix_ids
from build_site.values import (
    FORMATS,
    ValueUnformatted,
    ValueUnknown,
    format_kind,
    kind_at,
    lookup_text,
)
from common.diagnostics import Diagnostics
from common.formats import kinds, robustness

CLAIM_NS = {
    "reference_run": {
        "final": {"forward_distance": 1.59634, "terminated": True},
        "baselines": {
            "trot": {"forward_distance": 1.2},
            "stand": {"forward_distance": -0.0002},
        },
        "emergence_step": 15000,
    },
    "seeds": [
        {"forward_distance": 0.9},
        {"forward_distance": 1.1},
        {"forward_distance": 0.7},
    ],
}
"""A namespace for claims, which read numbers whatever their kind."""
NS = {
    "reference_run": {
        "hero": {
            "rank": 4,
            "of": 20,
            "summary": {
                "forward_distance": 1.59634,
                "mean_forward_velocity": 0.3271,
                "length": 255,
                "episode_return": 179.14,
                "terminated": True,
            },
        },
        "final": {"forward_distance": {"mean": 1.2, "sd": 0.4321, "iqm_low": -0.5}},
        "baselines": {"stand": {"forward_distance": {"mean": -0.0002}}},
        "emergence_step": 15000,
        "total_steps": 60000,
        "wall_clock_minutes": 4.08,
    },
    "seeds": [{"seed": 0}, {"seed": 1000}, {"seed": 2}],
    "run": {
        "command": "python walk.py",
        "args": {"hidden_dim": 256, "lr": 0.0003, "dr_mass_frac": 0.15},
        "surprise": 2.5,
    },
    "robustness": {
        "mass_scales": [0.7, 1.3],
        "policies": {"trot": [[{"stays_up_frac": 0.6}]]},
    },
}


NS_KINDS = kinds_with({"robustness": robustness.KINDS})
"""NS's kinds: the builder's, and those of a chapter's own figure (chapter 2.5's
grid) where course.py puts its data."""


@pytest.mark.parametrize(
    "path,text",
    [
        ("reference_run.hero.summary.forward_distance", "+1.596 m"),
        ("reference_run.baselines.stand.forward_distance.mean", "+0.000 m"),
        ("reference_run.hero.summary.mean_forward_velocity", "+0.327 m/s"),
        ("reference_run.hero.summary.episode_return", "179.1"),
        ("reference_run.hero.summary.length", "255 steps"),
        ("reference_run.hero.summary.terminated", "yes"),
        ("reference_run.hero.rank", "4th"),
        ("reference_run.hero.of", "20"),
        ("reference_run.final.forward_distance.mean", "+1.200 m"),
        ("reference_run.final.forward_distance.sd", "0.432 m"),
        ("reference_run.final.forward_distance.iqm_low", "-0.500 m"),
        ("reference_run.emergence_step", "15,000"),
        ("reference_run.total_steps", "60,000"),
        ("reference_run.wall_clock_minutes", "4.1 min"),
        ("seeds[1].seed", "1000"),
        ("run.command", "python walk.py"),
        ("run.args.hidden_dim", "256"),
        ("run.args.lr", "0.0003"),
        ("run.args.dr_mass_frac", "±15%"),
        ("robustness.mass_scales[1]", "×1.3"),
        ("robustness.policies.trot[0][0].stays_up_frac", "60%"),
    ],
)
def test_values_are_formatted_by_their_declared_kind(path, text):
    assert lookup_text(NS, NS_KINDS, path) == text


@pytest.mark.parametrize(
    "rank,text",
    [(1, "1st"), (2, "2nd"), (3, "3rd"), (4, "4th"), (11, "11th"), (12, "12th")]
    + [(13, "13th"), (21, "21st"), (22, "22nd"), (23, "23rd"), (101, "101st")]
    + [(111, "111th"), (112, "112th")],
)
def test_a_rank_reads_as_a_place(rank, text):
    assert format_kind(kinds.RANK, rank) == text


def test_a_kind_decides_the_look_not_the_key_name():
    """The same number under two keys that both say "distance": a rank and a
    displacement, told apart by what their formats declare."""
    assert kind_at(KINDS, ["run", "hero", "rank"]) == kinds.RANK
    assert kind_at(KINDS, ["run", "hero", "summary", "forward_distance"]) == (
        kinds.METRES
    )


def test_negative_distances_keep_their_sign():
    assert format_kind(kinds.METRES, -0.25) == "-0.250 m"


@pytest.mark.parametrize(
    "path,message",
    [
        ("reference_run.final.forward_distanc", "did you mean 'forward_distance'"),
        ("seeds[3].seed", "seeds has 3 items"),
        ("nothing.here", "the namespace has no 'nothing'"),
        ("reference_run.total_steps.x", "reference_run.total_steps has no 'x'"),
        ("seeds.0", "is not a value path"),
    ],
)
def test_unknown_values_say_where_the_path_broke_off(path, message):
    with pytest.raises(ValueUnknown, match=message):
        lookup_text(NS, KINDS, path)


def test_a_number_without_a_declared_kind_is_refused():
    with pytest.raises(
        ValueUnformatted, match="no kind is declared for the number at "
    ):
        lookup_text(NS, KINDS, "run.surprise")
    with pytest.raises(ValueUnformatted):
        lookup_text(NS, KINDS, "reference_run.final")


def test_every_declared_kind_has_a_format():
    """Every kind a format declares (walked through every declaration) reads somehow."""

    def leaves(decl):
        if isinstance(decl, dict):
            return [leaf for v in decl.values() for leaf in leaves(v)]
        if isinstance(decl, list):
            return leaves(decl[0])
        return [decl]

    declared = set(leaves(KINDS))
    assert {d.removeprefix(kinds.SPREAD) for d in declared} <= set(kinds.KINDS)
    assert set(kinds.KINDS) == set(FORMATS)


@pytest.mark.parametrize(
    "expr,value",
    [
        (
            "reference_run.final.forward_distance > "
            "reference_run.baselines.trot.forward_distance",
            True,
        ),
        ("all(s.forward_distance > 0.5 for s in seeds)", True),
        ("any(s.forward_distance > 1.5 for s in seeds)", False),
        ("min(s.forward_distance for s in seeds) > 0.6 and len(seeds) == 3", True),
        ("0 < reference_run.emergence_step <= 20000", True),
        ("not reference_run.final.terminated", False),
        ("abs(reference_run.baselines.stand.forward_distance) < 0.01", True),
        (
            "reference_run.final.forward_distance / "
            "reference_run.baselines.trot.forward_distance > 1.3",
            True,
        ),
        ("seeds[2]['forward_distance'] - 0.7 == 0", True),
        ("max([1, 2, 3]) == 3", True),
    ],
)
def test_claims_evaluate(expr, value):
    assert evaluate_claim(expr, CLAIM_NS).value is value


def test_claims_record_the_numbers_they_read():
    ev = evaluate_claim("all(s.forward_distance > 0.8 for s in seeds)", CLAIM_NS)
    assert ev.value is False
    assert ev.seen == [
        ("seeds[0].forward_distance", 0.9),
        ("seeds[1].forward_distance", 1.1),
        ("seeds[2].forward_distance", 0.7),
    ]


@pytest.mark.parametrize(
    "expr",
    [
        "__import__('os').system('true')",
        "seeds.__class__",
        "(lambda: 1)()",
        "open('/etc/passwd')",
        "[s for s in seeds]",
        "seeds[0:2]",
        "'a' * 10**9",
        "len(seeds) ** 2",
        "reference_run.final.forward_distance if True else 0",
        "x := 1",
    ],
)
def test_claims_refuse_everything_outside_the_whitelist(expr):
    with pytest.raises((ClaimInvalid, ValueUnknown)):
        evaluate_claim(expr, CLAIM_NS)


SOURCE = """\
import torch
# ANCHOR: outer
def f(x):
    # ANCHOR: inner
    y = x + 1
    # ANCHOR_END: inner
    return y
# ANCHOR_END: outer
print(f(1))
"""


def _regions(text: str):
    diags = Diagnostics(Path("/course"))
    return parse_regions(
        text, Path("/course/chapters/c/walk.py"), "walk.py", diags
    ), diags


def test_regions_strip_every_marker_and_hash_the_documented_text():
    regions, diags = _regions(SOURCE)
    assert not diags.items
    outer = regions["walk.py#outer"]
    assert outer.text == "def f(x):\n    y = x + 1\n    return y\n"
    assert outer.sha256 == hashlib.sha256(outer.text.encode("utf-8")).hexdigest()
    assert (outer.first_line, outer.last_line) == (2, 8)
    assert regions["walk.py#inner"].text == "    y = x + 1\n"
    assert "ANCHOR" not in regions["walk.py"].text and regions[
        "walk.py"
    ].text.startswith("import torch\n")
    assert outer.short == f"sha256:{outer.sha256[:10]}"


def test_crlf_files_fingerprint_like_lf_files(tmp_path):
    p = tmp_path / "walk.py"
    p.write_bytes(SOURCE.replace("\n", "\r\n").encode())
    text = read_text(p, Diagnostics(tmp_path))
    assert (
        _regions(text)[0]["walk.py#outer"].sha256
        == _regions(SOURCE)[0]["walk.py#outer"].sha256
    )


@pytest.mark.parametrize(
    "text,code,line",
    [
        (SOURCE.replace("    # ANCHOR_END: inner\n", ""), "region-nesting", 7),
        (SOURCE.replace("# ANCHOR_END: outer\n", ""), "region-unclosed", 2),
        (SOURCE + "# ANCHOR: outer\n# ANCHOR_END: outer\n", "region-duplicate", 10),
        (SOURCE + "# ANCHOR_END: gone\n", "region-nesting", 10),
        (SOURCE + "#ANCHOR:\n", "region-marker", 10),
    ],
)
def test_region_problems(text, code, line):
    _, diags = _regions(text)
    assert (code, line) in [(d.code, d.line) for d in diags.items], diags.report()


def test_lock_round_trips_awkward_text(tmp_path):
    text = '  leading spaces\n\ttab\ntrailing space \n\n"quotes" and : colons # hash\n'
    regions, _ = _regions(f"# ANCHOR: odd\n{text}# ANCHOR_END: odd\n")
    written = lock_text([regions["walk.py#odd"]])
    pins = read_lock(tmp_path / "regions.lock", written, Diagnostics(tmp_path))
    assert pins["walk.py#odd"].text == text and pins[
        "walk.py#odd"
    ].sha256 == fingerprint(text)


def test_yaml_values_remember_their_lines(tmp_path):
    diags = Diagnostics(tmp_path)
    data = load_yaml(
        "a: 1\nb:\n  c: 2\n  d:\n    - x\n    - y\n",
        tmp_path / "f.yaml",
        diags,
        line_offset=10,
    )
    assert (
        data.line_of("a") == 11
        and data["b"].line_of("d") == 14
        and data["b"]["d"].line_of(1) == 16
    )


def test_yaml_duplicate_keys_are_errors(tmp_path):
    diags = Diagnostics(tmp_path)
    load_yaml("a: 1\nb: 2\na: 3\n", tmp_path / "f.yaml", diags)
    assert [(d.code, d.line) for d in diags.items] == [("yaml", 3)]


def test_non_utf8_names_the_line(tmp_path):
    p = tmp_path / "x.md"
    p.write_bytes(b"one\ntwo\nth\xffree\n")
    diags = Diagnostics(tmp_path)
    assert read_text(p, diags) is None
    assert [(d.path, d.line, d.code) for d in diags.items] == [("x.md", 3, "encoding")]


def _scan(text: str, first_line: int = 1):
    md = make_markdown(lambda code, lang: "")
    diags = Diagnostics(Path("/c"))
    tokens = md.parse(text, {})
    return (
        scan(tokens, Path("/c/chapter.md"), first_line, diags, set()),
        diags,
        md,
        tokens,
    )


def test_directives_and_values_are_found_with_their_lines():
    found, diags, _, _ = _scan(
        "Intro {{ a.b }}\nmore {{ c[1].d }}\n::: figure hero Caption\n\n"
        "`{{ code.span }}`\n\n    {{ indented.code }}\n\n```\n{{ fence }}\n```\n",
        5,
    )
    assert [(d.name, d.args, d.line) for d in found.directives] == [
        ("figure", ["hero", "Caption"], 7)
    ]
    assert [(v.path, v.line) for v in found.values] == [("a.b", 5), ("c[1].d", 6)]
    assert not diags.items


def test_raw_html_is_text_and_unsafe_links_are_refused():
    found, diags, md, tokens = _scan(
        "<b>x</b> [a](javascript:alert(1)) [b](https://ok.example) [c](page.html)\n"
    )
    assert [(d.code, d.line) for d in diags.items] == [("unsafe-link", 1)]
    html = md.renderer.render(tokens, md.options, {})
    assert (
        "&lt;b&gt;" in html
        and "javascript:" not in html
        and 'href="https://ok.example"' in html
    )


def test_the_authoring_guide_states_the_format_table_as_the_code_has_it():
    guide = (Path(__file__).resolve().parents[1] / "docs" / "authoring.md").read_text(
        encoding="utf-8"
    )
    rows = [
        tuple(c.strip().strip("`") for c in line.strip("|").split("|"))
        for line in guide.split("## Values")[1].split("Booleans read")[0].splitlines()
        if line.startswith("| `")
    ]
    assert rows == [(kind, description) for kind, (description, _) in FORMATS.items()]


def test_the_notebook_resolves_the_values_the_page_resolves():
    """Not in code spans, fenced or indented code, nor after a backslash; elsewhere, as
    formatted on the page."""
    from build_site.notebook import markdown_with_values

    v = "{{ reference_run.final.forward_distance.mean }}"
    left_alone = f"`{v}` and \\{v}\n\n```\n{v}\n```\n\n    {v}\n"
    assert (
        markdown_with_values(
            f"Seed 1: {v}.\n\n- in a list {v}\n\n{left_alone}", NS, NS_KINDS
        )
        == f"Seed 1: +1.200 m.\n\n- in a list +1.200 m\n\n{left_alone}"
    )
    assert (
        markdown_with_values("{{ not.there }}", NS, NS_KINDS) == "{{ not.there }}"
    )  # the page build reports it


def test_short_inline_code_stays_whole_and_a_long_path_may_break():
    """`--resume` split at its hyphens across two lines reads as two things; a path too
    long for a phone's line must still be allowed to break."""
    md = make_markdown(lambda code, lang: code)
    long_path = "chapters/ch2.5_walk/exercises/results/ex2.json"
    assert len(long_path) > SHORT_CODE
    html = md.render(f"rerun with `--resume`, or read `{long_path}` and `a<b`")
    assert '<code class="whole">--resume</code>' in html
    assert f"<code>{long_path}</code>" in html
    assert '<code class="whole">a&lt;b</code>' in html


def test_suffix_ids_follows_every_reference_and_refuses_a_css_breaking_suffix():
    svg = (
        '<svg id="a" aria-labelledby="a-t b"><style>#a line{stroke:red}</style>'
        '<title id="a-t">t</title><use href="#a-t"/><rect fill="url(#a)"/></svg>'
    )
    out = suffix_ids(svg, "-card-ch2-2_sac")
    assert 'id="a-card-ch2-2_sac"' in out and "#a-card-ch2-2_sac line" in out
    assert 'aria-labelledby="a-t-card-ch2-2_sac b"' in out
    assert 'href="#a-t-card-ch2-2_sac"' in out and "url(#a-card-ch2-2_sac)" in out
    with pytest.raises(ValueError, match="letters, digits"):
        suffix_ids(svg, "-card-ch2.2_sac")  # `#a-card-ch2.2_sac` voids the style


@pytest.mark.parametrize(
    "count, cell_m, tall_m",
    [
        (6, 0.76, 0.48),
        (6, 0.3, 0.3),
        (6, 0.3, 2.2),
        (6, 0.2, 0.2),
        (6, 3.0, 0.5),
        (5, 0.4, 0.4),
    ],
)
def test_the_phones_filmstrip_fits_a_phone_in_even_rows(count, cell_m, tall_m):
    """The moments fit PHONE_W across and PHONE_H down, never drawn over SCALE, in
    rows no more uneven than they must be (six as 3 + 3 or 2 + 2 + 2, never 4 + 2)."""
    per_row, footer = 40.0, 34.0
    cols, scale = phone_grid(count, cell_m, tall_m, per_row, footer)
    rows = -(-count // cols)
    assert 0 < scale <= SCALE
    assert cols * cell_m * scale + (cols - 1) * CELL_GAP <= PHONE_W + 1e-6
    assert rows * (per_row + tall_m * scale + CELL_GAP) + footer <= PHONE_H + 1e-6
    assert cols == -(-count // rows)


def test_the_quadrupeds_moments_keep_their_full_size_on_a_phone():
    """Chapter 2.5's body (about 0.76 m by 0.48 m with its air): two a row at SCALE."""
    assert phone_grid(6, 0.76, 0.48, 40.0, 34.0) == (2, SCALE)
