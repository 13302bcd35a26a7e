"""The ``meshviz`` command: ``meshviz mesh``, ``meshviz info``, ``meshviz extrude``, ``meshviz gui``.

One module per subcommand, each with ``add_parser(subparsers)`` and its handler, listed in
:func:`subcommands`. Sizes are given in **km** on the command line (the core works in metres);
depths in metres. Parameters are resolved in this order, later winning: the preset (Table 1 of
Legrand et al. 2007), the ``--params`` TOML file (same nested layout as :meth:`Params.to_dict`,
metres unless a unit is written), the flags.

Every error meshviz anticipates (:class:`~meshviz.core.errors.MeshvizError`, :class:`OSError`)
is printed as one line ``meshviz: error: <message>`` on stderr with exit code 1; Ctrl-C at any
moment, start-up included, prints ``meshviz: interrupted`` and exits with 130 (SIGTERM:
``meshviz: terminated (SIGTERM)``, 143; SIGHUP: ``meshviz: hung up (SIGHUP)``, 129), with the
same clean-up: nothing is left in ``--out``; argparse usage
errors are one line too and exit with 2. Nothing is imported at module level beyond the
standard library, so that an interrupt during the (slow) imports of numpy, netCDF4 or mmgpy is caught like
any other. Nothing
here imports Qt except inside ``meshviz gui``.
"""

from __future__ import annotations

import re
import sys
from typing import Sequence

PROG = "meshviz"
#: What a negative number looks like on the command line (argparse then takes it as a value).
NEGATIVE_NUMBER = re.compile(r"^-(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$|^-inf$|^-nan$", re.IGNORECASE)


def subcommands() -> tuple:
    """The subcommand modules, in the order ``--help`` lists them."""
    from . import cmd_extrude as extrude
    from . import cmd_gui as gui
    from . import cmd_info as info
    from . import cmd_mesh as mesh

    return (mesh, info, extrude, gui)


def _version() -> str:
    import meshviz  # its __version__ only: meshviz.core.gauges.report would load numpy for --version

    return meshviz.__version__


def build_parser():
    import argparse

    class OneLineParser(argparse.ArgumentParser):
        """Usage errors as one line (and where to look), not the whole usage block; negative
        numbers in any spelling (``-8e0``, ``-8.``, ``-.5``) are values, not options."""

        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            # argparse's pattern knows only -8 and -8.5: "--bbox -8. -4 55 58" would take "-8." for a flag
            self._negative_number_matcher = NEGATIVE_NUMBER

        def error(self, message):
            self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")

    parser = OneLineParser(
        prog=PROG,
        description="Anisotropic meshes of shelf seas following Legrand et al. (2007).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module in subcommands():
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``meshviz`` command line; returns the exit code (0, 1 error, 2 usage, 130
    interrupt, 143 SIGTERM, 129 SIGHUP)."""
    previous = None
    try:
        from .signals import catch_termination
        from .streams import prepare_streams

        prepare_streams()
        previous = catch_termination()
        return _main(list(sys.argv[1:] if argv is None else argv))
    except KeyboardInterrupt as exc:  # Ctrl-C, or Terminated (SIGTERM, SIGHUP)
        words, code = ((exc.words, exc.exit_code) if hasattr(exc, "exit_code")
                       else ("interrupted", 130))
        try:
            print(f"{PROG}: {words}", file=sys.stderr, flush=True)
        except (OSError, ValueError, KeyboardInterrupt):
            pass
        return code
    finally:
        try:
            from .signals import restore_handlers

            restore_handlers(previous)
        except KeyboardInterrupt:  # pragma: no cover - a signal in the last microseconds
            pass


def _main(argv: list[str]) -> int:
    from meshviz.core.errors import MeshvizError

    from .common import err, os_message

    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version (0) and usage errors (2)
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2
    try:
        return args.handler(args, argv)
    except MeshvizError as exc:
        err(str(exc) or type(exc).__name__)
        return 1
    except BrokenPipeError:  # `meshviz info ... | head`: the reader has all it wanted
        from .streams import silence_stdout

        silence_stdout()  # no error at exit
        return 141  # 128 + SIGPIPE, as a shell reports it
    except OSError as exc:
        err(os_message(exc))
        return 1


def __getattr__(name: str):
    # The helpers this package re-exports, imported on first use (see the module docstring).
    if name == "SUBCOMMANDS":
        return subcommands()
    if name == "ProgressLine":
        from .common import ProgressLine

        return ProgressLine
    if name == "resolve_params":
        from .resolve import resolve_params

        return resolve_params
    if name == "print_summary":
        from .summary import print_summary

        return print_summary
    if name == "TABLE1":
        from meshviz.core.params import TABLE1

        return TABLE1
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["main", "build_parser", "subcommands", "resolve_params", "print_summary",
           "ProgressLine", "TABLE1", "SUBCOMMANDS"]
