"""The chapter's Colab notebook, written as plain nbformat-4 JSON (no nbformat
dependency).

It clones the published repository, installs it, and runs the chapter's own commands:
the reference run's command (from run.json) and each exercise's run and check. The page
links it through Colab's GitHub route, so it is only made when course.yaml names the
repository; the site is expected to be published from `site_branch` (default gh-pages)
of that repository.
"""

from __future__ import annotations

import hashlib
import json
import re

from .course import Chapter, Course
from .markdown import make_markdown
from .values import ValueUnformatted, ValueUnknown, lookup_text

_VALUE = re.compile(r"\{\{(.*?)\}\}")


def notebook_name(ch: Chapter) -> str:
    return f"{ch.name}.ipynb"


def colab_url(course: Course, ch: Chapter) -> str | None:
    slug = course.repo_slug
    if slug is None:
        return None
    return f"https://colab.research.google.com/github/{slug}/blob/{course.site_branch}/{ch.name}/{notebook_name(ch)}"


def markdown_with_values(text: str, namespace: dict, kinds: dict) -> str:
    """Markdown with each `{{ path }}` that the page reads as a value replaced by its
    text, formatted by its kind in `kinds`.

    Which braces are values is the page's parser's call (never in code spans or code
    blocks, never after a backslash), so each candidate is tagged with its index, the
    tagged text is parsed as the page parses it, and only the candidates that come back
    as values are replaced."""
    candidates = list(_VALUE.finditer(text))
    tags = iter(range(len(candidates)))
    tokens = make_markdown(lambda code, lang: "").parse(
        _VALUE.sub(lambda m: f"{{{{{next(tags)}}}}}", text)
    )
    values = {int(t.content) for t in _walk(tokens) if t.type == "value"}
    out, pos = [], 0
    for i, m in enumerate(candidates):
        out.append(text[pos : m.start()])
        try:
            out.append(
                lookup_text(namespace, kinds, m[1].strip()) if i in values else m[0]
            )
        except (ValueUnknown, ValueUnformatted):
            out.append(m[0])  # the page build reports it
        pos = m.end()
    return "".join(out) + text[pos:]


def _walk(tokens):
    for t in tokens:
        yield t
        yield from _walk(t.children or [])


def _cell(kind: str, text: str) -> dict:
    lines = text.strip("\n").split("\n")
    source = [line + "\n" for line in lines[:-1]] + [lines[-1]]
    cell = {
        "cell_type": kind,
        "id": hashlib.sha256(text.encode()).hexdigest()[:12],
        "metadata": {},
        "source": source,
    }
    if kind == "code":
        cell.update(execution_count=None, outputs=[])
    return cell


def notebook_json(course: Course, ch: Chapter) -> str:
    slug = course.repo_slug
    repo_dir = slug.split("/")[1]
    run = ch.artifacts.run if ch.artifacts else {}
    cells = [
        _cell(
            "markdown",
            f"# {ch.number} {ch.title}\n\n{ch.front.get('summary', '')}\n\n"
            f"This notebook runs the chapter's code from https://github.com/{slug}. "
            f"Read the chapter alongside; each cell below is a command from it.",
        ),
        _cell(
            "code",
            f"!git clone --depth 1 https://github.com/{slug}.git\n%cd {repo_dir}\n!pip "
            "install -q -e .",
        ),
    ]
    if run.get("command"):
        cells += [
            _cell(
                "markdown",
                "## Run it\n\nThe command that made the chapter's reference run:",
            ),
            _cell("code", f"!{run['command']}"),
        ]
    for ex in ch.exercises or []:
        choices = "\n".join(f"{i}. {c}" for i, c in enumerate(ex.choices, start=1))
        question = markdown_with_values(ex.question, ch.namespace, ch.kinds)
        cells += [
            _cell(
                "markdown",
                f"## Exercise {ex.id}: {ex.title}\n\n{question}\n\n"
                f"Predict first, and write down why:\n\n{choices}",
            ),
            _cell("code", f"!{ex.command}"),
            _cell("code", f"!{ex.check}"),
        ]
    seen, unique = set(), []
    for c in cells:  # cell ids must be unique; two identical cells would share one
        while c["id"] in seen:
            c["id"] = hashlib.sha256(c["id"].encode()).hexdigest()[:12]
        seen.add(c["id"])
        unique.append(c)
    nb = {
        "nbformat": 4,
        "nbformat_minor": 5,
        "cells": unique,
        "metadata": {
            "kernelspec": {
                "name": "python3",
                "display_name": "Python 3",
                "language": "python",
            },
            "language_info": {"name": "python"},
            "colab": {"provenance": []},
        },
    }
    return json.dumps(nb, indent=1, ensure_ascii=False) + "\n"
