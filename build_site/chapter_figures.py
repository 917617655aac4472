"""A chapter's own figures: a figure that only one chapter draws lives in that chapter's
folder, and the builder knows it only through the small interface below
(docs/authoring.md, "A figure of your own chapter"), so a new chapter's figure needs no
change here.

meta.yaml's `figures:` lists modules of the chapter folder. Each is one figure, drawn
from one file of a run folder, and defines (like an MkDocs hook module, by name):

    NAME    the figure's name: `::: figure NAME`, `::: table NAME`, and the values
            `NAME` (the reference run's file) and `seeds[i].NAME` (each seed run's)
    FILE    the file it is drawn from, in a run folder
    MAKE    the script in the chapter folder that writes FILE (the error for a missing
            FILE says to run it)
    KINDS   the kind of every number of its data, as a format's KINDS (common/formats/)
    load(path, text, diags, actor_sha256) -> data, or None when unusable
            FILE's text checked, every problem reported through `diags` at its line,
            and dated (a warning when it was made from files that changed since);
            `actor_sha256` is the record's hash of a seed run's actor, which stays out
            of git, None for the reference run
    svg(data) -> str        the poster, inline SVG
    table(data) -> Table    optional: a table of the same data (build_site/tables.py)

A module is run afresh on every build, so `serve` shows an edit at once; its source is
part of its poster's cache key, with FILE's bytes and the builder's own poster code. A
module that is missing, lacks a name, raises, exits, runs past its time limit or
tries to write a file (common/author_code.py) is one error, at the line to blame; one
linked from outside the course is never run.
"""

from __future__ import annotations

import ast
import importlib.util
import os
import re
import types
from dataclasses import dataclass
from pathlib import Path

from common.author_code import AuthorCodeFailed, run_author_code
from common.diagnostics import Diagnostics
from common.formats import kinds

from .derived import DERIVED
from .figures import FIGURES, FigureCache
from .sources import escapes, line_of, read_text
from .tables import TABLES, Table

CODE = "figure-module"
"""The diagnostic code of every problem a chapter's figure module has."""
CONSTANTS = {"NAME": str, "FILE": str, "MAKE": str, "KINDS": dict}
FUNCTIONS = ("load", "svg")
"""What a module must define, with the type of each constant (`table` is optional)."""
_NAME = re.compile(r"^[a-z][a-z0-9-]*$")
"""A figure's name is a directive argument, a value name's start and a cache file's."""
TAKEN = (*FIGURES, *TABLES, *DERIVED)
"""Names a chapter's figure may not have: the builder's own figures, tables and
values."""


@dataclass
class ChapterFigure:
    """One figure module, as it was run for this build."""

    path: Path
    source: bytes
    """The module's text as it was run: its poster's cache key covers it."""
    module: types.ModuleType
    shared_sources: list[bytes]
    """The text of every common/ module it imports, directly or through another: a
    change to the shared code a figure draws with redraws it too."""

    @property
    def name(self) -> str:
        return self.module.NAME

    @property
    def file(self) -> str:
        return self.module.FILE

    @property
    def make(self) -> str:
        return self.module.MAKE

    @property
    def kinds(self) -> dict:
        return self.module.KINDS

    @property
    def has_table(self) -> bool:
        return callable(getattr(self.module, "table", None))

    def call(self, hook: str, args: tuple, diags: Diagnostics, during: str, returns):
        """`hook(*args)` of the module, checked to return a `returns` (load may return
        None, after reporting why); None after reporting, at the module's line that
        raised, what went wrong."""
        fn = getattr(self.module, hook)
        defined = getattr(getattr(fn, "__code__", None), "co_firstlineno", 1)
        told = len(diags.items)
        try:
            out = run_author_code(self.path, fn, args, defined)
        except AuthorCodeFailed as e:
            diags.error(
                self.path,
                e.line,
                CODE,
                f"{hook}() of the {self.name} figure {e.message[:300]} ({during})",
            )
            return None
        if out is None and hook == "load" and len(diags.items) == told:
            diags.error(
                self.path,
                defined,
                CODE,
                f"load() of the {self.name} figure returned None without reporting "
                f"why through diags ({during})",
            )
            return None
        if not isinstance(out, returns):
            diags.error(
                self.path,
                defined,
                CODE,
                f"{hook}() of the {self.name} figure returned "
                f"{type(out).__name__}, not {returns.__name__} ({during})",
            )
            return None
        return out


@dataclass
class Measured:
    """A figure's file in one run folder, read and checked."""

    data: object
    """What load() returned: the values `NAME` / `seeds[i].NAME`, what svg() draws."""
    raw: bytes
    """The file's text, for the poster's cache key."""


