"""The claim language as a small interpreter: each piece against Python's own `eval`.

A claim is the page's guard against a false sentence, so a bug in the language (`and`
read as `or`, `<=` as `<`, a chain that checks only its first link) would let a false
claim through the build. Every operator and function the language allows is checked
here against Python evaluating the same text over the same values: over truth tables,
over random operands, and over random expressions built from all of them; and every
piece of Python outside the language must be refused, not evaluated.
"""

from __future__ import annotations

import itertools
import random

import pytest

from build_site.claims import ClaimInvalid, evaluate_claim
from build_site.values import ValueUnknown

NS = {
    "run": {
        "a": 3,
        "b": -2.5,
        "zero": 0,
        "yes": True,
        "no": False,
        "name": "trot",
        "pair": [1.5, -4],
        "nested": {"deep": {"x": 0.125}},
    },
    "seeds": [
        {"x": 0.9, "walks": True},
        {"x": -1.1, "walks": False},
        {"x": 0.7, "walks": True},
    ],
    "empty": [],
}


class _Fields(dict):
    """A dict whose keys also read as attributes: the namespace as Python's eval sees
    the claim's `.field` access."""

    __getattr__ = dict.__getitem__


def _as_python(value):
    if isinstance(value, dict):
        return _Fields({k: _as_python(v) for k, v in value.items()})
    if isinstance(value, list):
        return [_as_python(v) for v in value]
    return value


PYTHON_GLOBALS = {
    "__builtins__": {},
    **{f.__name__: f for f in (abs, min, max, all, any, len)},
    **{k: _as_python(v) for k, v in NS.items()},
}


def python(expr: str):
    """("ok", type, value) of Python's eval of `expr`; ("error",) if Python raises."""
    try:
        value = eval(expr, dict(PYTHON_GLOBALS))  # a test oracle over our own text
    except (TypeError, ValueError, ZeroDivisionError, KeyError, IndexError):
        return ("error",)
    return ("ok", dict if type(value) is _Fields else type(value), value)


def claim(expr: str):
    """The same triple from the claim language (its refusals count as errors)."""
    try:
        value = evaluate_claim(expr, NS).value
    except (ClaimInvalid, ValueUnknown):
        return ("error",)
    return ("ok", type(value), value)


def assert_as_python(expr: str) -> None:
    assert claim(expr) == python(expr), expr


OPERANDS = ["True", "False", "0", "1", "2", "-3", "0.0", "0.5", "'trot'", "''", "[]"]
"""Truthy and falsy values of each type a claim meets: the deciding operand of and/or
is returned as Python returns it (a number, not True)."""


@pytest.mark.parametrize("op", ["and", "or"])
@pytest.mark.parametrize("n", [2, 3])
def test_and_or_over_truth_tables_as_python(op, n):
    for operands in itertools.product(OPERANDS, repeat=n):
        assert_as_python(f" {op} ".join(operands))


@pytest.mark.parametrize("operand", OPERANDS + ["run.yes", "run.no", "seeds", "empty"])
def test_not_as_python(operand):
    assert_as_python(f"not {operand}")
    assert_as_python(f"not not {operand}")


def test_and_or_stop_at_the_deciding_operand_as_python():
    """Nothing after it is evaluated: `x > 0 and 1 / x > 2` guards the division."""
    for expr in (
        "run.zero and 1 / run.zero",
        "run.zero != 0 and 1 / run.zero > 2",
        "run.a or 1 / run.zero",
        "False or run.zero or 1 / run.zero",
        "True and run.a and 1 / run.zero",
    ):
        assert_as_python(expr)
    ev = evaluate_claim("run.no and run.a > 0", NS)
    assert ev.value is False and ev.seen == [("run.no", False)]


def test_mixed_precedence_of_not_and_or_as_python():
    names = ["True", "False"]
    for a, b, c in itertools.product(names, repeat=3):
        for form in (
            "{a} or {b} and {c}",
            "not {a} or {b}",
            "not ({a} or {b}) and {c}",
            "{a} and not {b} or {c}",
        ):
            assert_as_python(form.format(a=a, b=b, c=c))


