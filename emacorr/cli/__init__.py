"""The ``emacorr`` command line: argparse -> library call -> file.

Each sub-command lives in its own module ``emacorr.cli._<name>`` with
``add_parser(subparsers)``, which registers a parser whose default ``func`` is
``run(args) -> int``.  Results go to files or, with ``--json``, as ONE JSON
object to stdout; progress and logs go to stderr.  Errors print one line
``emacorr: error: ...`` on stderr and exit with 2 (a traceback only with
``--debug``).

The global options ``-v/--verbose``, ``--debug`` and ``--quiet`` are accepted before or
after the sub-command (``emacorr -v fit ...`` and ``emacorr fit ... -v``): :func:`build_parser`
adds them to every sub-parser, including nested ones, so a new sub-command gets them without
doing anything.  ``--quiet`` turns off the progress bars (:mod:`emacorr._progress`) and the
list of written files; warnings and errors still print.

What every command prints on stderr goes through :mod:`emacorr.cli._common`:
``report_written(args, paths)`` lists the files written (and returns them for the JSON
``"written"`` key), ``warn(text)`` prints one ``emacorr: warning: ...`` line.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys
import warnings

from ..errors import EmacorrError

__all__ = ["COMMANDS", "main"]

#: sub-command name -> module name inside emacorr.cli
COMMANDS: dict[str, str] = {
    "inspect": "_inspect",
    "convert": "_convert",
    "frf": "_frf",
    "fit": "_fit",
    "fe": "_fe",
    "correlate": "_correlate",
    "update": "_update",
    "select": "_select",
    "simulate": "_simulate",
    "study": "_study",
    "compare": "_compare",
}

log = logging.getLogger("emacorr")


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors as ONE line ``emacorr: error: <command>: ...`` (exit 2).

    ``--help`` still prints the usage; a wrong option value names the option and what
    was expected (argparse's own text), without the multi-line usage block.
    """

    def error(self, message: str):
        where = self.prog[len("emacorr"):].strip()
        prefix = f"{where}: " if where else ""
        self.exit(2, f"emacorr: error: {prefix}{message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    parser = _Parser(
        prog="emacorr",
        description="Gearbox vibration toolkit: EMA, FE housing modes, test-FE correlation, gear-rotor-casing simulation.",
    )
    parser.add_argument("--version", action="version", version=f"emacorr {__version__}")
    add_global_options(parser)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in COMMANDS.values():
        try:
            mod = importlib.import_module(f"{__name__}.{module}")
        except ModuleNotFoundError as exc:
            if exc.name == f"{__name__}.{module}":
                continue  # that command is not built yet
            raise
        mod.add_parser(sub)
    _global_options_on_subparsers(parser)
    return parser


def add_global_options(parser: argparse.ArgumentParser, *, suppress: bool = False) -> None:
    """``--debug``, ``-v/--verbose``, ``--quiet``.

    On the sub-parsers (``suppress=True``) an option not given leaves no attribute, so the value
    given before the sub-command (or the top-level default False) stands.
    """
    default = argparse.SUPPRESS if suppress else False
    g = parser.add_argument_group("global options (before or after the sub-command)")
    g.add_argument("--debug", action="store_true", default=default, help="show tracebacks and debug logs")
    g.add_argument("-v", "--verbose", action="store_true", default=default, help="progress messages on stderr")
    g.add_argument("--quiet", action="store_true", default=default,
                   help="no progress bars and no list of written files (warnings and errors still print)")


def _global_options_on_subparsers(parser: argparse.ArgumentParser) -> None:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for child in dict.fromkeys(action.choices.values()):  # aliases share one parser
                add_global_options(child, suppress=True)
                child.set_defaults(_cli_parser=child)  # the deepest sub-parser wins: its options word the errors
                _global_options_on_subparsers(child)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code (0 ok, 2 error)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in argv
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its message
        return int(exc.code or 0) if exc.code in (0, None) else 2
    from .. import _progress

    level = logging.DEBUG if args.debug else (logging.INFO if args.verbose else logging.WARNING)
    logging.basicConfig(level=level, stream=sys.stderr, format="emacorr: %(message)s", force=True)
    _progress.set_enabled(False if args.quiet else None)  # None: bars when stderr is a terminal
    if not debug:
        import functools

        warnings.showwarning = functools.partial(_warning_to_stderr, parser=getattr(args, "_cli_parser", None))
    if getattr(args, "func", None) is None:
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except BrokenPipeError:
        # the reader of stdout went away (`emacorr inspect --json f | head`): stop quietly;
        # point stdout at devnull so the interpreter's final flush does not fail again
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except EmacorrError as exc:
        if args.debug:
            raise
        from ._common import cli_wording

        print(f"emacorr: error: {cli_wording(str(exc), getattr(args, '_cli_parser', None))}", file=sys.stderr)
        return 2
    except (OSError, ValueError, KeyError, ImportError) as exc:
        if args.debug:
            raise
        print(f"emacorr: error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2


def _warning_to_stderr(message, category, filename, lineno, file=None, line=None, *, parser=None) -> None:
    from ._common import cli_wording, warn

    warn(cli_wording(str(message), parser))
