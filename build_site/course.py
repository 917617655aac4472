"""Reads course.yaml and every listed chapter folder into checked dataclasses.

Everything an author writes is read here, and every problem reported with its file and
line: course.yaml, chapter.md's front matter, meta.yaml (whose `reference_run` must
match run.json and whose claims must hold), wallclock.csv, exercises/exercises.yaml and
the artifacts folder. What cannot be read is left None and the build carries on, to
report the rest in the same run.
"""

from __future__ import annotations

import csv
import difflib
import io
import json
import re
import types
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import get_args, get_origin, get_type_hints

from common.diagnostics import Diagnostics
from common.formats import run_record as R

from .artifacts import Artifacts, check_fresh, load_artifacts
from .chapter_figures import ChapterFigure, Measured, load_modules, measure
from .claims import ClaimInvalid, evaluate_claim
from .derived import DERIVED, KINDS, chapter_namespace, kinds_with
from .player import CompareActor
from .sources import (
    INVALID,
    LineDict,
    check_types,
    escapes,
    line_of,
    load_yaml,
    read_text,
    read_yaml,
)
from .values import ValueUnknown

COURSE_FILE = "course.yaml"
CHAPTERS_DIR = "chapters"
HEADLINE = {"value": str, "label": str}
"""The front matter's optional `headline`: a value path and what the number says."""
FRONT_MATTER = {
    "title": str,
    "number": (str, int, float),
    "phase": str,
    "objectives": list,
    "summary": str,
}
WALLCLOCK_HEADER = ["tier", "machine", "command", "run_record"]
"""`machine` describes a pending tier; a measured one (with a run_record) reads it
there."""
META_KEYS = ("artifacts", "seed_runs", "claims", "figures", "compare")
"""What an author writes in meta.yaml; every number comes from the artifacts
(derived.py). `figures` names the chapter's own figure modules (chapter_figures.py),
`compare` an earlier run whose actor the player offers beside this chapter's."""
COMPARE_KEYS = {"artifacts": str, "label": str}
"""meta.yaml `compare`: the earlier run's folder, and the switch's words for its
actor."""
COMPARE_LABEL_MAX = 40
"""Characters at most in a compare label: it is a button beside "this chapter's gait",
and the pair must share a phone's row."""
_REPOSITORY = re.compile(r"^(?:github\.com/)?([A-Za-z0-9_.-]+)/([A-Za-z0-9_.-]+)$")
"""`<owner>/<name>` of a GitHub repository, `github.com/` in front or not."""
_SLUG = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
COURSE_KEYS = ("title", "description", "repository", "site_branch", "chapters")
SITE_BRANCH = "gh-pages"
"""Where pages.yml pushes the site when course.yaml names no `site_branch`."""
DEFAULT_BRANCHES = ("main", "master")
"""The branches a repository's history lives on; pages.yml checks its own default
branch as well, which the builder cannot know."""
_BRANCH = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_./-]{0,99}$")
"""The characters a branch name may have here (git forbids space, ~^:?*[\\ and control
characters; a leading - reads as an option)."""


@dataclass
class Exercise:
    id: str
    title: str
    question: str
    choices: list[str]
    answer: str
    command: str
    minutes: int | float | str
    """A number of minutes, or a value path (string) into the chapter's namespace."""
    check: str
    lines: dict[str, int] = field(metadata={"derived": True})
    """Field -> line of the first line of its text in exercises.yaml."""


def _yaml_types(hint) -> type | tuple[type, ...]:
    """The type(s) a YAML value needs for a field typed `hint` (list[str] -> list)."""
    if isinstance(hint, types.UnionType):
        return tuple(get_origin(t) or t for t in get_args(hint))
    return get_origin(hint) or hint


EXERCISE_FIELDS = {
    f.name: _yaml_types(get_type_hints(Exercise)[f.name])
    for f in fields(Exercise)
    if not f.metadata.get("derived")
}
"""Each field an exercise in exercises.yaml must have, with the dataclass's own type."""


