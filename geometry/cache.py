"""On-disk cache of clump templates, keyed by the mesh and the build settings.

Templates live in ``platformdirs.user_cache_dir("producedem")/clumps/<key>.npz`` (or
``$PRODUCEDEM_CACHE_DIR/clumps/`` when that variable is set), never in the repository. The key
is a SHA-256 of the mesh's vertices (on a 1 nm grid) and faces and of the sorted build
settings, including the builder version, so a change of any of them builds anew.

A few templates also ship with the package, in ``geometry/templates/`` (read only): the
built-in apple shapes of seeds 0 and 1 at the default build settings, which the drop test and
the pendulum use by default. :func:`load` falls back to them when the user cache has no entry,
so a first run on a new machine skips a few seconds of building and of compiling the builder's
Numba kernels (``docs/performance.md``). They are ordinary cache entries under the same keys; a
mesh that differs by more than rounding (another shape recipe, another builder version) simply
misses them and is built. ``python -m producedem.geometry.cache`` rebuilds them.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np
import platformdirs

from producedem import lazy

trimesh = lazy.module("trimesh")

#: Bumped whenever the builder's output for the same input changes.
BUILDER_VERSION = 1

#: Templates shipped with the package (same file format and keys as the user cache).
SHIPPED = Path(__file__).resolve().parent / "templates"

#: (shape, seed, max_pebbles) of the shipped templates, built at the default settings.
SHIPPED_TEMPLATES = (("apple", 0, 375), ("apple", 1, 375))


def cache_dir() -> Path:
    """The folder holding cached clump templates (created on demand)."""
    root = os.environ.get("PRODUCEDEM_CACHE_DIR")
    base = Path(root) if root else Path(platformdirs.user_cache_dir("producedem"))
    return base / "clumps"


#: Vertices are hashed on this grid [m]. The same recipe gives vertices a few ulps apart on
#: different CPUs (numpy's vectorised sin/cos/arccos and the BLAS differ between AVX2 and
#: AVX-512 machines): hashing the raw float bytes made the shipped templates miss on every
#: machine but the one that built them, and each first run compiled the builder. On a 1 nm
#: grid a coordinate ulps apart lands in another cell with odds of about 1e-7.
KEY_GRID = 1e-9


def mesh_key(mesh: trimesh.Trimesh, settings: dict) -> str:
    """Hex digest identifying a mesh (its vertices on a :data:`KEY_GRID` grid, its faces) and
    build settings."""
    h = hashlib.sha256()
    v = np.asarray(mesh.vertices, dtype=np.float64)
    h.update(np.ascontiguousarray(np.rint(v / KEY_GRID), dtype=np.int64).tobytes())
    h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    h.update(json.dumps({**settings, "builder_version": BUILDER_VERSION},
                        sort_keys=True, default=str).encode())
    return h.hexdigest()[:32]


def load(key: str) -> dict | None:
    """The arrays stored under ``key`` in the user cache, else in the shipped templates, or
    ``None`` when absent or unreadable."""
    for folder in (cache_dir(), SHIPPED):
        path = folder / f"{key}.npz"
        if not path.is_file():
            continue
        try:
            with np.load(path, allow_pickle=False) as z:
                return {k: z[k] for k in z.files}
        except Exception:  # a truncated or foreign file: rebuild rather than fail
            continue
    return None


def store(key: str, arrays: dict) -> Path:
    """Write ``arrays`` under ``key`` atomically (write to a temporary file, then rename)."""
    folder = cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp.npz")
    os.close(fd)
    try:
        np.savez(tmp, **arrays)
        os.replace(tmp, folder / f"{key}.npz")
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return folder / f"{key}.npz"


def ship() -> list[Path]:
    """Build :data:`SHIPPED_TEMPLATES` afresh and write them to :data:`SHIPPED` (maintainers:
    run after changing the builder, the built-in shapes or their defaults)."""
    from producedem.geometry import build_clump
    from producedem.geometry.shapes import shape

    SHIPPED.mkdir(exist_ok=True)
    for old in SHIPPED.glob("*.npz"):
        old.unlink()
    previous = os.environ.get("PRODUCEDEM_CACHE_DIR")
    written = []
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["PRODUCEDEM_CACHE_DIR"] = tmp  # build, do not read any cache
        try:
            for name, seed, pebbles in SHIPPED_TEMPLATES:
                key = build_clump(shape(name, seed=seed), max_pebbles=pebbles).settings["key"]
                written.append(SHIPPED / f"{key}.npz")
                os.replace(cache_dir() / f"{key}.npz", written[-1])
                written[-1].chmod(0o644)
        finally:
            if previous is None:
                os.environ.pop("PRODUCEDEM_CACHE_DIR", None)
            else:
                os.environ["PRODUCEDEM_CACHE_DIR"] = previous
    return written


if __name__ == "__main__":
    for path in ship():
        print(path)
