"""What a long-running script prints, kept and made safe: a log, a progress line, CPU
steal.

A training run prints for minutes. Its output is also its record (train.log), so every
line is kept whatever happens to the terminal: when the reader pipes the output into
`head` and the pipe closes, printing stops and the run goes on to write its artifacts.
"""

from __future__ import annotations

import os
import sys
import time


def _silence(stream) -> None:
    """Point a closed stream's file descriptor at /dev/null, so later writes (and the
    interpreter's flush at exit) cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, stream.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


class Log:
    """Prints lines and keeps them all, so train.log is the run's output verbatim,
    across resumes (pass the lines kept so far)."""

    def __init__(self, lines: list[str], stream=None):
        self.lines = lines
        self.stream = stream or sys.stdout
        self.console = True

    def __call__(self, line: str, progress: ProgressLine | None = None) -> None:
        self.lines.append(line)
        if progress is not None:
            progress.clear()
        if self.console:
            try:
                print(line, file=self.stream, flush=True)
            except (BrokenPipeError, OSError):
                self.console = (
                    False  # the reader closed the pipe; keep running, keep the log
                )
                _silence(self.stream)


class ProgressLine:
    """A live 'step / total, rate, ETA' line: redrawn in place on a terminal, a plain
    line every 30 s otherwise."""

    def __init__(self, total: int, start_step: int = 0, stream=None):
        self.stream = stream or sys.stderr
        self.total, self.start_step = total, start_step
        self.tty = self.stream.isatty()
        self.t0 = self.last = time.perf_counter()
        self.console = True

    def _write(self, text: str) -> None:
        if not self.console:
            return
        try:
            self.stream.write(text)
            self.stream.flush()
        except (BrokenPipeError, OSError):
            self.console = False
            _silence(self.stream)

    def update(self, step: int) -> None:
        now = time.perf_counter()
        if now - self.last < (0.5 if self.tty else 30.0):
            return
        self.last = now
        rate = (step - self.start_step) / max(now - self.t0, 1e-9)
        eta = (self.total - step) / rate if rate > 0 else float("inf")
        text = f"  {step:>7}/{self.total}  {rate:6.0f} steps/s  ETA {eta / 60:4.1f} min"
        self._write(f"\r{text}\033[K" if self.tty else text + "\n")

    def clear(self) -> None:
        if self.tty:
            self._write("\r\033[K")


def cpu_ticks() -> tuple[int, int] | None:
    """(steal, total) jiffies of all CPUs from /proc/stat, or None off Linux. The steal
    share of a stretch of time is how much of it a hypervisor gave to other machines: a
    timing taken with a large share is slower than the code."""
    try:
        with open("/proc/stat", encoding="ascii") as f:
            fields = f.readline().split()
    except OSError:
        return None
    if not fields or fields[0] != "cpu":
        return None
    ticks = [
        int(v) for v in fields[1:9]
    ]  # user nice system idle iowait irq softirq steal
    return ticks[7], sum(ticks)


def steal_share(
    start: tuple[int, int] | None, end: tuple[int, int] | None
) -> float | None:
    """Steal jiffies / all jiffies between two cpu_ticks() readings."""
    if start is None or end is None or end[1] <= start[1]:
        return None
    return (end[0] - start[0]) / (end[1] - start[1])


def quiet_ctrl_c(program: str):
    """A SIGINT handler for a script's first second (its imports, before it has written
    anything): one line and exit status 130, not a KeyboardInterrupt traceback from
    deep inside torch's import."""

    def handler(signum, frame):
        print(
            f"\n{program}: interrupted while starting; nothing was written",
            file=sys.stderr,
        )
        raise SystemExit(130)

    return handler