@dataclass
class Chapter:
    name: str
    folder: Path
    md_path: Path
    front: dict = field(default_factory=dict)
    body: str = ""
    body_line: int = 1
    """Line of chapter.md on which the markdown body (after the front matter) starts."""
    meta_path: Path | None = None
    meta: dict = field(default_factory=dict)
    artifacts: Artifacts | None = None
    figures: dict[str, ChapterFigure] = field(default_factory=dict)
    """The chapter's own figures (meta.yaml `figures`), by name."""
    figures_complete: bool = True
    """False when a module meta.yaml names could not be used (reported): a figure it
    may have drawn is then no error of its own."""
    measured: dict[str, Measured] = field(default_factory=dict)
    """Each own figure's file in the artifacts folder, where there is one that reads."""
    compare: CompareActor | None = None
    """meta.yaml `compare`, where it names a usable run: its actor, for the player."""
    mjcf: Path | None = None
    wallclock_path: Path | None = None
    wallclock: list[dict] | None = None
    exercises_path: Path | None = None
    exercises: list[Exercise] | None = None
    lock_path: Path | None = None
    lock_text: str | None = None
    namespace: dict = field(default_factory=dict)
    kinds: dict = field(default_factory=lambda: KINDS)
    """The kind of every number in the namespace, the own figures' data's included."""

    @property
    def title(self) -> str:
        return str(self.front.get("title", self.name))

    @property
    def number(self) -> str:
        return str(self.front.get("number", ""))


@dataclass
class Course:
    root: Path
    title: str
    description: str
    """What the course is, for its front page."""
    repository: str | None
    site_branch: str
    chapters: list[Chapter]

    @property
    def repo_slug(self) -> str | None:
        """`owner/name` of the published GitHub repository, or None."""
        m = _REPOSITORY.match(self.repository or "")
        return f"{m[1]}/{m[2]}" if m else None


def load_course(root: Path, diags: Diagnostics) -> Course | None:
    """The course at `root`, or None when course.yaml itself cannot be read."""
    path = root / COURSE_FILE
    if not path.is_file():
        diags.error(path, 1, "file-missing", f"no {COURSE_FILE} in {root}")
        return None
    data = read_yaml(
        path,
        diags,
        dict,
        "be a mapping with title, description, repository and chapters",
        {"title": str, "description": str, "chapters": list},
    )
    if data is None:
        return None
    repository = data.get("repository")
    if repository is not None and not (
        isinstance(repository, str) and _REPOSITORY.match(repository)
    ):
        diags.error(
            path,
            line_of(data, "repository"),
            "schema",
            f"repository must be <owner>/<name> (a GitHub repository) or null, "
            f"got {repository!r}",
        )
        repository = None
    _unknown_keys(path, data, diags)
    branch = _site_branch(path, data, diags)
    course = Course(
        root, data["title"], data["description"].strip(), repository, branch, []
    )
    if not data["chapters"]:
        diags.error(
            path,
            line_of(data, "chapters"),
            "schema",
            f"chapters is empty: list the folders under {CHAPTERS_DIR}/ to publish, "
            "in reading order",
        )
    seen, loaded = set(), {}
    for i, name in enumerate(data["chapters"]):
        line = line_of(data["chapters"], i)
        if not isinstance(name, str) or not _SLUG.match(name):
            code = (
                "path-escapes"
                if isinstance(name, str) and ("/" in name or "\\" in name)
                else "schema"
            )
            diags.error(
                path,
                line,
                code,
                f"a chapter is a folder name under {CHAPTERS_DIR}/, got {name!r}",
            )
            continue
        if name in seen:
            diags.error(path, line, "schema", f"chapter {name} is listed twice")
            continue
        seen.add(name)
        folder = root / CHAPTERS_DIR / name
        if escapes(root, folder):
            diags.error(
                path,
                line,
                "path-escapes",
                f"{CHAPTERS_DIR}/{name} links to {folder.resolve()}, "
                "outside the course",
            )
            continue
        if not (folder / "chapter.md").is_file():
            diags.error(
                path,
                line,
                "file-missing",
                f"{CHAPTERS_DIR}/{name}/chapter.md does not exist",
            )
            continue
        course.chapters.append(load_chapter(root, folder, diags, loaded))
    return course


def _unknown_keys(path: Path, data: dict, diags: Diagnostics) -> None:
    """A key course.yaml does not know is a typo (`repositry`) that would otherwise
    switch a feature off in silence: refuse it, naming the nearest known key."""
    for key in data:
        if key in COURSE_KEYS:
            continue
        near = difflib.get_close_matches(str(key), COURSE_KEYS, n=1)
        hint = (
            f"did you mean `{near[0]}`?" if near else f"it has {', '.join(COURSE_KEYS)}"
        )
        diags.error(
            path,
            line_of(data, key),
            "schema",
            f"unknown key `{str(key)[:40]}` in {COURSE_FILE}: {hint}",
        )


