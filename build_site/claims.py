"""Claims: what the prose asserts about the run, as expressions the build evaluates.

An expression is Python syntax, but it is never handed to `eval`: this module walks its
syntax tree and allows only what a claim needs — names and `.field` / `[index]` access
into the chapter's namespace, numbers and strings, comparisons (chained too),
`and`/`or`/`not`, `+ - * /`, unary minus, the functions abs/min/max/all/any/len, and
generator expressions over lists (`all(s.forward_distance > 0.5 for s in seeds)`).
Anything else is refused. What it allows means what it means in Python
(tests/test_claims.py checks each piece against `eval`), with one addition: a generator
handed to a function is a list first, so `len(s for s in seeds if s.walks)` counts.

While it evaluates, it records every number it read with the path it came from, so a
false claim can say which numbers made it false.
"""

from __future__ import annotations

import ast
import operator
from dataclasses import dataclass, field

from .values import ValueUnknown, resolve

_COMPARE = {
    ast.Lt: operator.lt,
    ast.LtE: operator.le,
    ast.Gt: operator.gt,
    ast.GtE: operator.ge,
    ast.Eq: operator.eq,
    ast.NotEq: operator.ne,
}
_BINARY = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
}
_FUNCTIONS = {
    "abs": abs,
    "min": min,
    "max": max,
    "all": all,
    "any": any,
    "len": len,
    "sum": sum,  # pooled counts: sum(s.stays_up for s in ...)
}


class ClaimInvalid(ValueError):
    """The expression uses syntax outside the allowed set, or fails to evaluate."""


@dataclass
class Evaluation:
    value: object
    seen: list[tuple[str, object]] = field(default_factory=list)
    """(path, value) of every namespace value read, in order, without repeats."""

    def numbers(self) -> str:
        return ", ".join(f"{path} = {value!r}" for path, value in self.seen)


def evaluate_claim(expr: str, namespace: dict) -> Evaluation:
    """Evaluate `expr` over `namespace`; ClaimInvalid or ValueUnknown if it cannot
    be."""
    ev = _Evaluator(namespace)
    try:  # Python's parser and this walker recurse: a claim nested deep runs out
        tree = ast.parse(expr.strip(), mode="eval")
        value = ev.eval(tree.body, {})
    except SyntaxError as e:
        raise ClaimInvalid(f"not an expression: {e.msg}") from None
    except (RecursionError, MemoryError):
        raise ClaimInvalid(
            "nested too deeply to evaluate: write the claim with fewer levels"
        ) from None
    return Evaluation(value, ev.seen)


