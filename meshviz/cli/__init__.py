"""The ``meshviz`` command: ``meshviz mesh``, ``meshviz info``, ``meshviz gui``.

One module per subcommand, each with ``add_parser(subparsers)`` and its handler. Sizes are given
in **km** on the command line (the core works in metres); depths in metres. Parameters are
resolved in this order, later winning: the preset (Table 1 of Legrand et al. 2007), the
``--params`` TOML file (same nested layout as :meth:`Params.to_dict`, metres), the flags.

Every error meshviz anticipates (:class:`~meshviz.core.errors.MeshvizError`, :class:`OSError`)
is printed as one line ``meshviz: error: <message>`` on stderr with exit code 1; an interrupt
prints ``meshviz: error: interrupted`` and exits with 130; argparse usage errors exit with 2.
Nothing here imports Qt except inside ``meshviz gui``.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from meshviz.core.errors import MeshvizError
from meshviz.core.params import TABLE1

from . import gui, info, mesh
from .common import PROG, ProgressLine, err, os_message
from .params import resolve_params
from .summary import print_summary

#: The subcommands, in the order ``--help`` lists them.
SUBCOMMANDS = (mesh, info, gui)


def _version() -> str:
    from meshviz.core.report import meshviz_version

    return meshviz_version()


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Anisotropic meshes of shelf seas following Legrand et al. (2007).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module in SUBCOMMANDS:
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``meshviz`` command line; returns the exit code (0, 1 error, 2 usage, 130 interrupt)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version (0) and usage errors (2)
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2
    try:
        return args.handler(args, argv)
    except KeyboardInterrupt:
        err("interrupted")
        return 130
    except MeshvizError as exc:
        err(str(exc) or type(exc).__name__)
        return 1
    except OSError as exc:
        err(os_message(exc))
        return 1


__all__ = ["main", "build_parser", "resolve_params", "print_summary", "ProgressLine", "TABLE1"]
