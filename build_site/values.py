"""Values from the reference run: dotted paths into one namespace, formatted by one
table.

A page writes `{{ reference_run.final.forward_distance }}`; the build looks the path up
in the chapter's namespace (build_site/derived.py: `run` = run.json, `spec`,
`reference_run`, `seeds` and more, all derived from the artifacts) and formats the
number by the path's last key, using `FORMATS` below: the one place that decides how a
distance or a step count looks, on every page, table and poster. A statistic of a metric
(`final.forward_distance.mean`, `.sd`, `.iqm`, ...) reads like the metric itself; a
spread (`sd`) has no sign.
"""

from __future__ import annotations

import difflib
import fnmatch
import re
from collections.abc import Callable

_PATH = re.compile(r"^[A-Za-z_]\w*(?:\.[A-Za-z_]\w*|\[\d+\])*$")
_PART = re.compile(r"\.?([A-Za-z_]\w*)|\[(\d+)\]")


class ValueUnknown(LookupError):
    """A path names nothing in the namespace; the message says what was there
    instead."""


class ValueUnformatted(ValueError):
    """A value exists but FORMATS has no rule for it (or it has the wrong type for its
    rule)."""


def _signed(unit: str, digits: int) -> Callable[[float], str]:
    def fmt(v: float) -> str:
        v = float(v)
        if round(v, digits) == 0:
            v = 0.0  # no "-0.000 m"
        return f"{v:+.{digits}f} {unit}"

    return fmt


def _number(v) -> str:
    return f"{v:,}" if isinstance(v, int) else f"{v:,.1f}"


FORMATS: tuple[tuple[str, str, Callable], ...] = (
    # (last key, fnmatch pattern; what it shows; formatter). The first matching row
    # wins.
    (
        "stays_up_frac",
        "a share of episodes as a percentage: 60%",
        lambda v: f"{float(v):.0%}",
    ),
    (
        "cpu_steal_frac",
        "a share of CPU time as a percentage: 4.2%",
        lambda v: f"{float(v):.1%}",
    ),
    (
        "length_mean",
        "mean control steps: 417 steps",
        lambda v: f"{float(v):,.0f} steps",
    ),
    (
        "*distance_sd",
        "a spread of metres, 3 decimals: 2.440 m",
        lambda v: f"{abs(float(v)):.3f} m",
    ),
    ("*distance*", "signed metres, 3 decimals: +1.596 m", _signed("m", 3)),
    (
        "*velocity",
        "signed metres per second, 3 decimals: +0.327 m/s",
        _signed("m/s", 3),
    ),
    ("*return", "1 decimal: 179.1", lambda v: f"{float(v):,.1f}"),
    ("return_*", "1 decimal: 179.1", lambda v: f"{float(v):,.1f}"),
    ("length", "whole control steps: 500 steps", lambda v: f"{_int(v):,} steps"),
    (
        "*_step",
        "a step count with thousands separators: 20,000",
        lambda v: f"{_int(v):,}",
    ),
    (
        "*steps",
        "a step count with thousands separators: 60,000",
        lambda v: f"{_int(v):,}",
    ),
    ("*minutes", "minutes, 1 decimal: 4.1 min", lambda v: f"{float(v):.1f} min"),
    ("*_s", "seconds, 1 decimal: 246.3 s", lambda v: f"{float(v):,.1f} s"),
    ("*_period", "seconds, as written: 0.02 s", lambda v: f"{float(v):g} s"),
    ("seed", "an integer: 0", lambda v: str(_int(v))),
    (
        "*_frac",
        "a fraction as a signed-both-ways percentage: ±15%",
        lambda v: f"±{float(v) * 100:g}%",
    ),
    (
        "action_scale",
        "radians per unit of action: 0.5 rad",
        lambda v: f"{float(v):g} rad",
    ),
    ("*_scale*", "a multiple of the nominal value: ×1.3", lambda v: f"×{float(v):g}"),
)
"""How each kind of value reads. Booleans read yes/no and strings as they are, whatever
their key; an int with no rule reads with thousands separators; a float with no rule is
an error (add a row here rather than let a number appear unformatted)."""


def _int(v) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or float(v) != int(v):
        raise ValueUnformatted(f"expected a whole number, got {v!r}")
    return int(v)


def format_value(key: str, value) -> str:
    """The text a page shows for `value` found under `key` (a path's last key)."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        for pattern, _, fmt in FORMATS:
            if fnmatch.fnmatchcase(key, pattern):
                try:
                    return fmt(value)
                except (TypeError, ValueError) as e:
                    raise ValueUnformatted(f"{key}: {e}") from None
        if isinstance(value, int):
            return f"{value:,}"
        raise ValueUnformatted(
            f"no format for a number under the key {key!r}: add a row to FORMATS in "
            f"build_site/values.py"
        )
    raise ValueUnformatted(
        f"{key} is a {type(value).__name__}, not a number, string or yes/no; "
        f"name one of its fields"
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
            keys = sorted(str(k) for k in value) if isinstance(value, dict) else []
            close = difflib.get_close_matches(part, keys, n=1)
            hint = (
                f"; did you mean {close[0]!r}?"
                if close
                else (f"; it has {', '.join(keys)}" if keys else "")
            )
            raise ValueUnknown(f"{where} has no {part!r}{hint}")
        value, walked = value[part], f"{walked}.{part}" if walked else part
    return value


STATISTICS = (
    "mean",
    "median",
    "iqm",
    "iqm_low",
    "iqm_high",
    "min",
    "max",
    "low",
    "high",
)
"""Statistics of one metric (common/stats.py's describe): each formats as the metric
does."""
SPREADS = ("sd",)
"""Statistics that are a spread of the metric: formatted as the metric, without its
sign."""


def last_key(parts: list[str | int]) -> str:
    """The key a value is formatted by: its own, or its metric's for a statistic."""
    names = [p for p in parts if isinstance(p, str)]
    if len(names) > 1 and names[-1] in STATISTICS + SPREADS:
        return names[-2]
    return names[-1] if names else ""


def format_at(parts: list[str | int], value) -> str:
    """`value` found at `parts`, formatted by its key (see last_key)."""
    text = format_value(last_key(parts), value)
    names = [p for p in parts if isinstance(p, str)]
    if names and names[-1] in SPREADS and text[:1] in "+-":
        return text[1:]
    return text


def lookup_text(namespace: dict, path: str) -> str:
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
    return format_at(parts, value)
