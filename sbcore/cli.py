"""The ``sbcore`` command: exit 0 on success, 2 on bad input, 1 on an internal error.

Each subcommand lives in its own module under :mod:`sbcore.commands` and provides
``register(subparsers)`` and a ``run(args) -> int`` set as the parser default.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback
from collections.abc import Sequence

from .errors import InputError

# Subcommand modules; a missing one (not yet written) is skipped, not fatal.
COMMANDS = ("response", "info", "fit", "diagnose", "span", "importcmd", "characteristic",
            "batch", "study")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 already; keep its text short
        self.print_usage(sys.stderr)
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sbcore", description="Stockbridge damper engine")
    from . import __version__

    parser.add_argument("--version", action="version", version=f"sbcore {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"sbcore.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"sbcore.commands.{name}":
                continue
            raise
        module.register(sub)
    return parser


def _tolerant_streams() -> None:
    """Never fail on a character the terminal cannot show (an ASCII or Latin-1 locale):
    print a replacement instead (``errors='replace'``)."""
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None:
            try:
                reconfigure(errors="replace")
            except (ValueError, OSError):  # a closed or detached stream
                pass


def main(argv: Sequence[str] | None = None) -> int:
    _tolerant_streams()
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "run", None):
        parser.error("a command is required (response, info, fit, diagnose; see sbcore -h)")
    try:
        from .atomic import clean_stale_temporaries

        clean_stale_temporaries(*_output_folders(args))
        return int(args.run(args) or 0)
    except InputError as exc:
        print(f"sbcore: {exc}", file=sys.stderr)
        return 2
    except MemoryError:  # a limit did not catch it: still one message, not a traceback
        print("sbcore: not enough memory for this input (lower the sizes or raise the memory "
              "limit)", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head` and the like
        sys.stderr.close()
        return 0
    except OSError as exc:  # the system refused a read or a write: disk full, permissions
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"sbcore: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("sbcore: interrupted", file=sys.stderr)
        return 1
    except Exception:  # an internal error: say so, with the traceback for the report
        traceback.print_exc()
        print("sbcore: internal error (please report the traceback above)", file=sys.stderr)
        return 1


def _output_folders(args: argparse.Namespace) -> list[str]:
    """The folders of the output files named on the command line (``--out`` and the like)."""
    import os

    names = ("out", "report", "curves", "table")
    return [os.path.dirname(os.path.abspath(v)) for n in names
            if isinstance(v := getattr(args, n, None), str) and v]


if __name__ == "__main__":
    sys.exit(main())
