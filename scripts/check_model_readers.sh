#!/usr/bin/env bash
# Read meshviz's fort.14 back with adcircpy and ocsmesh (and the grids with pyschism), in an
# environment of their own (.venv-readers): adcircpy and ocsmesh do not install into the main
# one (see tests/ecosystem/test_adcirc_schism.py). Needs the udunits2 C library (Debian libudunits2-0).
set -euo pipefail
cd "$(dirname "$0")/.."
if ! dpkg -s libudunits2-0 >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends libudunits2-0
fi
[ -x .venv-readers/bin/python ] || python3 -m venv .venv-readers
.venv-readers/bin/python -m pip install -q --upgrade pip
.venv-readers/bin/python -m pip install -q -e . "adcircpy==1.2.7" "pyschism==0.1.15" fiona "pandas<3" pytest
# ocsmesh needs a newer geopandas than adcircpy pins (< 0.11, whose pygeos fails under numpy 2);
# installed second, pip upgrades it with a warning, and adcircpy's fort.14 reader still works.
.venv-readers/bin/python -m pip install -q "ocsmesh==2.2.0" "pandas<3"
exec .venv-readers/bin/python -m pytest -p no:cacheprovider -q tests/ecosystem/test_adcirc_schism.py "$@"
