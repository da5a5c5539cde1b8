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


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "run", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args.run(args) or 0)
    except InputError as exc:
        print(f"sbcore: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head` and the like
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print("sbcore: interrupted", file=sys.stderr)
        return 1
    except Exception:  # an internal error: say so, with the traceback for the report
        traceback.print_exc()
        print("sbcore: internal error (please report the traceback above)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
