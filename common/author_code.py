"""The one rule for running an author's code (a chapter's figure module, a sweep's
training script) inside the builder or the sweep runner: under a time limit, with
whatever it raises or exits with turned into one error at its own file and line.

Without it, a module's `raise SystemExit(0)` ends `check --strict` with success and
no word, its `argparse.parse_args()` prints the builder's usage as its own, and a
`while True: pass` hangs build, check and serve for ever.

The time limit is SIGALRM's, so it holds in the main thread (the CLI, and serve's
rebuilds) and for Python code; elsewhere the code runs without one.
"""

from __future__ import annotations

import contextlib
import io
import signal
import sys
import threading
import traceback
from collections.abc import Callable
from pathlib import Path

TIME_LIMIT_S = 60.0
"""How long one call of an author's code may take: a figure's load() or svg() takes
well under a second on the course's files."""


class AuthorCodeFailed(Exception):
    """The author's code raised, exited or ran past the limit; `line` is the line of
    its file to blame, `message` says what happened."""

    def __init__(self, line: int, message: str):
        super().__init__(message)
        self.line, self.message = line, message


class _TimeUp(BaseException):
    """Raised into the author's code by the alarm (a BaseException, so that an
    `except Exception` in that code cannot swallow it)."""


def run_author_code(
    path: Path,
    fn: Callable,
    args: tuple = (),
    fallback_line: int = 1,
    limit_s: float | None = None,
):
    """`fn(*args)`, code of the file at `path`; raises AuthorCodeFailed instead of
    anything it raises or exits with, or when it runs past `limit_s` (default
    TIME_LIMIT_S). Only KeyboardInterrupt goes through: Ctrl-C is the reader's."""
    limit = TIME_LIMIT_S if limit_s is None else limit_s
    timed = threading.current_thread() is threading.main_thread()
    if timed:
        previous = signal.signal(signal.SIGALRM, _alarm)
        signal.setitimer(signal.ITIMER_REAL, limit)
    printed = io.StringIO()
    try:
        with contextlib.redirect_stdout(printed), contextlib.redirect_stderr(printed):
            out = fn(*args)
        sys.stderr.write(printed.getvalue())  # what it printed, it may say
        return out
    except _TimeUp as e:
        raise AuthorCodeFailed(
            _blame(e, path, fallback_line),
            f"was stopped after {limit:g} s, its time limit",
        ) from None
    except SystemExit as e:
        raise AuthorCodeFailed(
            _blame(e, path, fallback_line),
            f"exited (SystemExit {e.code!r}{_last_line(printed)}); a module the "
            "builder runs may not exit",
        ) from None
    except KeyboardInterrupt:
        raise  # the reader's Ctrl-C: it stops the whole build, as anywhere else
    except Exception as e:  # noqa: BLE001 - an author's code may raise anything
        raise AuthorCodeFailed(
            _blame(e, path, fallback_line), f"raised {type(e).__name__}: {e}"
        ) from None
    finally:
        if timed:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, previous)


def _last_line(printed: io.StringIO) -> str:
    """The last line the code printed before it exited (argparse's reason), if any."""
    lines = printed.getvalue().strip().splitlines()
    return f": {lines[-1][:200]}" if lines else ""


def _alarm(signum, frame):
    raise _TimeUp


def _blame(e: BaseException, path: Path, fallback: int) -> int:
    """The line of `path` nearest to where `e` was raised (the deepest frame in it)."""
    frames = [
        f for f in traceback.extract_tb(e.__traceback__) if f.filename == str(path)
    ]
    return frames[-1].lineno if frames and frames[-1].lineno else fallback