NUMBERS = ["0", "1", "-1", "2", "3", "0.5", "-2.5", "1e-3", "True", "False"]
COMPARISONS = ["<", "<=", ">", ">=", "==", "!="]


@pytest.mark.parametrize("op", COMPARISONS)
def test_each_comparison_as_python(op):
    for a, b in itertools.product(NUMBERS + ["'a'", "'b'", "[1]"], repeat=2):
        assert_as_python(f"{a} {op} {b}")


def test_chained_comparisons_check_every_link_as_python():
    values = ["0", "1", "2"]
    for ops in itertools.product(COMPARISONS, repeat=2):
        for a, b, c in itertools.product(values, repeat=3):
            assert_as_python(f"{a} {ops[0]} {b} {ops[1]} {c}")
    for a, b, c, d in itertools.product(values, repeat=4):
        assert_as_python(f"{a} < {b} <= {c} < {d}")
    # a link that fails stops the chain before the next operand, as in Python
    assert_as_python("2 < 1 < 1 / run.zero")
    assert_as_python("1 < 2 < 1 / run.zero")


@pytest.mark.parametrize("op", ["+", "-", "*", "/"])
def test_arithmetic_over_random_operands_as_python(op):
    rng = random.Random(op)
    pool = NUMBERS + ["run.a", "run.b", "run.zero", "run.pair[0]", "seeds[2].x"]
    for a, b in itertools.product(pool, repeat=2):
        assert_as_python(f"{a} {op} {b}")
    for _ in range(200):
        a = rng.uniform(-1e3, 1e3)
        b = rng.choice([rng.uniform(-5, 5), rng.randint(-9, 9)])
        assert_as_python(f"{a!r} {op} {b!r}")


def test_operator_precedence_and_unary_minus_as_python():
    for expr in (
        "1 + 2 * 3",
        "(1 + 2) * 3",
        "8 / 4 / 2",
        "8 - 4 - 2",
        "-run.a + 1",
        "--run.b",
        "-(run.a - 10)",
        "-run.a * -run.b",
        "2 * -run.b / 4 - -1",
        "-True",
        "-run.pair[1]",
        "-'a'",
    ):
        assert_as_python(expr)


@pytest.mark.parametrize(
    "expr",
    [
        "abs(-2)",
        "abs(run.b)",
        "abs(0.0)",
        "abs(-0.0)",
        "abs(True)",
        "abs('a')",
        "min(3, 1, 2)",
        "max(3, 1, 2)",
        "min(run.pair)",
        "max(run.pair)",
        "min([2, -1.5])",
        "max((2, 7))",
        "min(run.a, run.b)",
        "max(run.a, run.b, run.zero)",
        "min([])",
        "max(1)",
        "min(s.x for s in seeds)",
        "max(s.x for s in seeds)",
        "max(s.x for s in seeds if s.x < 0.8)",
        "all([])",
        "any([])",
        "all([1, 2, 0])",
        "any([0, '', 3])",
        "all(s.walks for s in seeds)",
        "any(s.walks for s in seeds)",
        "all(s.x > -2 for s in seeds)",
        "any(s.x > 1 for s in seeds)",
        "all(s.walks for s in seeds if s.x > 0)",
        "all(x > 0 for x in run.pair)",
        "any(x > 0 for x in (run.a, run.b))",
        "(1, 2) == [1, 2]",
        "(1, 2) == (1, 2)",
        "max((1, 2), (1, 3))",
        "[1, 2] < [1, 3]",
        "len(seeds)",
        "len(empty)",
        "len(run.name)",
        "len(run.nested)",
        "len(run.a)",
        "len([1, 2, 3]) == 3",
    ],
)
def test_each_function_as_python(expr):
    assert_as_python(expr)


def test_len_of_a_generator_counts_its_items():
    """The one addition to Python (claims.py's docstring): a generator handed to a
    function is a list first, so len() counts what the filter keeps."""
    expr = "len(s for s in seeds if s.walks)"
    assert python(expr) == ("error",)
    assert evaluate_claim(expr, NS).value == 2
    assert evaluate_claim("len(s for s in seeds if not s.walks)", NS).value == 1


