"""The yardsticks hold their bars on the 500-step episode, and evaluate() reports what
happened.

Bars from issue 2: stand stays up and moves < 0.05 m; the trot stays up and walks >= 1.5
m; random does not walk: thrashing jitters the body a few tenths of a metre either way,
so the bar is on the mean over 20 seeds (near zero) and on the table's own seed 0.
"""

from __future__ import annotations

import importlib
import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from common.envs.quadruped import QuadrupedEnv, evaluate
from common.envs.quadruped import config as C
from common.envs.quadruped.baselines import (
    BASELINES,
    make_random,
    make_trot,
    run_baselines,
    stand,
)

SEEDS = (0, 1, 2)


def _assert_consistent(stats, seed):
    """What evaluate() reports agrees with itself."""
    assert stats.seed == seed
    assert 1 <= stats.length <= C.EPISODE_STEPS
    assert stats.terminated == (stats.length < C.EPISODE_STEPS)
    assert stats.mean_forward_velocity == pytest.approx(
        stats.forward_distance / (stats.length * C.CONTROL_PERIOD)
    )
    assert list(stats.term_returns) == list(C.REWARD_WEIGHTS)
    assert stats.episode_return == pytest.approx(
        sum(stats.term_returns.values()), abs=1e-9
    )
    assert len(stats.foot_contacts) == stats.length
    assert all(
        len(row) == 4 and all(isinstance(c, bool) for c in row)
        for row in stats.foot_contacts
    )


@pytest.mark.parametrize("seed", SEEDS)
def test_stand_stays_up_and_still(seed):
    stats = evaluate(stand, seed)
    _assert_consistent(stats, seed)
    assert stats.length == C.EPISODE_STEPS and not stats.terminated
    assert abs(stats.forward_distance) < 0.05
    assert stats.term_returns["alive"] == pytest.approx(
        C.REWARD_WEIGHTS["alive"] * C.EPISODE_STEPS
    )
    assert stats.term_returns["action"] == 0.0


@pytest.mark.parametrize("seed", SEEDS)
def test_trot_stays_up_and_walks_past_the_bar(seed):
    stats = evaluate(make_trot(), seed)
    _assert_consistent(stats, seed)
    assert stats.length == C.EPISODE_STEPS and not stats.terminated
    assert stats.forward_distance >= 1.5
    assert stats.episode_return > evaluate(stand, seed).episode_return


def test_trot_is_a_trot():
    """Each foot both swings and stands, and diagonal pairs land together more than
    lateral ones."""
    contacts = np.array(
        evaluate(make_trot(), 0).foot_contacts, dtype=float
    )  # FL FR HL HR
    duty = contacts.mean(axis=0)
    assert np.all((duty > 0.2) & (duty < 0.8)), duty
    corr = np.corrcoef(contacts.T)
    fl, fr, hl, hr = range(4)
    assert corr[fl, hr] > corr[fl, fr] and corr[fr, hl] > corr[fr, hr], corr.round(2)


def test_trot_parameters_are_live():
    """Zero amplitudes give exactly the stand's actions; a bigger sweep gives a
    different gait."""
    still = make_trot(hip_amplitude=0.0, knee_lift=0.0)
    for t in range(50):
        np.testing.assert_array_equal(still(None, t), stand(None, t))
    default, wide = make_trot(), make_trot(hip_amplitude=0.4)
    assert not np.array_equal(default(None, 5), wide(None, 5))
    fast = make_trot(frequency=2.5)
    period_steps = round(1 / (2.5 * C.CONTROL_PERIOD))  # 20 steps per cycle
    np.testing.assert_allclose(fast(None, 3), fast(None, 3 + period_steps), atol=1e-12)
    assert not np.allclose(fast(None, 3), default(None, 3))


def test_random_does_not_walk():
    runs = [evaluate(make_random(seed), seed) for seed in range(20)]
    for seed, stats in enumerate(runs):
        _assert_consistent(stats, seed)
    distances = np.array([s.forward_distance for s in runs])
    assert abs(distances.mean()) < 0.25, distances
    assert abs(distances[0]) < 0.5
    assert distances.max() < 0.5 * make_trot_distance(), (
        "random never comes near the trot's bar"
    )


