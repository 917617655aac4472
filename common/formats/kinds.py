"""What kind of number each field of an artifact holds, so every reader shows it alike.

Each format module declares `KINDS`: its fields, each mapped to one of the kinds below
(a dict for a nested object, a one-item list for a list of like items, `ANY_KEY` for an
object keyed by name). The site builder formats a number by its declared kind
(build_site/values.py), never by its key's name: `hero.rank` is a rank
because the run record says so. A number whose kind
is not declared is the builder's error. The kinds are the course's, not one robot's: a
new chapter's formats name the same ones.
"""

from __future__ import annotations

METRES = "metres"
"""A signed displacement or position: +1.596 m."""
METRES_PER_SECOND = "m/s"
"""A signed speed: +0.327 m/s."""
STEPS = "steps"
"""A number of steps, env or control (the prose names which): 60,000."""
LENGTH = "length"
"""How long an episode lasted, in control steps: 456 steps."""
COUNT = "count"
"""How many of something (episodes, starts, dimensions, cores): 20."""
RANK = "rank"
"""A place in an order, 1 first: 4th."""
SHARE = "share"
"""A fraction of episodes, in whole percent: 85%."""
FINE_SHARE = "fine share"
"""A small fraction (of CPU time), in tenths of a percent: 0.2%."""
TOLERANCE = "tolerance"
"""A relative range either way around nominal: ±15%."""
MULTIPLE = "multiple"
"""A multiple of a nominal value: ×1.3."""
SECONDS = "seconds"
"""A duration or period, as measured: 0.02 s."""
DURATION = "duration"
"""Time within an episode, 2 decimals: 7.35 s."""
MINUTES = "minutes"
"""A duration, 1 decimal: 11.9 min."""
RETURN = "return"
"""An episode's return or a reward term, 1 decimal: 1,096.5."""
RADIANS = "radians"
"""An angle or an angle per unit of action: 0.5 rad."""
NEWTONS = "newtons"
"""A force: 60 N."""
NEWTON_METRES = "newton-metres"
"""A torque, 3 significant digits: 4.91 N·m."""
ID = "id"
"""A seed, an index or another identifier: 1000, no thousands separator."""
NUMBER = "number"
"""A plain setting without a unit (a learning rate, a discount): 0.0003."""

KINDS = (
    METRES,
    METRES_PER_SECOND,
    STEPS,
    LENGTH,
    COUNT,
    RANK,
    SHARE,
    FINE_SHARE,
    TOLERANCE,
    MULTIPLE,
    SECONDS,
    DURATION,
    MINUTES,
    RETURN,
    RADIANS,
    NEWTONS,
    NEWTON_METRES,
    ID,
    NUMBER,
)
"""Every kind a format may declare; build_site/values.py has one format for each."""

SPREAD = "spread of "
"""Prefix of a spread's kind (`spread(METRES)`): it reads as its metric, unsigned."""
ANY_KEY = "*"
"""In a declaration, the key standing for every key of an object keyed by name."""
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
"""Statistics of one metric (common/stats.py): each is of its metric's kind."""


def spread(kind: str) -> str:
    """The kind of a standard deviation of a `kind` metric."""
    return SPREAD + kind


def statistics(kind: str) -> dict:
    """The declaration of a metric's statistics (`final.forward_distance.mean`, ...)."""
    return {**{s: kind for s in STATISTICS}, "sd": spread(kind)}
