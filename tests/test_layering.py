"""The layers' arrows point one way: common/ imports nothing from tools/, build_site/
or chapters/ (docs: ../DESIGN's "the data flow"). Read off every module's import
statements, relative ones resolved, and a late import inside a function counts too."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
ABOVE_COMMON = ("tools", "build_site", "chapters")


def module_name(path: Path) -> str:
    parts = path.relative_to(REPO).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(text: str, module: str, is_package: bool) -> list[tuple[int, str]]:
    """(line, module) for every import in `text`, the source of `module`, relative
    imports made absolute; `importlib.import_module("...")` with a literal name counts
    as an import."""
    package = module.split(".") if is_package else module.split(".")[:-1]
    found = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                name = ".".join([*base, node.module] if node.module else base)
            else:
                name = node.module or ""
            found.append((node.lineno, name))
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr == "import_module"
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
        ):
            found.append((node.lineno, node.args[0].value))
    return found


def upward(text: str, module: str, is_package: bool = False) -> list[tuple[int, str]]:
    return [
        (line, name)
        for line, name in imported_modules(text, module, is_package)
        if name.split(".")[0] in ABOVE_COMMON
    ]


def test_common_imports_nothing_above_it():
    files = sorted((REPO / "common").rglob("*.py"))
    assert len(files) > 20  # the walk found the package, not an empty folder
    found = [
        f"{f.relative_to(REPO)}:{line}: imports {name}"
        for f in files
        for line, name in upward(
            f.read_text(encoding="utf-8"), module_name(f), f.name == "__init__.py"
        )
    ]
    assert found == []


@pytest.mark.parametrize(
    "source",
    [
        "from tools.sweep import load_spec\n",
        "import build_site.values\n",
        "def late():\n    from chapters import walk\n",
        "import importlib\nimportlib.import_module('build_site.derived')\n",
    ],
)
def test_the_check_sees_each_way_of_importing_upward(source):
    """Each spelling of an upward import is caught (a relative one cannot climb out
    of the `common` package, so every way out is absolute)."""
    assert upward(source, "common.envs.quadruped.probe")


def test_imports_within_common_pass():
    source = "from ..robot_package import spec_head\nfrom common.atomic import x\n"
    assert upward(source, "common.envs.quadruped.spec") == []