def make_trot_distance() -> float:
    return evaluate(make_trot(), 0).forward_distance


def test_random_is_seeded_and_in_the_box():
    a, b, c = make_random(4), make_random(4), make_random(5)
    rows_a = np.array([a(None, t) for t in range(100)])
    assert np.array_equal(rows_a, [b(None, t) for t in range(100)])
    assert not np.array_equal(rows_a, [c(None, t) for t in range(100)])
    assert rows_a.min() >= -1.0 and rows_a.max() <= 1.0 and rows_a.std() > 0.4


def test_evaluate_runs_on_a_given_env_and_its_body():
    env = QuadrupedEnv()
    env.set_torso_mass_scale(1.4)
    heavy = evaluate(make_trot(), 0, env=env)
    nominal = evaluate(make_trot(), 0)
    assert heavy.forward_distance != nominal.forward_distance
    seen = []
    evaluate(stand, 0, env=env, on_step=lambda e, a, info: seen.append(info["step"]))
    assert seen == list(
        range(1, C.EPISODE_STEPS + 1)
    )  # on_step saw every step, in order


def test_baselines_table_command(repo_root):
    out = subprocess.run(
        [sys.executable, "-m", "common.envs.quadruped.baselines"],
        cwd=repo_root,
        check=True,
        capture_output=True,
        text=True,
        timeout=120,
    ).stdout
    lines = out.strip().splitlines()
    assert lines[0].split()[:2] == ["policy", "fwd_dist"]
    rows = {line.split()[0]: line for line in lines[2:]}
    assert list(rows) == list(BASELINES) == ["stand", "random", "trot"]
    expected = run_baselines(0)  # the command ran the same episodes in another process
    for name, line in rows.items():
        distance = float(re.search(r"([+-]\d+\.\d+)m ", line).group(1))
        assert distance == pytest.approx(expected[name].forward_distance, abs=5e-4), (
            name
        )
        assert line.rstrip().endswith("yes" if expected[name].terminated else "no")


def test_baselines_json_command_matches_in_process_evaluation(repo_root):
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "common.envs.quadruped.baselines",
            "--json",
            "--seed",
            "1",
        ],
        cwd=repo_root,
        check=True,
        capture_output=True,
        text=True,
        timeout=120,
    ).stdout
    data = json.loads(out)
    assert list(data) == ["stand", "random", "trot"]
    for name, stats in run_baselines(1).items():
        assert data[name] == stats.summary(), name  # bit-identical across processes
    assert data["trot"]["forward_distance"] >= 1.5 and not data["trot"]["terminated"]
    assert math.isfinite(data["random"]["episode_return"])


@pytest.mark.parametrize("robot", ["quadruped", "pendulum"])
@pytest.mark.parametrize("seed", ["-1", str(2**32)])
def test_baselines_command_refuses_a_seed_out_of_range_in_one_line(robot, seed, capsys):
    """BL01, BL02: a seed reset() cannot take is one line naming --seed, exit 2, not
    the env's traceback. In this process, through the command's main; the next test
    runs the real command."""
    main = importlib.import_module(f"common.envs.{robot}.baselines").main
    with pytest.raises(SystemExit) as exit_:
        main(["--seed", seed])
    assert exit_.value.code == 2
    out, err = capsys.readouterr()
    last = err.strip().splitlines()[-1]
    assert f"--seed must be in [0, 2**32) (got {seed})" in last
    assert "Traceback" not in err and not out


@pytest.mark.parametrize("robot", ["quadruped", "pendulum"])
def test_the_real_baselines_command_refuses_a_seed_out_of_range(repo_root, robot):
    """One of those refusals from `python -m common.envs.<robot>.baselines`."""
    seed = "-1"
    done = subprocess.run(
        [sys.executable, "-m", f"common.envs.{robot}.baselines", "--seed", seed],
        cwd=repo_root,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2, done.stderr
    last = done.stderr.strip().splitlines()[-1]
    assert f"--seed must be in [0, 2**32) (got {seed})" in last
    assert "Traceback" not in done.stderr and not done.stdout
