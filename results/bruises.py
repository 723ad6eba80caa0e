"""From the damage ledger to per-fruit bruises: the overlap step after the run (thesis 5.6)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from producedem import lazy

trimesh = lazy.module("trimesh")


@dataclass(frozen=True)
class FruitBruises:
    """Per-fruit totals after overlap, per-row values after overlap, per-face owner."""

    bv: np.ndarray  # (n_fruit,) mm3
    ba: np.ndarray  # mm2
    bd: np.ndarray  # mm
    count_before: np.ndarray
    count_after: np.ndarray
    row_bv_after: np.ndarray  # (n_rows,) mm3
    row_ba_after: np.ndarray  # mm2
    face_owner: list[np.ndarray]  # per fruit, (n_faces,) global row index or -1


def apply_overlap(strategy, meshes: Sequence[trimesh.Trimesh], row_fruit: np.ndarray,
                  local: np.ndarray, bv: np.ndarray, ba: np.ndarray,
                  bd: np.ndarray) -> FruitBruises:
    """Run ``strategy`` (an ``OverlapStrategy``) on each fruit's ledger rows.

    ``row_fruit`` gives each ledger row's fruit index (rows of non-fruit bodies: -1, ignored);
    ``local`` the contact points in the fruit's principal frame [m]; ``meshes`` the fruit
    surfaces in the same frames.
    """
    n = len(meshes)
    out_bv, out_ba, out_bd = np.zeros(n), np.zeros(n), np.zeros(n)
    before, after = np.zeros(n, np.int64), np.zeros(n, np.int64)
    row_bv, row_ba = np.array(bv, float), np.array(ba, float)
    owners = []
    for f, mesh in enumerate(meshes):
        rows = np.nonzero(row_fruit == f)[0]
        if len(rows) == 0:
            owners.append(np.full(len(mesh.faces), -1, np.int64))
            continue
        res = strategy.apply(mesh, local[rows], bv[rows], ba[rows], bd[rows])
        out_bv[f], out_ba[f], out_bd[f] = res.total_bv, res.total_ba, res.max_bd
        before[f], after[f] = res.count_before, res.count_after
        row_bv[rows], row_ba[rows] = res.bv, res.ba
        owner = np.asarray(res.facet_owner, np.int64)
        owners.append(np.where(owner >= 0, rows[np.clip(owner, 0, None)], -1))
    return FruitBruises(out_bv, out_ba, out_bd, before, after, row_bv, row_ba, owners)
