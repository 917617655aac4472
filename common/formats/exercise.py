"""An exercise's measured result, `exercises/results/<id>.json`,
`zero2robot-exercise/1` (written by a chapter's exercises/checks.py, read by the page as
`exercise_runs.<id>`): per arm the runs it trained, their pooled Aggregate, and the
machine and time it took. Here: the kind of each of its numbers.
"""

from . import kinds as k
from .episode import AGGREGATE_KINDS

FORMAT = "zero2robot-exercise/1"
KINDS = {
    "arms": {
        k.ANY_KEY: [{"seed": k.ID, "wall_clock_s": k.SECONDS, "final": AGGREGATE_KINDS}]
    },
    "budget_steps": k.STEPS,
    "wall_clock_s": k.SECONDS,
    "cpu_steal_frac": k.FINE_SHARE,
    "seeds_walking": k.COUNT,
    "pooled": {k.ANY_KEY: AGGREGATE_KINDS},
    "distance_gap": k.statistics(k.METRES),
    "seeds_balancing": {k.ANY_KEY: k.COUNT},
    "upright_gap": k.statistics(k.DURATION),
    "shoved": {k.ANY_KEY: AGGREGATE_KINDS},
    "shoved_up_gap": k.statistics(k.SHARE),
    "minutes": k.MINUTES,
}
"""The kind of every number of a result (common/formats/kinds.py)."""
