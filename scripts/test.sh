#!/usr/bin/env bash
# Set up everything the test suite needs on a fresh Debian machine, then run the whole suite.
# Debian packages (root / apt-get): Xvfb and the xcb / GL libraries Qt and VTK need,
# ferret-datasets (NOAA ETOPO-5, to check that the bundled asset equals a fresh cut) and gmt with
# gmt-gshhg-high (GSHHG, to check that assets/gshhg_h_nw_europe.gmt equals a fresh cut);
# libudunits2-0, the C library pyschism (a SCHISM grid reader of the models extra) loads.
set -euo pipefail
cd "$(dirname "$0")/.."

DEBS=(xvfb xauth ferret-datasets libgl1 libegl1 libgl1-mesa-dri libglx-mesa0 libegl-mesa0
      libxkbcommon-x11-0 libxcb-icccm4 libxcb-keysyms1 libxcb-cursor0 libxcb-image0
      libxcb-render-util0 libxcb-shape0 libxcb-randr0 libxcb-xkb1 libfontconfig1 libdbus-1-3
      gmt gmt-gshhg-high libudunits2-0)
missing=()
for p in "${DEBS[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e '.[gui,test]'

# The linter first (pyproject.toml [tool.ruff]): a style error fails the command as a test would.
.venv/bin/ruff check .

# GUI tests need a real X server: under QT_QPA_PLATFORM=offscreen the VTK view is blank.
# Two workers, one file on each at a time (a GUI module's window, the coarse mesh made once:
# tests/conftest.py): most tests wait on a single-threaded MMG2D child or on a window's events.
exec xvfb-run -a -s "-screen 0 1280x1024x24" .venv/bin/python -m pytest -n 2 --dist loadgroup "$@"