def _site_branch(path: Path, data: dict, diags: Diagnostics) -> str:
    """`site_branch`, the branch pages.yml force-pushes the built site to: a valid
    branch name (git check-ref-format's rules), never a default branch, whose history
    the push would replace. Absent, it is gh-pages; refused, it is reported and the
    build goes on with gh-pages to report the rest."""
    if "site_branch" not in data:
        return SITE_BRANCH
    branch, line = data["site_branch"], line_of(data, "site_branch")
    if not isinstance(branch, str) or not _valid_branch(branch):
        shown = repr(branch) if isinstance(branch, str) else type(branch).__name__
        diags.error(
            path,
            line,
            "schema",
            f"site_branch must be a git branch name, e.g. {SITE_BRANCH} "
            f"(or leave it out), got {shown[:60]}",
        )
        return SITE_BRANCH
    if branch in DEFAULT_BRANCHES:
        diags.error(
            path,
            line,
            "schema",
            f"site_branch {branch} is a default branch: the site is force-pushed "
            "there, replacing its history; use a branch of its own, e.g. "
            f"{SITE_BRANCH}",
        )
        return SITE_BRANCH
    return branch


def _valid_branch(name: str) -> bool:
    """git check-ref-format --branch's rules, for the names a branch may have."""
    return bool(
        _BRANCH.match(name)
        and ".." not in name
        and "@{" not in name
        and "//" not in name
        and not name.endswith((".", "/", ".lock"))
        and not any(part.startswith(".") for part in name.split("/"))
        and name != "@"
    )


def load_chapter(
    root: Path, folder: Path, diags: Diagnostics, loaded: dict | None = None
) -> Chapter:
    """One chapter folder; `loaded` (artifacts folder -> what load_artifacts gave, and
    the own figures' files, chapter_figures.measure) is shared by a course's chapters,
    so a run two chapters read is reported on once."""
    ch = Chapter(name=folder.name, folder=folder, md_path=folder / "chapter.md")
    _read_page(ch, diags)
    _read_meta(root, ch, diags, {} if loaded is None else loaded)
    _read_wallclock(root, ch, diags)
    _read_exercises(ch, diags)
    ch.lock_path = folder / "regions.lock"
    if ch.lock_path.is_file():
        ch.lock_text = read_text(ch.lock_path, diags)
    return ch


# -- chapter.md ------------------------------------------------------------------------


def _read_page(ch: Chapter, diags: Diagnostics) -> None:
    text = read_text(ch.md_path, diags)
    if text is None:
        return
    lines = text.split("\n")
    if not lines or lines[0].strip() != "---":
        diags.error(
            ch.md_path,
            1,
            "front-matter",
            "chapter.md must begin with YAML front matter between `---` lines",
        )
        ch.body = text
        return
    try:
        end = next(i for i in range(1, len(lines)) if lines[i].strip() == "---")
    except StopIteration:
        diags.error(
            ch.md_path,
            1,
            "front-matter",
            "the front matter's closing `---` line is missing",
        )
        return
    ch.body = "\n".join(lines[end + 1 :])
    ch.body_line = end + 2
    front = load_yaml(
        "\n".join(lines[1:end]), ch.md_path, diags, code="front-matter", line_offset=1
    )
    if front is INVALID:
        return
    if front is None:
        diags.error(
            ch.md_path,
            1,
            "front-matter",
            "the front matter is empty: it must be a mapping (title, number, ...)",
        )
        return
    if not isinstance(front, dict):
        diags.error(
            ch.md_path,
            2,
            "front-matter",
            "the front matter must be a mapping (title, number, ...)",
        )
        return
    if check_types(
        front, FRONT_MATTER, ch.md_path, diags, "front-matter", "front matter", 1
    ):
        objectives = front["objectives"]
        if not objectives or not all(isinstance(o, str) for o in objectives):
            diags.error(
                ch.md_path,
                line_of(front, "objectives"),
                "front-matter",
                "objectives must be a non-empty list of sentences",
            )
    headline = front.get("headline")
    line = line_of(front, "headline")
    if headline is not None and not (
        isinstance(headline, dict)
        and check_types(
            headline, HEADLINE, ch.md_path, diags, "front-matter", "headline", line
        )
    ):
        if not isinstance(headline, dict):
            diags.error(
                ch.md_path,
                line,
                "front-matter",
                "headline must be a mapping: "
                "value (a value path) and label (its words)",
            )
        front.pop("headline")
    ch.front = front


