"""Helpers for the site-builder tests (no tests here): copies of the fixture course,
running the builder in-process or as a subprocess, parsing its diagnostics and its HTML,
and the fixture's own numbers (which tests/fixtures/make_fixture_artifacts.py rewrites
whenever the env changes, so the tests read them from its files instead of restating
them)."""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import yaml

from build_site.derived import KINDS
from build_site.hero import PHONE_W, PHONE_WIDEST
from build_site.svg import NARROW
from build_site.values import format_at, parse_path

REPO_ROOT = Path(__file__).resolve().parents[1]
FIXTURE = REPO_ROOT / "tests" / "fixtures" / "course"
CHAPTER = "chapters/ch0_fixture"
ARTIFACTS = "policies/ch0_fixture"

_DIAG = re.compile(
    r"^(?P<path>[^\s:][^:]*):(?P<line>\d+): "
    r"(?P<severity>error|warning)\[(?P<code>[\w-]+)\]: ",
    re.M,
)


LINKS = ("common", f"{CHAPTER}/robustness_page.py")
"""The fixture's links into the repo: the shared code, and chapter 2.5's own figure
module, which the fixture chapter shows too."""
COPIED_LINKS = (f"{CHAPTER}/robustness_page.py",)
"""Links a copy of the course gets as files: the builder runs a figure module only
from inside the course, and a copy in a temp folder is a course of its own."""


def copy_course(dest: Path, warm_cache: Path | None = None) -> Path:
    """A private copy of the fixture course at `dest` (its LINKS pointing at the
    repo's files, or copies of them: COPIED_LINKS)."""
    shutil.copytree(
        FIXTURE,
        dest,
        symlinks=True,
        ignore=shutil.ignore_patterns(".cache", "site", "__pycache__"),
    )
    for rel in LINKS:
        link = dest / rel
        link.unlink()
        target = (FIXTURE / rel).resolve()
        if rel in COPIED_LINKS:
            shutil.copyfile(target, link)
        else:
            link.symlink_to(target, target_is_directory=target.is_dir())
    if warm_cache is not None and warm_cache.is_dir():
        shutil.copytree(warm_cache, dest / ".cache" / "figures")
    return dest


def report_lines(root: Path) -> list[str]:
    """What `check` reports for a course, a line each."""
    from build_site import write

    return write.check(root).report().splitlines()


def fixture_meta(root: Path = FIXTURE) -> dict:
    """The fixture chapter's meta.yaml: the reference run's numbers, the seeds, the
    claims."""
    return yaml.safe_load((root / CHAPTER / "meta.yaml").read_text(encoding="utf-8"))


def fixture_run(root: Path = FIXTURE) -> dict:
    return json.loads((root / ARTIFACTS / "run.json").read_text(encoding="utf-8"))


def fixture_rollout(root: Path = FIXTURE) -> dict:
    return json.loads(
        (root / ARTIFACTS / "hero_rollout.json").read_text(encoding="utf-8")
    )


def fixture_curve(root: Path = FIXTURE) -> list[dict[str, str]]:
    """The training curve's rows, as the CSV's text."""
    with open(
        root / ARTIFACTS / "training_curve.csv", newline="", encoding="utf-8"
    ) as f:
        return list(csv.DictReader(f))


def reseal(root: Path) -> None:
    """Record the artifacts' current sha256 in run.json, as a run that wrote them would:
    an edited artifact then reads as a whole set, not a mixed one (artifacts-mixed)."""
    import hashlib

    folder = root / ARTIFACTS
    run = fixture_run(root)
    for name in run["artifact_sha256"]:
        run["artifact_sha256"][name] = hashlib.sha256(
            (folder / name).read_bytes()
        ).hexdigest()
    for snap in run["snapshots"]:
        for key in ("onnx", "rollout"):
            snap["sha256"][key] = hashlib.sha256(
                (folder / snap[key]).read_bytes()
            ).hexdigest()
    (folder / "run.json").write_text(json.dumps(run, indent=2) + "\n", encoding="utf-8")