def load_modules(
    folder: Path, meta: dict, meta_path: Path, diags: Diagnostics
) -> tuple[dict[str, ChapterFigure], bool]:
    """The figure modules meta.yaml's `figures` names (paths in the chapter `folder`,
    or another chapter's module beside it), by figure name, and whether every one
    could be used; each problem reported at its line."""
    paths = meta.get("figures")
    if paths is None:
        return {}, True
    line = line_of(meta, "figures")
    if not (isinstance(paths, list) and all(isinstance(p, str) for p in paths)):
        diags.error(
            meta_path,
            line,
            "schema",
            "figures must be a list of Python files in the chapter folder, each one "
            "figure of this chapter's own (docs/authoring.md)",
        )
        return {}, False
    out: dict[str, ChapterFigure] = {}
    for i, rel in enumerate(paths):
        where = line_of(paths, i, line)
        path = Path(os.path.normpath(folder / rel))
        # the folder's own modules, or another chapter's (../ch2.5_walk/x.py): a
        # figure drawn the same way for two chapters is one module, not a copy
        if (
            Path(rel).is_absolute()
            or not path.is_relative_to(folder.parent)
            or (not path.is_relative_to(folder) and path.suffix != ".py")
        ):
            diags.error(
                meta_path,
                where,
                "path-escapes",
                f"figures[{i}]: {rel} is neither in the chapter folder nor another "
                "chapter's figure module",
            )
            continue
        if not path.is_file():
            diags.error(
                meta_path,
                where,
                "file-missing",
                f"figures[{i}]: {rel} is a folder of {diags.rel(folder)}/, not a "
                "Python file"
                if path.is_dir()
                else f"figures[{i}]: {rel} does not exist in {diags.rel(folder)}/",
            )
            continue
        fig = _run_module(path, diags)
        if fig is None:
            continue
        if fig.name in out:
            diags.error(
                meta_path,
                where,
                CODE,
                f"figures[{i}]: {rel} is the {fig.name} figure too, as "
                f"{diags.rel(out[fig.name].path)} is: a figure's name is its own",
            )
            continue
        out[fig.name] = fig
    return out, len(out) == len(paths)


def _run_module(path: Path, diags: Diagnostics) -> ChapterFigure | None:
    """The module at `path`, run, with the hooks it must define; None after reporting
    why it cannot be used."""
    if escapes(diags.root, path):
        diags.error(
            path, 1, "path-escapes", f"links to {path.resolve()}, outside the course"
        )
        return None
    source = path.read_bytes()
    module = types.ModuleType(f"chapter_figure:{path.stem}")
    module.__file__ = str(path)
    try:
        code = compile(source, str(path), "exec")
    except SyntaxError as e:
        diags.error(path, e.lineno or 1, CODE, f"not Python: {e.msg}")
        return None
    try:
        run_author_code(path, exec, (code, module.__dict__))
    except AuthorCodeFailed as e:
        diags.error(path, e.line, CODE, f"running it {e.message[:300]}")
        return None
    wrong = [
        name
        for name, want in CONSTANTS.items()
        if not isinstance(getattr(module, name, None), want)
    ] + [name for name in FUNCTIONS if not callable(getattr(module, name, None))]
    if wrong:
        diags.error(
            path,
            1,
            CODE,
            f"a chapter's figure module defines {', '.join(CONSTANTS)}, "
            f"{', '.join(FUNCTIONS)} and optionally table; this one lacks or mistypes "
            f'{", ".join(wrong)} (docs/authoring.md, "A figure of your own chapter")',
        )
        return None
    if (problem := kinds_problem(module.KINDS, "KINDS")) is not None:
        line = _line_of_name(source, "KINDS")
        diags.error(path, line, CODE, problem)
        return None
    if not _NAME.match(module.NAME) or module.NAME in TAKEN:
        diags.error(
            path,
            1,
            CODE,
            f"NAME {module.NAME!r} must be lower-case letters, digits and dashes, and "
            f"none of the builder's own names ({', '.join(TAKEN)})",
        )
        return None
    return ChapterFigure(path, source, module, common_sources(source))


def common_sources(source: bytes) -> list[bytes]:
    """The text of each common/ module `source` imports, and of those they import in
    turn, in a fixed order (the builder's own code is in every cache key already)."""
    seen: dict[str, bytes] = {}
    todo = [(source, None)]
    while todo:
        text, package = todo.pop()
        for name in _imported(text, package):
            if name.split(".")[0] != "common" or name in seen:
                continue
            try:
                spec = importlib.util.find_spec(name)
            except ImportError:  # `from module import function`: no module of that name
                spec = None
            if spec is None or not (spec.origin or "").endswith(".py"):
                continue
            seen[name] = Path(spec.origin).read_bytes()
            is_package = spec.origin.endswith("__init__.py")
            todo.append((seen[name], name if is_package else name.rpartition(".")[0]))
    return [seen[name] for name in sorted(seen)]


