"""``repeat``: one scenario configuration run with N seeds, and its variability statistics."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import xarray as xr

from producedem.variability.statistics import DISCARD_AREA, PERCENTILES, variability_statistics


def repeat(scenario, params: Mapping[str, object] | None = None, repeats: int = 10,
           client=None, seed: int = 0, store=None, discard_area: float = DISCARD_AREA,
           percentiles: Sequence[float] = PERCENTILES, n_boot: int = 2000,
           level: float = 0.95, progress: bool = False) -> xr.Dataset:
    """Run ``scenario`` with ``params`` for ``repeats`` seeds; per-fruit and per-run statistics.

    The runs are a ``producedem.sweep`` with no swept parameter and ``repeats`` repeats (seeds
    :func:`producedem.sweeps.design.repeat_seed` ``(seed, r)``; ``client`` and ``store`` as
    there), so a repeat study resumes from its store and runs on any dask cluster.

    Returns
    -------
    xarray.Dataset
        The sweep's Dataset (``bv``, ``ba``, ``bd`` along ``repeat`` and ``fruit``, ``status``,
        the per-run scalars) with the variables of
        :func:`~producedem.variability.statistics.variability_statistics` added (bootstrap
        seeded by ``seed``).
    """
    from producedem.sweeps.driver import sweep

    runs = sweep(scenario, {}, fixed=dict(params or {}), repeats=repeats, client=client,
                 store=store, seed=seed, progress=progress)
    ok = runs[["bv", "ba", "bd"]].where(runs["status"] == "ok")  # failed runs: NaN, left out
    stats = variability_statistics(ok, discard_area, percentiles, n_boot, level, seed)
    out = runs.assign(stats.data_vars)
    out.attrs.update({f"variability_{k}": v for k, v in stats.attrs.items()})
    return out
