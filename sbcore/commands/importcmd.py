"""``sbcore import SOURCE --map MAP.json --out OUT.csv``: another tool's export as a
``sbcore-steppedsine/1`` recording (spec/formats.md §4).

Bad input — a map that is not ``sbcore-import/1``, a column the export lacks, a cell that is
not a finite number, a zero reference, frequencies out of order — is refused with the file,
row and column (exit 2).  What was converted is printed and written into the output's
``# import_note_NN:`` lines.
"""

from __future__ import annotations

import argparse
import sys
from typing import TextIO

from ..recordings.importer import import_to_file

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``import`` subcommand."""
    p = subparsers.add_parser(
        "import", help="convert another tool's export to a stepped-sine recording",
        description="Read a table exported by another program (CSV/TSV/semicolon text in "
                    "UTF-8, UTF-16 or Latin-1, or an .xlsx sheet) with an sbcore-import/1 "
                    "map, and write an sbcore-steppedsine/1 file.")
    p.add_argument("source", metavar="SOURCE", help="the export (.csv, .txt, .tsv, .xlsx)")
    p.add_argument("--map", required=True, metavar="MAP.json",
                   help="column mapping (sbcore-import/1)")
    p.add_argument("--out", required=True, metavar="OUT.csv",
                   help="stepped-sine recording to write (sbcore-steppedsine/1)")
    p.add_argument("--quiet", action="store_true", help="do not print the conversion notes")
    p.set_defaults(run=run)


def run(args: argparse.Namespace, out: TextIO | None = None) -> int:
    """Import, write, and print what was converted."""
    from ._checks import check_outputs

    out = out or sys.stdout
    check_outputs({"--out": args.out})
    rec = import_to_file(args.source, args.map, args.out)
    if not args.quiet:
        print(f"{args.out}: {rec.n_steps} steps, {rec.frequency_hz.min():g}-"
              f"{rec.frequency_hz.max():g} Hz, {rec.test} test, channels "
              f"{', '.join(rec.channel_names) or 'none'}"
              f"{' + force' if rec.force is not None else ''}", file=out)
        for note in rec.notes:
            print(f"  {note}", file=out)
    return 0
