"""Variability tests: the small box scene of ``benchmarks/variability_cost.py`` on sys.path,
and this folder for the toy scenario the dask workers unpickle by reference."""

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
for p in (HERE, HERE.parents[1] / "benchmarks"):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))
