"""The ``turnout-contact`` command.

Subcommands live in their own modules; each registers its parser and runs.
Errors in what the user typed end with a one-line message naming the option
(as typed: ``--back-to-back 900``) and exit code 2, as argparse does for its own
errors. Output piped into a reader that stops early (``| head``) ends quietly,
with the status of a process ended by SIGPIPE, as other command-line tools do.
"""
from __future__ import annotations

import argparse
import os
import sys
import warnings

from ..errors import InputError, TurnoutContactError
from .options import OPTION_NAMES, option_message
from . import figures_cmd, panel_cmd, profile_cmd, solve_cmd, sweep_cmd, table_cmd

COMMANDS = [profile_cmd, panel_cmd, solve_cmd, sweep_cmd, figures_cmd, table_cmd]


class UsageError(Exception):
    """A bad command-line value; the message names the option."""


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__
    p = argparse.ArgumentParser(
        prog="turnout-contact",
        description="Static wheel-rail contact in the switch panel of a railway turnout "
                    "(stock/switch rail relative motion). Units: mm, N, MPa; section position in m.")
    p.add_argument("--version", action="version", version=f"turnout-contact {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for mod in COMMANDS:
        mod.register(sub)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    warnings.simplefilter("default")
    warnings.formatwarning = lambda msg, cat, *a, **k: f"warning: {msg}\n"
    try:
        code = int(args.run(args) or 0)
        sys.stdout.flush()      # a closed pipe shows here, not at exit
        return code
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_BROKEN_PIPE
    except UsageError as exc:
        parser.exit(2, f"turnout-contact {args.command}: error: {exc}\n")
    except InputError as exc:
        msg = option_message(exc, getattr(args, "option_names", OPTION_NAMES), args) or exc
        parser.exit(2, f"turnout-contact {args.command}: error: {msg}\n")
    except (TurnoutContactError, ValueError, OSError) as exc:
        parser.exit(2, f"turnout-contact {args.command}: error: {exc}\n")
    except KeyboardInterrupt:
        parser.exit(130, "interrupted\n")
    return 0


#: exit status of a command whose reader closed the pipe (128 + SIGPIPE, as the shell reports)
EXIT_BROKEN_PIPE = 141


def _quiet_stdout() -> None:
    """Point stdout at the null device, so the interpreter's final flush finds no closed pipe."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):   # stdout without a file descriptor (captured): nothing to flush
        pass


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
