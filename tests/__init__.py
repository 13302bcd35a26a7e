"""The test suite (a regular package: mikecore and f90nml, installed by the models extra, ship a
top-level package named tests that would otherwise shadow this one)."""
