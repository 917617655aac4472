"""The fixture course built end to end: what the site holds, and how it is written."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from urllib.parse import urlparse

import pytest
from test_build_support import (
    ARTIFACTS,
    CHAPTER,
    copy_course,
    diagnostics,
    edit,
    fixture_curve,
    fixture_run,
    line_of,
    parse_html,
    phone_filmstrip_problems,
    reseal,
    run_cli,
    shown,
)

from build_site import write
from build_site.values import format_kind
from common.formats import kinds

POSTERS = {
    "hero-svg": "hero",
    "gait-svg": "gait-phases",
    "training-curve-svg": "training-curve",
    "baselines-svg": "baselines",
}


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> tuple[Path, Path]:
    """(course root, site dir) of one --strict build of a copy of the fixture course."""
    root = copy_course(tmp_path_factory.mktemp("course") / "course")
    site = root / "site"
    diags = write.build(root, site, strict=True)
    assert not diags.items, diags.report()
    return root, site


@pytest.fixture(scope="module")
def page(built) -> str:
    return (built[1] / "ch0_fixture" / "index.html").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def dom(page):
    return parse_html(page)


def test_site_has_index_chapter_assets_and_notebook(built):
    _, site = built
    for rel in (
        "index.html",
        "ch0_fixture/index.html",
        "ch0_fixture/ch0_fixture.ipynb",
        "assets/style.css",
        "assets/favicon.svg",
        "assets/exercises.js",
        "assets/player.js",
        write.MARKER,
    ):
        assert (site / rel).is_file(), rel
    index = parse_html((site / "index.html").read_text(encoding="utf-8"))
    hrefs = [a.attrs["href"] for a in index.iter("a")]
    assert "ch0_fixture/index.html" in hrefs


def test_every_poster_is_inline_svg_with_title_and_desc(dom):
    svgs = {el.attrs.get("id"): el for el in dom.iter("svg")}
    for svg_id in POSTERS:
        svg = svgs.get(svg_id)
        assert svg is not None, (
            f"{svg_id} missing; found {sorted(k for k in svgs if k)}"
        )
        assert svg.attrs["role"] == "img"
        titles, descs = list(svg.iter("title")), list(svg.iter("desc"))
        assert titles and titles[0].text().strip() and descs and descs[0].text().strip()
        assert (
            svg.attrs["aria-labelledby"]
            == f"{titles[0].attrs['id']} {descs[0].attrs['id']}"
        )
        assert "viewBox" in {k for k in svg.attrs} or "viewbox" in svg.attrs


def test_posters_shown_twice_keep_ids_unique(page):
    ids = re.findall(r'\bid="([^"]+)"', page)
    duplicates = sorted({i for i in ids if ids.count(i) > 1})
    assert not duplicates, duplicates


def test_training_curve_keeps_text_as_text_and_follows_the_page_colours(dom):
    svg = next(
        el for el in dom.iter("svg") if el.attrs.get("id") == "training-curve-svg"
    )
    texts = [t.text() for t in svg.iter("text")]
    assert "scripted trot" in texts and "just stand" in texts and "env steps" in texts
    raw = str(svg.attrs) + "".join(str(e.attrs) for e in svg.iter())
    assert (
        "currentColor" in raw
        and "var(--z2r-learned" in raw
        and "#" not in raw.replace("url(#", "")
    )


def test_hero_poster_has_stable_geom_ids_from_mujoco_and_a_world_mapping(dom):
    import mujoco

    from common.envs.quadruped.config import MJCF_PATH

    model = mujoco.MjModel.from_xml_path(str(MJCF_PATH))
    names = [
        model.geom(i).name for i in range(model.ngeom) if model.geom(i).name != "floor"
    ]
    svg = next(el for el in dom.iter("svg") if el.attrs.get("id") == "hero-svg")
    body = next(el for el in svg.iter("g") if el.attrs.get("id") == "hero-body")
    ids = {el.attrs.get("id") for el in body.iter()}
    assert {f"hero-geom-{n}" for n in names} <= ids
    mapping = [float(svg.attrs[f"data-{k}"]) for k in ("world-x0", "world-z0", "scale")]
    assert all(math.isfinite(v) for v in mapping) and mapping[2] > 0
    ghosts = [g for g in svg.iter("g") if "hero-ghost" in g.attrs.get("class", "")]
    assert ghosts and not any(el.attrs.get("id") for g in ghosts for el in g.iter())
    found = {el.attrs.get("id") for el in svg.iter()}
    assert {"hero-ground", "hero-progress", "hero-distance"} <= found


def test_hero_geoms_sit_where_mujoco_puts_them(built, dom):
    """The frame-0 torso capsule's end points are MuJoCo's, through the documented
    mapping."""
    import mujoco

    root, _ = built
    rollout = json.loads((root / ARTIFACTS / "hero_rollout.json").read_text())
    from common.envs.quadruped.config import MJCF_PATH

    model = mujoco.MjModel.from_xml_path(str(MJCF_PATH))
    data = mujoco.MjData(model)
    data.qpos[:] = rollout["qpos"][0]
    mujoco.mj_kinematics(model, data)
    g = model.geom("torso").id
    axis = data.geom_xmat[g].reshape(3, 3)[:, 2] * model.geom_size[g][1]
    a = data.geom_xpos[g] - axis
    svg = next(el for el in dom.iter("svg") if el.attrs.get("id") == "hero-svg")
    line = next(el for el in svg.iter() if el.attrs.get("id") == "hero-geom-torso")
    x0, z0, s = (
        float(svg.attrs[f"data-{k}"]) for k in ("world-x0", "world-z0", "scale")
    )
    assert float(line.attrs["x1"]) == pytest.approx((a[0] - x0) * s, abs=0.01)
    assert float(line.attrs["y1"]) == pytest.approx((z0 - a[2]) * s, abs=0.01)
    assert float(line.attrs["stroke-width"]) == pytest.approx(
        2 * model.geom_size[g][0] * s, abs=0.01
    )


def test_the_filmstrip_is_drawn_again_for_a_phones_column(dom):
    """The walk's moments one to a cell, each over its own stretch of the ruler (the
    wide drawing's metres from the start), and the distance as a bar under them."""
    problems = phone_filmstrip_problems(dom)
    assert not problems, problems
    narrow = next(e for e in dom.iter("svg") if e.attrs.get("id") == "hero-svg-narrow")
    labels = [t.text() for t in narrow.iter("text") if "tick-label" in t.attrs["class"]]
    assert "0 m" in labels and len(labels) > 6, labels
    assert any(e.attrs.get("id") == "hero-progress-narrow" for e in narrow.iter())


