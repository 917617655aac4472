"""How many realistic one-line bugs do the tests catch? A mutation score per module,
measured by mutmut (pyproject.toml's `mutation` extra), not run by CI: it is slow.

    pip install -e '.[test,mutation]'
    python benchmarks/mutation_score.py                   # every target below
    python benchmarks/mutation_score.py claims stats      # some of them
    python benchmarks/mutation_score.py --minutes 20 --children 1 --survivors
    python benchmarks/mutation_score.py --learner         # the learner and run plumbing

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

`--learner` scores what a reader of the SAC chapters is taught and what a run rests on
(LEARNER_TARGETS): the shown `model`, `replay`, `update` and `train` regions of one copy
of the learner and its loop (the build checks the other copies are the same bytes), the
`env` region of each chapter's program (and chapter 2.7's `randomizer`), and the run's
plumbing. A region target mutates only the functions and classes inside those regions.
Every survivor must have a class in benchmarks/mutation_survivors.toml (equivalent, or a
speed- or message-only change, with one line on why); one without is printed as
UNCLASSIFIED, which means a test is missing or the file is out of date. Run it after
any change to a shown program region (docs/authoring.md).
"""

from __future__ import annotations

import argparse
import ast
import fnmatch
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

RANDOMIZER_TESTS = [
    f"tests/test_randomize.py::{name}"
    for name in (
        "test_the_randomizer_writes_what_the_envs_setters_write",
        "test_each_training_episode_draws_a_new_body_inside_the_ranges",
        "test_training_shoves_come_at_the_configured_rate_and_never_at_zero",
    )
]
"""test_randomize.py's in-process checks of the randomizer, not its whole runs."""

LEARNER_TARGETS: dict[str, tuple[str, tuple[str, ...], list[str]]] = {
    # name: (path to mutate, the regions of it to mutate (all: ()), the tests)
    "learner": (
        "chapters/ch2.2_sac/sac.py",
        ("model", "replay", "update"),
        ["tests/test_learner_contracts.py"],
    ),
    "train": (
        "chapters/ch2.2_sac/sac.py",
        ("train",),
        ["tests/test_training_loop.py"],
    ),
    "env_2.2": (
        "chapters/ch2.2_sac/sac.py",
        ("env",),
        ["tests/test_env_regions.py"],
    ),
    "env_2.5": (
        "chapters/ch2.5_walk/walk.py",
        ("env",),
        ["tests/test_env_regions.py"],
    ),
    "env_2.7": (
        "chapters/ch2.7_randomize/randomize.py",
        ("env", "randomizer"),
        ["tests/test_env_regions.py", *RANDOMIZER_TESTS],
    ),
    "run_folder": ("common/run_folder.py", (), ["tests/test_common_plumbing.py"]),
    "checkpoint": ("common/checkpoint.py", (), ["tests/test_common_plumbing.py"]),
    "onnx_export": ("common/onnx_export.py", (), ["tests/test_onnx_export.py"]),
    "training_run": ("common/training_run.py", (), ["tests/test_training_run.py"]),
}
"""The learner (`model`, `replay`, `update`) and the loop (`train`) are scored once, in
sac.py: walk.py's and randomize.py's copies are the same bytes (the build checks
`same-as=ch2.2_sac/sac.py#...`). The `env` region differs per chapter, so each is
scored in its own program (randomize.py's with its `randomizer`): each target's tests
load the program under its dotted name (tests/sac_helpers.py), or mutmut cannot reach
it."""


SURVIVORS = REPO / "benchmarks" / "mutation_survivors.toml"
"""Each known survivor of --learner by its mutmut name: its class and why."""
SURVIVOR_CLASSES = ("equivalent", "speed-only", "message-only")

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


def module_of(path: str) -> str:
    """The dotted name mutmut gives the file at `path` (chapters/ch2.2_sac/sac.py ->
    chapters.ch2.2_sac.sac); tests must load a script under this name for its
    mutants to be reached."""
    return path.removesuffix(".py").replace("/", ".")


def region_patterns(path: str, names: tuple[str, ...]) -> list[str]:
    """mutmut name patterns for every function and method defined inside the regions
    `names` of `path`: the only mutants a region target runs and counts."""
    from build_site.regions import parse_regions
    from common.diagnostics import Diagnostics

    file, diags = REPO / path, Diagnostics(REPO)
    text = file.read_text()
    found = parse_regions(text, file, file.name, diags)
    if diags.failed():
        raise SystemExit(diags.report())
    spans = []
    for name in names:
        region = found.get(f"{file.name}#{name}")
        if region is None:
            raise SystemExit(f"{path}: error[region-missing]: no region {name!r}")
        spans.append((region.first_line, region.last_line))
    module, patterns = module_of(path), []
    for node in ast.parse(text).body:
        if not any(a <= node.lineno <= b for a, b in spans):
            continue
        if isinstance(node, ast.FunctionDef):
            patterns.append(f"{module}.x_{node.name}__mutmut_*")
        elif isinstance(node, ast.ClassDef):
            patterns.append(f"{module}.xǁ{node.name}ǁ*")
    return patterns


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


