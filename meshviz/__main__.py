"""``python -m meshviz …`` — the same as the ``meshviz`` command."""

from meshviz.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
