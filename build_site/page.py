"""One chapter page: its markdown parsed, every directive and value resolved, then
rendered.

Directives are resolved in two passes: code panels first (so the colophon knows every
shown region), then everything else. Each handler reports its own problems and returns
the HTML that replaces the directive line; a page with errors is still rendered as far
as it goes, so every error in it is found, but the writer will not write it.
"""

from __future__ import annotations

import difflib
import posixpath
import re
import textwrap
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from jinja2 import Environment
from markupsafe import Markup
from pygments import highlight as pygments_highlight
from pygments.formatters import HtmlFormatter
from pygments.lexers import TextLexer, get_lexer_by_name, get_lexer_for_filename
from pygments.util import ClassNotFound

from common.diagnostics import Diagnostics
from common.envs import robot_for_spec
from common.formats import kinds

from . import chapter_figures, player
from .chapter_figures import ChapterFigure, Measured
from .course import Chapter, Course
from .figures import FIGURES, FigureCache, poster
from .markdown import Directive, Scan, check_headings, make_markdown, scan, value_html
from .regions import Region, check_lock, parse_regions, read_lock
from .sources import read_text
from .svg import suffix_ids
from .tables import TABLES, TableUnavailable, make_table
from .values import (
    ValueUnformatted,
    ValueUnknown,
    format_at,
    format_kind,
    parse_path,
    resolve,
)

_FORMATTER = HtmlFormatter(nowrap=True)


_LEXERS = {
    ".py": "python",
    ".yaml": "yaml",
    ".yml": "yaml",
    ".toml": "toml",
    ".json": "json",
    ".xml": "xml",
    ".js": "javascript",
    ".sh": "bash",
    ".md": "markdown",
    ".csv": "text",
    ".txt": "text",
}
"""File suffix -> Pygments lexer name; other files ask Pygments to guess from the
name."""


def highlight(code: str, lexer_name: str, cache: FigureCache | None) -> Markup:
    """Pygments HTML (CSS classes, no inline styles) for `code`, from the cache when it
    can."""

    def draw() -> str:
        try:
            lexer = get_lexer_by_name(lexer_name)
        except ClassNotFound:
            lexer = TextLexer()
        return (
            '<pre class="highlight" '
            f'tabindex="0"><code>{pygments_highlight(code, lexer, _FORMATTER)}'
            f"</code></pre>"
        )

    if cache is None:
        return Markup(draw())
    name = (
        "code-" + re.sub(r"[^\w-]", "_", lexer_name)[:40]
    )  # a fence's language is author text
    return Markup(
        cache.get(
            name,
            [code.encode("utf-8"), lexer_name.encode("utf-8")],
            draw,
            suffix=".html",
        )
    )


def lexer_for(path: Path) -> str:
    if path.suffix in _LEXERS:
        return _LEXERS[path.suffix]
    try:
        return get_lexer_for_filename(path.name).aliases[0]
    except (ClassNotFound, IndexError):
        return "text"


def code_anchor(key: str) -> str:
    """The id of a code panel: `walk.py#update` -> `code-walk-py-update`."""
    return "code-" + key.replace("#", "-").replace("/", "-").replace(".", "-")


@dataclass
class PageResult:
    html: str
    uses_player: bool
    assets: dict[str, bytes]
    """Files the page needs in site/assets/ (path relative to it -> bytes): live-play
    data."""


@dataclass
class _Page:
    course: Course
    chapter: Chapter
    diags: Diagnostics
    jinja: Environment
    figures: FigureCache
    asset_prefix: str
    shown: dict[str, tuple[Region, Path, int]] = field(default_factory=dict)
    introduced: dict[str, set[str]] = field(default_factory=dict)
    """Chapter name -> the regions its page shows as its own (_introduced)."""
    files: dict[Path, dict[str, Region] | None] = field(default_factory=dict)
    poster_count: dict[str, int] = field(default_factory=dict)
    ids: set[str] = field(default_factory=set)
    uses_player: bool = False
    assets: dict[str, bytes] = field(default_factory=dict)

    def __post_init__(self):
        self.md = make_markdown(
            lambda code, lang: str(highlight(code, lang or "text", self.figures))
        )
        self.macros = self.jinja.get_template("directives.html").module


