"""Where a body template's surface reaches along a direction: for placing bodies touching-close.

A scenario that starts a body resting on a floor, on another body or just short of an impactor
needs the distance from the body's centre of mass to its pebble surface along one world
direction, for the orientation the body is given.
"""

from __future__ import annotations

import numpy as np

from producedem.core.rigid import matrix_from_quat


def surface_extent(template, orientation, direction) -> tuple[float, float]:
    """``(lo, hi)`` [m]: the pebble surface of ``template`` at ``orientation`` (w, x, y, z)
    spans ``lo <= (x - centre) . e <= hi`` along the unit vector ``e`` of ``direction``."""
    e = np.asarray(direction, float)
    e = e / np.linalg.norm(e)
    r = matrix_from_quat(np.asarray(orientation, float))
    s = (template.pebbles[:, :3] @ r.T) @ e
    rad = template.pebbles[:, 3]
    return float((s - rad).min()), float((s + rad).max())


#: Principal frame aligned with the world: the axis of the largest principal moment (the
#: stem-calyx axis of an oblate fruit; principal moments ascend) vertical, the cheek sideways.
UPRIGHT = (1.0, 0.0, 0.0, 0.0)
