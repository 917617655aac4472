"""Values from the reference run: dotted paths into one namespace, formatted by their
declared kind.

A page writes `{{ reference_run.final.forward_distance.mean }}`; the build looks the
path up in the chapter's namespace (build_site/derived.py: `run` = run.json, `spec`,
`reference_run`, `seeds` and more, all derived from the artifacts) and formats the
number by the kind its format declares for that field (common/formats/kinds.py, and
each format's `KINDS`), using `FORMATS` below: the one place that decides how a
distance or a step count looks, on every page, table and poster. The key's name
decides nothing: a rank whose key says "distance" still reads "1st".
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Callable

from common.formats import kinds as k

_PATH = re.compile(r"^[A-Za-z_]\w*(?:\.[A-Za-z_]\w*|\[\d+\])*$")
_PART = re.compile(r"\.?([A-Za-z_]\w*)|\[(\d+)\]")


class ValueUnknown(LookupError):
    """A path names nothing in the namespace; the message says what was there
    instead."""


class ValueUnformatted(ValueError):
    """A value exists but no kind is declared for it (or it has the wrong type for its
    kind)."""


def _signed(unit: str, digits: int) -> Callable[[float], str]:
    def fmt(v: float) -> str:
        v = float(v)
        if round(v, digits) == 0:
            v = 0.0  # no "-0.000 m"
        return f"{v:+.{digits}f} {unit}"

    return fmt


def _int(v) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or float(v) != int(v):
        raise ValueUnformatted(f"expected a whole number, got {v!r}")
    return int(v)


def ordinal(v) -> str:
    """1st, 2nd, 3rd, 4th, ..., 11th, 12th, 13th, ..., 21st, 22nd, 101st."""
    n = _int(v)
    suffix = (
        "th"
        if n % 100 in (11, 12, 13)
        else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    )
    return f"{n}{suffix}"


FORMATS: dict[str, tuple[str, Callable]] = {
    k.METRES: ("signed metres, 3 decimals: +1.596 m", _signed("m", 3)),
    k.METRES_PER_SECOND: (
        "signed metres per second, 3 decimals: +0.327 m/s",
        _signed("m/s", 3),
    ),
    k.STEPS: (
        "a step count with thousands separators: 60,000",
        lambda v: f"{_int(v):,}",
    ),
    k.LENGTH: ("control steps, whole: 456 steps", lambda v: f"{float(v):,.0f} steps"),
    k.COUNT: ("a whole number with thousands separators: 20", lambda v: f"{_int(v):,}"),
    k.RANK: ("a place, 1 first: 4th", ordinal),
    k.SHARE: ("a share of episodes as a percentage: 60%", lambda v: f"{float(v):.0%}"),
    k.FINE_SHARE: (
        "a share of CPU time as a percentage: 4.2%",
        lambda v: f"{float(v):.1%}",
    ),
    k.TOLERANCE: (
        "a fraction as a signed-both-ways percentage: ±15%",
        lambda v: f"±{float(v) * 100:g}%",
    ),
    k.MULTIPLE: ("a multiple of the nominal value: ×1.3", lambda v: f"×{float(v):g}"),
    k.SECONDS: ("seconds, as measured: 0.02 s", lambda v: f"{float(v):,g} s"),
    k.DURATION: ("seconds, 2 decimals: 7.35 s", lambda v: f"{float(v):,.2f} s"),
    k.MINUTES: ("minutes, 1 decimal: 4.1 min", lambda v: f"{float(v):.1f} min"),
    k.RETURN: ("1 decimal: 179.1", lambda v: f"{float(v):,.1f}"),
    k.RADIANS: ("radians: 0.5 rad", lambda v: f"{float(v):g} rad"),
    k.NEWTONS: ("newtons: 60 N", lambda v: f"{float(v):g} N"),
    k.NEWTON_METRES: (
        "a torque, 3 significant digits: 4.91 N·m",
        lambda v: f"{float(v):.3g} N·m",
    ),
    k.ID: ("an integer as written: 1000", lambda v: str(_int(v))),
    k.NUMBER: ("a plain number as written: 0.0003", lambda v: f"{float(v):g}"),
}
"""How each kind of number reads (kind: (what it shows, formatter)). A spread
(`kinds.spread(kind)`, a standard deviation) reads as its kind without a sign. Booleans
read yes/no and strings as they are, whatever their kind; a number whose path has no
declared kind is an error (declare it in its format's KINDS rather than let a number
appear unformatted)."""


def format_kind(kind: str, value) -> str:
    """The text a page shows for the number `value` of kind `kind`."""
    base = kind.removeprefix(k.SPREAD)
    if base not in FORMATS:
        raise ValueUnformatted(f"{kind!r} is not a kind (common/formats/kinds.py)")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueUnformatted(f"a {kind} must be a number, got {value!r}")
    if base != kind:
        value = abs(value)
    try:
        text = FORMATS[base][1](value)
    except (TypeError, ValueError) as e:
        raise ValueUnformatted(f"{kind}: {e}") from None
    return text.lstrip("+") if base != kind else text


def kind_at(kinds, parts: list[str | int]) -> str | None:
    """The kind declared for the field at `parts` in the declaration `kinds` (a dict
    per object, a one-item list per list, kinds.ANY_KEY for any key); None if
    undeclared."""
    for part in parts:
        if isinstance(part, int):
            if not (isinstance(kinds, list) and len(kinds) == 1):
                return None
            kinds = kinds[0]
        elif isinstance(kinds, dict) and (part in kinds or k.ANY_KEY in kinds):
            kinds = kinds.get(part, kinds.get(k.ANY_KEY))
        else:
            return None
    return kinds if isinstance(kinds, str) else None


def _path_text(parts: list[str | int]) -> str:
    return "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in parts).lstrip(
        "."
    )


def format_at(kinds, parts: list[str | int], value) -> str:
    """`value` found at `parts`, formatted by the kind `kinds` declares there."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        kind = kind_at(kinds, parts)
        if kind is None:
            raise ValueUnformatted(
                f"no kind is declared for the number at {_path_text(parts)}: add it to "
                f"the KINDS of its format (common/formats/)"
            )
        return format_kind(kind, value)
    raise ValueUnformatted(
        f"{_path_text(parts)} is a {type(value).__name__}, not a number, string or "
        f"yes/no; name one of its fields"
    )