def fixture_namespace(root: Path = FIXTURE) -> dict:
    """The values the fixture's pages may name, read straight from its run records (not
    through the builder): `reference_run` is run.json's headline, `seeds` its seed
    records."""
    run = fixture_run(root)
    folder = root / ARTIFACTS
    seeds = [
        json.loads((folder / rel).read_text(encoding="utf-8"))
        for rel in fixture_meta(root)["seed_runs"]
    ]
    return {
        "run": run,
        "reference_run": {
            k: run[k]
            for k in (
                "total_steps",
                "emergence_step",
                "final",
                "hero",
                "baselines",
            )
        },
        "seeds": [{"seed": s["seed"], "final": s["final"]} for s in seeds],
    }


def meta_value(path: str, root: Path = FIXTURE):
    """The value at a path (`seeds[1].final.forward_distance.mean`) in the fixture's
    records."""
    value = fixture_namespace(root)
    for name, index in re.findall(r"([A-Za-z_]\w*)|\[(\d+)\]", path):
        value = value[name] if name else value[int(index)]
    return value


def shown(path: str, root: Path = FIXTURE) -> str:
    """What the page should show for `{{ path }}`: the records' number, formatted by
    the kind its format declares."""
    return format_at(KINDS, parse_path(path), meta_value(path, root))


def run_cli(
    *args: str, cwd: Path = REPO_ROOT, timeout: float = 120
) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT)}
    return subprocess.run(
        [sys.executable, "-m", "build_site", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def diagnostics(text: str) -> list[tuple[str, int, str, str]]:
    """(path, line, severity, code) of every diagnostic line in the builder's output."""
    return [
        (m["path"], int(m["line"]), m["severity"], m["code"])
        for m in _DIAG.finditer(text)
    ]


def edit(path: Path, old: str, new: str, count: int = 1) -> None:
    """Replace `old` by `new` in a text file, insisting that `old` is there."""
    text = path.read_text(encoding="utf-8")
    assert old in text, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new, count), encoding="utf-8")


def line_of(path: Path, needle: str) -> int:
    """1-based number of the first line of `path` containing `needle`."""
    for i, line in enumerate(path.read_text(encoding="utf-8").split("\n"), start=1):
        if needle in line:
            return i
    raise AssertionError(f"{needle!r} not in {path}")


class Element:
    def __init__(self, tag: str, attrs: dict, parent: Element | None):
        self.tag, self.attrs, self.parent = tag, attrs, parent
        self.nodes: list[Element | str] = []
        """Child elements and text, in document order."""

    def text(self) -> str:
        return "".join(c if isinstance(c, str) else c.text() for c in self.nodes)

    def iter(self, tag: str | None = None):
        for c in self.nodes:
            if isinstance(c, str):
                continue
            if tag is None or c.tag == tag:
                yield c
            yield from c.iter(tag)

    def ancestors(self):
        p = self.parent
        while p is not None:
            yield p
            p = p.parent


_VOID = {
    "area",
    "base",
    "br",
    "col",
    "embed",
    "hr",
    "img",
    "input",
    "link",
    "meta",
    "source",
    "track",
    "wbr",
}


