"""The one rule for running an author's code (a chapter's figure module, a sweep's
training script) inside the builder or the sweep runner: under a time limit, with
whatever it raises or exits with turned into one error at its own file and line.

Without it, a module's `raise SystemExit(0)` ends `check --strict` with success and
no word, its `argparse.parse_args()` prints the builder's usage as its own, and a
`while True: pass` hangs build, check and serve for ever.

The time limit is SIGALRM's, so it holds in the main thread (the CLI, and serve's
rebuilds) and for Python code; elsewhere the code runs without one. A module the
builder runs writes nothing (`check` writes nothing at all): an audit hook refuses its
thread every write and every process it would start, and the attempt is its error even
where the code caught the PermissionError. The one exit it cannot catch in this process
is `os._exit`, which ends the builder with no word.
"""

from __future__ import annotations

import contextlib
import io
import os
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
    TIME_LIMIT_S). Only the reader's Ctrl-C goes through, as KeyboardInterrupt; the
    code's own KeyboardInterrupt is an error at its line like any other."""
    limit = TIME_LIMIT_S if limit_s is None else limit_s
    timed = threading.current_thread() is threading.main_thread()
    pressed = []  # the reader's Ctrl-C, as it arrived while the code ran
    if timed:
        previous = signal.signal(signal.SIGALRM, _alarm)
        previous_int = signal.signal(signal.SIGINT, _noting(pressed))
        signal.setitimer(signal.ITIMER_REAL, limit)
    printed, refused = io.StringIO(), []
    try:
        with contextlib.redirect_stdout(printed), contextlib.redirect_stderr(printed):
            with _writing_refused(path, refused):
                out = fn(*args)
        if refused:  # refused even where the code caught the PermissionError
            line, what = refused[0]
            raise AuthorCodeFailed(
                line or fallback_line,
                f"tried to {what}; a module the builder runs writes nothing",
            )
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
    except KeyboardInterrupt as e:
        if pressed:
            raise  # the reader's Ctrl-C: it stops the whole build, as anywhere else
        raise AuthorCodeFailed(  # the code's own `raise KeyboardInterrupt`
            _blame(e, path, fallback_line),
            "raised KeyboardInterrupt; only the reader's Ctrl-C stops the builder",
        ) from None
    except AuthorCodeFailed:
        raise
    except Exception as e:  # noqa: BLE001 - an author's code may raise anything
        if refused:
            line, what = refused[0]
            raise AuthorCodeFailed(
                line or fallback_line,
                f"tried to {what}; a module the builder runs writes nothing",
            ) from None
        raise AuthorCodeFailed(
            _blame(e, path, fallback_line), f"raised {type(e).__name__}: {e}"
        ) from None
    finally:
        if timed:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, previous)
            signal.signal(signal.SIGINT, previous_int)


_WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_APPEND
_CHANGES = {
    "os.remove": "remove",
    "os.rename": "rename",
    "os.mkdir": "make the folder",
    "os.rmdir": "remove the folder",
    "os.symlink": "link",
    "os.link": "link",
    "os.truncate": "truncate",
    "os.chmod": "change the mode of",
    "os.chown": "change the owner of",
    "os.utime": "change the times of",
    "os.setxattr": "change the attributes of",
    "os.removexattr": "change the attributes of",
    "shutil.rmtree": "remove the folder",
    "os.system": "run",
    "os.exec": "run",
    "os.posix_spawn": "run",
    "os.spawn": "run",
    "os.fork": "start a process",
    "os.forkpty": "start a process",
    "subprocess.Popen": "run",
}
"""Audit events (docs.python.org/3/library/audit_events.html) that change files, or
start a process that could, with what the message says it tried to do."""
_rule = threading.local()
"""This thread's (path, refused) while it runs author code; unset otherwise."""


def _audit(event: str, args: tuple) -> None:
    """Refuse, in the thread that runs author code, every event that writes."""
    state = getattr(_rule, "state", None)
    if state is None:
        return
    if event == "open":
        name, mode, flags = args
        writes = (isinstance(mode, str) and any(c in mode for c in "wax+")) or (
            mode is None and isinstance(flags, int) and flags & _WRITE_FLAGS
        )
        what = f"write {name}" if writes else None
    else:
        what = _CHANGES.get(event)
        if what is not None and args:
            what = f"{what} {args[0]}"
    if what is None:
        return
    path, refused = state
    frames = [f for f in traceback.extract_stack() if f.filename == str(path)]
    refused.append((frames[-1].lineno if frames else None, what))
    raise PermissionError(f"a module the builder runs may not {what}")


_hooked = []


@contextlib.contextmanager
def _writing_refused(path: Path, refused: list):
    """While the body runs, this thread's writes raise PermissionError and are noted
    in `refused` as (line of `path`, what). The audit hook stays once added (Python
    has no way to remove one) and does nothing outside author code."""
    if not _hooked:
        sys.addaudithook(_audit)
        _hooked.append(True)
    _rule.state, bytecode = (path, refused), sys.dont_write_bytecode
    sys.dont_write_bytecode = True  # what it imports is compiled, not cached
    try:
        yield
    finally:
        _rule.state, sys.dont_write_bytecode = None, bytecode


def _last_line(printed: io.StringIO) -> str:
    """The last line the code printed before it exited (argparse's reason), if any."""
    lines = printed.getvalue().strip().splitlines()
    return f": {lines[-1][:200]}" if lines else ""


def _alarm(signum, frame):
    raise _TimeUp


def _noting(pressed: list):
    """A SIGINT handler that notes the signal, then interrupts as Python's own does:
    a KeyboardInterrupt that came with no signal was raised by the code itself."""

    def interrupt(signum, frame):
        pressed.append(signum)
        raise KeyboardInterrupt

    return interrupt


def _blame(e: BaseException, path: Path, fallback: int) -> int:
    """The line of `path` nearest to where `e` was raised (the deepest frame in it)."""
    frames = [
        f for f in traceback.extract_tb(e.__traceback__) if f.filename == str(path)
    ]
    return frames[-1].lineno if frames and frames[-1].lineno else fallback