def render_chapter(
    course: Course,
    ch: Chapter,
    diags: Diagnostics,
    jinja: Environment,
    figures: FigureCache,
    colab_url: str | None,
    notebook_name: str | None,
) -> PageResult:
    page = _Page(course, ch, diags, jinja, figures, "../assets/")
    tokens = page.md.parse(ch.body, {})
    found = scan(tokens, ch.md_path, ch.body_line, diags, page.ids)
    check_headings(found.headings, ch.md_path, diags)
    _resolve_values(page, found, ch.md_path)
    for first in (True, False):  # code panels first: the colophon lists what they show
        for d in found.directives:
            kind = DIRECTIVES.get(d.name)
            if (kind is not None and kind.first) == first:
                d.token.meta["html"] = _directive(page, d, found) or ""
    if ch.lock_path is not None:
        check_lock(
            page.shown,
            read_lock(ch.lock_path, ch.lock_text, diags),
            ch.lock_path,
            diags,
        )
    body = page.md.renderer.render(tokens, page.md.options, {})
    at = course.chapters.index(ch)
    html = jinja.get_template("chapter.html").render(
        course=course,
        chapter=ch,
        front=ch.front,
        body=Markup(body),
        asset_prefix=page.asset_prefix,
        home="../index.html",
        colab_url=colab_url,
        notebook_name=notebook_name,
        uses_player=page.uses_player,
        outline=outline(page, tokens),
        previous=course.chapters[at - 1] if at > 0 else None,
        next=course.chapters[at + 1] if at + 1 < len(course.chapters) else None,
    )
    return PageResult(html, page.uses_player, page.assets)


def shown_regions(
    course: Course, ch: Chapter, diags: Diagnostics, jinja: Environment
) -> list[Region]:
    """The regions a chapter's page shows, for `lock` (values, figures and the rest not
    resolved)."""
    page = _Page(course, ch, diags, jinja, None, "")
    for d in scan(
        page.md.parse(ch.body, {}), ch.md_path, ch.body_line, diags, set()
    ).directives:
        if d.name == "code":
            _code(page, d)
    return [region for region, _, _ in page.shown.values()]


@dataclass
class Section:
    """One entry of the page's "on this page" outline."""

    id: str
    html: Markup
    """The heading's text as the page shows it (values formatted), without links."""
    subsections: list[Section] = field(default_factory=list)


def outline(page: _Page, tokens: list) -> list[Section]:
    """The chapter's sections from its headings: each h2, with the h3s under it."""
    out: list[Section] = []
    for i, tok in enumerate(tokens):
        if tok.type != "heading_open" or tok.tag not in ("h2", "h3"):
            continue
        inline = page.md.renderer.renderInline(
            tokens[i + 1].children or [], page.md.options, {}
        )
        entry = Section(tok.attrGet("id"), Markup(re.sub(r"</?a\b[^>]*>", "", inline)))
        if tok.tag == "h3" and out:
            out[-1].subsections.append(entry)
        else:
            out.append(entry)
    return out


# -- values ----------------------------------------------------------------------------


def _value_text(
    page: _Page, path_text: str, file: Path, line: int, kind: str | None = None
) -> str | None:
    """A value path's formatted text, or None after reporting why it has none."""
    parts = parse_path(path_text)
    if parts is None:
        page.diags.error(
            file,
            line,
            "value-unknown",
            f"{{{{ {path_text} }}}} is not a value path (names joined by "
            f"dots, [n] for a list item: reference_run.final.forward_distance)",
        )
        return None
    if not page.chapter.namespace:
        # meta.yaml or the artifacts could not be read; that is reported already
        return None
    try:
        value = resolve(page.chapter.namespace, parts)
    except ValueUnknown as e:
        page.diags.error(file, line, "value-unknown", f"{{{{ {path_text} }}}}: {e}")
        return None
    if value is None:
        page.diags.warning(
            file,
            line,
            "value-null",
            f"{{{{ {path_text} }}}} is null in the data; the page says 'none'",
        )
        return "none"
    try:
        if kind:
            return format_kind(kind, value)
        return format_at(page.chapter.kinds, parts, value)
    except ValueUnformatted as e:
        page.diags.error(file, line, "value-unformatted", f"{{{{ {path_text} }}}}: {e}")
        return None


