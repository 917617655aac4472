"""Which of the player's named JavaScript functions does no browser test run?

    Z2R_JS_COVERAGE=/tmp/js.jsonl python -m pytest tests/browser -q
    python tools/js_coverage.py /tmp/js.jsonl

The browser tests' `new_page` (tests/browser/conftest.py) records, when
Z2R_JS_COVERAGE names a file, V8's function coverage of every page it opens: per player
script, the source offset of each function that was called. This lists each
function of build_site/static/player*.js (every `function` keyword: declarations,
methods, entries of a table, callbacks) that no page ever called, by line.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

STATIC = Path(__file__).resolve().parents[1] / "build_site" / "static"
FUNCTION = re.compile(r"\bfunction\b")
NAME_BEFORE = re.compile(r"(?:([\w.]+)\s*=|(\w+):)\s*$")
NAME_AFTER = re.compile(r"\s+(\w+)\s*\(")


def functions(source: str) -> list[tuple[str, int, int]]:
    """(name, offset of its `function` keyword, line) of each function in `source`:
    a declaration's name, a method's `Type.prototype.name`, an entry's `name`, else
    "(anonymous)"."""
    out = []
    for m in FUNCTION.finditer(source):
        start = m.start()
        after = NAME_AFTER.match(source, m.end())
        before = NAME_BEFORE.search(source, max(0, start - 80), start)
        if after:
            name = after[1]
        elif before:
            name = before[1] or before[2]
        else:
            name = "(anonymous)"
        out.append((name, start, source.count("\n", 0, start) + 1))
    return out


def ran_offsets(coverage: Path) -> dict[str, set[int]]:
    ran: dict[str, set[int]] = {}
    for line in coverage.read_text(encoding="utf-8").splitlines():
        for script, offsets in json.loads(line).items():
            ran.setdefault(script, set()).update(offsets)
    return ran


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("coverage", type=Path, help="the file Z2R_JS_COVERAGE named")
    args = p.parse_args(argv)
    ran = ran_offsets(args.coverage)
    if not ran:
        sys.exit(f"{args.coverage}: no coverage recorded")
    for path in sorted(STATIC.glob("player*.js")):
        source = path.read_text(encoding="utf-8")
        found = functions(source)
        never = [f for f in found if f[1] not in ran.get(path.name, ())]
        print(f"{path.name}: {len(found) - len(never)} of {len(found)} functions ran")
        lines = source.splitlines()
        for name, _, line in never:
            print(f"  never ran: line {line}: {name}: {lines[line - 1].strip()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