def _imported(source: bytes, package: str | None) -> set[str]:
    """The absolute module names `source`, a module of `package`, imports (relative
    imports resolved; `from m import x` counts m and m.x, either may be a module),
    and every package above them."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module
            if node.level:
                if package is None:
                    continue
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*up, node.module] if node.module else up)
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
    parents = {
        ".".join(n.split(".")[:i]) for n in names for i in range(1, n.count(".") + 1)
    }
    return names | parents


def kinds_problem(decl, where: str) -> str | None:
    """Why `decl` is not a declaration of kinds as a format's KINDS is (a kind of
    common/formats/kinds.py, or its spread, at each leaf; a mapping by key; a list of
    one declaration for every item), or None."""
    if isinstance(decl, str):
        if decl in kinds.KINDS or decl.removeprefix(kinds.SPREAD) in kinds.KINDS:
            return None
        return (
            f"{where} is {decl[:40]!r}, which is no kind: use one of "
            f"common/formats/kinds.py's ({', '.join(kinds.KINDS)})"
        )
    if isinstance(decl, dict):
        for key, inner in decl.items():
            if not isinstance(key, str):
                return f"{where} has the key {key!r}: a key is a field's name"
            if (problem := kinds_problem(inner, f"{where}[{key!r}]")) is not None:
                return problem
        return None
    if isinstance(decl, list) and len(decl) == 1:
        return kinds_problem(decl[0], f"{where}[0]")
    return (
        f"{where} is {type(decl).__name__} {str(decl)[:40]}: a kind is a name of "
        "common/formats/kinds.py, a mapping of them, or a list of one"
    )


def _line_of_name(source: bytes, name: str) -> int:
    """The first line of the module that assigns `name` (1 when none does)."""
    for i, line in enumerate(source.decode("utf-8", "replace").splitlines(), 1):
        if line.lstrip().startswith(f"{name} ") or line.startswith(f"{name}="):
            return i
    return 1


def measure(
    fig: ChapterFigure,
    folder: Path,
    diags: Diagnostics,
    loaded: dict,
    actor_sha256: str | None = None,
) -> Measured | None:
    """`fig`'s file in the run folder `folder`, read and checked once per build
    (`loaded` is shared by a course's chapters); None where it is absent or unusable
    (reported)."""
    path = folder / fig.file
    key = (fig.path, fig.source, path)
    if key not in loaded:
        loaded[key] = None
        text = read_text(path, diags) if path.is_file() else None
        if text is not None:
            data = fig.call(
                "load",
                (path, text, diags, actor_sha256),
                diags,
                f"reading {diags.rel(path)}",
                object,
            )
            if data is not None:
                loaded[key] = Measured(data, text.encode("utf-8"))
    return loaded[key]


MAX_SVG_CHARS = 2_000_000
"""The largest poster a chapter's figure may draw: the course's are tens of
kilobytes; a page carries every poster inline."""
_UNSAFE = re.compile(
    r"<\s*(script|foreignObject|iframe|object|embed)\b|\son\w+\s*=|javascript:", re.I
)
"""What no poster carries: a script, embedded HTML, an event handler attribute."""


def svg_problem(svg: str) -> str | None:
    """Why `svg` is not a poster as the builder's own are (build_site/svg.py's shell:
    one <svg role="img"> element with its <title> and <desc>, nothing after it, no
    script), or None."""
    if len(svg) > MAX_SVG_CHARS:
        return f"returned {len(svg)} characters, more than a poster's {MAX_SVG_CHARS}"
    text = svg.strip()
    head = text[: text.find(">") + 1]
    if not (
        text.startswith("<svg")
        and text.endswith("</svg>")
        and text.count("<svg") == text.count("</svg>")
        and text.rfind("</svg>") == len(text) - len("</svg>")
        and 'role="img"' in head
        and "<title" in text
        and "<desc" in text
    ):
        return (
            'returned no poster: one <svg role="img"> element with a <title> and a '
            "<desc> (build_site/svg.py shell() makes one), and nothing after it"
        )
    if (m := _UNSAFE.search(text)) is not None:
        return (
            f"returned a poster with {m[0].strip()!r}: a poster draws, it runs nothing"
        )
    return None


class _Reported(Exception):
    """svg() failed and said so: nothing to cache."""


def poster(
    fig: ChapterFigure,
    measured: Measured,
    cache: FigureCache,
    diags: Diagnostics,
    during: str,
) -> str | None:
    """The figure's SVG, from the cache when neither its module nor its file changed."""

    def draw() -> str:
        svg = fig.call("svg", (measured.data,), diags, during, str)
        if svg is None:
            raise _Reported
        problem = svg_problem(svg)
        if problem is not None:
            line = getattr(
                getattr(fig.module.svg, "__code__", None), "co_firstlineno", 1
            )
            diags.error(
                fig.path,
                line,
                CODE,
                f"svg() of the {fig.name} figure {problem} ({during})",
            )
            raise _Reported
        return svg

    try:
        inputs = [fig.source, *fig.shared_sources, measured.raw]
        return cache.get(fig.name, inputs, draw)
    except _Reported:
        return None


def table(
    fig: ChapterFigure, measured: Measured, diags: Diagnostics, during: str
) -> Table | None:
    return fig.call("table", (measured.data,), diags, during, Table)
