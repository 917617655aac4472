"""How many realistic one-line bugs do the tests catch? A mutation score per module,
measured by mutmut (pyproject.toml's `mutation` extra), not run by CI: it is slow.

    pip install -e '.[test,mutation]'
    python benchmarks/mutation_score.py                   # every target below
    python benchmarks/mutation_score.py claims stats      # some of them
    python benchmarks/mutation_score.py --minutes 20 --children 1 --survivors

mutmut rewrites each function of a module into many copies, each with one small change
(`<` for `<=`, `and` for `or`, a constant off by one, a dropped argument...), and runs
the tests that reach that function once per copy: a copy the tests still pass is a
*survivor*, a bug they would miss. The score is killed / mutants.

Each target runs in a throwaway copy of this tree (in a temporary folder), so mutmut's
`mutants/` folder and its `[tool.mutmut]` settings never touch the worktree, and
common/envs/quadruped/ (whose sha256 the training artifacts pin) stays as it is. Each
target's mutants are checked against a small, fast selection of tests (TARGETS) so a
run fits the shared machine; `--minutes` caps each target, and mutants not reached by
then are reported as not checked rather than counted.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import tomllib
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

TARGETS: dict[str, tuple[str, list[str]]] = {
    # name: (path to mutate, the tests that check it)
    "claims": ("build_site/claims.py", ["tests/test_claims.py"]),
    "values": (
        "build_site/values.py",
        ["tests/test_values.py", "tests/test_build_units.py"],
    ),
    "stats": ("common/stats.py", ["tests/test_stats.py"]),
    "formats": ("common/formats", ["tests/test_formats.py"]),
    "env.py": (
        "common/envs/quadruped/env.py",
        [
            "tests/test_env.py",
            "tests/test_env_shove_and_snapshot.py",
            "tests/test_env_step_details.py",
        ],
    ),
    "env": (
        "common/envs/quadruped",
        [
            "tests/test_env.py",
            "tests/test_env_shove_and_snapshot.py",
            "tests/test_env_step_details.py",
            "tests/test_spec.py",
            "tests/test_rollout.py",
            "tests/test_baselines.py",
        ],
    ),
}

KILLED = {"killed", "timeout", "caught by type check", "segfault"}
"""mutmut's outcomes that mean the tests noticed the change (a mutant that hangs or
crashes the test run is caught too)."""


def project_files() -> list[Path]:
    """The tree as git sees it: tracked files and untracked ones not ignored (so tests
    being written count), paths relative to the repository root."""
    out = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
        cwd=REPO,
        check=True,
        capture_output=True,
    ).stdout.decode()
    return [Path(p) for p in out.split("\0") if p and (REPO / p).is_file()]


def copy_tree(dest: Path) -> None:
    for rel in project_files():
        (dest / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / rel, dest / rel)
    vendor = REPO / ".cache" / "vendor"  # the browser runtimes some builder tests read
    if vendor.is_dir():
        shutil.copytree(vendor, dest / ".cache" / "vendor", symlinks=True)


def configure(project: Path, target: str, tests: list[str]) -> None:
    """Append mutmut's settings to the copy's pyproject.toml: what to mutate, which
    tests check it, and everything else the tests read copied beside the mutants."""
    pyproject = project / "pyproject.toml"
    if "mutmut" in tomllib.loads(pyproject.read_text()).get("tool", {}):
        raise SystemExit(f"{pyproject}: already has [tool.mutmut]")
    others = sorted({p.parts[0] for p in project_files()} - {"tests"})
    settings = {
        "source_paths": [target],
        "also_copy": others + [".cache"],
        "pytest_add_cli_args_test_selection": tests,
        "pytest_add_cli_args": ["-q", "-x", "-p", "no:cacheprovider"],
    }
    lines = ["", "[tool.mutmut]"] + [
        f"{k} = {json.dumps(v)}" for k, v in settings.items()
    ]
    with pyproject.open("a") as f:
        f.write("\n".join(lines) + "\n")


def outcomes(project: Path, mutmut: str) -> dict[str, str]:
    """Each mutant's outcome, by name, from `mutmut results --all true`."""
    out = subprocess.run(
        [mutmut, "results", "--all", "true"],
        cwd=project,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    found = {}
    for line in out.splitlines():
        name, sep, status = line.strip().rpartition(": ")
        if sep:
            found[name] = status
    return found


def measure(name: str, minutes: float, children: int, show: bool) -> dict:
    target, tests = TARGETS[name]
    mutmut = str(Path(sys.executable).with_name("mutmut"))
    with tempfile.TemporaryDirectory(prefix=f"mutation-{name}-") as tmp:
        project = Path(tmp)
        copy_tree(project)
        configure(project, target, tests)
        log = project / "mutmut-run.log"
        try:
            with log.open("w") as f:
                subprocess.run(
                    [mutmut, "run", "--max-children", str(children)],
                    cwd=project,
                    stdout=f,
                    stderr=subprocess.STDOUT,
                    timeout=60 * minutes,
                    env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"},
                )
            capped = False
        except subprocess.TimeoutExpired:
            capped = True
        found = outcomes(project, mutmut)
        if not capped and not any(v != "not checked" for v in found.values()):
            tail = log.read_text(errors="replace")[-3000:]
            raise SystemExit(f"{name}: mutmut checked no mutant; its log ends:\n{tail}")
        survivors = sorted(k for k, v in found.items() if v == "survived")
        untested = sorted(k for k, v in found.items() if v == "no tests")
        diffs = {}
        if show:
            for k in survivors:
                diffs[k] = subprocess.run(
                    [mutmut, "show", k], cwd=project, capture_output=True, text=True
                ).stdout
    counts = Counter(found.values())
    killed = sum(n for status, n in counts.items() if status in KILLED)
    checked = sum(n for status, n in counts.items() if status != "not checked")
    return {
        "target": target,
        "tests": tests,
        "mutants": len(found),
        "checked": checked,
        "killed": killed,
        "outcomes": dict(counts),
        "capped": capped,
        "survivors": survivors,
        "untested": untested,
        "diffs": diffs,
    }


def function_of(mutant: str) -> str:
    """`common.stats.x_describe__mutmut_3` -> `common.stats.describe` (mutmut's names
    mark a method's class with ǁ)."""
    module, _, rest = mutant.rpartition(".")
    name = rest.split("__mutmut_")[0][2:]  # drop "x_", or "xǁ" before a class
    name = name.replace("ǁ", ".")
    return f"{module}.{name}"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("targets", nargs="*", choices=list(TARGETS), default=[])
    p.add_argument("--minutes", type=float, default=15.0, help="cap per target")
    p.add_argument("--children", type=int, default=1, help="mutants run at once")
    p.add_argument("--survivors", action="store_true", help="print each survivor")
    p.add_argument("--json", help="also write the results to this file")
    args = p.parse_args(argv)
    results = {}
    for name in args.targets or TARGETS:
        r = results[name] = measure(name, args.minutes, args.children, args.survivors)
        score = r["killed"] / r["checked"] if r["checked"] else float("nan")
        note = " (capped: not all checked)" if r["capped"] else ""
        print(
            f"{name:8} {r['target']:24} killed {r['killed']}/{r['checked']} checked "
            f"= {score:.0%} of {r['mutants']} mutants{note}; {r['outcomes']}",
            flush=True,
        )
        for function, n in sorted(Counter(map(function_of, r["untested"])).items()):
            print(f"  no selected test reaches {function} ({n} mutants)")
        for k in r["survivors"]:
            print(f"  survived: {k}")
            if k in r["diffs"]:
                print("    " + r["diffs"][k].strip().replace("\n", "\n    "))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
