"""What chapter 2.7's exercise measures, shared by the reader's check and the author's
recording step.

The exercise is a sweep file, sweeps/ch2.7_ex1.yaml: randomize.py at a short budget,
seeds 0, 1 and 2, with training's shoves off (`--shove_every 0`) and on (every 3 s on
average, the chapter's default). The reader's Run command, `python tools/sweep.py
sweeps/ch2.7_ex1.yaml`, writes its runs under `runs/ch2.7_ex1/`; the check (checks.py)
judges exactly those runs and trains nothing. The author's step (record.py) trains the
same sweep in its own folder and writes results/ex1.json, which the page reads.
Each run is read twice: its final policy's held-out starts on the nominal body (the
run's own final evaluation) and the same starts on the hard-shove test body
(transfer.py's), every seed pooled: one seed is an anecdote.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[2]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(HERE.parent))  # transfer.py, the chapter's measurement

from transfer import TEST_BODIES, play_body  # noqa: E402

from common.envs import robot_for_dir  # noqa: E402
from common.envs.quadruped import QuadrupedEnv  # noqa: E402
from common.formats.run_record import actor_file  # noqa: E402
from common.onnx_policy import onnx_policy  # noqa: E402
from common.stats import MEASURES, aggregate  # noqa: E402
from tools import exercise_runs  # noqa: E402
from tools.exercise_runs import READER_RUNS  # noqa: E402

AUTHOR_RUNS = HERE / "runs"
"""Where the author's recording step trains, apart from any reader's runs."""
RESULTS = HERE / "results"
OUTCOME = robot_for_dir(REPO / "common" / "envs" / "quadruped").outcome
SWEEPS = {"ex1": REPO / "sweeps" / "ch2.7_ex1.yaml"}
"""Each exercise's sweep file: its Run command is `python tools/sweep.py <file>`."""
TEST_BODY = "shoved"
"""The test body the exercise asks about: one backwards shove twice the player's."""


def finished_runs(name: str, root: Path = READER_RUNS) -> list[dict]:
    return exercise_runs.finished_runs(SWEEPS[name], root)


def train(name: str, root: Path, smoke: bool = False) -> tuple[list[dict], dict]:
    return exercise_runs.train(SWEEPS[name], root, smoke)


def arm_of(record: dict) -> str:
    return "shoves" if record["args"]["shove_every"] > 0 else "no_shoves"


def on_test_body(record: dict) -> list[dict]:
    """The run's final actor from its own held-out starts on the test body: each
    episode's summary."""
    actor = Path(record["out_dir"]) / actor_file(record)
    first = record["evaluation"]["eval_seed"]
    seeds = [first + i for i in range(record["evaluation"]["final_episodes"])]
    envs = [QuadrupedEnv() for _ in seeds]
    body = TEST_BODIES[TEST_BODY][1]
    return [e.summary() for e in play_body(onnx_policy(actor), seeds, envs, body)]


def measure(name: str, records: list[dict]) -> dict:
    """Per arm: its runs, every seed's starts pooled on the nominal body and on the
    test body, and the gap in starts that stay up on the test body (shoves minus no
    shoves) with a bootstrap interval."""
    arms: dict[str, list[dict]] = {}
    shoved: dict[str, list[dict]] = {}
    for record in records:
        arms.setdefault(arm_of(record), []).append(exercise_runs.arm_entry(record))
        shoved.setdefault(arm_of(record), []).extend(on_test_body(record))
    up = {
        arm: [0.0 if s["terminated"] else 1.0 for s in ss] for arm, ss in shoved.items()
    }
    return {
        "arms": arms,
        "budget_steps": int(records[0]["total_steps"]),
        "pooled": {
            arm: exercise_runs.pooled(runs, MEASURES) for arm, runs in arms.items()
        },
        "shoved": {arm: aggregate(ss, MEASURES) for arm, ss in shoved.items()},
        "shoved_up_gap": exercise_runs.mean_gap(up["shoves"], up["no_shoves"]),
    }


def describe(name: str, data: dict) -> str:
    """The lines a check or the recording step prints about what it measured."""
    lines = [exercise_runs.describe(data, OUTCOME)]
    for arm, agg in data["shoved"].items():
        lines.append(
            f"  {arm:<15} on the {TEST_BODIES[TEST_BODY][0]}: {agg['stays_up']} of "
            f"{agg['episodes']} stay up, {agg['forward_distance']['mean']:+.3f} m"
        )
    g = data["shoved_up_gap"]
    lines.append(
        f"  stays-up share on it, shoves - no shoves: {g['mean']:+.2f}, 95% interval "
        f"[{g['low']:+.2f}, {g['high']:+.2f}] over every start of every seed"
    )
    return "\n".join(lines)


def write_results(name: str, data: dict, cost: dict) -> Path:
    """The chapter's results/<name>.json: the author's step only."""
    return exercise_runs.write_results(RESULTS / f"{name}.json", data, cost)
