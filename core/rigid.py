"""Quaternion and rigid-body helpers (Numba, inlined into the generated kernel).

Quaternions are ``(w, x, y, z)`` and rotate the body's principal frame into the world frame:
``v_world = q v_body q*``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from producedem.core.fp import CONTRACT


@numba.njit(fastmath=CONTRACT, forceinline=True, error_model="numpy", no_cfunc_wrapper=True)
def qmul(aw, ax, ay, az, bw, bx, by, bz):
    """Hamilton product ``a b``."""
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


@numba.njit(fastmath=CONTRACT, forceinline=True, error_model="numpy", no_cfunc_wrapper=True)
def qrot(w, x, y, z, vx, vy, vz):
    """Rotate ``v`` by the unit quaternion ``q`` (body -> world)."""
    # t = 2 q_vec x v ; v' = v + w t + q_vec x t
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (vx + w * tx + (y * tz - z * ty),
            vy + w * ty + (z * tx - x * tz),
            vz + w * tz + (x * ty - y * tx))


@numba.njit(fastmath=CONTRACT, forceinline=True, error_model="numpy", no_cfunc_wrapper=True)
def qrot_inv(w, x, y, z, vx, vy, vz):
    """Rotate ``v`` by the conjugate of ``q`` (world -> body)."""
    return qrot(w, -x, -y, -z, vx, vy, vz)


@numba.njit(fastmath=CONTRACT, forceinline=True, error_model="numpy", no_cfunc_wrapper=True)
def cos_sinc(x2):
    """``cos(x)`` and ``sin(x) / x`` (1 at 0) from ``x2 = x * x``. Below x = 0.002 rad (a turn
    of 0.004 rad per step: 200 rad/s at dt = 2e-5 s) by their Taylor series to the x^4 term
    (the next terms are below 1e-19): the sqrt and two libm calls were half of a sphere's
    drift."""
    if x2 < 4e-6:
        return 1.0 + x2 * (-0.5 + x2 * (1.0 / 24.0)), 1.0 + x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0))
    x = math.sqrt(x2)
    return math.cos(x), math.sin(x) / x


@numba.njit(fastmath=CONTRACT, forceinline=True, error_model="numpy", no_cfunc_wrapper=True)
def _axis_rotation(k, phi, qw, qx, qy, qz, p0, p1, p2):
    # Exact flow of the split Hamiltonian pi_k^2 / (2 I_k): the body turns by phi about its
    # axis k and the body-frame angular momentum turns by -phi about the same axis.
    c = math.cos(phi)
    s = math.sin(phi)
    c2 = math.cos(0.5 * phi)
    s2 = math.sin(0.5 * phi)
    if k == 0:
        p1, p2 = c * p1 + s * p2, -s * p1 + c * p2
        qw, qx, qy, qz = qmul(qw, qx, qy, qz, c2, s2, 0.0, 0.0)
    elif k == 1:
        p2, p0 = c * p2 + s * p0, -s * p2 + c * p0
        qw, qx, qy, qz = qmul(qw, qx, qy, qz, c2, 0.0, s2, 0.0)
    else:
        p0, p1 = c * p0 + s * p1, -s * p0 + c * p1
        qw, qx, qy, qz = qmul(qw, qx, qy, qz, c2, 0.0, 0.0, s2)
    return qw, qx, qy, qz, p0, p1, p2


# The axis as an int64, not a literal: one compile of _axis_rotation instead of three.
_K0, _K1, _K2 = numba.int64(0), numba.int64(1), numba.int64(2)


@numba.njit(fastmath=CONTRACT, forceinline=True, error_model="numpy", no_cfunc_wrapper=True)
def free_rotation(qw, qx, qy, qz, p0, p1, p2, i0, i1, i2, h):
    """Advance a free rigid body's orientation by ``h`` [s] (symplectic splitting).

    Dullweber, Leimkuhler & McLachlan (1997) splitting of the free-rotor Hamiltonian into
    rotations about the principal axes, x(h/2) y(h/2) z(h) y(h/2) x(h/2): time reversible,
    symplectic, exact for spheres. ``p`` is the angular momentum in the body frame, ``i`` the
    principal moments. Returns the new (q, p), q renormalised.
    """
    qw, qx, qy, qz, p0, p1, p2 = _axis_rotation(_K0, 0.5 * h * p0 / i0, qw, qx, qy, qz, p0, p1, p2)
    qw, qx, qy, qz, p0, p1, p2 = _axis_rotation(_K1, 0.5 * h * p1 / i1, qw, qx, qy, qz, p0, p1, p2)
    qw, qx, qy, qz, p0, p1, p2 = _axis_rotation(_K2, h * p2 / i2, qw, qx, qy, qz, p0, p1, p2)
    qw, qx, qy, qz, p0, p1, p2 = _axis_rotation(_K1, 0.5 * h * p1 / i1, qw, qx, qy, qz, p0, p1, p2)
    qw, qx, qy, qz, p0, p1, p2 = _axis_rotation(_K0, 0.5 * h * p0 / i0, qw, qx, qy, qz, p0, p1, p2)
    n = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    return qw / n, qx / n, qy / n, qz / n, p0, p1, p2


def quat_from_matrix(r: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a proper rotation matrix (columns: body axes in world)."""
    r = np.asarray(r, dtype=float)
    tr = np.trace(r)
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
        q = [(r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s]
    elif r[1, 1] > r[2, 2]:
        s = math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
        q = [(r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s]
    else:
        s = math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
        q = [(r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    return q / np.linalg.norm(q)


def matrix_from_quat(q) -> np.ndarray:
    """Rotation matrix of the unit quaternion ``q`` (w, x, y, z)."""
    w, x, y, z = (float(v) for v in q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])
