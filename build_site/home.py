"""The course's front page: its title and description, and one card per chapter.

A card shows the chapter's number, title and summary, a small picture (the chapter's
hero robot mid-stride, inline SVG, so it reads with JS off and follows dark mode), and
one measured headline: the value path the chapter names in its front matter (`headline:
{value, label}`), resolved and formatted by build_site/values.py like any number on a
page.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from jinja2 import Environment
from markupsafe import Markup

from common.diagnostics import Diagnostics

from .course import Chapter, Course
from .figures import FigureCache, poster
from .sources import line_of
from .svg import suffix_ids
from .values import ValueUnformatted, ValueUnknown, lookup_text


@dataclass
class Card:
    chapter: Chapter
    href: str
    picture: Markup | None
    headline: str | None
    """The headline's number as the value table formats it, or None."""
    headline_label: str | None
    headline_path: str | None


def _picture(ch: Chapter, figures: FigureCache, diags: Diagnostics) -> Markup | None:
    """The chapter's hero, drawn as a thumbnail (build_site/hero.py), its ids made the
    card's own (two cards may show one run)."""
    if ch.artifacts is None or ch.mjcf is None:
        return None  # reported already
    try:
        svg = poster("hero-thumbnail", ch.artifacts, ch.mjcf, figures)
    except (ValueError, KeyError, IndexError, TypeError) as e:
        diags.error(
            ch.md_path, 1, "artifact-malformed", f"cannot draw the hero poster: {e}"
        )
        return None
    card = re.sub(r"[^A-Za-z0-9_-]", "-", ch.name)  # ch2.2_sac -> ch2-2_sac
    return Markup(suffix_ids(svg, f"-card-{card}"))


def _headline(ch: Chapter, diags: Diagnostics) -> str | None:
    headline = ch.front.get("headline")
    if headline is None or not ch.namespace:
        return None  # none asked for, or meta.yaml/the artifacts are reported already
    line = line_of(headline, "value", line_of(ch.front, "headline"))
    try:
        return lookup_text(ch.namespace, ch.kinds, headline["value"])
    except (ValueUnknown, ValueUnformatted) as e:
        code = "value-unknown" if isinstance(e, ValueUnknown) else "value-unformatted"
        diags.error(ch.md_path, line, code, f"headline {headline['value']!r}: {e}")
        return None


def cards(course: Course, figures: FigureCache, diags: Diagnostics) -> list[Card]:
    out = []
    for ch in course.chapters:
        headline = ch.front.get("headline") or {}
        out.append(
            Card(
                ch,
                f"{ch.name}/index.html",
                _picture(ch, figures, diags),
                _headline(ch, diags),
                headline.get("label"),
                headline.get("value"),
            )
        )
    return out


def render_index(
    course: Course, jinja: Environment, figures: FigureCache, diags: Diagnostics
) -> str:
    return jinja.get_template("index.html").render(
        course=course,
        cards=cards(course, figures, diags),
        asset_prefix="assets/",
        home="index.html",
    )