def parse_path(text: str) -> list[str | int] | None:
    """`seeds[1].forward_distance` -> ['seeds', 1, 'forward_distance']; None if
    malformed."""
    if not _PATH.match(text):
        return None
    return [name if name else int(index) for name, index in _PART.findall(text)]


def resolve(namespace: dict, parts: list[str | int]):
    """Follow `parts` through dicts and lists; ValueUnknown says where the path broke
    off."""
    value, walked = namespace, ""
    for part in parts:
        where = walked or "the namespace"
        if isinstance(part, int):
            if not isinstance(value, list):
                raise ValueUnknown(f"{where} is not a list, so [{part}] names nothing")
            if part >= len(value):
                raise ValueUnknown(
                    f"{where} has {len(value)} items, so [{part}] names nothing"
                )
            value, walked = value[part], f"{walked}[{part}]"
            continue
        if not isinstance(value, dict) or part not in value:
            keys = sorted(str(key) for key in value) if isinstance(value, dict) else []
            close = difflib.get_close_matches(part, keys, n=1)
            hint = (
                f"; did you mean {close[0]!r}?"
                if close
                else (f"; it has {', '.join(keys)}" if keys else "")
            )
            raise ValueUnknown(f"{where} has no {part!r}{hint}")
        value, walked = value[part], f"{walked}.{part}" if walked else part
    return value


def lookup_text(namespace: dict, kinds, path: str) -> str:
    """Resolve and format a path in one go (ValueUnknown / ValueUnformatted on
    failure)."""
    parts = parse_path(path)
    if parts is None:
        raise ValueUnknown(
            f"{path!r} is not a value path (write names joined by dots, like "
            f"reference_run.final.forward_distance, with [n] for a list item)"
        )
    value = resolve(namespace, parts)
    if value is None:
        return "none"
    return format_at(kinds, parts, value)
