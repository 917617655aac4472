"""common/formats/ on their own: each artifact check against one wrong field at a time.

The builder's tests (test_build_artifacts.py) show that a bad artifact stops the build
with its file and line; these show, fast and without a build, that each check of the
run record, the rollout, the actor and the shared episode shapes finds exactly the
problem made, says it in its own words, and finds nothing in the fixture course's real
artifacts.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import mujoco
import onnx
import pytest

from common.envs.quadruped.config import MJCF_PATH
from common.formats import actor_onnx, episode, run_record
from common.formats import rollout as rollout_format

RUN = Path(__file__).parent / "fixtures" / "course" / "policies" / "ch0_fixture"
ACTOR = actor_onnx.file_for("walk.py")  # the fixture chapter's program is a walk.py
MODEL = mujoco.MjModel.from_xml_path(str(MJCF_PATH))


@pytest.fixture(scope="module")
def run() -> dict:
    return json.loads((RUN / run_record.FILE).read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def rollout() -> dict:
    return json.loads((RUN / rollout_format.FILE).read_text(encoding="utf-8"))


def changed(record: dict, path: str, value) -> dict:
    """A deep copy of `record` with the dotted `path` set to `value` (or deleted, for
    DELETE); a number in the path indexes a list."""
    out = copy.deepcopy(record)
    *parents, last = [int(p) if p.isdigit() else p for p in path.split(".")]
    node = out
    for p in parents:
        node = node[p]
    if value is DELETE:
        del node[last]
    else:
        node[last] = value
    return out


DELETE = object()


def test_the_fixture_artifacts_have_no_problems(run, rollout):
    assert run_record.validate(run) == []
    assert rollout_format.validate(rollout, MODEL.nq, MODEL.nv) == []
    data = (RUN / ACTOR).read_bytes()
    assert actor_onnx.validate(data, rollout) == []
    assert actor_onnx.validate(data, rollout, expected_step=run["total_steps"]) == []


H = "ab" * 32
"""A well-formed sha256 hex digest."""


@pytest.mark.parametrize(
    "path,value,problem",
    [
        (
            "format",
            "zero2robot-run/1",
            "not a zero2robot-run/3 record (format is 'zero2robot-run/1')",
        ),
        ("command", 3, "command must be the training command line, a string"),
        ("total_steps", 0, "total_steps must be a positive integer, got 0"),
        ("total_steps", True, "total_steps must be a positive integer, got True"),
        ("wall_clock_s", "1", "wall_clock_s must be a number, got '1'"),
        (
            "emergence_step",
            2.5,
            "emergence_step must be an integer or null, got 2.5",
        ),
        (
            "emergence_step",
            DELETE,
            "emergence_step must be an integer or null, got 'absent'",
        ),
        (
            "evaluation.hero_seed",
            "2",
            "evaluation must hold integers eval_seed, "
            "curve_episodes, final_episodes, hero_seed and hero_rule",
        ),
        (
            "evaluation.hero_rule",
            None,
            "evaluation.hero_rule must say how the hero start was chosen",
        ),
        (
            "evaluation.curve_episodes",
            0,
            "evaluation.curve_episodes and final_episodes must be positive",
        ),
        (
            "evaluation.final_episodes",
            0,
            "evaluation.curve_episodes and final_episodes must be positive",
        ),
        ("baselines", [], "baselines must map stand, random, trot to Aggregates"),
        ("hero.of", None, "hero must be {seed, rank, of, summary}"),
        ("hero.rank", 0, "hero.rank must be 1..4"),
        ("hero.rank", 5, "hero.rank must be 1..4"),
        (
            "hero.summary.length",
            0,
            "hero.summary.length must be a positive integer, got 0",
        ),
        ("snapshots", {}, "snapshots must be a list of {step, onnx, rollout, sha256}"),
        (
            "snapshots.0.step",
            "2000",
            "snapshots[0] must be {step, onnx, rollout, sha256} with an integer step",
        ),
        (
            "snapshots.0.onnx",
            "walk_actor.onnx",
            "snapshots[0].onnx must be "
            "snapshots/step_002000/walk_actor.onnx, got 'walk_actor.onnx'",
        ),
        (
            "snapshots.0.rollout",
            None,
            "snapshots[0].rollout must be "
            "snapshots/step_002000/hero_rollout.json, got None",
        ),
        (
            "snapshots.0.sha256.onnx",
            H.upper(),
            "snapshots[0].sha256 must map onnx and rollout to 64-digit hex digests",
        ),
        (
            "snapshots.0.sha256.rollout",
            H[:-1],
            "snapshots[0].sha256 must map onnx and rollout to 64-digit hex digests",
        ),
        (
            "artifact_sha256.train.log",
            DELETE,
            "artifact_sha256 must map exactly "
            "walk_actor.onnx, hero_rollout.json, training_curve.csv, "
            "training_evals.csv, train.log to 64-digit hex digests",
        ),
        (
            "artifact_sha256.walk_actor.onnx",
            "g" * 64,
            "artifact_sha256 must map "
            "exactly walk_actor.onnx, hero_rollout.json, training_curve.csv, "
            "training_evals.csv, train.log to 64-digit hex digests",
        ),
        ("sha256", {}, "sha256 must map repo-relative paths to 64-digit hex digests"),
    ],
)
def test_one_wrong_field_of_the_run_record_is_one_problem(run, path, value, problem):
    if path.startswith("artifact_sha256."):  # its keys are file names, with dots
        bad = copy.deepcopy(run)
        key = path.split(".", 1)[1]
        if value is DELETE:
            del bad["artifact_sha256"][key]
        else:
            bad["artifact_sha256"][key] = value
    else:
        bad = changed(run, path, value)
    assert run_record.validate(bad) == [problem]


def with_snapshot_step(run: dict, i: int, step: int) -> dict:
    """`run` with snapshot i moved to `step`, its files named for that step."""
    out = copy.deepcopy(run)
    folder = run_record.snapshot_dir(step)
    out["snapshots"][i].update(
        step=step,
        onnx=f"{folder}/walk_actor.onnx",
        rollout=f"{folder}/hero_rollout.json",
    )
    return out


def test_snapshots_come_in_order_before_the_end_of_training(run):
    assert len(run["snapshots"]) >= 2
    first, total = run["snapshots"][0]["step"], run["total_steps"]
    assert run_record.validate(with_snapshot_step(run, 1, first)) == [
        f"snapshots[1].step {first} must increase and stay below total_steps"
    ]
    last = len(run["snapshots"]) - 1
    assert run_record.validate(with_snapshot_step(run, last, total)) == [
        f"snapshots[{last}].step {total} must increase and stay below total_steps"
    ]
    assert run_record.validate(with_snapshot_step(run, 0, 0)) == [
        "snapshots[0].step 0 must increase and stay below total_steps"
    ]
    assert run_record.validate(with_snapshot_step(run, last, total - 1)) == []
    assert run_record.snapshot_dir(5000) == "snapshots/step_005000"


def test_a_record_that_is_not_an_object_names_its_type():
    assert run_record.validate([]) == [
        "not a zero2robot-run/3 record (format is 'list')"
    ]


@pytest.mark.parametrize(
    "change,problem",
    [
        ({"episodes": 0}, "final.episodes must be a positive integer, got 0"),
        ({"stays_up": 5}, "final.stays_up must be an integer from 0 to 4, got 5"),
        ({"stays_up": -1}, "final.stays_up must be an integer from 0 to 4, got -1"),
        (
            {"stays_up_frac": 0.3},
            "final.stays_up_frac must be stays_up / episodes, got 0.3",
        ),
        ({"length_mean": None}, "final.length_mean must be a finite number, got None"),
        (
            {"episode_return": 1.0},
            "final.episode_return must map mean, sd, median, "
            "iqm, iqm_low, iqm_high, min, max to numbers",
        ),
        (
            {"forward_distance.iqm_low": float("nan")},
            "final.forward_distance.iqm_low must be a finite number, got nan",
        ),
        ({"per_start": []}, "final.per_start must list 4 episode summaries, has 0"),
        ({"per_start": {}}, "final.per_start must list 4 episode summaries, has dict"),
        (
            {"per_start.1.terminated": 0},
            "final.per_start[1].terminated must be true or false, got 0",
        ),
        (
            {"per_start.2.episode_return": float("inf")},
            "final.per_start[2].episode_return must be a finite number, got inf",
        ),
        ({"per_start.0.seed": DELETE}, "final.per_start[0] lacks seed"),
        ({"per_start.3": 4}, "final.per_start[3] must be an episode summary object"),
        (
            {"per_start.0.length": 1.0},
            "final.per_start[0].length must be a positive integer, got 1.0",
        ),
        (
            {"per_start.0.length": -3},
            "final.per_start[0].length must be a positive integer, got -3",
        ),
    ],
)
def test_one_wrong_field_of_an_aggregate_is_one_problem(run, change, problem):
    ((path, value),) = change.items()
    bad = changed(run["final"], path, value)
    assert episode.aggregate_problems("final", bad, 4) == [problem]


def test_an_aggregate_without_its_keys_or_an_object_says_so(run):
    keys = ", ".join(
        (*episode.AGGREGATE_KEYS[:-1], *episode.MEASURES, episode.AGGREGATE_KEYS[-1])
    )
    assert episode.aggregate_problems("x", None) == [
        f"x must be an Aggregate object ({keys})"
    ]
    assert episode.aggregate_problems("x", changed(run["final"], "per_start", DELETE))
    assert episode.aggregate_problems(
        "x", {k: v for k, v in run["final"].items() if k not in ("episodes", "sd")}
    ) == ["x lacks episodes"]
    assert episode.aggregate_problems("x", run["final"]) == []  # no count to match
    assert episode.aggregate_problems("x", run["final"], 5) == [
        "x.episodes is 4, but the evaluation has 5 starts"
    ]


@pytest.mark.parametrize(
    "value,number,integer",
    [
        (1, True, True),
        (1.5, True, False),
        (-0.0, True, False),
        (True, False, False),
        (float("nan"), False, False),
        (float("inf"), False, False),
        ("1", False, False),
        (None, False, False),
    ],
)
def test_numbers_and_integers(value, number, integer):
    assert episode.is_number(value) is number
    assert episode.is_int(value) is integer


@pytest.mark.parametrize(
    "path,value,problem",
    [
        ("format", "x", "not a zero2robot-rollout/1 file (format is 'x')"),
        (
            "spec.feet",
            "FL",
            "spec must be the env spec (observation, mjcf, "
            "control_period, act_dim, obs_dim, ...)",
        ),
        (
            "spec.act_dim",
            8.0,
            "spec must be the env spec (observation, mjcf, "
            "control_period, act_dim, obs_dim, ...)",
        ),
        (
            "spec.obs_dim",
            DELETE,
            "spec must be the env spec (observation, "
            "mjcf, control_period, act_dim, obs_dim, ...)",
        ),
        ("steps", 0, "steps must be a positive integer, got 0"),
        ("seed", "2", "seed must be an integer, got '2'"),
        (
            "qpos.3",
            [0.0] * 14,
            "qpos row 3 has 14 numbers, expected 15 (nq of quadruped.xml)",
        ),
        ("qvel.0", 1.0, "qvel row 0 is not a list of 14 numbers (nv of quadruped.xml)"),
        (
            "qvel.500.13",
            float("nan"),
            "qvel row 500, entry 13 is nan, not a finite number",
        ),
        ("torso_x.2", None, "torso_x row 2 is None, not a finite number"),
        (
            "action.499",
            [0.0] * 9,
            "action row 499 has 9 numbers, expected 8 (the spec's act_dim)",
        ),
        ("reward.7", "1", "reward row 7 is '1', not a finite number"),
        (
            "foot_contact.4",
            [True, False, True],
            "foot_contact row 4 is [True, False, "
            "True], expected 4 booleans (FL, FR, HL, HR)",
        ),
        (
            "foot_contact.5",
            [1, 0, 0, 0],
            "foot_contact row 5 is [1, 0, 0, 0], expected 4 booleans (FL, FR, HL, HR)",
        ),
        (
            "summary.terminated",
            None,
            "summary.terminated must be true or false, got None",
        ),
    ],
)
def test_one_wrong_field_of_the_rollout_is_one_problem(rollout, path, value, problem):
    bad = changed(rollout, path, value)
    assert rollout_format.validate(bad, MODEL.nq, MODEL.nv) == [problem]


QUADRUPED_STATES = (*rollout_format.STATE_FIELDS, "torso_x")
"""A quadruped rollout's per-state fields: every robot's, and its trace torso_x."""


@pytest.mark.parametrize("field", ["qpos", "torso_x", "action", "foot_contact"])
def test_a_field_with_the_wrong_row_count_names_both_counts(rollout, field):
    bad = copy.deepcopy(rollout)
    bad[field] = bad[field][:-1]
    count = 501 if field in QUADRUPED_STATES else 500
    assert rollout_format.validate(bad, MODEL.nq, MODEL.nv) == [
        f"{field} must have {count} rows for 500 steps, has {count - 1}"
    ]
    bad[field] = None
    assert rollout_format.validate(bad, MODEL.nq, MODEL.nv) == [
        f"{field} must have {count} rows for 500 steps, has NoneType"
    ]


def test_a_rollout_that_is_not_an_object_names_its_type():
    assert rollout_format.validate("x", 15, 14) == [
        "not a zero2robot-rollout/1 file (format is 'str')"
    ]


def actor_with(**metadata) -> bytes:
    """The fixture actor with some metadata_props replaced (None: removed)."""
    model = onnx.load(str(RUN / ACTOR))
    props = {p.key: p.value for p in model.metadata_props}
    props.update(metadata)
    del model.metadata_props[:]
    for k, v in props.items():
        if v is not None:
            model.metadata_props.add(key=k, value=v)
    return model.SerializeToString()


def test_one_wrong_metadata_entry_of_the_actor_is_one_problem(rollout):
    mask = json.loads(
        dict((p.key, p.value) for p in onnx.load(str(RUN / ACTOR)).metadata_props)[
            "obs_mask"
        ]
    )
    blind = list(mask)
    blind[20:23] = [0.0, 0.0, 0.0]
    half = list(mask)
    half[21] = 0.0
    spec = dict(rollout["spec"], act_dim=7)
    cases = [
        ({"seed": None}, "metadata_props lack seed"),
        (
            {"env_spec": json.dumps(spec)},
            "metadata env_spec differs from the spec "
            "its hero rollout ran under: the actor and the rollout come from different "
            "runs or env versions",
        ),
        (
            {"env_spec": "{"},
            "metadata env_spec is not JSON: Expecting property name "
            "enclosed in double quotes",
        ),
        ({"obs_mask": "["}, "metadata obs_mask is not JSON: Expecting value"),
        (
            {"obs_mask": json.dumps(mask[:-1])},
            "metadata obs_mask must be a list of 23 numbers",
        ),
        (
            {"obs_mask": json.dumps(mask[:-1] + [True])},
            "metadata obs_mask must be a list of 23 numbers",
        ),
        (
            {"blind_velocity": "yes"},
            'metadata blind_velocity must be "true" or "false", got \'yes\'',
        ),
        (
            {"obs_mask": json.dumps(blind)},
            "metadata blind_velocity is false but "
            "obs_mask hides torso_velocity (entries 20..22)",
        ),
        (
            {"obs_mask": json.dumps(half)},
            "metadata blind_velocity is false but "
            "obs_mask hides torso_velocity (entries 20..22)",
        ),
        (
            {"blind_velocity": "true"},
            "metadata blind_velocity is true but obs_mask "
            "shows torso_velocity (entries 20..22)",
        ),
        (
            {"blind_velocity": "true", "obs_mask": json.dumps(half)},
            "metadata "
            "blind_velocity is true but obs_mask shows torso_velocity (entries 20..22)",
        ),
    ]
    for metadata, problem in cases:
        assert actor_onnx.validate(actor_with(**metadata), rollout) == [problem]
    assert (
        actor_onnx.validate(
            actor_with(blind_velocity="true", obs_mask=json.dumps(blind)), rollout
        )
        == []
    )
    assert actor_onnx.validate(actor_with(), rollout, expected_step=2000) == [
        "metadata step is 6000, but this actor belongs to step 2000: the file comes "
        "from another point of the run"
    ]


# -- what the mutation score (benchmarks/mutation_score.py) found untested -------------


def test_the_run_records_aggregates_are_checked_against_its_starts(run):
    bad = changed(run, "final.stays_up", 9)
    assert run_record.validate(bad) == [
        "final.stays_up must be an integer from 0 to 4, got 9"
    ]
    for where in ("final", "baselines.trot"):
        bad = changed(run, f"{where}.episodes", 3)
        short = bad["final"] if where == "final" else bad["baselines"]["trot"]
        short.update(per_start=short["per_start"][:3], stays_up=0, stays_up_frac=0.0)
        assert run_record.validate(bad) == [
            f"{where}.episodes is 3, but the evaluation has 4 starts"
        ]


def test_the_run_records_edges_are_allowed(run):
    assert run_record.validate(changed(run, "hero.rank", 1)) == []
    assert run_record.validate(changed(run, "hero.rank", 4)) == []
    assert run_record.validate(changed(run, "evaluation.curve_episodes", 1)) == []
    one = changed(run, "total_steps", 1)
    one["snapshots"] = []
    assert run_record.validate(one) == []
    assert run_record.validate(with_snapshot_step(run, 0, 1)) == []
    evaluation = dict(run["evaluation"], final_episodes=1)
    assert run_record._evaluation_problems(evaluation) == []


@pytest.mark.parametrize(
    "value", [{"a.py": "x" * 64}, {"a.py": "X" * 64}, {"a.py": H, "b.py": H[:-1]}]
)
def test_every_file_hash_of_the_run_record_must_be_a_digest(run, value):
    assert run_record.validate(changed(run, "sha256", value)) == [
        "sha256 must map repo-relative paths to 64-digit hex digests"
    ]


def test_each_bad_snapshot_is_reported(run):
    bad = changed(run, "snapshots.0", 5)
    bad["snapshots"][1]["onnx"] = "x"
    folder = run_record.snapshot_dir(bad["snapshots"][1]["step"])
    assert run_record.validate(bad) == [
        "snapshots[0] must be {step, onnx, rollout, sha256} with an integer step",
        f"snapshots[1].onnx must be {folder}/walk_actor.onnx, got 'x'",
    ]


def test_each_bad_part_of_an_aggregate_is_reported(run):
    from common.stats import aggregate

    bad = changed(run["final"], "forward_distance", 1.0)
    bad["episode_return"]["iqm"] = None
    assert episode.aggregate_problems("a", bad) == [
        "a.forward_distance must map mean, sd, median, iqm, iqm_low, iqm_high, min, "
        "max to numbers",
        "a.episode_return.iqm must be a finite number, got None",
    ]
    two = {k: v for k, v in run["final"].items() if k not in ("stays_up", "per_start")}
    assert episode.aggregate_problems("a", two) == ["a lacks stays_up, per_start"]
    short = {k: v for k, v in run["hero"]["summary"].items() if k not in ("seed",)}
    del short["length"]
    assert episode.summary_problems("s", short) == ["s lacks seed, length"]
    one = dict(run["final"]["per_start"][0], length=1)
    assert episode.summary_problems("s", one) == []
    assert episode.aggregate_problems("a", aggregate([one]), 1) == []


def test_the_rollouts_edges_and_every_bad_field_are_reported(rollout):
    one = {k: v for k, v in rollout.items()}
    for field in QUADRUPED_STATES:
        one[field] = rollout[field][:2]
    for field in (*rollout_format.STEP_FIELDS, "foot_contact"):
        one[field] = rollout[field][:1]
    one["steps"] = 1
    assert rollout_format.validate(one, MODEL.nq, MODEL.nv) == []
    bad = dict(rollout, qpos={}, action=rollout["action"][:3])
    assert rollout_format.validate(bad, MODEL.nq, MODEL.nv) == [
        "qpos must have 501 rows for 500 steps, has dict",
        "action must have 500 rows for 500 steps, has 3",
    ]


def actor_edited(edit, **metadata) -> bytes:
    model = onnx.load_model_from_string(actor_with(**metadata))
    edit(model.graph)
    return model.SerializeToString()


def test_the_actors_inputs_and_outputs_are_checked(rollout):
    def batch_of_one(g):
        g.input[0].type.tensor_type.shape.dim[0].dim_value = 1

    def narrow(g):
        g.input[0].type.tensor_type.shape.dim[1].dim_value = 22

    def double_out(g):
        g.output[0].type.tensor_type.elem_type = onnx.TensorProto.DOUBLE

    def renamed_in_double_out(g):
        g.input[0].name = "x"
        for node in g.node:
            node.input[:] = ["x" if i == "obs" else i for i in node.input]
        double_out(g)

    cases = [
        (batch_of_one, {}, ["input 'obs' has shape [1, 23], expected [batch, 23]"]),
        (narrow, {}, ["input 'obs' has shape ['batch', 22], expected [batch, 23]"]),
        (double_out, {}, ["output 'action' is DOUBLE, expected FLOAT"]),
        (
            renamed_in_double_out,
            {"seed": None, "step": None},
            [
                "inputs are ['x'], expected one named 'obs'",
                "output 'action' is DOUBLE, expected FLOAT",
                "metadata_props lack seed, step",
            ],
        ),
    ]
    for edit, metadata, problems in cases:
        assert actor_onnx.validate(actor_edited(edit, **metadata), rollout) == problems


def test_an_actor_that_is_not_onnx_or_not_this_rollouts_is_refused(rollout):
    [problem] = actor_onnx.validate(b"not a model", rollout)
    assert problem.startswith("not a loadable ONNX model (") and problem.endswith(
        "): the file is truncated or corrupt; rerun the training command or restore "
        "it from git"
    )
    other = copy.deepcopy(rollout)
    other["action"][3][2] += 1e-3
    recorded = other["action"][3]
    [problem] = actor_onnx.validate((RUN / ACTOR).read_bytes(), other)
    assert problem.startswith("on the hero rollout's observation 3 it acts [")
    assert problem.endswith(
        f"but the rollout recorded {recorded} (max difference 0.001 > 1e-06): the "
        "actor is not the policy that recorded this rollout"
    )


def test_an_env_without_a_velocity_block_has_no_blind_velocity_rule(rollout):
    """A second robot's spec may have no torso_velocity: the mask rule is skipped."""
    spec = copy.deepcopy(rollout["spec"])
    spec["observation"] = [
        b for b in spec["observation"] if b["name"] != actor_onnx.VELOCITY_BLOCK
    ]
    other = dict(rollout, spec=spec)
    data = actor_with(env_spec=json.dumps(spec), blind_velocity="true")
    assert actor_onnx.validate(data, other) == []