# -- meta.yaml and the artifacts -------------------------------------------------------


def _read_meta(root: Path, ch: Chapter, diags: Diagnostics, loaded: dict) -> None:
    ch.meta_path = path = ch.folder / "meta.yaml"
    if not path.is_file():
        diags.error(
            path,
            1,
            "file-missing",
            "meta.yaml is missing (artifacts, seed_runs, claims)",
        )
        return
    meta = read_yaml(path, diags, dict, "be a mapping (artifacts, seed_runs, claims)")
    if meta is None:
        return
    ch.meta = meta
    if not check_types(meta, {"artifacts": str}, path, diags, "schema", "meta.yaml", 1):
        return
    for key in meta:
        if key in DERIVED:
            diags.error(
                path,
                meta.line_of(key),
                "schema",
                f"`{key}` is derived from the artifacts at "
                "build time: delete it here (nothing measured is copied into "
                "meta.yaml)",
            )
        elif key not in META_KEYS:
            diags.error(
                path,
                meta.line_of(key),
                "schema",
                f"unknown key `{key}`: meta.yaml holds {', '.join(META_KEYS)}",
            )
    ch.figures, ch.figures_complete = load_modules(ch.folder, meta, path, diags)
    folder = (root / meta["artifacts"]).resolve()
    if not folder.is_relative_to(root.resolve()):
        diags.error(
            path,
            meta.line_of("artifacts"),
            "path-escapes",
            f"artifacts {meta['artifacts']!r} is outside the course",
        )
        return
    if not folder.is_dir():
        diags.error(
            path,
            meta.line_of("artifacts"),
            "artifact-missing",
            f"no artifacts folder {meta['artifacts']}",
        )
        return
    first = folder not in loaded  # a folder two chapters read is read and checked once
    if first:
        loaded[folder], _ = load_artifacts(root, folder, diags)
    ch.artifacts = loaded[folder]
    for name, fig in ch.figures.items():
        measured = measure(fig, folder, diags, loaded)
        if measured is not None:
            ch.measured[name] = measured
    if ch.artifacts is None:
        return
    if first:
        check_fresh(root, ch.artifacts, diags)
    if "compare" in meta:
        ch.compare = _read_compare(root, ch, diags, loaded)
    ch.mjcf = ch.artifacts.mjcf
    ch.namespace = chapter_namespace(meta, path, ch.folder, ch.artifacts, diags)
    ch.namespace.update({name: m.data for name, m in ch.measured.items()})
    ch.kinds = kinds_with({name: fig.kinds for name, fig in ch.figures.items()})
    _attach_seed_figures(ch, diags, loaded)
    _check_claims(ch, diags)


