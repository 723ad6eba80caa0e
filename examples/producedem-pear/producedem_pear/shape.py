"""A pear as a surface of revolution, with seeded variation of its neck and slenderness."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import trimesh


def pear_profile(height: float, width: float, neck: float, n: int = 64) -> np.ndarray:
    """(radius, z) points of the meridian from the calyx (z = 0) to the stem (z = height) [m].

    ``r(s) = w/2 · sqrt(sin(π s)) · (1 − neck · s) / norm`` for ``s = z / height``: the square
    root gives rounded, sphere-like ends; ``neck`` narrows the stem end. ``norm`` rescales so
    the widest section is ``width``.
    """
    s = np.linspace(0.0, 1.0, n)
    r = np.sqrt(np.clip(np.sin(np.pi * s), 0.0, None)) * (1.0 - neck * s)
    r *= 0.5 * width / r.max()
    r[0] = r[-1] = 0.0  # both ends on the axis: the revolved surface is closed
    return np.column_stack([r, s * height])


def build(rng: np.random.Generator | None, p: dict) -> trimesh.Trimesh:
    """Pear mesh with its long axis along z, before scaling (producedem scales it to the
    volume-equivalent ``diameter`` [m] and centres it at its centre of mass).

    ``p["aspect"]`` height/width [-]; ``p["neck"]`` in [0, 0.9] narrows the stem end;
    ``p["variation"]`` is the relative spread of aspect and neck drawn from ``rng`` (``None``:
    the nominal pear).
    """
    # (imported here: producedem imports every plugin when its registry loads, and trimesh
    # takes ~0.6 s, which a run without pears should not pay)
    import trimesh

    aspect, neck, variation = float(p["aspect"]), float(p["neck"]), float(p["variation"])
    if rng is not None and variation > 0:
        aspect *= 1.0 + variation * rng.uniform(-1, 1)
        neck = float(np.clip(neck * (1.0 + variation * rng.uniform(-1, 1)), 0.0, 0.9))
    mesh = trimesh.creation.revolve(pear_profile(aspect, 1.0, neck), sections=48)
    mesh.merge_vertices()
    mesh.fix_normals()
    return mesh