def _resolve_values(page: _Page, found: Scan, file: Path) -> None:
    for ref in found.values:
        text = _value_text(page, ref.path, file, ref.line)
        ref.token.meta["html"] = value_html(text if text is not None else "?", ref.path)


def _fragment(
    page: _Page, text: str, file: Path, line: int, inline: bool = False
) -> Markup:
    """Markdown from a data file (exercises.yaml): values resolved, no directives
    allowed."""
    tokens = page.md.parseInline(text, {}) if inline else page.md.parse(text, {})
    found = scan(tokens, file, line, page.diags, page.ids)
    for d in found.directives:
        page.diags.error(
            file,
            d.line,
            "directive-unknown",
            f"`::: {d.name}` cannot be used here, only in chapter.md",
        )
    _resolve_values(page, found, file)
    return Markup(page.md.renderer.render(tokens, page.md.options, {}))


# -- directives ------------------------------------------------------------------------


def _directive(page: _Page, d: Directive, found: Scan) -> str | None:
    """One directive's HTML, by its row in DIRECTIVES (None once a problem is told)."""
    ch, md = page.chapter, page.chapter.md_path
    kind = DIRECTIVES.get(d.name)
    if kind is None:
        page.diags.error(
            md,
            d.line,
            "directive-unknown",
            f"unknown directive `::: {d.name}`; "
            f"the directives are {', '.join(DIRECTIVES)}",
        )
        return None
    if not kind.takes_args and d.args:
        page.diags.error(
            md, d.line, "directive-args", f"`::: {d.name}` takes no arguments"
        )
        return None
    if kind.needs_artifacts and (ch.artifacts is None or ch.mjcf is None):
        return None  # the artifacts' problems are reported already
    # one level under the section the directive sits in: the nearest heading above it
    above = [
        lvl for lvl, line in sorted(found.headings, key=lambda h: h[1]) if line < d.line
    ]
    level = min(6, (above[-1] if above else 1) + 1)
    return kind.render(page, d, level)


REUSE_OPTION = "same-as="
"""`::: code walk.py#update same-as=ch2.2_sac/sac.py#update`: the panel's region must
be, byte for byte, that region of another chapter of the course."""


def _code(page: _Page, d: Directive) -> str | None:
    ch, diags, md = page.chapter, page.diags, page.chapter.md_path
    options = d.args[1:]
    if not 1 <= len(d.args) <= 2 or any(
        not o.startswith(REUSE_OPTION) for o in options
    ):
        diags.error(
            md,
            d.line,
            "directive-args",
            "write `::: code <file>#<region>` (or `::: code <file>` for all of it), "
            f"optionally followed by `{REUSE_OPTION}<chapter>/<file>#<region>`",
        )
        return None
    found = _region(page, ch, d.args[0], d)
    if found is None:
        return None
    key, region, path = found
    # shown, and so pinned, even when its same-as fails below: that error is the
    # one to fix, not an orphan pin in regions.lock
    page.shown.setdefault(key, (region, md, d.line))
    same_as = None
    if options:
        same_as = _same_as(page, region, options[0].removeprefix(REUSE_OPTION), d)
        if same_as is None:
            return None
    named = "#" in key
    first, last = (
        (region.first_line + 1, region.last_line - 1)
        if named
        else (1, region.last_line)
    )
    code = highlight(textwrap.dedent(region.text), lexer_for(path), page.figures)
    return page.macros.code_panel(
        key=key,
        short=region.short,
        sha256=region.sha256,
        first=first,
        last=last,
        anchor=code_anchor(key),
        code=code,
        same_as=same_as,
    )