class _Evaluator:
    def __init__(self, namespace: dict):
        self.namespace = namespace
        self.seen: list[tuple[str, object]] = []

    def eval(self, node: ast.AST, scope: dict):
        """The value of `node`; `scope` maps generator variables to (value, path)."""
        if isinstance(node, (ast.Name, ast.Attribute, ast.Subscript)):
            value, path = self.access(node, scope)
            if not isinstance(value, (dict, list)) and (path, value) not in self.seen:
                self.seen.append((path, value))
            return value
        if isinstance(node, ast.Constant) and isinstance(
            node.value, (int, float, str, bool, type(None))
        ):
            return node.value
        if isinstance(node, ast.Compare):
            left = self.eval(node.left, scope)
            for op, right_node in zip(node.ops, node.comparators):
                if type(op) not in _COMPARE:
                    raise ClaimInvalid(
                        f"the comparison {type(op).__name__} is not allowed"
                    )
                right = self.eval(right_node, scope)
                if not self.apply(_COMPARE[type(op)], left, right):
                    return False
                left = right
            return True
        if isinstance(node, ast.BoolOp):
            # as Python: the first operand that decides (a falsy one for `and`, a
            # truthy one for `or`) or else the last, and nothing evaluated after it
            stop_on = not isinstance(node.op, ast.And)
            for operand in node.values:
                value = self.eval(operand, scope)
                if bool(value) is stop_on:
                    return value
            return value
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.Not, ast.USub)):
            operand = self.eval(node.operand, scope)
            return (
                (not operand)
                if isinstance(node.op, ast.Not)
                else self.apply(operator.neg, operand)
            )
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            left, right = self.eval(node.left, scope), self.eval(node.right, scope)
            if not all(isinstance(v, (int, float)) for v in (left, right)):
                raise ClaimInvalid(f"arithmetic needs numbers: {ast.unparse(node)!r}")
            return self.apply(_BINARY[type(node.op)], left, right)
        if isinstance(node, ast.Call):
            return self.call(node, scope)
        if isinstance(node, (ast.List, ast.Tuple)):
            items = [self.eval(e, scope) for e in node.elts]
            return items if isinstance(node, ast.List) else tuple(items)
        raise ClaimInvalid(
            f"{type(node).__name__} ({ast.unparse(node)!r}) is not allowed in a claim"
        )

    def access(self, node: ast.AST, scope: dict) -> tuple[object, str]:
        """A value read from the namespace or a generator variable, with its path."""
        if isinstance(node, ast.Name):
            if node.id in scope:
                return scope[node.id]
            return resolve(self.namespace, [node.id]), node.id
        if isinstance(node, ast.Attribute):
            base, path = self.access(node.value, scope)
            return self.step(base, path, node.attr), f"{path}.{node.attr}"
        if isinstance(node, ast.Subscript):
            base, path = self.access(node.value, scope)
            index = node.slice
            if not (
                isinstance(index, ast.Constant)
                and isinstance(index.value, (int, str))
                and not isinstance(index.value, bool)
            ):
                raise ClaimInvalid(
                    f"only a constant index is allowed, not [{ast.unparse(index)}]"
                )
            if isinstance(index.value, int):
                return self.step(base, path, index.value), f"{path}[{index.value}]"
            return self.step(base, path, index.value), f"{path}.{index.value}"
        raise ClaimInvalid(f"{ast.unparse(node)!r} is not a name, field or item")

    @staticmethod
    def step(base, path: str, part):
        try:
            return resolve(base, [part])
        except ValueUnknown as e:
            raise ValueUnknown(str(e).replace("the namespace", path, 1)) from None

    def call(self, node: ast.Call, scope: dict):
        if (
            not (isinstance(node.func, ast.Name) and node.func.id in _FUNCTIONS)
            or node.keywords
        ):
            raise ClaimInvalid(
                f"only {', '.join(_FUNCTIONS)} may be called, without keywords"
            )
        fn = _FUNCTIONS[node.func.id]
        if len(node.args) == 1 and isinstance(node.args[0], ast.GeneratorExp):
            return self.apply(fn, self.generate(node.args[0], scope))
        return self.apply(fn, *[self.eval(a, scope) for a in node.args])

    def generate(self, node: ast.GeneratorExp, scope: dict) -> list:
        """The generator's values, eagerly (claims iterate over short lists)."""
        if len(node.generators) != 1:
            raise ClaimInvalid("a generator may have one `for` clause")
        gen = node.generators[0]
        if not isinstance(gen.target, ast.Name) or gen.is_async:
            raise ClaimInvalid("the `for` target must be one plain name")
        if isinstance(gen.iter, (ast.Name, ast.Attribute, ast.Subscript)):
            items, path = self.access(gen.iter, scope)
        else:
            items, path = self.eval(gen.iter, scope), ast.unparse(gen.iter)
        if not isinstance(items, (list, tuple)):
            raise ClaimInvalid(f"{path} is not a list to iterate over")
        out = []
        for i, item in enumerate(items):
            inner = {**scope, gen.target.id: (item, f"{path}[{i}]")}
            if all(self.eval(cond, inner) for cond in gen.ifs):
                out.append(self.eval(node.elt, inner))
        return out

    @staticmethod
    def apply(fn, *args):
        try:
            return fn(*args)
        except (TypeError, ValueError, ZeroDivisionError) as e:
            raise ClaimInvalid(f"cannot evaluate: {e}") from None
