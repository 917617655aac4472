"""What a task's episodes are judged by: the one number a training run's log, curve and
record lead with, and the level past which a policy counts as having learned the task.

Every env declares one (common/envs/__init__.py), so the shared plumbing measures a
walking quadruped by metres and a balancing pendulum by seconds without knowing either.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Outcome:
    measure: str
    """The episode summary's headline field, e.g. "forward_distance"."""
    unit: str
    """Its unit as the log prints it ("m", "s")."""
    label: str
    """Its short name in the log ("fwd_dist")."""
    learned_above: float
    """An evaluation whose mean `measure` exceeds this has learned the task; the first
    step where that happens is the run's emergence step."""
    learned: str
    """What a policy past that level does, as a verb ("walks")."""
    kind: str
    """How the page formats `measure` (common/formats/kinds.py: metres, seconds)."""
    noun: str
    """`measure` in words, for axis labels and captions ("forward distance")."""
    lowest: float | None = None
    """The least value `measure` can take (0 s upright), where the curve's band of one
    standard deviation stops; None for one with no floor (a walk can go backwards)."""
    terminates: bool = True
    """Whether an episode can end before its time limit (the quadruped falls). A task
    that cannot (the pendulum runs every episode to its limit) has no "stays up" count
    worth printing or drawing: it would always be all of them."""

    @property
    def measures(self) -> tuple[str, str]:
        """The summary fields an Aggregate describes: the headline and the return."""
        return (self.measure, "episode_return")
