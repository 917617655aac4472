"""Small helpers every poster shares: number formatting for coordinates, and the `<svg>`
shell.

Each poster is inline SVG with `role="img"`, a `<title>` and a `<desc>` (named by
`aria-labelledby`), a viewBox and no fixed size, so it scales with the page and a screen
reader announces what it shows. Colours are CSS classes styled by style.css (light and
dark), with presentation attributes as the fallback.
"""

from __future__ import annotations

import re
from html import escape

READABLE_PX = 11.0
"""The smallest text a poster may render, in CSS px."""
SMALLEST_TEXT = 11.0
"""The smallest font size, in SVG units, the posters' styles give their text."""


def n(v: float) -> str:
    """A coordinate with at most 2 decimals and no trailing zeros: small files, stable
    text."""
    s = f"{v:.2f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def attrs(**kw) -> str:
    """`key="value"` pairs, escaped; underscores in keys become dashes; None values are
    skipped."""
    return " ".join(
        f'{k.rstrip("_").replace("_", "-")}="{escape(str(v), quote=True)}"'
        for k, v in kw.items()
        if v is not None
    )


def shell(
    poster_id: str,
    width: float,
    height: float,
    title: str,
    desc: str,
    body: str,
    data: dict | None = None,
    smallest_text: float | None = SMALLEST_TEXT,
    widest: float | None = None,
) -> str:
    """The `<svg>` element around a poster's drawing, with its accessible title and
    description. `smallest_text`: the poster's smallest font size in SVG units; the
    poster never renders narrower than makes that READABLE_PX, so on a narrow screen it
    keeps its size and its figure scrolls sideways instead (None: a picture without
    text, which may shrink to any box). `widest`: at most this many CSS px per SVG
    unit, for a poster laid out for a phone."""
    sizes = []
    if smallest_text is not None:
        sizes.append(f"min-width:{n(narrowest_px(width, smallest_text))}px")
    if widest:
        sizes.append(f"max-width:{n(width * widest)}px")
    style = f'style="{";".join(sizes)}" ' if sizes else ""
    data_attrs = " ".join(
        f'data-{k}="{escape(str(v), quote=True)}"' for k, v in (data or {}).items()
    )
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" id="{poster_id}" class="poster-svg" '
        f'viewBox="0 0 {n(width)} {n(height)}" role="img" '
        f"{style}"
        f'aria-labelledby="{poster_id}-title '
        f'{poster_id}-desc"{" " + data_attrs if data_attrs else ""}>'
        f'<title id="{poster_id}-title">{escape(title)}</title>'
        f'<desc id="{poster_id}-desc">{escape(desc)}</desc>\n{body}</svg>'
    )


def narrowest_px(width: float, smallest_text: float = SMALLEST_TEXT) -> float:
    """The narrowest a poster `width` SVG units wide may render, in CSS px, for its
    smallest text (`smallest_text` SVG units) to read at READABLE_PX."""
    return width * READABLE_PX / smallest_text


NARROW = "-narrow"
"""The id suffix of a poster's drawing for a narrow column."""


def wide_or_narrow(wide: str, narrow: str, wide_from_px: float) -> str:
    """Two drawings of one poster, of which the page shows one: `wide` where their box
    (the element around them, made a CSS size container) is at least `wide_from_px`
    CSS px wide, `narrow` (laid out again for a phone's column, its ids ending in
    NARROW) below that.
    A CSS container query inside each SVG picks, so it works with JS off; the one not
    shown is `display: none`, which screen readers skip too."""
    wide_id = re.search(r'\bid="([^"]+)"', wide)[1]
    narrow = suffix_ids(narrow, NARROW)
    # the box the two share is the container, whatever page they are on; min-/max-width,
    # not `width < …`: inside inline SVG a `<` would open a tag
    box = f":has(> #{wide_id}){{container-type:inline-size}}"
    rule = "@container ({}-width: {}px){{#{}{{display:none}}}}"
    hide_wide = rule.format("max", n(wide_from_px - 0.01), wide_id)
    hide_narrow = rule.format("min", n(wide_from_px), wide_id + NARROW)
    return (
        _inside(wide, f"<style>{box}{hide_wide}</style>")
        + "\n"
        + _inside(narrow, f"<style>{hide_narrow}</style>")
    )


def _inside(svg: str, style: str) -> str:
    """`style` as the first child of the `<svg>` element: the ids it names follow
    suffix_ids, as everything inside the poster does."""
    head = svg.index(">") + 1
    return svg[:head] + style + svg[head:]


def suffix_ids(svg: str, suffix: str) -> str:
    """The SVG with every id it defines, and every reference to one, ending in `suffix`.

    For a poster shown twice on a page (ids must stay unique): `id="x"`, `#x` in `href`
    and `url(#x)`, and the names in `aria-labelledby` all follow. The suffix must be
    letters, digits, `_` and `-`: a poster's own <style> selects by `#id`, where a `.`
    would start a class name and void the rule (the drawing loses its strokes)."""
    if not re.fullmatch(r"[A-Za-z0-9_-]+", suffix):
        raise ValueError(f"id suffix {suffix!r} must be letters, digits, _ and -")
    ids = set(re.findall(r'\bid="([^"]+)"', svg))

    def rename(m: re.Match) -> str:
        return m[1] + (m[2] + suffix if m[2] in ids else m[2])

    svg = re.sub(r'(\bid="|#)([\w.:-]+)', rename, svg)

    def labels(m: re.Match) -> str:
        names = (t + suffix if t in ids else t for t in m[1].split())
        return f'aria-labelledby="{" ".join(names)}"'

    return re.sub(r'aria-labelledby="([^"]+)"', labels, svg)