class _TreeBuilder(HTMLParser):
    """A small DOM from html.parser: enough to find elements, their attributes and
    text."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.root = Element("#document", {}, None)
        self.cur = self.root

    def handle_starttag(self, tag, attrs):
        el = Element(tag, dict(attrs), self.cur)
        self.cur.nodes.append(el)
        if tag not in _VOID:
            self.cur = el

    def handle_startendtag(self, tag, attrs):
        self.cur.nodes.append(Element(tag, dict(attrs), self.cur))

    def handle_endtag(self, tag):
        node = self.cur
        while node is not None and node.tag != tag:
            node = node.parent
        if node is not None and node.parent is not None:
            self.cur = node.parent

    def handle_data(self, data):
        self.cur.nodes.append(data)


def parse_html(text: str) -> Element:
    builder = _TreeBuilder()
    builder.feed(text)
    builder.close()
    return builder.root


def phone_filmstrip_problems(dom: Element) -> list[str]:
    """What is wrong with a page's filmstrip drawn for a phone (`hero-svg-narrow`): it
    must be hero.PHONE_W units wide and never rendered narrower (its 11-unit text
    reads at 11 px) nor over PHONE_WIDEST px a unit (in a laptop's column without JS
    it would blow up); a cell per moment of the wide drawing, in order, each inside
    the drawing with its body inside it (_cell_problems); the wide drawing's readout;
    and no id the player would find (the geoms', or any without the narrow suffix)."""
    svgs = {el.attrs.get("id"): el for el in dom.iter("svg")}
    wide, narrow = svgs.get("hero-svg"), svgs.get("hero-svg" + NARROW)
    if wide is None or narrow is None:
        return [f"no wide and narrow filmstrip among {sorted(k for k in svgs if k)}"]
    out = []
    box = [float(v) for v in narrow.attrs["viewbox"].split()]
    style = f"min-width:{PHONE_W:g}px;max-width:{PHONE_W * PHONE_WIDEST:g}px"
    if box[2] != PHONE_W or narrow.attrs.get("style") != style:
        out.append(f"viewBox {box}, style {narrow.attrs.get('style')!r}, not {style!r}")
    cells = [e for e in narrow.iter("g") if "hero-moment" in e.attrs.get("class", "")]
    frames = [c.attrs["data-frame"] for c in cells]
    if frames != wide.attrs["data-frames"].split(","):
        out.append(
            f"cells for frames {frames}, the wide drawing's are "
            f"{wide.attrs['data-frames']}"
        )
    for cell in cells:
        out += _cell_problems(cell, box[3])
    said = {e.attrs.get("id"): e.text() for s in (wide, narrow) for e in s.iter("text")}
    if said.get("hero-distance") != said.get("hero-distance" + NARROW):
        out.append(
            f"readouts {said.get('hero-distance')!r} and "
            f"{said.get('hero-distance' + NARROW)!r}"
        )
    ids = [e.attrs["id"] for e in narrow.iter() if e.attrs.get("id")]
    out += [f"id {i}" for i in ids if i.startswith("hero-geom") or NARROW not in i]
    return out


def _cell_problems(cell: Element, height: float) -> list[str]:
    """What is wrong with one cell of the phone's filmstrip, in a drawing `height`
    units tall: the cell must start inside the drawing and end inside PHONE_W, and
    each geom of its body lie inside it, across and under its time (a line's ends
    padded by half its stroke, a circle by its radius). The cell's width is read from
    its time, which is centred over it."""
    where = f"cell {cell.attrs['data-frame']}"
    x, y = map(
        float,
        re.fullmatch(
            r"translate\(([-\d.]+) ([-\d.]+)\)", cell.attrs["transform"]
        ).groups(),
    )
    label = next(t for t in cell.iter("text") if "frame-label" in t.attrs["class"])
    width = 2 * float(label.attrs["x"])
    if x < 0 or x + width > PHONE_W + 0.01 or y < 0 or y >= height:
        return [f"{where} at ({x}, {y}), {width} wide"]
    out = []
    for g in cell.iter():
        if "geom" not in g.attrs.get("class", "").split():
            continue
        if g.tag == "line":
            pad = float(g.attrs["stroke-width"]) / 2
            xs = [float(g.attrs["x1"]), float(g.attrs["x2"])]
            ys = [float(g.attrs["y1"]), float(g.attrs["y2"])]
        else:
            pad = float(g.attrs["r"])
            xs, ys = [float(g.attrs["cx"])], [float(g.attrs["cy"])]
        left, right, top = min(xs) - pad, max(xs) + pad, min(ys) - pad
        if left < -0.01 or right > width + 0.01 or top < -0.01:
            out.append(
                f"{where}: {g.attrs['class']} spans x {left:.1f} to {right:.1f}, "
                f"top {top:.1f} under its time, in a {width:.1f}-wide cell"
            )
    return out
