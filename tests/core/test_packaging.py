"""The wheel carries the data (ETOPO-5 and GSHHG cuts) and a licence for each file; the sdist
carries assets/ and its scripts; an installed (non-editable) wheel finds its data from any
directory."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # builds a wheel and an sdist, installs the wheel in a fresh venv

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def dists(tmp_path_factory):
    pytest.importorskip("build")
    if not (ROOT / ".git").exists() and not (ROOT / "PKG-INFO").exists():
        pytest.skip("not a source tree")
    src = tmp_path_factory.mktemp("src")
    # Only what git tracks (plus new files not yet committed), as a clean clone would have.
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                           cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    for name in files:
        if (ROOT / name).is_file():
            (src / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, src / name)
    out = tmp_path_factory.mktemp("dist")
    subprocess.run([sys.executable, "-m", "build", "--no-isolation", "--sdist", "--wheel",
                    "-o", str(out), str(src)], check=True, capture_output=True, text=True)
    (wheel,) = out.glob("*.whl")
    (sdist,) = out.glob("*.tar.gz")
    return wheel, sdist


#: Every bundled data file and the licence that covers it (SPDX), as assets/README.md has it.
BUNDLED = {"meshviz/data/etopo5_nw_europe.nc": "LicenseRef-Public-Domain",
           "meshviz/data/gshhg_h_nw_europe.gmt": "LGPL-3.0-or-later"}


def test_wheel_holds_the_data_and_every_licence(dists):
    wheel, _ = dists
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        meta = z.read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
        licences = {n.rsplit("/licenses/", 1)[1]: z.read(n).decode("utf-8")
                    for n in names if "/licenses/" in n}
        gmt = z.read("meshviz/data/gshhg_h_nw_europe.gmt")
    assert set(BUNDLED) <= names
    assert gmt == (ROOT / "meshviz/data/gshhg_h_nw_europe.gmt").read_bytes()
    expression = next(ln.split(": ", 1)[1] for ln in meta.splitlines()
                      if ln.startswith("License-Expression: "))
    assert set(expression.split(" AND ")) == {"BSD-3-Clause", *BUNDLED.values()}
    # the texts themselves, not only their names: the LGPL with the GPL it supplements
    assert licences["LICENSE"].startswith("BSD 3-Clause License")
    assert "GNU LESSER GENERAL PUBLIC LICENSE" in licences["LICENSES/LGPL-3.0-or-later.txt"]
    assert "GNU GENERAL PUBLIC LICENSE" in licences["LICENSES/GPL-3.0-or-later.txt"]
    notice = licences["LICENSES/LicenseRef-Public-Domain.txt"]
    assert all(f in notice for f in BUNDLED)
    assert not any(n.startswith(("tests/", "assets/", "benchmarks/")) for n in names)


def test_sdist_holds_assets_and_scripts(dists):
    _, sdist = dists
    with tarfile.open(sdist) as t:
        members = {m.name.split("/", 1)[1]: m for m in t.getmembers() if "/" in m.name}
        meta = t.extractfile(next(m for n, m in members.items() if n == "PKG-INFO")).read().decode()
    for name in ("assets/README.md", "assets/cut_etopo5.py", "assets/cut_gshhg.py",
                 *BUNDLED, "LICENSE", "LICENSES/LGPL-3.0-or-later.txt",
                 "LICENSES/GPL-3.0-or-later.txt", "LICENSES/LicenseRef-Public-Domain.txt",
                 "scripts/test.sh", "tests/conftest.py"):
        assert name in members, name
    # the GSHHG cut once (the old assets/ path is a link in the source tree, not shipped)
    assert "assets/gshhg_h_nw_europe.gmt" not in members
    assert "License-Expression: BSD-3-Clause AND LGPL-3.0-or-later" in meta


def test_installed_wheel_finds_its_bathymetry(dists, tmp_path):
    wheel, _ = dists
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--no-index", "-q",
                    "--target", str(target), str(wheel)], check=True)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(target)
    code = ("import meshviz, meshviz.core.inputs.bathymetry as b, meshviz.core.inputs.coastline as c; "
            "p = b.default_asset_path(); print(meshviz.__file__); print(p); "
            "print(b.load(p).shape); print(c.bundled_coastline_path())")
    out = subprocess.run([sys.executable, "-c", code], cwd=elsewhere, env=env,
                         capture_output=True, text=True, check=True).stdout.splitlines()
    assert out[0].startswith(str(target)) and out[1].startswith(str(target))
    assert out[2] == "(241, 396)"
    assert out[3].startswith(str(target)) and out[3].endswith("gshhg_h_nw_europe.gmt")