def test_gait_poster_rows_come_from_the_recorded_contacts(built, dom):
    root, _ = built
    rollout = json.loads((root / ARTIFACTS / "hero_rollout.json").read_text())
    svg = next(el for el in dom.iter("svg") if el.attrs.get("id") == "gait-svg")
    for k, foot in enumerate(("FL", "FR", "HL", "HR")):
        row = next(
            el for el in svg.iter("g") if el.attrs.get("id") == f"gait-row-{foot}"
        )
        [stance] = [p for p in row.iter("path") if "stance" in p.attrs.get("class", "")]
        boxes = re.findall(r"M[-\d.]+ [-\d.]+h([-\d.]+)v", stance.attrs["d"])
        width = sum(float(b) for b in boxes)
        down = sum(c[k] for c in rollout["foot_contact"])
        assert width == pytest.approx(
            600 * down / rollout["steps"], abs=0.05 * len(boxes) + 0.01
        )


def test_reading_needs_no_script(dom, page):
    """Scripts are deferred enhancements or JSON data; the text, posters and answers are
    in the HTML."""
    for script in dom.iter("script"):
        src, kind = script.attrs.get("src"), script.attrs.get("type")
        if src is None:
            assert kind == "application/json", "an inline executable script"
        else:
            assert "defer" in script.attrs and not urlparse(src).scheme, src
    answer = next(
        d for d in dom.iter("details") if "reveal" in d.attrs.get("class", "")
    )
    # the answer is in the page, in a plain <details>
    assert shown("seeds[1].final.forward_distance.mean") in answer.text()
    final = "reference_run.final"
    sentence = (
        f"The trot travels {shown(f'{final}.forward_distance.mean')} on average over "
        f"{shown(f'{final}.episodes')} held-out starts "
        f"({shown(f'{final}.forward_distance.sd')} apart)"
    )
    assert sentence in re.sub(
        r"<[^>]+>|\s+", lambda m: " " if m[0].strip() == "" else "", page
    )


