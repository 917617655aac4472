"""Reading what authors write: UTF-8 text and YAML, with a line number for every
problem.

`read_text` refuses bytes that are not UTF-8 (naming the line of the first bad byte),
and normalises line endings to `\\n`. `load_yaml` returns plain dicts and lists that
remember where they came from (`LineDict.line_of(key)`, `LineList.line_of(i)`), so a
later check on a value can point at the line that holds it.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from common.diagnostics import Diagnostics
from common.input_limits import TooLarge, yaml_node


class LineDict(dict):
    """A YAML mapping that knows its own line and the line of each of its keys."""

    line: int = 1

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.key_lines: dict = {}

    def line_of(self, key) -> int:
        return self.key_lines.get(key, self.line)


class LineList(list):
    """A YAML sequence that knows its own line and the line of each item."""

    line: int = 1

    def __init__(self, *args):
        super().__init__(*args)
        self.item_lines: list[int] = []

    def line_of(self, index: int) -> int:
        return (
            self.item_lines[index] if 0 <= index < len(self.item_lines) else self.line
        )


def line_of(container, key, default: int = 1) -> int:
    """The line of `container[key]` when the container came from `load_yaml`, else
    `default`."""
    if isinstance(container, (LineDict, LineList)):
        return container.line_of(key)
    return default


class _LineLoader(yaml.SafeLoader):
    """SafeLoader whose mappings and sequences record line numbers and refuse duplicate
    keys."""

    def __init__(self, stream, offset: int):
        super().__init__(stream)
        self.offset = offset
        self.duplicates: list[tuple[int, object]] = []


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode) -> LineDict:
    loader.flatten_mapping(node)
    out = LineDict()
    out.line = node.start_mark.line + 1 + loader.offset
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        line = key_node.start_mark.line + 1 + loader.offset
        if key in out:
            loader.duplicates.append((line, key))
        out[key] = loader.construct_object(value_node, deep=True)
        out.key_lines[key] = line
    return out


def _construct_sequence(loader: _LineLoader, node: yaml.SequenceNode) -> LineList:
    out = LineList(loader.construct_object(child, deep=True) for child in node.value)
    out.line = node.start_mark.line + 1 + loader.offset
    out.item_lines = [child.start_mark.line + 1 + loader.offset for child in node.value]
    return out


_LineLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping
)
_LineLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence
)


def escapes(root: Path, path: Path) -> bool:
    """True when `path`, its links followed, lies outside the course at `root`: a path
    an author writes (or a link in the course) never makes the build read, and publish,
    a file from elsewhere on the machine."""
    return not path.resolve().is_relative_to(root.resolve())


def read_text(path: Path, diags: Diagnostics) -> str | None:
    """The file as text with `\\n` line endings, or None after an error: when it is
    not UTF-8, or when it (its links followed) lies outside the course at
    `diags.root`. Every file an author's path names is read through here, so that
    one rule says what an author's path may reach."""
    if escapes(diags.root, path):
        diags.error(
            path, 1, "path-escapes", f"links to {path.resolve()}, outside the course"
        )
        return None
    data = path.read_bytes()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        diags.error(
            path,
            line,
            "encoding",
            f"not UTF-8: byte 0x{data[e.start]:02x} at offset {e.start} cannot be "
            "decoded; "
            f"save the file as UTF-8",
        )
        return None
    if text.startswith("\ufeff"):
        text = text[1:]
    return text.replace("\r\n", "\n").replace("\r", "\n")


INVALID = object()
"""What `load_yaml` returns for text that is not YAML (after reporting it): unlike None,
which is what an empty or comment-only document parses to, and which no file here may
be."""


def load_yaml(
    text: str, path: Path, diags: Diagnostics, code: str = "yaml", line_offset: int = 0
):
    """Parse one YAML document; on a syntax error report `code` at its line and return
    INVALID. An empty document is None, for the caller to refuse with what it
    expected."""
    loader = _LineLoader(text, line_offset)
    try:
        node = yaml_node(loader, text)
        value = None if node is None else loader.construct_document(node)
    except TooLarge as e:
        diags.error(path, e.line + line_offset, code, f"YAML too large: {e}")
        return INVALID
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None) or getattr(e, "context_mark", None)
        line = (mark.line + 1 + line_offset) if mark is not None else 1 + line_offset
        problem = getattr(e, "problem", None) or str(e)
        context, where = getattr(e, "context", None), getattr(e, "context_mark", None)
        if context and where is not None:
            context += f" that starts on line {where.line + 1 + line_offset}"
        diags.error(
            path,
            line,
            code,
            f"invalid YAML: {problem}" + (f" ({context})" if context else ""),
        )
        return INVALID
    finally:
        loader.dispose()
    for line, key in loader.duplicates:
        diags.error(
            path,
            line,
            code,
            f"duplicate key {key!r}: YAML would silently keep only the last one",
        )
    return value


def check_types(
    data: dict,
    spec: dict,
    path: Path,
    diags: Diagnostics,
    code: str,
    where: str,
    line: int,
) -> bool:
    """Each key of `spec` in `data`, a value of its type(s); a bool is no number."""
    ok = True
    for key, kind in spec.items():
        if key not in data:
            diags.error(path, line, code, f"{where} lacks `{key}`")
            ok = False
        elif not isinstance(data[key], kind) or isinstance(data[key], bool):
            kinds = kind if isinstance(kind, tuple) else (kind,)
            names = " or ".join(t.__name__ for t in kinds)
            diags.error(
                path,
                line_of(data, key, line),
                code,
                f"{where}: `{key}` must be {names}, got {type(data[key]).__name__}",
            )
            ok = False
    return ok


def read_yaml(
    path: Path,
    diags: Diagnostics,
    shape: type,
    expected: str,
    fields: dict | None = None,
    text: str | None = None,
    code: str = "schema",
):
    """A YAML file read, parsed and checked in one step: its data, or None once told.

    The data must be a `shape` (dict or list; `expected` ends the error's "<file> must"
    sentence) and, for a mapping, carry `fields` (key -> type) at the top level. `text`
    is the file's text when the caller has read it already."""
    if text is None:
        text = read_text(path, diags)
    data = load_yaml(text, path, diags) if text is not None else INVALID
    if data is INVALID:
        return None
    if data is None:
        diags.error(path, 1, code, f"{path.name} is empty: it must {expected}")
        return None
    if not isinstance(data, shape):
        diags.error(path, 1, code, f"{path.name} must {expected}")
        return None
    if fields and not check_types(data, fields, path, diags, code, path.name, 1):
        return None
    return data
