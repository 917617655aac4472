"""The robustness grid `robustness.json`, `zero2robot-robustness/1`.

Written by chapters/ch2.5_walk/robustness.py, read by the page side beside it,
robustness_page.py (chapter 2.5's own figure, which checks each cell and reports a
problem at its line). Fields in docs/artifacts.md.
"""

from . import kinds as k

FORMAT = "zero2robot-robustness/1"
FILE = "robustness.json"
POLICIES = ("learned", "trot")
"""The policies every grid measures."""
BEFORE = "before"
"""An optional third policy: an earlier chapter's gait of the same training seed
(robustness.py --before), so one grid holds a policy before and after a change to its
training, beside the trot. Its file is named by `before_actor`."""
ORDER = ("learned", BEFORE, "trot")
"""The order the poster and the table show the policies a grid holds."""
CELL_KINDS = {
    "mass_scale": k.MULTIPLE,
    "shove_scale": k.MULTIPLE,
    "episodes": k.COUNT,
    "stays_up_frac": k.SHARE,
    "forward_distance_mean": k.METRES,
    "forward_distance_sd": k.spread(k.METRES),
}
"""One cell of the grid: a torso mass and a shove, measured over `episodes` starts."""
KINDS = {
    "episodes_per_cell": k.COUNT,
    "eval_seed": k.ID,
    "seeds": [k.ID],
    "mass_scales": [k.MULTIPLE],
    "shove_scales": [k.MULTIPLE],
    "shove": {
        "force_n": k.NEWTONS,
        "control_steps": k.STEPS,
        "at_step": k.STEPS,
        "direction": k.NUMBER,
    },
    "policies": {k.ANY_KEY: [[CELL_KINDS]]},
    "before_actor": {"seed": k.ID},
}
"""The kind of every number of the grid (common/formats/kinds.py)."""