def test_values_are_formatted_by_the_one_table_and_code_is_left_alone(dom):
    values = {
        el.attrs["title"]: el.text()
        for el in dom.iter("span")
        if "value" in el.attrs.get("class", "")
    }
    # each path's number from meta.yaml, and the shape its FORMATS row gives it
    shapes = {
        "reference_run.final.forward_distance.mean": r"[+-]\d+\.\d{3} m",
        "reference_run.final.forward_distance.sd": r"\d+\.\d{3} m",
        "reference_run.hero.summary.length": r"\d[\d,]* steps",
        "reference_run.final.episodes": r"\d+",
        "seeds[1].seed": r"\d+",
        "seeds[1].final.forward_distance.mean": r"[+-]\d+\.\d{3} m",
        "reference_run.baselines.stand.episode_return.mean": r"-?[\d,]+\.\d",
        "reference_run.emergence_step": r"\d{1,3}(,\d{3})*",
        "reference_run.total_steps": r"\d{1,3}(,\d{3})*",
    }
    for path, shape in shapes.items():
        assert values[path] == shown(path), path
        assert re.fullmatch(shape, values[path]), (path, values[path])
    codes = " ".join(c.text() for c in dom.iter("code"))
    assert "{{ not.a.value }}" in codes and "{{ left.alone }}" in codes


def test_raw_html_is_escaped(page):
    assert "<script>alert(1)</script>" not in page
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in page


def test_code_panels_show_name_fingerprint_and_strip_markers(built, dom):
    from build_site.regions import fingerprint

    root, _ = built
    panels = {
        f.attrs["id"]: f
        for f in dom.iter("figure")
        if "code-panel" in f.attrs.get("class", "")
    }
    policy = panels["code-walk-py-policy"]
    caption = policy.text()
    text = (root / CHAPTER / "walk.py").read_text()
    region = text.split("# ANCHOR: policy\n")[1].split("# ANCHOR_END: policy\n")[0]
    region = "".join(
        line + "\n" for line in region.split("\n")[:-1] if "ANCHOR" not in line
    )
    assert f"walk.py#policy sha256:{fingerprint(region)[:10]}…" in " ".join(
        caption.split()
    )
    code = policy.iter("pre").__next__().text()
    assert "ANCHOR" not in code and "amplitude = TROT_HIP_AMPLITUDE * progress" in code
    assert "class=" not in code and any(
        "class" in s.attrs for s in policy.iter("span")
    )  # Pygments tokens


def test_colophon_lists_every_shown_region(dom):
    colophon = next(
        s for s in dom.iter("section") if "colophon" in s.attrs.get("class", "")
    )
    text = colophon.text()
    for key in ("walk.py#config", "walk.py#policy", "walk.py#amplitude"):
        assert key in text
    assert text.count("sha256:") == 3


