"""producedem: predict bruise damage of fresh produce during handling with the DEM.

The package root holds only the version and a few convenience entry points; the work is done in
the subpackages (``producedem.core``, ``producedem.contact_laws``, ...). See docs/architecture.md.
"""

from importlib import metadata as _metadata

try:
    __version__ = _metadata.version("producedem")
except _metadata.PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = ["__version__", "damage", "get_registry", "hookimpl", "open_results", "sweep"]


def __getattr__(name):
    # Lazy so that ``import producedem`` stays cheap (no numba compilation, no pyvista import).
    if name in ("get_registry", "hookimpl"):
        from producedem import registry

        return getattr(registry, name)
    if name == "damage":
        from producedem.damage_models.bruise_dataset import damage

        return damage
    if name == "open_results":
        # Importing producedem.results also registers the ``ds.producedem`` accessor.
        from producedem.results.recorder import open_results

        return open_results
    if name == "sweep":
        from producedem.sweeps import sweep

        return sweep
    raise AttributeError(f"module 'producedem' has no attribute {name!r}")
