"""Chapter 2.7's randomizer: what it draws, what it writes into MuJoCo's model (the
same fields, to the bit, as the env's own setters that the page's controls and the
test bodies use), its training shoves, and its flags."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from sac_helpers import load_randomize

from common.envs.quadruped import QuadrupedEnv

REPO = Path(__file__).resolve().parents[1]
PROGRAM = REPO / "chapters" / "ch2.7_randomize" / "randomize.py"
TINY = (
    "--total_steps 600 --learning_starts 100 --eval_every 200 --eval_episodes 2 "
    "--final_eval_episodes 3 --batch_size 32 --hidden_dim 16 --device cpu --threads 1"
).split()
"""A whole run in seconds. One torch thread, as tests/walk_helpers.py's TINY: 16-wide
networks gain nothing from a second, and under pytest-xdist two threads per run on two
shared cores only fight (randomize.py's default is 2, for its 256-wide networks)."""
FIELDS = (
    "geom_friction",
    "body_mass",
    "body_inertia",
    "actuator_gainprm",
    "actuator_biasprm",
    "actuator_delay",
    "body_subtreemass",
    "dof_invweight0",
    "body_invweight0",
)


@pytest.fixture(scope="module")
def randomize():
    return load_randomize()


def test_the_randomizer_writes_what_the_envs_setters_write(randomize):
    """One source of truth for each body change: the shown randomizer's direct writes
    into MuJoCo's model equal the env's setters (which Live and the test bodies use),
    field by field, derived constants included."""
    body = randomize.Body(friction=0.62, mass_scale=1.17, strength=0.84, latency=2)
    shown, setters = QuadrupedEnv(), QuadrupedEnv()
    randomize.write_body(shown, body)
    setters.set_floor_friction(0.62)
    setters.set_torso_mass_scale(1.17)
    setters.set_motor_strength(0.84)
    setters.set_action_latency(2)
    for name in FIELDS:
        assert np.array_equal(getattr(shown.model, name), getattr(setters.model, name))
    assert (shown.floor_friction, shown.latency_steps) == (0.62, 2)
    assert shown.motor_strength == pytest.approx(0.84)


def test_each_training_episode_draws_a_new_body_inside_the_ranges(randomize):
    cfg, rng = randomize.parse_config([]), np.random.default_rng(0)
    bodies = [randomize.draw_body(cfg, rng) for _ in range(200)]
    for name, low, high in (
        ("friction", cfg.friction_min, cfg.friction_max),
        ("mass_scale", cfg.mass_min, cfg.mass_max),
        ("strength", cfg.strength_min, cfg.strength_max),
    ):
        values = [getattr(b, name) for b in bodies]
        assert low <= min(values) < low + 0.1 * (high - low), name
        assert high - 0.1 * (high - low) < max(values) <= high, name
    assert {b.latency for b in bodies} == set(range(cfg.latency_max + 1))
    env = randomize.training_env(cfg, rng)
    masses = set()
    for _ in range(5):
        randomize.reset_training_episode(env, cfg, rng)
        masses.add(env.torso_mass)
    assert len(masses) == 5  # per episode, not once per run


def test_training_shoves_come_at_the_configured_rate_and_never_at_zero(randomize):
    cfg = randomize.parse_config(["--shove_every", "0.5", "--shove_max", "0.8"])
    env = randomize.ShovedQuadruped(cfg, np.random.default_rng(3))
    scales, steps = [], 4000
    real_shove = env.shove

    def spy(direction, scale=1.0):
        scales.append((direction, scale))
        real_shove(direction, scale)

    env.shove = spy
    env.reset(1)
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(np.zeros(8))
        if terminated or truncated:
            env.reset(1)
    expected = steps * 0.02 / 0.5  # 160
    assert abs(len(scales) - expected) < 4 * np.sqrt(expected)
    assert {d for d, _ in scales} == {-1, 1}
    assert all(0.0 <= s <= 0.8 for _, s in scales)
    calm = randomize.ShovedQuadruped(
        randomize.parse_config(["--shove_every", "0"]), np.random.default_rng(3)
    )
    calm.shove = lambda *a: pytest.fail("shoved with --shove_every 0")
    calm.reset(1)
    for _ in range(200):
        calm.step(np.zeros(8))


BAD_RANGES = [
    (["--friction_min", "1.3"], "--friction_min (1.3) is above --friction_max"),
    (["--mass_min", "nan"], "--mass_min must be a finite number greater than 0"),
    (["--friction_max", "-0.5"], "--friction_max must be a finite number"),
    (["--strength_min", "0"], "--strength_min must be a finite number"),
    (["--latency_max", "5"], "--latency_max must be 0 to 4 control steps"),
    (["--shove_every", "-1"], "--shove_every must be a finite number of at least"),
]
"""Flags randomize.py must refuse, each with what its one line says."""


@pytest.mark.parametrize("argv, says", BAD_RANGES)
def test_a_bad_range_is_one_line_before_any_work(
    randomize, tmp_path, argv, says, capsys, keep_process_state
):
    """In this process, through the flag parsing that main() does before anything
    else: main itself, on the default budget, would train for hours should a refusal
    not come. The real command line is the next test's."""
    out = tmp_path / "run"
    with pytest.raises(SystemExit) as exit_:
        randomize.parse_config([*argv, "--out", str(out)])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    last = err.strip().splitlines()[-1]
    assert last.startswith("randomize.py: error: ") and says in last, err
    assert not out.exists()


def test_a_bad_range_is_refused_by_the_real_command_before_any_work(tmp_path):
    """One of those refusals from `python randomize.py`: exit 2, its one line last,
    no folder."""
    import subprocess

    argv, says = BAD_RANGES[0]
    out = tmp_path / "run"
    done = subprocess.run(
        [sys.executable, str(PROGRAM), *argv, "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    last = done.stderr.strip().splitlines()[-1]
    assert says in last, done.stderr
    assert not out.exists()


SHOVED = [*TINY, "--shove_every", "0.2"]
"""TINY with a training shove about every 0.2 s: an interrupted run must continue
those draws too."""


@pytest.fixture(scope="module")
def whole_run(randomize, tmp_path_factory):
    """A tiny run to the end, in this process (main is the command's): the folder the
    interrupted run's resume must match, and the record the flags are read from."""
    from walk_helpers import process_state_kept

    out = tmp_path_factory.mktemp("whole") / "run"
    with process_state_kept():  # main sets torch's threads and the signal handlers
        assert randomize.main([*SHOVED, "--out", str(out)]) == 0
    return out


def test_a_tiny_run_writes_its_own_actor_and_measures_the_nominal_body(whole_run):
    import json

    record = json.loads((whole_run / "run.json").read_text())
    assert record["actor"] == "randomize_actor.onnx"
    assert (whole_run / "randomize_actor.onnx").is_file()
    assert record["args"]["friction_min"] == 0.5 and record["args"]["latency_max"] == 2
    log = (whole_run / "train.log").read_text()
    assert log.startswith("randomize.py  seed 0") and "friction_min 0.5" in log


def test_an_interrupted_run_resumes_to_the_uninterrupted_runs_actor(
    whole_run, tmp_path
):
    """Ctrl-C mid-run, then --resume: the bodies drawn, the shoves (drawn as the env
    steps, from the run's one generator) and the learning continue bit for bit, so the
    final actor is the uninterrupted run's (made in the test process: the command's
    main, the same bytes)."""
    import signal
    import subprocess

    from walk_helpers import start_as_from_a_terminal

    whole, cut = whole_run, tmp_path / "cut"
    command = [sys.executable, str(PROGRAM), *SHOVED]
    proc = start_as_from_a_terminal([*command, "--out", str(cut)])
    for line in proc.stdout:
        if "step    400/600" in line:
            proc.send_signal(signal.SIGINT)
            break
    proc.communicate(timeout=300)
    assert proc.returncode == 130 and (cut / "checkpoint.pt").is_file()
    subprocess.run([*command, "--out", str(cut), "--resume"], check=True, timeout=300)
    actor = "randomize_actor.onnx"
    assert (whole / actor).read_bytes() == (cut / actor).read_bytes()
    curve = "training_curve.csv"
    assert (whole / curve).read_text() == (cut / curve).read_text()