def test_tables_log_run_command_and_exercises(built, dom, page):
    root, _ = built
    tables = {t.attrs["class"].split()[-1]: t for t in dom.iter("table")}
    assert set(tables) >= {
        "table-baselines",
        "table-seeds",
        "table-observation",
        "table-wallclock",
    }
    assert "not yet measured" in tables["table-wallclock"].text()
    run = fixture_run(root)
    aggregates = {
        name: run["final"] if name == "learned" else run["baselines"][name]
        for name in ("random", "stand", "trot", "learned")
    }  # the documented order
    rows = [
        [c.text().strip() for c in tr.iter() if c.tag in ("th", "td")]
        for tr in tables["table-baselines"].iter("tr")
    ]
    for row, (name, agg) in zip(rows[1:], aggregates.items(), strict=True):
        d = agg["forward_distance"]
        assert row[0] == name
        mean, sd = format_kind(kinds.METRES, d["mean"]), f"{d['sd']:.3f} m"
        # no-break spaces but one: the cell may wrap before its spread, nowhere else
        assert row[1].replace("\xa0", " ") == f"{mean} ± {sd}", name
        assert row[1].count(" ") == 1 and row[1].index(" ") == row[1].index("±") - 1
        assert row[3] == f"{agg['stays_up']}\xa0of\xa0{agg['episodes']}", name
        assert row[4] == format_kind(kinds.RETURN, agg["episode_return"]["mean"]), name
    poster = next(el for el in dom.iter("svg") if el.attrs.get("id") == "baselines-svg")
    rows_svg = {
        g.attrs["data-policy"]: g
        for g in poster.iter("g")
        if "bar-row" in g.attrs.get("class", "")
    }
    for name, agg in aggregates.items():
        dots = [c for c in rows_svg[name].iter("circle")]
        assert len(dots) == agg["episodes"], name  # one dot per held-out start
        assert (
            sum("fell" in c.attrs["class"] for c in dots)
            == agg["episodes"] - agg["stays_up"]
        )
        assert (
            f"stays up {agg['stays_up']} of {agg['episodes']}" in rows_svg[name].text()
        )
    assert "torso_velocity" in tables["table-observation"].text()
    log = next(p for p in dom.iter("pre") if "log-text" in p.attrs.get("class", ""))
    assert log.text() == (root / ARTIFACTS / "train.log").read_text()
    assert "python tests/fixtures/make_fixture_artifacts.py" in page
    ex = next(s for s in dom.iter("section") if s.attrs.get("id") == "exercise-ex1")
    radios = [i for i in ex.iter("input") if i.attrs.get("type") == "radio"]
    assert len(radios) == 3


def test_headings_are_in_order(dom):
    levels = [int(el.tag[1]) for el in dom.iter() if re.fullmatch(r"h[1-6]", el.tag)]
    assert levels[0] == 1 and levels.count(1) == 1
    assert all(b <= a + 1 for a, b in zip(levels, levels[1:])), levels


def test_internal_links_resolve_from_file_urls(built):
    """Every relative href/src points at a file in the site (never a bare directory)."""
    _, site = built
    for html_file in site.rglob("*.html"):
        dom = parse_html(html_file.read_text(encoding="utf-8"))
        for el in dom.iter():
            for attr in ("href", "src"):
                url = el.attrs.get(attr)
                if (
                    not url
                    or url.startswith("#")
                    or urlparse(url).scheme in ("http", "https", "mailto")
                ):
                    continue
                assert not urlparse(url).scheme, url
                target = (html_file.parent / urlparse(url).path).resolve()
                assert target.is_file(), f"{html_file.relative_to(site)}: {attr}={url}"


def test_nothing_is_fetched_from_elsewhere(built):
    _, site = built
    for html_file in site.rglob("*.html"):
        dom = parse_html(html_file.read_text(encoding="utf-8"))
        for el in (
            list(dom.iter("link")) + list(dom.iter("script")) + list(dom.iter("img"))
        ):
            for attr in ("href", "src"):
                assert not urlparse(el.attrs.get(attr) or "").scheme, el.attrs
    css = (site / "assets" / "style.css").read_text()
    assert "@import" not in css and "url(http" not in css
    assert "prefers-color-scheme: dark" in css and ".highlight .k" in css


def test_every_page_links_our_own_favicon(built):
    """A small SVG of our own, linked relative to each page: no data: URL, and no
    /favicon.ico 404 over http."""
    import xml.etree.ElementTree as ET

    _, site = built
    icon = site / "assets" / "favicon.svg"
    svg = ET.fromstring(icon.read_bytes())
    assert svg.tag == "{http://www.w3.org/2000/svg}svg" and svg.get("viewBox")
    assert not [
        v for el in svg.iter() for k, v in el.attrib.items() if k.endswith("href")
    ]  # self-contained
    for html_file in site.rglob("*.html"):
        icons = [
            el
            for el in parse_html(html_file.read_text(encoding="utf-8")).iter("link")
            if el.attrs.get("rel") == "icon"
        ]
        assert len(icons) == 1, html_file
        assert icons[0].attrs.get("type") == "image/svg+xml"
        assert (
            html_file.parent / icons[0].attrs["href"]
        ).resolve() == icon.resolve(), html_file