def measure(
    name: str,
    target: str,
    regions: tuple[str, ...],
    tests: list[str],
    *,
    minutes: float,
    children: int,
    show: bool,
) -> dict:
    """Mutate `target` (only inside `regions`, when named) in a throwaway copy of the
    tree and check each mutant against `tests`: the counts, and each survivor."""
    patterns = region_patterns(target, regions) if regions else []
    mutmut = str(Path(sys.executable).with_name("mutmut"))
    with tempfile.TemporaryDirectory(prefix=f"mutation-{name}-") as tmp:
        project = Path(tmp)
        copy_tree(project)
        configure(project, target, tests)
        log = project / "mutmut-run.log"
        try:
            with log.open("w") as f:
                subprocess.run(
                    [mutmut, "run", "--max-children", str(children), *patterns],
                    cwd=project,
                    stdout=f,
                    stderr=subprocess.STDOUT,
                    timeout=60 * minutes,
                    env={
                        **os.environ,
                        "PYTHONDONTWRITEBYTECODE": "1",
                        # one torch thread per mutant: the machine is shared, and
                        # the learner's networks are too small to gain from more
                        "OMP_NUM_THREADS": "1",
                    },
                )
            capped = False
        except subprocess.TimeoutExpired:
            capped = True
        found = outcomes(project, mutmut)
        if patterns:
            found = {
                k: v
                for k, v in found.items()
                if any(fnmatch.fnmatchcase(k, p) for p in patterns)
            }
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
        "regions": list(regions),
        "patterns": patterns or [f"{module_of(target)}.*"],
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


def survivor_classes() -> dict[str, dict]:
    """benchmarks/mutation_survivors.toml: {mutant name: {class, why}}, each checked."""
    table = tomllib.loads(SURVIVORS.read_text())
    for mutant, entry in table.items():
        if entry.get("class") not in SURVIVOR_CLASSES or not entry.get("why"):
            raise SystemExit(
                f"{SURVIVORS.relative_to(REPO)}: error[survivor-class]: {mutant} needs "
                f"class (one of {', '.join(SURVIVOR_CLASSES)}) and why"
            )
    return table


def report(name: str, r: dict, classes: dict[str, dict] | None) -> None:
    """One target's line, what no selected test reaches, and each survivor (with its
    class, when `classes` is given)."""
    score = r["killed"] / r["checked"] if r["checked"] else float("nan")
    note = " (capped: not all checked)" if r["capped"] else ""
    where = r["target"] + (f"#{','.join(r['regions'])}" if r["regions"] else "")
    print(
        f"{name:12} {where:42} killed {r['killed']}/{r['checked']} checked "
        f"= {score:.0%} of {r['mutants']} mutants{note}; {r['outcomes']}",
        flush=True,
    )
    for function, n in sorted(Counter(map(function_of, r["untested"])).items()):
        print(f"  no selected test reaches {function} ({n} mutants)")
    for k in r["survivors"]:
        if classes is None:
            print(f"  survived: {k}")
        elif k in classes:
            print(f"  survived: {k}  [{classes[k]['class']}: {classes[k]['why']}]")
        else:
            print(
                f"  survived: {k}  [UNCLASSIFIED: add a test, or a class to "
                f"{SURVIVORS.relative_to(REPO)}]"
            )
        if k in r["diffs"]:
            print("    " + r["diffs"][k].strip().replace("\n", "\n    "))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    names = [*TARGETS, *LEARNER_TARGETS]
    p.add_argument("targets", nargs="*", help=f"some of: {', '.join(names)}")
    p.add_argument(
        "--learner",
        action="store_true",
        help="the shown learner and the run plumbing (LEARNER_TARGETS), with classes",
    )
    p.add_argument("--minutes", type=float, default=15.0, help="cap per target")
    p.add_argument("--children", type=int, default=1, help="mutants run at once")
    p.add_argument("--survivors", action="store_true", help="print each survivor")
    p.add_argument("--json", help="also write the results to this file")
    args = p.parse_args(argv)
    unknown = [t for t in args.targets if t not in names]
    if unknown:  # (argparse's choices refuse an empty list for nargs="*")
        p.error(f"unknown target {', '.join(unknown)}: choose from {', '.join(names)}")
    chosen = args.targets or (list(LEARNER_TARGETS) if args.learner else list(TARGETS))
    scored = args.learner or set(chosen) & set(LEARNER_TARGETS)
    classes = survivor_classes() if scored else None
    results = {}
    for name in chosen:
        if name in LEARNER_TARGETS:
            target, regions, tests = LEARNER_TARGETS[name]
        else:
            (target, tests), regions = TARGETS[name], ()
        r = results[name] = measure(
            name,
            target,
            regions,
            tests,
            minutes=args.minutes,
            children=args.children,
            show=args.survivors,
        )
        report(name, r, classes)
    if classes is not None:
        survivors = {k for r in results.values() for k in r["survivors"]}
        print(f"{len(survivors - set(classes))} unclassified survivors")
        # what was scored whole: a region target's functions, not the rest of its file
        scored = [p for r in results.values() if not r["capped"] for p in r["patterns"]]
        for k in sorted(set(classes) - survivors):  # killed now, or renumbered
            if any(fnmatch.fnmatchcase(k, p) for p in scored):
                print(f"  {SURVIVORS.relative_to(REPO)}: {k} no longer survives")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
