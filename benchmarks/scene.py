"""The settling-box scene shared by producedem and its peers (LIGGGHTS, Yade).

The lattice and box are producedem's own (:func:`producedem.scenarios.settling_box.lattice`):
bodies of diameter ``D`` (a sphere, or the bounding diameter of a clump) on a cubic lattice of
spacing ``s = 1.001 D``, ten per row in x and y, filled row by row, then layer by layer, in a
closed box just large enough (``nx s`` by ``ny s`` by ``nz s``, centred on x = y = 0, floor at
z = 0). Bodies start at rest and settle under gravity (-z). Clumps get producedem's seeded
random orientations, so the peer input files are generated from the very numbers producedem
uses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from producedem.scenarios import settling_box as _sb

#: Apple sphere of the benchmark (issue 3): 65 mm, 778 kg/m^3.
DIAMETER = _sb.DIAMETER
DENSITY = _sb.DENSITY
SPACING_FACTOR = _sb.SPACING
PER_ROW = _sb.PER_ROW
GRAVITY = 9.81


@dataclass(frozen=True)
class Scene:
    """Lattice positions and box of a settling-box scene.

    Attributes
    ----------
    positions : ndarray, shape (n, 3)
        Body centres [m].
    lo, hi : ndarray, shape (3,)
        Inner faces of the box walls [m] (planes x = lo[0], x = hi[0], ...).
    diameter : float
        Sphere (or clump bounding) diameter D [m].
    spacing : float
        Lattice spacing [m].
    shape : tuple of int
        Lattice cells per axis (nx, ny, nz).
    orientations : ndarray, shape (n, 4) or None
        Body orientations as unit quaternions (w, x, y, z), clumps only.
    """

    positions: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    diameter: float
    spacing: float
    shape: tuple[int, int, int]
    orientations: np.ndarray | None = None

    @property
    def n(self) -> int:
        return len(self.positions)


def lattice_shape(n: int, per_row: int = PER_ROW) -> tuple[int, int, int]:
    """Cells per axis for ``n`` bodies: ``per_row`` in x, up to ``per_row`` rows in y, then z."""
    if n < 1:
        raise ValueError(f"n = {n!r}: need at least one body")
    nx = min(per_row, n)
    ny = min(per_row, math.ceil(n / per_row))
    nz = math.ceil(n / (per_row * per_row))
    return nx, ny, nz


def settling_box(n: int, diameter: float = DIAMETER, clump_seed: int | None = None) -> Scene:
    """The scene for ``n`` bodies of (bounding) diameter ``diameter`` [m].

    ``clump_seed`` (the scenario's ``seed``) adds producedem's clump orientations.
    """
    if not diameter > 0:
        raise ValueError(f"diameter = {diameter!r} m: must be > 0")
    shape = lattice_shape(n)
    pos, lo, hi = _sb.lattice(n, diameter)
    quats = None
    if clump_seed is not None:
        quats = _sb.random_quaternions(np.random.default_rng(int(clump_seed)), n)
    return Scene(positions=pos, lo=lo, hi=hi, diameter=diameter,
                 spacing=SPACING_FACTOR * diameter, shape=shape, orientations=quats)


def rotation_matrices(q: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotation matrices of unit quaternions ``q`` (w, x, y, z): world = R @ body."""
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], axis=1)