def _region(
    page: _Page, ch: Chapter, target: str, d: Directive
) -> tuple[str, Region, Path] | None:
    """`file#region` (or a whole `file`) of chapter `ch`: its key, the region and the
    file's path; None after reporting why it cannot be shown."""
    diags, md = page.diags, page.chapter.md_path
    file, _, name = target.partition("#")
    rel = Path(file)
    path = (ch.folder / rel).resolve()
    if rel.is_absolute() or not path.is_relative_to(ch.folder.resolve()):
        diags.error(
            md,
            d.line,
            "path-escapes",
            f"{file} is outside the chapter folder; code panels show files "
            f"of {diags.rel(ch.folder)}/ only",
        )
        return None
    if not path.is_file():
        diags.error(
            md,
            d.line,
            "file-missing",
            f"{file} is a folder of {diags.rel(ch.folder)}/, not a file"
            if path.is_dir()
            else f"{file} does not exist in {diags.rel(ch.folder)}/",
        )
        return None
    if path not in page.files:
        text = read_text(path, diags)
        page.files[path] = (
            parse_regions(text, path, rel.as_posix(), diags)
            if text is not None
            else None
        )
    regions = page.files[path]
    if regions is None:
        return None
    key = _key(target)
    region = regions.get(key)
    if region is None:
        names = sorted(k.partition("#")[2] for k in regions if "#" in k)
        diags.error(
            md,
            d.line,
            "region-missing",
            f"{file} has no region {name!r} (it has: "
            f"{', '.join(names) or 'none'}); mark it with `# ANCHOR: {name}` ... `# "
            f"ANCHOR_END: {name}`",
        )
        return None
    return key, region, path


def _key(target: str) -> str:
    """A panel's region key, as its file's regions are keyed: `walk.py#update`, or
    `walk.py` for a whole file."""
    file, _, name = target.partition("#")
    return f"{Path(file).as_posix()}#{name}" if name else Path(file).as_posix()


def _same_as(page: _Page, region: Region, source: str, d: Directive) -> dict | None:
    """The chapter and region `source` (`<chapter>/<file>#<region>`) names, checked to
    hold exactly `region`'s text; what the panel says about it, or None after
    reporting (with the diff, when the two differ)."""
    diags, md = page.diags, page.chapter.md_path
    name, _, target = source.partition("/")
    chapters = {c.name: c for c in page.course.chapters}
    file, _, region_name = target.partition("#")
    if (
        name not in chapters
        or name == page.chapter.name
        or not region_name  # a region by name: never the whole file
        or posixpath.normpath(file) != file  # one spelling, the one its anchor has
    ):
        others = ", ".join(c for c in chapters if c != page.chapter.name) or "none"
        diags.error(
            md,
            d.line,
            "reuse-source",
            f"{REUSE_OPTION}{source} must name another chapter of the course and a "
            f"region of one of its files, as <chapter>/<file>#<region> (chapters: "
            f"{others})",
        )
        return None
    found = _region(page, chapters[name], target, d)
    if found is None:
        return None
    _, original, _ = found
    if original.text != region.text:
        diff = difflib.unified_diff(
            original.text.split("\n"),
            region.text.split("\n"),
            f"{name}/{target}",
            region.key,
            lineterm="",
        )
        diags.error(
            md,
            d.line,
            "reuse-differs",
            f"{region.key} says it is {name}/{target}, but the two differ:\n"
            + "\n".join(diff),
        )
        return None
    source_chapter = chapters[name]
    if target not in _introduced(page, source_chapter):
        diags.error(
            md,
            d.line,
            "reuse-source",
            f"{REUSE_OPTION}{source}: {name}'s page shows no panel of its own for "
            f"{target} (a `::: code {target}` without {REUSE_OPTION}), so this panel "
            "would link to nothing: name the chapter that introduces it",
        )
        return None
    return {
        "chapter": source_chapter.number or source_chapter.title,
        "key": target,
        "href": f"../{name}/index.html#{code_anchor(target)}",
    }


def _introduced(page: _Page, ch: Chapter) -> set[str]:
    """The regions `ch`'s page shows as its own (`::: code file#region` without
    same-as): the panels a same-as may link to. Read from its directives alone; its
    problems are its own page's to report."""
    if ch.name not in page.introduced:
        tokens = page.md.parse(ch.body, {})
        found = scan(
            tokens, ch.md_path, ch.body_line, Diagnostics(page.diags.root), set()
        )
        page.introduced[ch.name] = {
            _key(d.args[0])
            for d in found.directives
            if d.name == "code" and len(d.args) == 1
        }
    return page.introduced[ch.name]


def _unique_ids(page: _Page, name: str, svg: str) -> str:
    """The poster's SVG, its ids suffixed when the page already shows it (ids must stay
    unique)."""
    page.poster_count[name] = count = page.poster_count.get(name, 0) + 1
    return svg if count == 1 else suffix_ids(svg, f"-{count}")


