"""Results: the run's xarray Dataset, written incrementally (netCDF4) while the run goes.

Importing this package registers the ``ds.producedem`` accessor (``results/accessor.py``).
"""

from producedem.results import accessor as _accessor  # noqa: F401  registers ds.producedem
from producedem.results.writers import OutputWriter, writer_for

__all__ = ["OutputWriter", "open_results", "writer_for"]


def __getattr__(name):
    # Lazy: the recorder imports trimesh, which plain readers of the writers do not need.
    if name == "open_results":
        from producedem.results.recorder import open_results

        return open_results
    raise AttributeError(f"module 'producedem.results' has no attribute {name!r}")
