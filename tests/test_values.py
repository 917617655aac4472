"""build_site/values.py's path logic: which key formats a statistic, a spread's sign,
yes/no and none, whole numbers, and the messages that say where a path broke off.

The format of each kind of number is FORMATS' business (and its tests'); these tests ask
what holds whatever a row says: a statistic reads as its metric, a spread as its metric
without the sign, and a value that cannot be shown is an error naming its key.
"""

from __future__ import annotations

import pytest

from build_site.values import (
    ValueUnformatted,
    ValueUnknown,
    format_at,
    format_value,
    last_key,
    lookup_text,
    resolve,
)


@pytest.mark.parametrize(
    "parts,key",
    [
        (["forward_distance"], "forward_distance"),
        (["mean"], "mean"),
        (["forward_distance", "mean"], "forward_distance"),
        (["run", "final", "forward_distance", "iqm_low"], "forward_distance"),
        (["seeds", 1, "final", "episode_return", "sd"], "episode_return"),
        (["run", "final", "forward_distance", "sd", "x"], "x"),
        (["seeds", 0], "seeds"),
    ],
)
def test_a_statistic_is_formatted_by_its_metric(parts, key):
    assert last_key(parts) == key


def test_a_statistic_reads_as_its_metric_and_a_spread_without_its_sign():
    ns = {"final": {"forward_distance": {"mean": 1.25, "sd": 0.75, "min": -0.5}}}
    metric = lambda v: format_value("forward_distance", v)
    assert lookup_text(ns, "final.forward_distance.mean") == metric(1.25)
    assert lookup_text(ns, "final.forward_distance.min") == metric(-0.5)
    signed = metric(0.75)
    assert signed[0] == "+", "the distance format is signed"
    assert lookup_text(ns, "final.forward_distance.sd") == signed[1:]
    assert format_at(["final", "forward_distance", "sd"], 0.75) == signed[1:]


def test_yes_no_and_none():
    assert format_value("terminated", True) == "yes"
    assert format_value("terminated", False) == "no"
    assert format_value("forward_distance", False) == "no"
    assert lookup_text({"x": {"budget_steps": None}}, "x.budget_steps") == "none"


def test_a_step_count_must_be_a_whole_number():
    assert format_value("seed", 4.0) == "4"
    with pytest.raises(ValueUnformatted) as e:
        format_value("seed", 2.5)
    assert str(e.value) == "seed: expected a whole number, got 2.5"


def test_a_value_that_is_not_a_number_string_or_yes_no_is_refused_by_name():
    with pytest.raises(ValueUnformatted) as e:
        format_value("final", {"forward_distance": 1.0})
    assert str(e.value) == (
        "final is a dict, not a number, string or yes/no; name one of its fields"
    )


NS = {"run": {"final": {"length": 255, "steps": [1, 2]}, "seed": 0}}


@pytest.mark.parametrize(
    "parts,message",
    [
        (
            ["run", "final", "lenght"],
            "run.final has no 'lenght'; did you mean 'length'?",
        ),
        (["run", "zzz"], "run has no 'zzz'; it has final, seed"),
        (["run", "final", "length", "x"], "run.final.length has no 'x'"),
        (
            ["run", "final", "steps", 2],
            "run.final.steps has 2 items, so [2] names nothing",
        ),
        (["run", "seed", 0], "run.seed is not a list, so [0] names nothing"),
        (["nothing"], "the namespace has no 'nothing'; it has run"),
        ([0], "the namespace is not a list, so [0] names nothing"),
    ],
)
def test_a_path_that_names_nothing_says_exactly_where_it_broke_off(parts, message):
    with pytest.raises(ValueUnknown) as e:
        resolve(NS, parts)
    assert str(e.value) == message
