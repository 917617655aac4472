"""A training script's flags: one dataclass, each field a flag with its --help line and
its valid range, parsed and checked before any work starts.

CleanRL keeps a script's config in one dataclass with a line of help under each
field; this is that, with argparse built from the fields and every value checked, so a
typo fails in a second with one line naming the flag, not minutes later inside the env.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from dataclasses import field, fields

Valid = tuple[Callable[[object], bool], str]
"""(predicate, "what the value must be"): the range of one flag."""


def flag(default, help: str, valid: Valid | None = None):
    """A config field with its --help line and, optionally, its valid range."""
    return field(default=default, metadata={"help": help, "valid": valid})


def default(value, help: str | None = None):
    """A chapter's own default for a flag its base config declares: the base's range
    and --help line are kept, unless `help` says it in the chapter's own words."""
    return field(default=value, metadata={"help": help, "inherited": True})


def described(config_class, name: str) -> dict:
    """A field's help and range, looked up through the bases for what a `default()`
    left to them."""
    meta: dict = {}
    for cls in config_class.__mro__:
        own = cls.__dict__.get("__dataclass_fields__", {}).get(name)
        if own is None or own.metadata is None:
            continue
        for key in ("help", "valid"):
            if meta.get(key) is None and own.metadata.get(key) is not None:
                meta[key] = own.metadata[key]
        if not own.metadata.get("inherited"):
            break
    return meta


def _finite(v) -> bool:
    return not isinstance(v, float) or math.isfinite(v)


AT_LEAST_0: Valid = (lambda v: v >= 0, "at least 0")
AT_LEAST_1: Valid = (lambda v: v >= 1, "at least 1")
POSITIVE: Valid = (lambda v: _finite(v) and v > 0, "a finite number greater than 0")
UNIT: Valid = (lambda v: 0 < v <= 1, "in (0, 1]")
FRACTION: Valid = (lambda v: 0 <= v < 1, "in [0, 1)")
SEED: Valid = (lambda v: 0 <= v < 2**32, "in [0, 2**32)")


class FlagError(ValueError):
    """A flag is out of its range; the message names the flag and the range."""


def check_ranges(cfg) -> None:
    """Each field against its own range (NaN fails every range: no comparison holds)."""
    for f in fields(cfg):
        valid, value = described(type(cfg), f.name).get("valid"), getattr(cfg, f.name)
        if valid is not None and not valid[0](value):
            raise FlagError(f"--{f.name} must be {valid[1]} (got {value!r})")


def parse_flags(
    config_class,
    argv: list[str] | None,
    prog: str,
    description: str,
    check=check_ranges,
):
    """argparse from the dataclass: each field's `help` is its --help line, with its
    default and range; `check`
    raises FlagError for a bad combination. Every flag answers to both spellings
    (--total_steps and --total-steps), each boolean also to its --no- form; a bad value
    is one line naming the flag, exit status 2, before any work. No flag answers to a
    prefix of its name (`--se 7` is not --seed 7): a sweep's `set: {se: 7}` would
    otherwise override the seed it sets itself."""
    parser = argparse.ArgumentParser(
        prog=prog, description=description, allow_abbrev=False
    )
    for f in fields(config_class):
        names = sorted({f"--{f.name}", f"--{f.name.replace('_', '-')}"})
        meta = described(config_class, f.name)
        help_line = meta["help"]
        if isinstance(f.default, bool):
            action = argparse.BooleanOptionalAction
            parser.add_argument(
                *names, dest=f.name, action=action, default=f.default, help=help_line
            )
        else:
            valid = meta.get("valid")
            within = f"; {valid[1]}" if valid else ""
            parser.add_argument(
                *names,
                dest=f.name,
                type=type(f.default),
                default=f.default,
                help=f"{help_line} (default {f.default}{within})",
            )
    cfg = config_class(**vars(parser.parse_args(argv)))
    try:
        check(cfg)
    except FlagError as e:
        parser.error(str(e))
    return cfg