def _read_compare(
    root: Path, ch: Chapter, diags: Diagnostics, loaded: dict
) -> CompareActor | None:
    """meta.yaml `compare: {artifacts: <folder>, label: <words>}`: another run of the
    course, read and checked as any chapter's artifacts are (once per build, however
    many chapters read it), whose actor was trained under this chapter's env spec, so
    that Live can run it on the same body from the same start. None after reporting
    each problem at its line."""
    path, entry = ch.meta_path, ch.meta["compare"]
    line = line_of(ch.meta, "compare")
    if not isinstance(entry, dict):
        diags.error(
            path,
            line,
            "schema",
            "compare must be a mapping: {artifacts: <an earlier run's folder>, "
            "label: <what the switch calls its actor>}",
        )
        return None
    ok = check_types(entry, COMPARE_KEYS, path, diags, "schema", "compare", line)
    for key in entry:
        if key not in COMPARE_KEYS:
            diags.error(
                path,
                line_of(entry, key, line),
                "schema",
                f"compare: unknown key `{key}`: compare holds "
                f"{', '.join(COMPARE_KEYS)}",
            )
            ok = False
    if not ok:
        return None
    label, rel = entry["label"].strip(), entry["artifacts"]
    if not label or len(label) > COMPARE_LABEL_MAX or "\n" in label:
        diags.error(
            path,
            line_of(entry, "label", line),
            "schema",
            f"compare: `label` must be one line of 1 to {COMPARE_LABEL_MAX} "
            f"characters (a button's words), got {len(label)}",
        )
        return None
    where = line_of(entry, "artifacts", line)
    folder = (root / rel).resolve()
    if not folder.is_relative_to(root.resolve()):
        diags.error(
            path, where, "path-escapes", f"compare: {rel!r} is outside the course"
        )
        return None
    if not folder.is_dir():
        diags.error(
            path, where, "artifact-missing", f"compare: no artifacts folder {rel}"
        )
        return None
    if folder == ch.artifacts.folder.resolve():
        diags.error(
            path,
            where,
            "schema",
            f"compare: {rel} is this chapter's own run; name an earlier one",
        )
        return None
    if folder not in loaded:  # its files' own problems are reported at those files
        loaded[folder], _ = load_artifacts(root, folder, diags)
        if loaded[folder] is not None:
            check_fresh(root, loaded[folder], diags)
    other = loaded[folder]
    if other is None:
        return None
    ours, theirs = ch.artifacts.spec, other.spec
    if theirs != ours:
        differ = (
            f"it is {theirs.get('name')}'s, this chapter's is {ours.get('name')}'s"
            if theirs.get("name") != ours.get("name")
            else "they differ in "
            + ", ".join(
                sorted(k for k in theirs | ours if theirs.get(k) != ours.get(k))
            )
        )
        diags.error(
            path,
            where,
            "meta-mismatch",
            f"compare: {rel}'s actor was trained under another env spec than this "
            f"chapter's ({differ}): Live could not run it on this chapter's body; "
            "retrain it under this env, or compare another run",
        )
        return None
    actor = other.path(R.actor_file(other.run))
    return CompareActor(label, actor, other.run.get("total_steps"))


def _attach_seed_figures(ch: Chapter, diags: Diagnostics, loaded: dict):
    """Each own figure's file in each seed run's folder, where it has one, as
    `seeds[i].<name>`: one seed's result is one draw of training's luck, and a claim
    can read them all. The reference run's is the chapter's own."""
    for entry in ch.namespace.get("seeds") or []:
        folder = (ch.artifacts.folder / entry["run_record"]).parent.resolve()
        for name, fig in ch.figures.items():
            if folder == ch.artifacts.folder.resolve():
                measured = ch.measured.get(name)
            else:
                measured = measure(fig, folder, diags, loaded, entry["actor_sha256"])
            if measured is not None:
                entry[name] = measured.data


def _check_claims(ch: Chapter, diags: Diagnostics) -> None:
    claims = ch.meta.get("claims", [])
    path = ch.meta_path
    if not isinstance(claims, list):
        diags.error(
            path,
            line_of(ch.meta, "claims"),
            "schema",
            "claims must be a list of {id, text, expr}",
        )
        return
    ids = set()
    for i, claim in enumerate(claims):
        line = line_of(claims, i)
        if not (
            isinstance(claim, dict)
            and check_types(
                claim,
                {"id": str, "text": str, "expr": str},
                path,
                diags,
                "schema",
                f"claim {i + 1}",
                line,
            )
        ):
            continue
        if claim["id"] in ids:
            diags.error(path, line, "schema", f"claim id {claim['id']!r} is used twice")
        ids.add(claim["id"])
        line = line_of(claim, "expr", line)
        try:
            ev = evaluate_claim(claim["expr"], ch.namespace)
        except ValueUnknown as e:
            diags.error(path, line, "value-unknown", f"claim {claim['id']}: {e}")
            continue
        except ClaimInvalid as e:
            diags.error(path, line, "claim-invalid", f"claim {claim['id']}: {e}")
            continue
        if not isinstance(ev.value, bool):
            diags.error(
                path,
                line,
                "claim-invalid",
                f"claim {claim['id']} evaluates to {ev.value!r}, not true or false",
            )
        elif not ev.value:
            diags.error(
                path,
                line,
                "claim-false",
                f"claim {claim['id']} is false: {claim['text']}\n"
                f"expr: {claim['expr'].strip()}\nwith: {ev.numbers()}",
            )


# -- wallclock.csv ---------------------------------------------------------------------


