"""build_site/values.py's logic whatever each kind's format says: a spread's sign,
yes/no and none, whole numbers, a value that is not a number, and the messages that say
where a path broke off (each found by benchmarks/mutation_score.py, a change the rest of
the suite let through)."""

from __future__ import annotations

import pytest

from build_site.values import (
    ValueUnformatted,
    ValueUnknown,
    format_at,
    format_kind,
    lookup_text,
    resolve,
)
from common.formats import kinds as k


def test_a_spread_reads_as_its_kind_without_its_sign():
    signed = format_kind(k.METRES, 0.75)
    assert signed[0] == "+", "the distance format is signed"
    assert format_kind(k.spread(k.METRES), 0.75) == signed[1:]
    assert format_kind(k.spread(k.METRES), -0.75) == signed[1:]


def test_yes_no_and_none():
    kinds = {"x": {"flag": k.METRES, "budget_steps": k.STEPS}}
    assert format_at(kinds, ["x", "flag"], True) == "yes"
    assert format_at(kinds, ["x", "flag"], False) == "no"
    assert lookup_text({"x": {"budget_steps": None}}, kinds, "x.budget_steps") == (
        "none"
    )


def test_a_step_count_must_be_a_whole_number():
    assert format_kind(k.ID, 4.0) == "4"
    with pytest.raises(ValueUnformatted) as e:
        format_kind(k.ID, 2.5)
    assert str(e.value) == f"{k.ID}: expected a whole number, got 2.5"


def test_a_value_that_is_not_a_number_string_or_yes_no_is_refused_by_name():
    with pytest.raises(ValueUnformatted) as e:
        format_at({}, ["run", "final"], {"forward_distance": 1.0})
    assert str(e.value) == (
        "run.final is a dict, not a number, string or yes/no; name one of its fields"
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