@pytest.mark.parametrize(
    "expr,value",
    [
        ("run.a", 3),
        ("run.nested.deep.x", 0.125),
        ("run['nested']['deep']['x']", 0.125),
        ("run.nested['deep'].x", 0.125),
        ("seeds[1].x", -1.1),
        ("seeds[1]['walks']", False),
        ("run.pair[1]", -4),
        ("run.name", "trot"),
        ("seeds[0]", {"x": 0.9, "walks": True}),
        ("run.pair", [1.5, -4]),
    ],
)
def test_subscripts_and_attributes_read_the_namespace(expr, value):
    assert_as_python(expr)
    got = evaluate_claim(expr, NS).value
    assert got == value and type(got) is type(value)


@pytest.mark.parametrize(
    "expr,message",
    [
        ("run.c", "run has no 'c'"),
        ("run.nested.deep.y", "run.nested.deep has no 'y'"),
        ("seeds[3].x", "seeds has 3 items"),
        ("seeds[0].z", r"seeds\[0\] has no 'z'"),
        ("run.a.b", "run.a has no 'b'"),
        ("run.a[0]", "run.a is not a list"),
        ("nothing", "the namespace has no 'nothing'"),
        ("all(s.y for s in seeds)", r"seeds\[0\] has no 'y'"),
        ("seeds[0]['z']", r"seeds\[0\] has no 'z'"),
        ("run['nested']['nope']", "run.nested has no 'nope'"),
    ],
)
def test_a_path_that_names_nothing_says_where_it_broke_off(expr, message):
    with pytest.raises(ValueUnknown, match=message):
        evaluate_claim(expr, NS)


def test_the_numbers_read_are_recorded_in_order_once_each():
    ev = evaluate_claim("run.a > run.b and run.a > 1 and seeds[1].x < 0", NS)
    assert ev.value is True
    assert ev.seen == [("run.a", 3), ("run.b", -2.5), ("seeds[1].x", -1.1)]
    assert ev.numbers() == "run.a = 3, run.b = -2.5, seeds[1].x = -1.1"


# -- random expressions from the whole language ---------------------------------------

LEAVES = [
    *NUMBERS,
    "run.a",
    "run.b",
    "run.zero",
    "run.yes",
    "run.no",
    "run.pair[0]",
    "run.pair[1]",
    "run['a']",
    "seeds[0].x",
    "seeds[2]['x']",
    "run.nested.deep.x",
]


def random_expr(rng: random.Random, depth: int) -> str:
    """One random claim over LEAVES, up to `depth` levels of the language's pieces,
    parenthesised so that the text means one tree to both evaluators."""
    if depth == 0 or rng.random() < 0.2:
        return rng.choice(LEAVES)
    sub = lambda: random_expr(rng, depth - 1)
    kind = rng.randrange(9)
    if kind == 0:
        return f"({sub()} {rng.choice('+-*/')} {sub()})"
    if kind == 1:
        ops = [rng.choice(COMPARISONS) for _ in range(rng.randint(1, 3))]
        return "(" + sub() + "".join(f" {op} {sub()}" for op in ops) + ")"
    if kind == 2:
        op = rng.choice([" and ", " or "])
        return "(" + op.join(sub() for _ in range(rng.randint(2, 3))) + ")"
    if kind == 3:
        return f"({rng.choice(['not ', '-'])}{sub()})"
    if kind == 4:
        return f"abs({sub()})"
    if kind == 5:
        fn = rng.choice(["min", "max"])
        args = ", ".join(sub() for _ in range(rng.randint(1, 3)))
        return f"{fn}({args})" if "," in args else f"{fn}([{args}])"
    if kind == 6:
        fn = rng.choice(["all", "any", "len"])
        return f"{fn}([{', '.join(sub() for _ in range(rng.randint(0, 3)))}])"
    if kind == 7:
        fn = rng.choice(["all", "any", "min", "max"])
        body = random_expr(rng, depth - 1).replace("seeds[0]", "s")
        return f"{fn}({body} for s in seeds)"
    return f"({sub()})"