def _read_wallclock(root: Path, ch: Chapter, diags: Diagnostics) -> None:
    """wallclock.csv lists machine tiers; a measured tier names its run record, and the
    minutes, the machine and the CPU steal share are read from that record, never
    typed."""
    path = ch.folder / "wallclock.csv"
    if not path.is_file():
        return
    ch.wallclock_path = path
    text = read_text(path, diags)
    if text is None:
        return
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if header != WALLCLOCK_HEADER:
        diags.error(
            path,
            1,
            "schema",
            f"header must be {','.join(WALLCLOCK_HEADER)}, "
            f"got {','.join(header or [])}",
        )
        return
    rows = []
    for cells in reader:
        line = reader.line_num
        if not cells:
            continue
        if len(cells) != len(header):
            diags.error(
                path, line, "schema", f"expected {len(header)} cells, got {len(cells)}"
            )
            continue
        row = dict(zip(header, (c.strip() for c in cells)), line=line, record=None)
        if row["run_record"]:
            record_path = root / row["run_record"]
            if Path(row["run_record"]).is_absolute() or escapes(root, record_path):
                diags.error(
                    path,
                    line,
                    "path-escapes",
                    f"run_record {row['run_record']} is outside the course",
                )
                continue
            try:
                record = json.loads(record_path.read_text(encoding="utf-8"))
                row["record"] = {
                    "minutes": record["wall_clock_s"] / 60.0,
                    "machine": record["machine"],
                    "command": record["command"],
                }
            except (OSError, ValueError, KeyError, TypeError) as e:
                diags.error(
                    path,
                    line,
                    "artifact-missing",
                    f"run_record {row['run_record']}: "
                    f"not a readable run record ({type(e).__name__}: {e})",
                )
                continue
            if row["command"] != record["command"]:
                diags.error(
                    path,
                    line,
                    "meta-mismatch",
                    f"command {row['command']!r} is not "
                    f"the one {row['run_record']} ran: {record['command']!r}",
                )
                continue
        rows.append(row)
    ch.wallclock = rows


# -- exercises/exercises.yaml ----------------------------------------------------------


def _read_exercises(ch: Chapter, diags: Diagnostics) -> None:
    path = ch.folder / "exercises" / "exercises.yaml"
    if not path.is_file():
        return
    ch.exercises_path = path
    text = read_text(path, diags)
    data = (
        read_yaml(path, diags, list, "be a list of exercises", text=text)
        if text is not None
        else None
    )
    if data is None:
        return
    source_lines = text.split("\n")
    out, ids = [], set()
    for i, item in enumerate(data):
        line = line_of(data, i)
        if not (
            isinstance(item, dict)
            and check_types(
                item, EXERCISE_FIELDS, path, diags, "schema", f"exercise {i + 1}", line
            )
        ):
            continue
        if not _SLUG.match(item["id"]) or item["id"] in ids:
            diags.error(
                path,
                item.line_of("id"),
                "schema",
                f"exercise id {item['id']!r} must be unique and slug-like",
            )
            continue
        ids.add(item["id"])
        choices = item["choices"]
        if len(choices) != 3 or not all(isinstance(c, str) for c in choices):
            diags.error(
                path,
                item.line_of("choices"),
                "schema",
                "choices must be exactly three predictions (strings)",
            )
            continue
        lines = {k: _text_line(source_lines, item, k) for k in EXERCISE_FIELDS}
        _check_check_command(ch, path, item["check"], lines["check"], diags)
        out.append(Exercise(**{k: item[k] for k in EXERCISE_FIELDS}, lines=lines))
    ch.exercises = out


def _text_line(source_lines: list[str], item: LineDict, key: str) -> int:
    """The line a field's text starts on: the key's own, or the next for a `|` / `>`
    block."""
    line = item.line_of(key)
    raw = source_lines[line - 1] if 0 < line <= len(source_lines) else ""
    return line + 1 if re.search(r":\s*[|>][-+0-9]*\s*$", raw) else line


def _check_check_command(
    ch: Chapter, path: Path, check: str, line: int, diags: Diagnostics
) -> None:
    """The exercise's pytest check must name test files that exist (relative to the
    course root)."""
    root = ch.folder.parent.parent
    for token in check.split():
        if token.endswith(".py") or ".py::" in token:
            target = root / token.split("::")[0]
            if not target.is_file():
                diags.error(
                    path,
                    line,
                    "file-missing",
                    f"the check runs {token.split('::')[0]}, which does not exist",
                )
