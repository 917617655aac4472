"""Named regions of source files, their fingerprints, and the lock that pins them.

A region is marked mdBook-style, each marker a comment line of its own:

    # ANCHOR: update
    ...the lines the page shows...
    # ANCHOR_END: update

Regions may nest when properly nested; every marker line (the region's own and any inner
region's) is left out of what the page shows and of the fingerprint. A file shown whole
(`walk.py` with no `#name`) is every line of the file minus all marker lines.

The fingerprint is the sha256 of the region's text: its lines, exactly as in the file
(UTF-8, `\\r\\n` read as `\\n`, indentation kept, marker lines removed), each followed
by `\\n`.

`regions.lock` is YAML: per shown region (`walk.py#update`) its `sha256` and its `text`
as last reviewed, so a stale pin can show the reader a diff, not just two hashes.
"""

from __future__ import annotations

import difflib
import hashlib
import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from common.diagnostics import Diagnostics

from .sources import LineDict, read_yaml

_MARKER_HINT = re.compile(r"^\s*#\s*ANCHOR(_END)?\b")
_MARKER = re.compile(r"^\s*#\s*ANCHOR(?P<end>_END)?:\s*(?P<name>[A-Za-z0-9_.-]+)\s*$")

LOCK_HEADER = (
    "# regions.lock: the sha256 of every region chapter.md shows, with its text as "
    "last reviewed.\n"
    "# Written by `python -m build_site lock` after reviewing the prose; do not edit "
    "by hand.\n"
)


