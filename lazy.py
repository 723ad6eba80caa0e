"""Heavy dependencies imported when first used, not when producedem is.

``import trimesh`` costs ~0.6 s (it brings scipy.spatial and scipy.optimize), a quarter of
every ``producedem`` start-up, and the plugins' modules are all imported when the registry
loads. Scenes of spheres and planes never touch a mesh, so the modules that use trimesh hold
``trimesh = lazy.module("trimesh")`` instead: an attribute access imports it. (The standard
library's ``importlib.util.LazyLoader`` does not help here: an ``import`` statement of a lazily
loaded module reads its ``__spec__``, which loads it.)
"""

from __future__ import annotations

import importlib
from types import ModuleType


class LazyModule:
    """Stands for module ``name`` until an attribute is read, then imports it."""

    def __init__(self, name: str):
        self._name = name
        self._module: ModuleType | None = None

    def __getattr__(self, attr: str):
        if self._module is None:
            self._module = importlib.import_module(self._name)
        return getattr(self._module, attr)

    def __repr__(self) -> str:
        state = "imported" if self._module is not None else "not imported yet"
        return f"<lazy module {self._name!r}, {state}>"


def module(name: str) -> LazyModule:
    """A stand-in for ``import name`` that imports on first attribute access."""
    return LazyModule(name)