def test_random_claims_evaluate_as_python():
    """Thousands of random expressions mixing every piece: the same value, of the same
    type, or an error in both (a claim that Python cannot evaluate is refused, never
    given a value)."""
    rng = random.Random(27)
    outcomes = {"ok": 0, "error": 0}
    for _ in range(4000):
        expr = random_expr(rng, 4)
        got = claim(expr)
        assert got == python(expr), expr
        outcomes[got[0]] += 1
    assert outcomes["ok"] > 2000 and outcomes["error"] > 100, outcomes


# -- refusals -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "expr",
    [
        "2 ** 3",
        "7 // 2",
        "7 % 2",
        "1 << 2",
        "6 & 3",
        "6 | 3",
        "6 ^ 3",
        "+1",
        "~1",
        "'a' + 'b'",
        "run.pair + run.pair",
        "run.pair * 2",
        "'a' * 3",
        "1 in run.pair",
        "1 not in run.pair",
        "run.a is run.a",
        "run.a is not None",
        "run.a if run.yes else 0",
        "lambda: 1",
        "(lambda: 1)()",
        "[s for s in seeds]",
        "{s for s in seeds}",
        "{k: 1 for k in run}",
        "{'a': 1}",
        "{1, 2}",
        "f'{run.a}'",
        "b'x'",
        "1j",
        "...",
        "round(0.5)",
        "print(1)",
        "__import__('os')",
        "open('/etc/passwd')",
        "getattr(run, 'a')",
        "abs(x=1)",
        "min(*run.pair)",
        "run.name.upper()",
        "seeds.count(1)",
        "min(run.pair).real",
        "[1, 2][0]",
        "seeds[0:2]",
        "seeds[-1]",
        "seeds[run.a]",
        "seeds[True]",
        "seeds[0.5]",
        "(x := 1)",
        "all(s for s in seeds for t in seeds)",
        "all(a for a, b in seeds)",
        "all(s for s in run.a)",
        "all(s for s in run.nested)",
        "1 +",
        "import os",
        "x = 1",
        "",
        "(" * 500 + "1" + ")" * 500,
        "-" * 5000 + "1",
    ],
)
def test_everything_outside_the_language_is_refused(expr):
    with pytest.raises(ClaimInvalid):
        evaluate_claim(expr, NS)


def test_a_refused_claim_names_what_it_used():
    with pytest.raises(ClaimInvalid, match=r"BinOp \('2 \*\* 3'\) is not allowed"):
        evaluate_claim("run.a < 2 ** 3", NS)
    only = "only abs, min, max, all, any, len, sum may be called"
    with pytest.raises(ClaimInvalid, match=only):
        evaluate_claim("sorted(run.pair) == run.pair", NS)
    with pytest.raises(ClaimInvalid, match="the comparison In is not allowed"):
        evaluate_claim("1 in run.pair", NS)
    with pytest.raises(ClaimInvalid, match=r"only a constant index .*\[-1\]"):
        evaluate_claim("seeds[-1].x > 0", NS)
    with pytest.raises(ClaimInvalid, match="cannot evaluate: division by zero"):
        evaluate_claim("run.a / run.zero > 1", NS)
    with pytest.raises(
        ClaimInvalid, match=r"arithmetic needs numbers: 'run.name \+ 1'"
    ):
        evaluate_claim("run.name + 1 > 0", NS)
    with pytest.raises(ClaimInvalid, match=r"'min\(run.pair\)' is not a name, field"):
        evaluate_claim("min(run.pair).real > 0", NS)
    with pytest.raises(ClaimInvalid, match="a generator may have one `for` clause"):
        evaluate_claim("all(s for s in seeds for t in seeds)", NS)
    with pytest.raises(ClaimInvalid, match="the `for` target must be one plain name"):
        evaluate_claim("all(a for a, b in seeds)", NS)
    with pytest.raises(ClaimInvalid, match="run.a is not a list to iterate over"):
        evaluate_claim("all(s for s in run.a)", NS)
    with pytest.raises(ClaimInvalid, match="not an expression: invalid syntax"):
        evaluate_claim("run.a >", NS)
    with pytest.raises(ClaimInvalid, match="nested too deeply to evaluate"):
        evaluate_claim("-" * 5000 + "1", NS)
