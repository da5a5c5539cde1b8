"""The job kinds of a batch: which ``sbcore`` command each one is, and how a job's options
become that command's parsed arguments.

A job is the command's own ``run(args)`` called with the ``argparse.Namespace`` that its own
parser makes of the manifest's options, so that a job's result is the command's result.
"""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import InputError

__all__ = ["KINDS", "JobKind", "OptionError", "command_arguments", "job_kind", "parse_job_args"]


class OptionError(InputError):
    """A job's options do not fit its command."""


@dataclass(frozen=True)
class JobKind:
    """One job kind.

    Attributes
    ----------
    name : str
        The kind as written in the manifest (the command's name).
    takes_recordings : bool
        The command takes recordings (after the model, or alone).
    outputs : tuple of (str, str)
        (option dest, file name) the batch always gives, in the job's folder.
    optional_outputs : tuple of (str, str)
        (option dest, file name) written when the job's options set that dest to ``true``.
    model_option : str or None
        The model is this option of the command (optional, ``characteristic``), not its
        first positional argument.
    single_recording : bool
        The command takes exactly one recording.
    """

    name: str
    takes_recordings: bool
    outputs: tuple[tuple[str, str], ...]
    optional_outputs: tuple[tuple[str, str], ...] = ()
    model_option: str | None = None
    single_recording: bool = False

    @property
    def output_dests(self) -> frozenset[str]:
        return frozenset(d for d, _ in self.outputs + self.optional_outputs)


KINDS: dict[str, JobKind] = {
    "diagnose": JobKind("diagnose", True, (("report", "REPORT.json"), ("curves", "CURVES.csv"))),
    "fit": JobKind("fit", True, (("out", "RESULT.json"),),
                   (("table", "TABLE.csv"), ("curves", "CURVES.csv"))),
    "response": JobKind("response", False, (("out", "RESPONSE.csv"),)),
    "characteristic": JobKind("characteristic", True,
                              (("table", "TABLE.csv"), ("report", "REPORT.pdf"),
                               ("checks", "CHECKS.csv")), model_option="model",
                              single_recording=True),
}

# set by the batch, never by a job's options
_RESERVED = frozenset({"help", "quiet", "model", "data", "files", "recording", "run",
                       "command"})