def test_notebook_is_valid_nbformat_json_and_colab_links_it(built, dom):
    _, site = built
    nb = json.loads((site / "ch0_fixture" / "ch0_fixture.ipynb").read_text())
    assert nb["nbformat"] == 4 and nb["nbformat_minor"] >= 5
    ids = [c["id"] for c in nb["cells"]]
    assert len(set(ids)) == len(ids)
    sources = ["".join(c["source"]) for c in nb["cells"]]
    assert any(
        "git clone --depth 1 https://github.com/zero2robot/zero2robot.git" in s
        for s in sources
    )
    assert any(s == "!python tests/fixtures/make_fixture_artifacts.py" for s in sources)
    travels = (
        f"from seed {shown('run.hero.seed')} it travels\n"
        f"{shown('run.hero.summary.forward_distance')}."
    )
    assert any(travels in s for s in sources)  # values resolved, as on the page
    assert not any("{{" in s for s in sources)
    colab = next(a for a in dom.iter("a") if a.text().strip() == "Open in Colab")
    assert colab.attrs["href"] == (
        "https://colab.research.google.com/github/zero2robot/zero2robot/blob/gh-pages/"
        "ch0_fixture/ch0_fixture.ipynb"
    )


def test_colab_says_soon_without_a_repository(tmp_path, warm_cache):
    root = copy_course(tmp_path / "course", warm_cache)
    edit(
        root / "course.yaml",
        "repository: github.com/zero2robot/zero2robot",
        "repository: null",
    )
    diags = write.build(root, tmp_path / "site", strict=True)
    assert not diags.failed(True), diags.report()
    html = (tmp_path / "site" / "ch0_fixture" / "index.html").read_text()
    assert "Open in Colab: soon" in html and "colab.research.google.com" not in html
    assert not (tmp_path / "site" / "ch0_fixture" / "ch0_fixture.ipynb").exists()


def test_a_directives_headings_sit_one_level_under_its_own_section(
    tmp_path, warm_cache
):
    """The exercises and the colophon under a `##` that follows a `###` elsewhere are
    `h3`: one under the nearest heading above, not under the deepest one so far."""
    root = copy_course(tmp_path / "course", warm_cache)
    md = root / CHAPTER / "chapter.md"
    edit(md, "## Pushed and loaded", "## Pushed and loaded\n\n### Loaded")
    diags = write.build(root, tmp_path / "site", strict=True)
    assert not diags.failed(True), diags.report()
    dom = parse_html((tmp_path / "site" / "ch0_fixture" / "index.html").read_text())
    ids = {"exercise-ex1-title", "colophon-heading", "loaded"}
    levels = {h.attrs["id"]: h.tag for h in dom.iter() if h.attrs.get("id") in ids}
    assert levels == {
        "loaded": "h3",
        "exercise-ex1-title": "h3",
        "colophon-heading": "h3",
    }


def test_a_failed_build_leaves_the_previous_site_intact(tmp_path, warm_cache):
    root = copy_course(tmp_path / "course", warm_cache)
    site = tmp_path / "site"
    assert not write.build(root, site, strict=False).failed()
    before = {
        p.relative_to(site): p.read_bytes() for p in site.rglob("*") if p.is_file()
    }
    edit(root / CHAPTER / "chapter.md", "::: log", "::: logg")
    line = line_of(root / CHAPTER / "chapter.md", "::: logg")
    result = run_cli("build", "--root", str(root), "--site-dir", str(site))
    assert result.returncode != 0 and (
        "chapters/ch0_fixture/chapter.md",
        line,
        "error",
        "directive-unknown",
    ) in diagnostics(result.stderr), result.stderr
    after = {
        p.relative_to(site): p.read_bytes() for p in site.rglob("*") if p.is_file()
    }
    assert after == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "course",
        "site",
    ]  # no temp folders left behind