def _figure(page: _Page, d: Directive) -> str | None:
    md, own = page.chapter.md_path, page.chapter.figures
    names = (*FIGURES, *own)
    if d.args and d.args[0] not in names and not page.chapter.figures_complete:
        return None  # it may be the figure of a module that is reported already
    if not d.args or d.args[0] not in names:
        page.diags.error(
            md,
            d.line,
            "directive-args",
            f"write `::: figure <name> [caption]` with a name among "
            f"{', '.join(names)}; "
            f"got {' '.join(d.args) or 'nothing'}",
        )
        return None
    name = d.args[0]
    if name in own:
        svg = _own_poster(page, own[name], d)
    else:
        svg = _poster(page, name, d.line)
    if svg is None:
        return None
    caption = (
        _fragment(page, " ".join(d.args[1:]), md, d.line, inline=True)
        if len(d.args) > 1
        else None
    )
    return page.macros.poster(name=name, svg=Markup(svg), caption=caption)


def _poster(page: _Page, name: str, line: int) -> str | None:
    ch = page.chapter
    try:
        return _unique_ids(
            page, name, poster(name, ch.artifacts, ch.mjcf, page.figures)
        )
    except (ValueError, KeyError, IndexError, TypeError) as e:
        page.diags.error(
            ch.md_path,
            line,
            "artifact-malformed",
            f"cannot draw the {name} poster: {e}",
        )
        return None


def _table(page: _Page, d: Directive) -> str | None:
    md = page.chapter.md_path
    own = {n: f for n, f in page.chapter.figures.items() if f.has_table}
    names = (*TABLES, *own)
    if d.args and d.args[0] not in names and not page.chapter.figures_complete:
        return None  # it may be the table of a module that is reported already
    if len(d.args) != 1 or d.args[0] not in names:
        page.diags.error(
            md,
            d.line,
            "directive-args",
            f"write `::: table <name>` with a name among "
            f"{', '.join(names)}; "
            f"got {' '.join(d.args) or 'nothing'}",
        )
        return None
    if d.args[0] in own:
        fig = own[d.args[0]]
        measured = _measured(page, fig, d)
        if measured is None:
            return None
        table = chapter_figures.table(fig, measured, page.diags, _during(page, d))
        return page.macros.data_table(table=table, name=fig.name) if table else None
    try:
        table = make_table(d.args[0], page.chapter)
    except TableUnavailable as e:
        page.diags.error(
            md, d.line, "directive-args", f"cannot make the {d.args[0]} table: {e}"
        )
        return None
    return page.macros.data_table(table=table, name=d.args[0])


def _own_poster(page: _Page, fig: ChapterFigure, d: Directive) -> str | None:
    """The SVG of one of the chapter's own figures (chapter_figures.py)."""
    measured = _measured(page, fig, d)
    if measured is None:
        return None
    svg = chapter_figures.poster(
        fig, measured, page.figures, page.diags, _during(page, d)
    )
    return _unique_ids(page, fig.name, svg) if svg is not None else None


def _measured(page: _Page, fig: ChapterFigure, d: Directive) -> Measured | None:
    """The own figure's file in the artifacts folder, read, or None after saying why
    there is none."""
    ch = page.chapter
    path = ch.artifacts.path(fig.file)
    if fig.name not in ch.measured and not path.is_file():
        page.diags.error(
            ch.md_path,
            d.line,
            "artifact-missing",
            f"`::: {d.name} {fig.name}` needs {page.diags.rel(path)}: "
            f"make it with `python {page.diags.rel(fig.path.parent)}/{fig.make}`",
        )
    return ch.measured.get(fig.name)  # one there but unusable is reported already


def _during(page: _Page, d: Directive) -> str:
    """Where a figure module was called from, for its error."""
    where = f"{page.diags.rel(page.chapter.md_path)}:{d.line}"
    return f"for `::: {d.name} {d.args[0]}` at {where}"


