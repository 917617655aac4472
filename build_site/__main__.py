"""The command line: `python -m build_site [build|serve|check|lock]` (build is the
default).

python -m build_site                      # build site/ from course.yaml and chapters/
python -m build_site build --strict       # warnings fail the build too (CI)
python -m build_site check                # validate everything, write nothing
python -m build_site serve --port 8000    # build, serve on 127.0.0.1, rebuild on change
python -m build_site lock                 # re-pin regions.lock after reviewing the
                                          # prose
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

VERBS = {
    "build": "build site/ from course.yaml, the chapters and their artifacts (the "
    "default)",
    "serve": "build, serve on 127.0.0.1, and rebuild when a source changes",
    "check": "validate everything a build would, and write nothing",
    "lock": "re-pin every chapter's regions.lock after reviewing the prose",
}
INTERRUPTED = 130
"""The exit status of a command stopped by Ctrl-C (128 + SIGINT), as shells report
it."""


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m build_site",
        description="Build the course site.",
        epilog="Each command has its own --help; without one, build runs.",
    )
    verbs = p.add_subparsers(dest="verb", metavar="{" + ",".join(VERBS) + "}")
    for verb, summary in VERBS.items():
        sub = verbs.add_parser(
            verb, help=summary, description=summary[0].upper() + summary[1:] + "."
        )
        sub.add_argument(
            "--root",
            type=Path,
            default=Path("."),
            help="the course root, holding course.yaml (default: .)",
        )
        if verb in ("build", "serve"):
            sub.add_argument(
                "--site-dir",
                type=Path,
                default=None,
                help="where the site goes (default: <root>/site)",
            )
        if verb != "lock":
            sub.add_argument(
                "--strict", action="store_true", help="treat warnings as errors"
            )
        if verb == "serve":
            sub.add_argument(
                "--port",
                type=_port,
                default=8000,
                help="the port on 127.0.0.1 (default 8000)",
            )
    return p


def _port(text: str) -> int:
    """A TCP port number, 0 to 65535 (0: any free port)."""
    try:
        port = int(text)
    except ValueError:
        port = -1
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"a port is 0 to 65535, got {text!r}")
    return port


def _with_verb(argv: list[str]) -> list[str]:
    """`build` when no command is named (`python -m build_site --strict` builds)."""
    if argv and (argv[0] in VERBS or argv[0] in ("-h", "--help")):
        return argv
    return ["build", *argv]


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(
        _with_verb(sys.argv[1:] if argv is None else list(argv))
    )
    try:
        return _run(args)
    except KeyboardInterrupt as e:
        left = getattr(e, "left", None)  # write.SwapInterrupted: stopped mid-cleanup
        if left is None:
            print("build_site: interrupted; site/ left as it was", file=sys.stderr)
        else:
            print(
                "build_site: interrupted; "
                + ", ".join(str(p) for p in left)
                + " left partly deleted: the new site is in place, and the next "
                "build removes what is left",
                file=sys.stderr,
            )
        return INTERRUPTED


def _run(args: argparse.Namespace) -> int:
    from . import write  # imported here: a Ctrl-C while it loads is a one-line stop

    root = args.root
    site_dir = getattr(args, "site_dir", None) or root / "site"
    if args.verb == "serve":
        from . import serve  # the HTTP server is only imported when serving

        try:
            serve.serve(root, site_dir, args.port, args.strict)
        except serve.ServeError as e:
            print(f"serve: error: {e}", file=sys.stderr)
            return 1
        return 0
    if args.verb == "lock":
        diags, written = write.lock(root)
        strict = False
    elif args.verb == "check":
        diags, strict = write.check(root), args.strict
    else:
        diags, strict = write.build(root, site_dir, args.strict), args.strict
    if diags.items:
        print(diags.report(strict), file=sys.stderr)
    failed = diags.failed(strict)
    n_err, n_warn = (
        len(diags.errors(strict)),
        len(diags.items) - len(diags.errors(strict)),
    )
    if failed:
        wrote = any(d.code == "write" for d in diags.items)  # it says what it wrote
        print(
            f"{args.verb} failed: {n_err} error(s), {n_warn} warning(s)"
            + ("" if wrote else "; nothing was written"),
            file=sys.stderr,
        )
        return 1
    if args.verb == "lock":
        print(
            "\n".join(f"pinned {diags.rel(p)}" for p in written)
            or "regions.lock already up to date"
        )
    elif args.verb == "build":
        print(f"built {site_dir} ({n_warn} warning(s))")
    else:
        print(f"check passed ({n_warn} warning(s))")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