def test_rebuild_replaces_the_site_as_a_whole(tmp_path, warm_cache):
    root = copy_course(tmp_path / "course", warm_cache)
    site = tmp_path / "site"
    assert not write.build(root, site, strict=False).failed()
    (site / "stale.html").write_text("left over")
    assert not write.build(root, site, strict=False).failed()
    assert (
        not (site / "stale.html").exists()
        and (site / "ch0_fixture" / "index.html").is_file()
    )


def test_refuses_to_replace_a_folder_it_did_not_make(tmp_path, warm_cache):
    root = copy_course(tmp_path / "course", warm_cache)
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "thesis.tex").write_text("do not delete")
    diags = write.build(root, precious, strict=False)
    assert [d.code for d in diags.errors()] == ["site-dir"]
    assert (precious / "thesis.tex").read_text() == "do not delete"


def test_check_writes_nothing(tmp_path):
    root = copy_course(tmp_path / "course")
    before = sorted(p.relative_to(root) for p in root.rglob("*"))
    result = run_cli("check", "--root", str(root), "--strict")
    assert result.returncode == 0, result.stderr
    assert (
        sorted(p.relative_to(root) for p in root.rglob("*")) == before
    )  # no site/, no .cache/


def test_a_no_change_rebuild_draws_nothing(tmp_path, monkeypatch):
    import build_site.curve
    import build_site.hero
    import build_site.page
    import build_site.posters
    from build_site.chapter_figures import ChapterFigure

    root = copy_course(tmp_path / "course")
    assert not write.build(root, tmp_path / "site", strict=True).failed(True)
    # the four posters, the chapter's own (the robustness grid), the front page's card
    assert len(list((root / ".cache" / "figures").glob("*.svg"))) == 6

    def no_drawing(*args, **kwargs):
        raise AssertionError("a poster was drawn although nothing changed")

    call = ChapterFigure.call  # a chapter's figure module is run afresh each build
    monkeypatch.setattr(
        ChapterFigure,
        "call",
        lambda fig, hook, *a: no_drawing() if hook == "svg" else call(fig, hook, *a),
    )

    for module, name in (
        (build_site.curve, "curve_svg"),
        (build_site.hero, "hero_svg"),
        (build_site.hero, "thumbnail_svg"),
        (build_site.posters, "baselines_svg"),
        (build_site.posters, "gait_svg"),
        (build_site.page, "pygments_highlight"),
    ):
        monkeypatch.setattr(module, name, no_drawing)
    assert not write.build(root, tmp_path / "site", strict=True).failed(True)
    first = int(fixture_curve(root)[0]["step"])
    edit(root / ARTIFACTS / "training_curve.csv", f"\n{first},", f"\n{first - 1},")
    reseal(root)
    with pytest.raises(AssertionError, match="a poster was drawn"):
        write.build(
            root, tmp_path / "site", strict=True
        )  # a changed input is a new key: drawn again


def test_cli_build_default_verb_and_strict(tmp_path, warm_cache):
    root = copy_course(tmp_path / "course", warm_cache)
    result = run_cli("--root", str(root), "--strict")
    assert result.returncode == 0, result.stderr
    assert (root / "site" / "ch0_fixture" / "index.html").is_file()


# -- the reader's way: outline, permalinks, the front page, previous and next ----------


def test_outline_lists_every_section_with_its_subsections(built):
    for name in ("ch0_fixture", "ch1_fixture"):
        dom = parse_html((built[1] / name / "index.html").read_text(encoding="utf-8"))
        article = next(dom.iter("article"))
        headings = [
            h
            for h in article.iter()
            if h.tag in ("h2", "h3")
            and not any(
                a.attrs.get("class") in ("exercises", "colophon") or a.tag == "section"
                for a in h.ancestors()
            )
        ]
        outline = next(n for n in dom.iter("nav") if n.attrs.get("class") == "outline")
        links = [a.attrs["href"] for a in outline.iter("a")]
        assert links == [f"#{h.attrs['id']}" for h in headings], name
    nested = next(li for li in outline.iter("li") if list(li.iter("ol")))
    assert [a.attrs["href"] for a in nested.iter("a")] == [
        "#where-it-went",
        "#how-far-that-is",
    ]


