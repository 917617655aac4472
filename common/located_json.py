"""JSON whose objects and arrays know the line they start on, so a reader of an artifact
can report a problem at its file and line rather than at line 1.

Used by the chapters' own figure modules (chapter 2.5's robustness grid, chapter 2.7's
transfer measurements), which check every field of the file they draw.
"""

from __future__ import annotations

import bisect
import json
import json.decoder
import json.scanner


class LocatedObject(dict):
    """A JSON object that knows the line its `{` is on."""

    line = 1


class LocatedArray(list):
    """A JSON array that knows the line its `[` is on."""

    line = 1


def loads_located(text: str):
    """json.loads, except that every object and array carries its `line`. Raises
    json.JSONDecodeError (with its lineno) as json.loads does."""
    newlines = [i for i, c in enumerate(text) if c == "\n"]

    def line_at(pos: int) -> int:
        return bisect.bisect_left(newlines, pos) + 1

    def parse_object(s_and_end, *args):
        obj, end = json.decoder.JSONObject(s_and_end, *args)
        out = LocatedObject(obj)
        out.line = line_at(s_and_end[1] - 1)
        return out, end

    def parse_array(s_and_end, scan_once):
        arr, end = json.decoder.JSONArray(s_and_end, scan_once)
        out = LocatedArray(arr)
        out.line = line_at(s_and_end[1] - 1)
        return out, end

    decoder = json.JSONDecoder()
    decoder.parse_object, decoder.parse_array = parse_object, parse_array
    # the pure-Python scanner, the one that calls the two parsers above
    decoder.scan_once = json.scanner.py_make_scanner(decoder)
    return decoder.decode(text)


def line_of(value, parent=None) -> int:
    """The line `value` starts on, else its parent's (a number or string has none)."""
    return getattr(value, "line", None) or getattr(parent, "line", 1)
