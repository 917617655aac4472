"""markdown-it-py set up for this course: raw HTML off, tables on, and three additions.

- A **block directive** is a line of its own that starts with `:::`
  (`::: code walk.py#update`, `::: figure hero`): the name, then space-separated
  arguments. It becomes a `directive` token that the page fills in (page.py); it may
  interrupt a paragraph, so a directive is never silently read as text.
- Every heading ends with a **permalink** to its id (the ids scan() gives headings).
- An **inline value** is `{{ dotted.path }}` in running text, not inside code spans or
  code blocks (those are never parsed for it). It becomes a `value` token. `\\{{` writes
  a literal brace.

`scan` walks the parsed tokens once to collect directives and values with their source
lines, and to refuse what a page must not carry: links with a scheme other than
http(s)/mailto (`javascript:` above all), images without alt text, and headings out of
order.
"""

from __future__ import annotations

import re
import urllib.parse
from dataclasses import dataclass
from html import escape
from pathlib import Path

from markdown_it import MarkdownIt
from markdown_it.token import Token

from common.diagnostics import Diagnostics

SAFE_SCHEMES = ("http", "https", "mailto")
_SCHEME = re.compile(r"^([a-z][a-z0-9+.-]*):")


@dataclass
class Directive:
    name: str
    args: list[str]
    line: int
    token: Token


@dataclass
class ValueRef:
    path: str
    line: int
    token: Token


@dataclass
class Scan:
    directives: list[Directive]
    values: list[ValueRef]
    headings: list[tuple[int, int]]
    """(level, line) of each heading, in order."""


def _directive_rule(state, start: int, end: int, silent: bool) -> bool:
    pos = state.bMarks[start] + state.tShift[start]
    if state.sCount[start] - state.blkIndent >= 4:
        return False
    line = state.src[pos : state.eMarks[start]]
    if not line.startswith(":::"):
        return False
    if silent:
        return True
    token = state.push("directive", "", 0)
    token.info = line[3:].strip()
    token.map = [start, start + 1]
    token.block = True
    state.line = start + 1
    return True


def _value_rule(state, silent: bool) -> bool:
    src, pos = state.src, state.pos
    if not src.startswith("{{", pos):
        return False
    end = src.find("}}", pos + 2)
    if end < 0 or "\n" in src[pos:end]:
        return False
    if not silent:
        token = state.push("value", "", 0)
        token.content = src[pos + 2 : end].strip()
        token.meta = {"offset": pos}
    state.pos = end + 2
    return True


def make_markdown(highlight) -> MarkdownIt:
    """The course's parser; `highlight(code, lang) -> html` renders fenced code
    (Pygments)."""
    md = MarkdownIt(
        "commonmark",
        {
            "html": False,
            "linkify": False,
            "typographer": False,
            "highlight": lambda code, lang, attrs: highlight(code, lang),
        },
    )
    md.enable("table")
    md.validateLink = (
        lambda url: True
    )  # every link is checked in scan(), which reports refusals
    md.block.ruler.before(
        "paragraph",
        "directive",
        _directive_rule,
        {"alt": ["paragraph", "reference", "blockquote", "list"]},
    )
    md.inline.ruler.before("escape", "value", _value_rule)
    md.add_render_rule(
        "directive",
        lambda self, tokens, idx, options, env: tokens[idx].meta.get("html", ""),
    )
    md.add_render_rule(
        "value",
        lambda self, tokens, idx, options, env: tokens[idx].meta.get("html", ""),
    )
    md.add_render_rule("heading_close", _heading_close)
    md.add_render_rule("code_inline", _code_inline)
    return md


SHORT_CODE = 32
"""Characters: inline code up to this long never breaks across lines (a flag such as
`--resume` would otherwise split at its hyphens); longer code, a path, may break rather
than widen a phone's page."""


def _code_inline(self, tokens, idx, options, env) -> str:
    text = tokens[idx].content
    whole = ' class="whole"' if len(text) <= SHORT_CODE else ""
    return f"<code{whole}>{escape(text)}</code>"


def permalink_html(anchor: str) -> str:
    """The link a heading ends with, to its own id (style.css shows it on hover)."""
    return (
        f'<a class="permalink" href="#{escape(anchor, quote=True)}" '
        f'aria-label="Link to this section">#</a>'
    )


