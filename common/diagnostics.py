"""Diagnostics: every problem in a course (or a sweep file), collected in one run,
printed as `path:line: error[code]: msg`.

Shared by the site builder and tools/sweep.py, so a sweep needs nothing of the builder.
The builder never stops at the first problem: each stage reports into one `Diagnostics`
and carries on with what it could read, so an author fixes everything in one round.
Paths are relative to the course root, lines are 1-based; a message may run over several
lines (a diff), which are printed indented under the first.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

ERROR = "error"
WARNING = "warning"


@dataclass(frozen=True)
class Diagnostic:
    path: str
    line: int
    severity: str
    code: str
    message: str

    def format(self, strict: bool = False) -> str:
        severity = ERROR if strict else self.severity
        first, *rest = self.message.split("\n")
        head = f"{self.path}:{self.line}: {severity}[{self.code}]: {first}"
        return "\n".join([head, *("    " + r for r in rest)])


@dataclass
class Diagnostics:
    """The problems found so far; `root` turns absolute paths into course-relative
    ones."""

    root: Path
    items: list[Diagnostic] = field(default_factory=list)

    def rel(self, path: Path | str) -> str:
        """`path` relative to the root, by its name (a link in the course is named
        where it is, not where it points), else as given."""
        root = self.root.resolve()
        for p in (Path(os.path.abspath(path)), Path(path).resolve()):
            if p.is_relative_to(root):
                return p.relative_to(root).as_posix()
        return Path(path).as_posix()

    def error(self, path: Path | str, line: int, code: str, message: str) -> None:
        self.items.append(
            Diagnostic(self.rel(path), max(int(line), 1), ERROR, code, message)
        )

    def warning(self, path: Path | str, line: int, code: str, message: str) -> None:
        self.items.append(
            Diagnostic(self.rel(path), max(int(line), 1), WARNING, code, message)
        )

    def errors(self, strict: bool = False) -> list[Diagnostic]:
        """What fails the build: errors, and under --strict warnings too."""
        return [d for d in self.items if strict or d.severity == ERROR]

    def failed(self, strict: bool = False) -> bool:
        return bool(self.errors(strict))

    def report(self, strict: bool = False) -> str:
        """All diagnostics, in the order found, one per line (continuations
        indented)."""
        return "\n".join(d.format(strict) for d in self.items)