def test_every_heading_has_a_permalink_to_its_own_id(built):
    for name in ("ch0_fixture", "ch1_fixture"):
        dom = parse_html((built[1] / name / "index.html").read_text(encoding="utf-8"))
        headings = [h for h in dom.iter() if h.tag in ("h2", "h3", "h4")]
        assert len(headings) >= 4
        for h in headings:
            links = [a for a in h.iter("a") if a.attrs.get("class") == "permalink"]
            assert [a.attrs["href"] for a in links] == [f"#{h.attrs['id']}"], h.text()
    # the code panels keep their own anchors, and the colophon links them
    page = (built[1] / "ch0_fixture" / "index.html").read_text(encoding="utf-8")
    assert 'id="code-walk-py-config"' in page and 'href="#code-walk-py-config"' in page


def test_front_page_has_the_description_and_a_card_per_chapter(built):
    root, site = built
    dom = parse_html((site / "index.html").read_text(encoding="utf-8"))
    assert (
        "small enough for the tests"
        in next(
            p for p in dom.iter("p") if p.attrs.get("class") == "course-description"
        ).text()
    )
    cards = [li for li in dom.iter("li") if li.attrs.get("class") == "chapter-card"]
    run = fixture_run(root)
    expected = [
        (
            "ch0_fixture",
            "0",
            "The Fixture Trots",
            shown("reference_run.final.forward_distance.mean"),
        ),
        (
            "ch1_fixture",
            "1",
            "The Fixture Looks Back",
            format_kind(kinds.STEPS, run["total_steps"]),
        ),
    ]
    assert len(cards) == len(expected)
    ids = re.findall(
        r'\bid="([^"]+)"', (site / "index.html").read_text(encoding="utf-8")
    )
    assert len(ids) == len(set(ids)), "two cards showing one run keep their ids unique"
    for card, (name, number, title, headline) in zip(cards, expected):
        link = next(a for a in card.iter("a"))
        assert link.attrs["href"] == f"{name}/index.html" and link.text() == title
        assert (
            next(
                s for s in card.iter("span") if s.attrs.get("class") == "chapter-number"
            ).text()
            == number
        )
        assert next(
            p for p in card.iter("p") if p.attrs.get("class") == "card-summary"
        ).text()
        svg = next(card.iter("svg"))
        assert svg.attrs["id"] == f"hero-thumb-card-{name}" and list(svg.iter("line"))
        # a thumbnail, not a sliver of the strip, and its ground ends inside it
        _, _, width, height = map(float, svg.attrs["viewbox"].split())
        assert width / height < 3, svg.attrs["viewbox"]
        xs = [float(ln.attrs[a]) for ln in svg.iter("line") for a in ("x1", "x2")]
        assert 0 <= min(xs) and max(xs) <= width, (min(xs), max(xs), width)
        value = next(s for s in card.iter("span") if s.attrs.get("class") == "value")
        assert value.text() == headline


def test_each_chapter_links_the_previous_the_next_and_the_front_page(built):
    def chapter_nav(name):
        dom = parse_html((built[1] / name / "index.html").read_text(encoding="utf-8"))
        nav = next(n for n in dom.iter("nav") if n.attrs.get("class") == "chapter-nav")
        return {a.attrs.get("rel", "front"): a.attrs["href"] for a in nav.iter("a")}

    assert chapter_nav("ch0_fixture") == {
        "front": "../index.html",
        "next": "../ch1_fixture/index.html",
    }
    assert chapter_nav("ch1_fixture") == {
        "prev": "../ch0_fixture/index.html",
        "front": "../index.html",
    }


def test_code_colours_read_on_their_panel_in_both_schemes():
    from build_site.code_style import _COLOR, MIN_CONTRAST, SCHEMES, _rules, contrast

    for style, background, towards in SCHEMES:
        colours = [
            m[1]
            for line in _rules(style, background, towards)
            for m in _COLOR.finditer(line)
        ]
        assert colours and all(
            contrast(c, background) >= MIN_CONTRAST for c in colours
        ), style
