"""The one size and depth limit for what an author writes as YAML or as a format string.

A YAML file is small text, but its aliases can make it expand without bound (a
"billion laughs": nine nested lists of ten aliases are 10^9 values), and a format
string's width (`{seed:>3000000000}`) asks for gigabytes. Both are refused before any
value is built, with the line that holds them: every YAML file the builder and the
sweeps read is composed through `yaml_node`, every template formatted through
`checked_format`.
"""

from __future__ import annotations

import string

import yaml

MAX_YAML_BYTES = 1_000_000
"""The largest YAML file read: the course's are a few kilobytes."""
MAX_YAML_VALUES = 100_000
"""The most values a YAML document may expand to, every alias counted each time it is
used."""
MAX_YAML_DEPTH = 50
"""The deepest nesting of lists and mappings."""
MAX_FORMAT_CHARS = 1_000
"""The longest text a format string may produce, and the widest field it may ask for."""


class TooLarge(ValueError):
    """Input over a limit; `line` (1-based, in the text) says where."""

    def __init__(self, line: int, message: str):
        super().__init__(message)
        self.line = line


def yaml_node(loader: yaml.SafeLoader, text: str) -> yaml.Node | None:
    """The loader's one document as a node graph, refused when too large, too deep or
    expanding to too many values (raises TooLarge; a syntax error is yaml's own)."""
    size = len(text.encode("utf-8"))
    if size > MAX_YAML_BYTES:
        raise TooLarge(
            1, f"the file is {size} bytes; a YAML file here is at most {MAX_YAML_BYTES}"
        )
    node = loader.get_single_node()
    if node is not None:
        _measure(node)
    return node


def _measure(root: yaml.Node) -> None:
    """Count the values `root` expands to and its depth, each alias'd node once per
    use (memoised, so the count itself stays cheap)."""
    expanded: dict[int, tuple[int, int]] = {}

    def visit(node: yaml.Node, depth: int) -> tuple[int, int]:
        if depth > MAX_YAML_DEPTH:
            raise TooLarge(
                node.start_mark.line + 1,
                f"nested deeper than {MAX_YAML_DEPTH} lists or mappings",
            )
        if id(node) in expanded:
            return expanded[id(node)]
        count, deepest = 1, 0
        if isinstance(node, yaml.SequenceNode):
            children = node.value
        elif isinstance(node, yaml.MappingNode):
            children = [n for pair in node.value for n in pair]
        else:
            children = []
        for child in children:
            n, d = visit(child, depth + 1)
            count, deepest = count + n, max(deepest, d + 1)
            if count > MAX_YAML_VALUES:
                raise TooLarge(
                    node.start_mark.line + 1,
                    f"expands to more than {MAX_YAML_VALUES} values (aliases "
                    "counted at each use): write the values out, fewer of them",
                )
        expanded[id(node)] = (count, deepest)
        return count, deepest

    visit(root, 0)


def checked_format(template: str, **fields) -> str:
    """`template.format(**fields)`, refused (TooLarge, line 1) when a field asks for a
    width or precision over MAX_FORMAT_CHARS or the result would be longer: only
    fields by name, no attribute or index lookups."""
    if len(template) > MAX_FORMAT_CHARS:
        raise TooLarge(1, f"longer than {MAX_FORMAT_CHARS} characters")
    for _, name, spec, _ in string.Formatter().parse(template):
        if name is None:
            continue
        if not name.isidentifier():
            raise TooLarge(1, f"{{{name}}} is not a plain field name")
        if "{" in (spec or ""):
            raise TooLarge(1, f"{{{name}:{spec}}} nests a field in its format")
        widths = [int(d) for d in _numbers(spec or "")]
        if any(w > MAX_FORMAT_CHARS for w in widths):
            raise TooLarge(
                1,
                f"{{{name}:{spec[:20]}}} asks for a width over {MAX_FORMAT_CHARS}",
            )
    text = template.format(**fields)
    if len(text) > MAX_FORMAT_CHARS:
        raise TooLarge(1, f"makes text longer than {MAX_FORMAT_CHARS} characters")
    return text


def _numbers(spec: str) -> list[str]:
    """The runs of digits in a format spec (its width and precision)."""
    out, digits = [], ""
    for c in spec + " ":
        if c.isdigit():
            digits += c
        elif digits:
            out.append(digits)
            digits = ""
    return out