def _heading_close(self, tokens, idx, options, env) -> str:
    """`</h2>`, preceded by the heading's permalink when scan() gave it an id."""
    opened = tokens[idx - 2] if idx >= 2 else None
    is_open = opened is not None and opened.type == "heading_open"
    anchor = opened.attrGet("id") if is_open else None
    return (permalink_html(str(anchor)) if anchor else "") + f"</{tokens[idx].tag}>\n"


def _scheme(url: str) -> str | None:
    """The URL's scheme as a browser would read it (controls and whitespace ignored), or
    None."""
    raw = urllib.parse.unquote(url)
    raw = "".join(c for c in raw if ord(c) > 0x20 and c != "\x7f").lower()
    m = _SCHEME.match(raw)
    return m[1] if m else None


def _slug(text: str) -> str:
    s = re.sub(r"[^\w\s-]", "", text.lower()).strip()
    return re.sub(r"[\s_]+", "-", s) or "section"


def scan(
    tokens: list[Token],
    path: Path,
    first_line: int,
    diags: Diagnostics,
    used_ids: set[str],
) -> Scan:
    """Collect directives and values (with lines) and check links, images and
    headings."""
    found = Scan([], [], [])
    for i, tok in enumerate(tokens):
        line = first_line + (tok.map[0] if tok.map else 0)
        if tok.type == "directive":
            name, *args = tok.info.split() or [""]
            found.directives.append(Directive(name, args, line, tok))
        elif tok.type == "heading_open":
            found.headings.append((int(tok.tag[1]), line))
            title = tokens[i + 1].content if i + 1 < len(tokens) else ""
            slug, k = _slug(re.sub(r"\{\{.*?\}\}", "", title)), 2
            base = slug
            while slug in used_ids:
                slug, k = f"{base}-{k}", k + 1
            used_ids.add(slug)
            tok.attrSet("id", slug)
        elif tok.type == "inline":
            for child in tok.children or []:
                _check_inline(
                    child,
                    path,
                    line + tok.content.count("\n", 0, _offset(tok.content, child)),
                    diags,
                    found,
                )
    return found


def _offset(content: str, tok: Token) -> int:
    """Where in its paragraph an inline token came from, as near as can be told (for its
    line)."""
    if "offset" in (tok.meta or {}):
        return tok.meta["offset"]
    url = str(tok.attrGet("href") or tok.attrGet("src") or "")
    for needle in (url, urllib.parse.unquote(url)):
        at = content.find(needle) if needle else -1
        if at >= 0:
            return at
    return 0


def _check_inline(
    tok: Token, path: Path, line: int, diags: Diagnostics, found: Scan
) -> None:
    if tok.type == "value":
        found.values.append(ValueRef(tok.content, line, tok))
    elif tok.type in ("link_open", "image"):
        attr = "href" if tok.type == "link_open" else "src"
        url = str(tok.attrGet(attr) or "")
        scheme = _scheme(url)
        if scheme is not None and scheme not in SAFE_SCHEMES:
            diags.error(
                path,
                line,
                "unsafe-link",
                f"{scheme}: links are refused ({url[:60]!r}); link to "
                f"http(s), mailto or a relative path",
            )
            tok.attrSet(attr, "#")
        if (
            tok.type == "image"
            and not "".join(c.content for c in tok.children or []).strip()
        ):
            diags.warning(
                path,
                line,
                "alt-missing",
                f"image {url!r} has no alt text: write ![what it shows]({url})",
            )


def check_headings(
    headings: list[tuple[int, int]], path: Path, diags: Diagnostics, top: int = 2
) -> None:
    """Section headings start at `top` (the page title is the h1) and never skip a
    level."""
    previous = top - 1
    for level, line in headings:
        if level < top:
            diags.warning(
                path,
                line,
                "heading-order",
                f"h{level} in the body: the chapter title is the page's "
                f"only h1, so sections start at {'#' * top}",
            )
        elif level > previous + 1:
            diags.warning(
                path,
                line,
                "heading-order",
                f"h{level} follows h{previous}: headings must not skip a level",
            )
        previous = max(level, top - 1)


def value_html(text: str, path: str) -> str:
    return (
        f'<span class="value" title="{escape(path, quote=True)}">{escape(text)}</span>'
    )