class _RaisingParser(argparse.ArgumentParser):
    """A parser that raises :class:`OptionError` instead of printing and exiting."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise OptionError(message)

    def exit(self, status: int = 0, message: str | None = None) -> None:  # type: ignore[override]
        raise OptionError(message or f"the command would exit with status {status}")


def command_parser(kind: str) -> argparse.ArgumentParser | None:
    """The subcommand parser of ``kind``, or None when this build has no such command."""
    try:
        module = importlib.import_module(f"sbcore.commands.{kind}")
    except ModuleNotFoundError as exc:
        if exc.name == f"sbcore.commands.{kind}":
            return None
        raise
    root = _RaisingParser(prog="sbcore", add_help=False)
    sub = root.add_subparsers(dest="command", parser_class=_RaisingParser)
    module.register(sub)
    return sub.choices[kind]


def job_kind(name: str) -> JobKind:
    """The :class:`JobKind` called ``name``; :class:`OptionError` for an unknown one."""
    try:
        return KINDS[name]
    except KeyError:
        raise OptionError(f"unknown kind {name!r}; expected one of "
                          + ", ".join(sorted(KINDS))) from None


def _options_of(parser: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    return {a.dest: a for a in parser._actions if a.option_strings}  # noqa: SLF001


def _scalar(value: Any, key: str) -> str:
    if isinstance(value, bool) or not isinstance(value, (str, int, float)):
        raise OptionError(f"option {key!r}: expected a number or a string, got {value!r}")
    return str(value)


def _pairs(value: dict[str, Any], key: str) -> list[str]:
    """``{"NAME": VALUE}`` of a repeatable NAME=VALUE option: ``{"a.eta": 0.1}`` ->
    ``a.eta=0.1``, ``{"a.EI": [1, 3]}`` -> ``a.EI=1:3`` (bounds), ``{"a.EI": null}`` -> ``a.EI``."""
    out = []
    for name, v in value.items():
        if v is None:
            out.append(str(name))
        elif isinstance(v, list) and len(v) == 2:
            out.append(f"{name}={_scalar(v[0], key)}:{_scalar(v[1], key)}")
        else:
            out.append(f"{name}={_scalar(v, key)}")
    return out


def command_arguments(kind: JobKind, parser: argparse.ArgumentParser, options: Mapping[str, Any],
                      model: str | None, recordings: Sequence[str], folder: str) -> list[str]:
    """The command line (after the command's name) that runs one job.

    Parameters
    ----------
    kind : JobKind
    parser : argparse.ArgumentParser
        The command's own parser (:func:`command_parser`).
    options : mapping
        The job's options: option names (``seed``, ``per_recording`` or ``per-recording``)
        to a number or string (``null``: the command's default), ``true``/``false`` for a
        flag, a list (or one value) for a repeatable option, or for a repeatable
        ``NAME=VALUE`` option an object (``"free": {"large.bending_stiffness_Nm2": [1, 3]}``,
        ``"fix": {"large.mass_kg": 0.8}``).
    model : str or None
        The model's path (None: none, for a kind whose model is an option).
    recordings : sequence of str
        The recordings' paths.
    folder : str
        The job's output folder.

    Raises
    ------
    OptionError
        An option the command does not have, a value of the wrong kind, an output path.
    """
    actions = _options_of(parser)
    if kind.model_option is not None:
        argv: list[str] = list(recordings)
        if model is not None:
            argv += [actions[kind.model_option].option_strings[-1], model]
    elif model is None:
        raise OptionError(f"a '{kind.name}' job needs a model")
    else:
        argv = [model, *recordings] if kind.takes_recordings else [model]
    if kind.single_recording and len(recordings) != 1:
        raise OptionError(f"a '{kind.name}' job takes one recording, got {len(recordings)}")
    optional = dict(kind.optional_outputs)
    for dest, filename in kind.outputs:
        argv += [actions[dest].option_strings[-1], f"{folder}/{filename}"]
    for raw_key, value in options.items():
        key = str(raw_key).replace("-", "_")
        action = actions.get(key)
        if key in _RESERVED or action is None:
            known = sorted(d for d in actions if d not in _RESERVED | kind.output_dests)
            known += sorted(optional)
            raise OptionError(f"option {raw_key!r} is not an option of '{kind.name}'; known: "
                              + ", ".join(sorted(set(known))))
        flag = action.option_strings[-1]
        if key in dict(kind.outputs):
            raise OptionError(f"option {raw_key!r}: the batch writes it as "
                              f"DIR/<job>/{dict(kind.outputs)[key]}")
        if key in optional:
            if not isinstance(value, bool):
                raise OptionError(f"option {raw_key!r}: give true to write "
                                  f"DIR/<job>/{optional[key]}")
            if value:
                argv += [flag, f"{folder}/{optional[key]}"]
            continue
        if action.nargs == 0:  # a flag
            if not isinstance(value, bool):
                raise OptionError(f"option {raw_key!r} is a flag: give true or false")
            if value:
                argv.append(flag)
        elif value is None:  # the command's default
            continue
        elif isinstance(action, argparse._AppendAction):  # noqa: SLF001
            values = _pairs(value, raw_key) if isinstance(value, dict) else (
                value if isinstance(value, list) else [value])
            for v in values:
                argv += [flag, _scalar(v, raw_key)]
        else:
            argv += [flag, _scalar(value, raw_key)]
    return argv


def parse_job_args(kind_name: str, options: Mapping[str, Any], model: str | None,
                   recordings: Sequence[str], folder: str) -> argparse.Namespace:
    """The parsed arguments of one job, as its command's parser makes them.

    Raises
    ------
    OptionError
        The options do not fit the command; the command is not in this build.
    """
    kind = job_kind(kind_name)
    parser = command_parser(kind.name)
    if parser is None:
        raise OptionError(f"kind '{kind.name}': this build of sbcore has no "
                          f"'sbcore {kind.name}' command")
    argv = command_arguments(kind, parser, options, model, recordings, folder)
    try:
        return parser.parse_args(argv)
    except OptionError as exc:
        raise OptionError(f"options: {exc.message}") from None