def _exercises(page: _Page, d: Directive, level: int) -> str | None:
    ch = page.chapter
    if ch.exercises_path is None:
        page.diags.error(
            ch.md_path,
            d.line,
            "file-missing",
            f"`::: exercises` needs "
            f"{page.diags.rel(ch.folder)}/exercises/exercises.yaml",
        )
        return None
    if ch.exercises is None:
        return None
    items = []
    for ex in ch.exercises:
        file = ch.exercises_path
        if isinstance(ex.minutes, str):
            minutes = _value_text(
                page, ex.minutes, file, ex.lines["minutes"], kind=kinds.MINUTES
            )
        else:
            minutes = format_kind(kinds.MINUTES, ex.minutes)
        items.append(
            {
                "id": ex.id,
                "title": ex.title,
                "command": ex.command,
                "check": ex.check,
                "minutes": minutes,
                "question": _fragment(page, ex.question, file, ex.lines["question"]),
                "choices": [
                    _fragment(page, c, file, ex.lines["choices"], inline=True)
                    for c in ex.choices
                ],
                "answer": _fragment(page, ex.answer, file, ex.lines["answer"]),
            }
        )
    return page.macros.exercises(items=items, level=level)


def _colophon(page: _Page, d: Directive, level: int) -> str:
    ch = page.chapter
    regions = [
        {"key": key, "sha256": r.sha256, "short": r.short, "anchor": code_anchor(key)}
        for key, (r, _, _) in page.shown.items()
    ]
    run = ch.artifacts.run if ch.artifacts else None
    return page.macros.colophon(
        regions=regions,
        run=run,
        level=level,
        run_path=page.diags.rel(ch.artifacts.path("run.json"))
        if ch.artifacts
        else None,
    )


def _player(page: _Page, d: Directive, level: int) -> str | None:
    ch = page.chapter
    hero = _poster(page, "hero", d.line)
    if hero is None:  # its error names what the artifacts lack
        return None
    # a gait poster only where the robot's row asks for a gait strip
    with_gait = robot_for_spec(ch.artifacts.spec).page.live.gait
    gait = _poster(page, "gait-phases", d.line) if with_gait else ""
    if gait is None:
        return None
    a = ch.artifacts
    context = {
        "hero_svg": Markup(hero),
        "gait_svg": Markup(gait),
        "rollout": a.rollout,
        "spec": a.spec,
        "chapter": ch.name,
        "asset_prefix": page.asset_prefix,
    }
    try:
        context.update(
            player.player_context(
                ch.folder,
                a.folder,
                a.rollout,
                a.spec,
                ch.mjcf,
                curve=a.curve,
                compare=ch.compare,
            )
        )
        page.assets.update(context.pop("player_assets"))
    except (
        ValueError
    ) as e:  # the player's PlayerDataError names the file it could not use
        path = Path(getattr(e, "path", a.folder))
        code = "artifact-malformed" if path.is_file() else "artifact-missing"
        page.diags.error(path, 1, code, getattr(e, "message", str(e)))
        return None
    page.uses_player = True
    return page.jinja.get_template("player.html").render(**context)


def _log(page: _Page, d: Directive, level: int) -> str:
    a = page.chapter.artifacts
    return page.macros.log(a.log, page.diags.rel(a.path("train.log")))


def _run_command(page: _Page, d: Directive, level: int) -> str:
    return page.macros.run_command(page.chapter.artifacts.run["command"])


@dataclass(frozen=True)
class DirectiveKind:
    """How one `::: name` directive is rendered, and what it needs first."""

    render: Callable[[_Page, Directive, int], str | None]
    """(page, directive, heading level for headings it writes) -> HTML, or None."""
    takes_args: bool = False
    needs_artifacts: bool = True
    """Rendered only when the chapter's artifacts could be read."""
    first: bool = False
    """Rendered before every other kind (the colophon lists the code panels)."""


DIRECTIVES: dict[str, DirectiveKind] = {
    "code": DirectiveKind(
        lambda page, d, level: _code(page, d),
        takes_args=True,
        needs_artifacts=False,
        first=True,
    ),
    "figure": DirectiveKind(lambda page, d, level: _figure(page, d), takes_args=True),
    "table": DirectiveKind(lambda page, d, level: _table(page, d), takes_args=True),
    "log": DirectiveKind(_log),
    "exercises": DirectiveKind(_exercises, needs_artifacts=False),
    "colophon": DirectiveKind(_colophon, needs_artifacts=False),
    "player": DirectiveKind(_player),
    "run-command": DirectiveKind(_run_command),
}
"""Every block directive a chapter may use, by name: the one table the page reads."""