def fingerprint(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class Region:
    key: str
    """`walk.py#update`, or `walk.py` for a whole file (path relative to the chapter
    folder)."""
    path: Path
    first_line: int
    """Line of the first shown line's ANCHOR marker (or 1 for a whole file)."""
    last_line: int
    text: str

    @property
    def sha256(self) -> str:
        return fingerprint(self.text)

    @property
    def short(self) -> str:
        """The fingerprint as pages show it: `sha256:` and the first 10 hex digits."""
        return f"sha256:{self.sha256[:10]}"


@dataclass
class _Open:
    name: str
    line: int
    lines: list[str]


def parse_regions(
    text: str, path: Path, rel_name: str, diags: Diagnostics
) -> dict[str, Region]:
    """Every region of a file, keyed `rel_name#name`, plus the whole file keyed
    `rel_name`."""
    regions: dict[str, Region] = {}
    stack: list[_Open] = []
    whole: list[str] = []
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    for number, line in enumerate(lines, start=1):
        if not _MARKER_HINT.match(line):
            whole.append(line)
            for region in stack:
                region.lines.append(line)
            continue
        m = _MARKER.match(line)
        if m is None:
            diags.error(
                path,
                number,
                "region-marker",
                f"malformed marker {line.strip()!r}: write `# ANCHOR: name` or `# "
                "ANCHOR_END: name`",
            )
            continue
        name = m["name"]
        key = f"{rel_name}#{name}"
        if not m["end"]:
            if key in regions or any(o.name == name for o in stack):
                diags.error(
                    path,
                    number,
                    "region-duplicate",
                    f"region {name!r} is opened a second time",
                )
            stack.append(_Open(name, number, []))
            continue
        if not stack:
            diags.error(
                path,
                number,
                "region-nesting",
                f"ANCHOR_END: {name} closes no open region",
            )
        elif stack[-1].name != name:
            inner = stack[-1]
            opened = [o.name for o in stack]
            if name in opened:
                diags.error(
                    path,
                    number,
                    "region-nesting",
                    f"ANCHOR_END: {name} closes {name!r} while {inner.name!r} (opened "
                    "at line "
                    f"{inner.line}) is still open inside it: regions must nest "
                    "properly",
                )
            else:
                diags.error(
                    path,
                    number,
                    "region-nesting",
                    f"ANCHOR_END: {name} closes no open region "
                    f"(open: {', '.join(opened)})",
                )
        else:
            done = stack.pop()
            if key not in regions:
                regions[key] = Region(key, path, done.line, number, _join(done.lines))
    for region in stack:
        diags.error(
            path,
            region.line,
            "region-unclosed",
            f"region {region.name!r} is never closed: add `# ANCHOR_END: "
            f"{region.name}`",
        )
    regions[rel_name] = Region(rel_name, path, 1, max(len(lines), 1), _join(whole))
    return regions


def _join(lines: list[str]) -> str:
    return "".join(line + "\n" for line in lines)


# -- the lock --------------------------------------------------------------------------


@dataclass(frozen=True)
class Pin:
    sha256: str
    text: str
    line: int


def read_lock(path: Path, text: str | None, diags: Diagnostics) -> dict[str, Pin]:
    """The pins in a lock file's text ({} when the file does not exist: text is
    None)."""
    if text is None:
        return {}
    data = read_yaml(
        path,
        diags,
        dict,
        "map region names to {sha256, text}",
        text=text,
        code="lock-malformed",
    )
    if data is None:
        return {}
    pins = {}
    for key, entry in data.items():
        line = data.line_of(key) if isinstance(data, LineDict) else 1
        if not (
            isinstance(entry, dict)
            and isinstance(entry.get("sha256"), str)
            and isinstance(entry.get("text"), str)
        ):
            diags.error(
                path, line, "lock-malformed", f"{key}: expected `sha256:` and `text:`"
            )
            continue
        if fingerprint(entry["text"]) != entry["sha256"]:
            diags.error(
                path,
                line,
                "lock-malformed",
                f"{key}: the pinned text does not hash to the pinned sha256 "
                f"(edited by hand?); run `python -m build_site lock`",
            )
            continue
        pins[str(key)] = Pin(entry["sha256"], entry["text"], line)
    return pins


class _LockDumper(yaml.SafeDumper):
    """Multi-line strings as literal blocks, so the lock reads like the code it pins."""


_LockDumper.add_representer(
    str,
    lambda d, s: d.represent_scalar(
        "tag:yaml.org,2002:str", s, style="|" if "\n" in s else None
    ),
)


def lock_text(regions: list[Region]) -> str:
    data = {
        r.key: {"sha256": r.sha256, "text": r.text}
        for r in sorted(regions, key=lambda r: r.key)
    }
    body = (
        yaml.dump(
            data, Dumper=_LockDumper, sort_keys=False, allow_unicode=True, width=10_000
        )
        if data
        else "{}\n"
    )
    return LOCK_HEADER + body


def check_lock(
    shown: dict[str, tuple[Region, Path, int]],
    pins: dict[str, Pin],
    lock_path: Path,
    diags: Diagnostics,
) -> None:
    """Every shown region pinned at its current fingerprint; every pin shown by the
    page.

    `shown` maps region key -> (region, page path, line of the directive that shows
    it)."""
    for key, (region, page, line) in shown.items():
        pin = pins.get(key)
        if pin is None:
            diags.error(
                page,
                line,
                "lock-missing",
                f"region {key} is not pinned in regions.lock: review it, then "
                f"run `python -m build_site lock`",
            )
        elif pin.sha256 != region.sha256:
            diff = "".join(
                difflib.unified_diff(
                    pin.text.splitlines(keepends=True),
                    region.text.splitlines(keepends=True),
                    fromfile=f"{key} (regions.lock)",
                    tofile=f"{key} (now)",
                )
            )
            diags.error(
                region.path,
                region.first_line,
                "lock-stale",
                f"region {key} changed since it was pinned: sha256 {pin.sha256[:10]}… "
                "in regions.lock, "
                f"{region.sha256[:10]}… now. Check the prose that explains it, then "
                "run "
                f"`python -m build_site lock`.\n" + diff.rstrip("\n"),
            )
    for key, pin in pins.items():
        if key not in shown:
            diags.error(
                lock_path,
                pin.line,
                "lock-orphan",
                f"regions.lock pins {key}, but no page shows it: remove the pin with "
                "`python -m build_site lock`",
            )
