"""A scenario without physics for the repeat tests: per-fruit BV/BA/BD drawn from known
normals with the run seed (importable, so dask can unpickle its run function by reference)."""

import numpy as np
import xarray as xr

from producedem.core.parameters import Parameter
from producedem.scenarios import Scenario

MEANS = {"bv": 300.0, "ba": 120.0, "bd": 2.0}
SDS = {"bv": 100.0, "ba": 40.0, "bd": 0.5}
UNITS = {"bv": "mm3", "ba": "mm2", "bd": "mm"}


def run(params, output=None, progress=False):
    rng = np.random.default_rng(int(params["seed"]))
    n = int(params["n_fruit"])
    data = {k: (("fruit",), rng.normal(MEANS[k], SDS[k], n), {"units": UNITS[k]}) for k in MEANS}
    return xr.Dataset(data)


SCENARIO = Scenario("toy-bruises", "known per-fruit bruise distributions", (
    Parameter("n_fruit", "-", 30, low=1, high=10_000, type=int),
    Parameter("seed", "-", 0, low=0, high=2**31 - 1, type=int),
), run=run)
