"""Voxelisation of closed meshes on a regular grid (inside/outside at cell centres)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from producedem import lazy
from producedem.geometry import _kernels

trimesh = lazy.module("trimesh")

# An irrational fraction of a cell added to the grid origin, so that cell centres do not fall
# on the symmetric vertices of generated meshes (a ray through a vertex is counted twice).
_JITTER = (np.sqrt(2.0) - 1.0) * 1e-3


@dataclass(frozen=True)
class VoxelGrid:
    """Cell-centre inside/outside flags of a mesh.

    ``inside[i, j, k]`` is the flag at ``origin + (np.array([i, j, k]) + 0.5) * h`` [m].
    """

    origin: np.ndarray  # (3,) corner of cell (0, 0, 0), m
    h: float  # cell size, m
    inside: np.ndarray  # (nx, ny, nz) bool

    @property
    def shape(self) -> tuple[int, int, int]:
        return self.inside.shape

    def centres(self, index: np.ndarray) -> np.ndarray:
        """Coordinates [m] of cells given as an (n, 3) integer index array."""
        return self.origin + (np.asarray(index, float) + 0.5) * self.h


def voxelize(mesh: trimesh.Trimesh, h: float, pad: float = 0.0,
             offset: float = 0.0) -> VoxelGrid:
    """Inside/outside flags of a closed mesh at the centres of cells of size ``h`` [m].

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Closed (watertight) mesh.
    h : float
        Cell size [m].
    pad : float
        Extra margin around the mesh bounding box [m] (room for pebbles that stick out).
    offset : float
        Shift of the grid as a fraction of ``h`` (two grids with different offsets sample the
        same shape independently).
    """
    if not h > 0:
        raise ValueError(f"voxel size h = {h!r} must be > 0")
    lo, hi = mesh.bounds
    origin = lo - pad - h * (1.0 + _JITTER + offset)
    n = np.ceil((hi + pad + h - origin) / h).astype(int) + 1
    tri = np.ascontiguousarray(mesh.triangles, dtype=np.float64)
    inside, bad = _kernels.voxelize_scanline(tri, origin[0], origin[1], origin[2], float(h),
                                             int(n[0]), int(n[1]), int(n[2]))
    if bad.any():
        # A ray through an edge or a vertex: take the column of a clean neighbour.
        for i, j in zip(*np.nonzero(bad), strict=True):
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                a, b = i + di, j + dj
                if 0 <= a < n[0] and 0 <= b < n[1] and not bad[a, b]:
                    inside[i, j, :] = inside[a, b, :]
                    break
    return VoxelGrid(origin=origin, h=float(h), inside=inside)
