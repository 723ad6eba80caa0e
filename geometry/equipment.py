"""Handling equipment of the thesis's experiments as triangle-wall meshes (metres).

Convention: every generator returns a ``trimesh.Trimesh`` whose face normals point towards the
side where the produce is (into the box, the cylinder or the drum; up from a plate). A triangle
wall is two-sided for contact detection, so the normals do not decide contact, but they are kept
consistent so that outputs, renderings and "which side" questions agree. Gravity is taken along
-z: floors lie in z = 0 with their normal +z.

==============  ===========================================================================
generator       geometry
==============  ===========================================================================
plate           rectangle in the plane z = 0 centred on the origin (drop tests, impactor)
open_box        vibration box 0.386 x 0.282 x 0.27 m, floor at z = 0, open top (thesis 6.5)
cylinder        vibrating cylinder, inner diameter 0.14 m, axis z, floor at z = 0 (thesis 6.3)
rotating_drum   drum of diameter 1.0 m, depth 0.2 or 0.4 m, six semicircular lifters of radius
                0.05 m, end plates; axis along y through the origin (thesis 6.4)
wall_from_file  any STL/OBJ/PLY surface as a wall
==============  ===========================================================================
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from producedem import lazy
from producedem.core.errors import ParameterError
from producedem.geometry.meshes import UNITS, MeshError

trimesh = lazy.module("trimesh")


def _positive(name: str, value: float, high: float = 100.0) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"parameter {name!r} = {value!r} must be a number; allowed: "
                             f"0 < {name} <= {high:g} [m]") from None
    if not (x > 0 and x <= high):
        raise ParameterError(f"parameter {name!r} = {value!r} is out of range; allowed: "
                             f"0 < {name} <= {high:g} [m]")
    return x


def _count(name: str, value: int, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or not \
            low <= value <= high:
        raise ParameterError(f"parameter {name!r} = {value!r} is out of range; allowed: an "
                             f"integer, {low} <= {name} <= {high}")
    return int(value)


def _orient(vertices: np.ndarray, faces: np.ndarray, wanted: np.ndarray) -> np.ndarray:
    """Flip faces whose normal points away from ``wanted`` (one direction per face)."""
    tri = vertices[faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    flip = np.einsum("ij,ij->i", n, wanted) < 0
    faces = faces.copy()
    faces[flip] = faces[flip][:, ::-1]
    return faces


def _mesh(parts: list[tuple[np.ndarray, np.ndarray]], name: str) -> trimesh.Trimesh:
    verts, faces, off = [], [], 0
    for v, f in parts:
        verts.append(v)
        faces.append(f + off)
        off += len(v)
    m = trimesh.Trimesh(np.concatenate(verts), np.concatenate(faces), process=True)
    m.metadata["name"] = name
    return m


def _rect(corner: np.ndarray, e1: np.ndarray, e2: np.ndarray, inward: np.ndarray,
          n1: int = 1, n2: int = 1):
    """Rectangle ``corner + s e1 + t e2`` split into n1 x n2 cells of two triangles."""
    s = np.linspace(0, 1, n1 + 1)
    t = np.linspace(0, 1, n2 + 1)
    S, T = np.meshgrid(s, t, indexing="ij")
    v = corner + S.reshape(-1, 1) * e1 + T.reshape(-1, 1) * e2
    idx = np.arange((n1 + 1) * (n2 + 1)).reshape(n1 + 1, n2 + 1)
    a, b = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel()
    c, d = idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    f = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return v, _orient(v, f, np.broadcast_to(inward, (len(f), 3)))


def _cells(length: float, max_edge: float | None) -> int:
    return 1 if max_edge is None else max(1, int(np.ceil(length / max_edge)))


def plate(length: float = 0.5, width: float = 0.5, max_edge: float | None = None
          ) -> trimesh.Trimesh:
    """Flat plate ``length`` (x) by ``width`` (y) [m] in z = 0, centred, normal +z.

    ``max_edge`` [m] splits it into smaller triangles (never needed for contact, sometimes for
    rendering or per-facet output).
    """
    L = _positive("length", length)
    W = _positive("width", width)
    v, f = _rect(np.array([-L / 2, -W / 2, 0.0]), np.array([L, 0, 0.0]),
                 np.array([0, W, 0.0]), np.array([0, 0, 1.0]),
                 _cells(L, max_edge), _cells(W, max_edge))
    return _mesh([(v, f)], "plate")


def open_box(length: float = 0.386, width: float = 0.282, height: float = 0.27,
             max_edge: float | None = None) -> trimesh.Trimesh:
    """Open-top box (thesis 6.5: 0.386 x 0.282 x 0.27 m): inner length along x, width along y,
    floor at z = 0, walls up to ``height``; normals point into the box."""
    L = _positive("length", length)
    W = _positive("width", width)
    H = _positive("height", height)
    x0, y0 = -L / 2, -W / 2
    ex, ey, ez = np.array([L, 0, 0.0]), np.array([0, W, 0.0]), np.array([0, 0, H])
    nl, nw, nh = _cells(L, max_edge), _cells(W, max_edge), _cells(H, max_edge)
    parts = [
        _rect(np.array([x0, y0, 0]), ex, ey, np.array([0, 0, 1.0]), nl, nw),  # floor
        _rect(np.array([x0, y0, 0]), ex, ez, np.array([0, 1.0, 0]), nl, nh),  # y = -W/2
        _rect(np.array([x0, -y0, 0]), ex, ez, np.array([0, -1.0, 0]), nl, nh),  # y = +W/2
        _rect(np.array([x0, y0, 0]), ey, ez, np.array([1.0, 0, 0]), nw, nh),  # x = -L/2
        _rect(np.array([-x0, y0, 0]), ey, ez, np.array([-1.0, 0, 0]), nw, nh),  # x = +L/2
    ]
    return _mesh(parts, "open_box")


def _disc_fan(radius_vertices: np.ndarray, z: float, up: bool):
    n = len(radius_vertices)
    v = np.vstack([[0.0, 0.0, z], radius_vertices])
    i = np.arange(n)
    f = np.stack([np.zeros(n, int), 1 + i, 1 + (i + 1) % n], 1)
    return v, _orient(v, f, np.broadcast_to([0, 0, 1.0 if up else -1.0], (n, 3)))


def cylinder(diameter: float = 0.14, height: float = 0.25, segments: int = 72,
             bottom: bool = True, top: bool = False) -> trimesh.Trimesh:
    """Vertical cylinder (thesis 6.3: inner diameter 140 mm) with its floor at z = 0.

    The shell is a prism of ``segments`` flat faces whose mid-lines lie on the circle of
    ``diameter`` (vertices at ``R / cos(pi / segments)``), so nothing inside can reach beyond
    the nominal radius. Normals point inwards: towards the axis, +z on the floor.
    """
    R = _positive("diameter", diameter) / 2
    H = _positive("height", height)
    n = _count("segments", segments, 8, 4096)
    rv = R / np.cos(np.pi / n)
    a = 2 * np.pi * np.arange(n) / n
    ring = np.column_stack([rv * np.cos(a), rv * np.sin(a), np.zeros(n)])
    v = np.vstack([ring, ring + [0, 0, H]])
    i = np.arange(n)
    j = (i + 1) % n
    f = np.concatenate([np.stack([i, j, n + j], 1), np.stack([i, n + j, n + i], 1)])
    mid = 0.5 * (ring[i] + ring[j])
    inward = -np.concatenate([mid, mid])
    inward[:, 2] = 0
    parts = [(v, _orient(v, f, inward))]
    if bottom:
        parts.append(_disc_fan(ring, 0.0, up=True))
    if top:
        parts.append(_disc_fan(ring + [0, 0, H], H, up=False))
    return _mesh(parts, "cylinder")


def _ear_clip(poly: np.ndarray) -> np.ndarray:
    """Triangles (indices) of a simple counter-clockwise polygon, by ear clipping."""
    idx = list(range(len(poly)))
    tris = []

    def cross(o, a, b):
        return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - \
            (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])

    guard = 0
    i = 0
    while len(idx) > 3:
        guard += 1
        if guard > 10 * len(poly) ** 2:
            raise MeshError("could not triangulate the drum profile (self-intersecting); "
                            "check the lifter radius against the drum diameter")
        n = len(idx)
        ia, ib, ic = idx[(i - 1) % n], idx[i % n], idx[(i + 1) % n]
        a, b, c = poly[ia], poly[ib], poly[ic]
        if cross(a, b, c) > 1e-15:
            others = np.array([k for k in idx if k not in (ia, ib, ic)])
            p = poly[others]
            inside = (cross(a, b, p) >= 0) & (cross(b, c, p) >= 0) & (cross(c, a, p) >= 0)
            if not inside.any():
                tris.append((ia, ib, ic))
                idx.pop(i % n)
                continue
        i = (i + 1) % len(idx)
    tris.append(tuple(idx))
    return np.array(tris, int)


def drum_profile(diameter: float, n_lifters: int, lifter_radius: float, segments: int,
                 lifter_segments: int) -> np.ndarray:
    """Inner outline of the drum in its cross-section, counter-clockwise, as (u, v) = (x, z).

    The drum circle of radius R is interrupted by ``n_lifters`` semicircular lifters: circles of
    ``lifter_radius`` centred on the drum circle, whose inner part bulges into the drum (the
    part inside the drum is a semicircle widened by asin(r / 2R)). The first lifter is at the
    bottom (angle -90 degrees).
    """
    R = diameter / 2
    r = lifter_radius
    pts = []
    psi = -np.pi / 2 + 2 * np.pi * np.arange(n_lifters) / max(n_lifters, 1)
    if n_lifters == 0:
        a = 2 * np.pi * np.arange(segments) / segments
        return np.column_stack([R * np.cos(a), R * np.sin(a)])
    delta = 2 * np.arcsin(r / (2 * R))  # drum-centre angle from a lifter centre to its rim
    g0 = np.arccos(-r / (2 * R))  # lifter-centre angle from outward radial to the rim
    for k in range(n_lifters):
        pk = psi[k]
        e_out = np.array([np.cos(pk), np.sin(pk)])
        e_tan = np.array([-np.sin(pk), np.cos(pk)])
        centre = R * e_out
        # lifter arc from the rim at psi_k - delta, through the inward point, to psi_k + delta
        g = np.linspace(-g0, g0 - 2 * np.pi, lifter_segments + 1)
        arc = centre + r * (np.cos(g)[:, None] * e_out + np.sin(g)[:, None] * e_tan)
        pts.append(arc)
        # drum arc to the next lifter (exclusive of both rims)
        p_next = psi[(k + 1) % n_lifters] + (2 * np.pi if k == n_lifters - 1 else 0.0)
        span = (p_next - delta) - (pk + delta)
        m = max(int(np.ceil(segments * span / (2 * np.pi))), 1)
        a = pk + delta + span * np.arange(1, m) / m
        pts.append(np.column_stack([R * np.cos(a), R * np.sin(a)]))
    return np.vstack(pts)


def rotating_drum(diameter: float = 1.0, depth: float = 0.2, n_lifters: int = 6,
                  lifter_radius: float = 0.05, end_plates: bool = True, segments: int = 180,
                  lifter_segments: int = 16) -> trimesh.Trimesh:
    """Rotating drum (thesis 6.4: diameter 1.0 m, depth 0.2 or 0.4 m, six semicircular lifters
    of 50 mm radius, closed by end plates).

    The axis is y, through the origin; the shell spans ``-depth/2 <= y <= depth/2``. Normals
    point into the drum (towards the axis on the shell, away from each lifter's axis on the
    lifters, towards y = 0 on the end plates). Rotate the mesh about y to turn the drum.
    """
    D = _positive("diameter", diameter)
    depth = _positive("depth", depth)
    n_l = _count("n_lifters", n_lifters, 0, 64)
    r_l = _positive("lifter_radius", lifter_radius)
    if n_l and r_l >= 0.25 * D:
        raise ParameterError(f"parameter 'lifter_radius' = {lifter_radius!r} is out of range "
                             f"for diameter = {diameter!r}; allowed: 0 < lifter_radius < "
                             f"{0.25 * D:g} [m]")
    if n_l and n_l * 2 * np.arcsin(r_l / D) * 2 >= 2 * np.pi:
        raise ParameterError(f"parameter 'n_lifters' = {n_lifters!r}: lifters of radius "
                             f"{lifter_radius!r} m overlap on a drum of diameter {diameter!r} m")
    seg = _count("segments", segments, 12, 8192)
    lseg = _count("lifter_segments", lifter_segments, 4, 1024)
    prof = drum_profile(D, n_l, r_l, seg, lseg)
    n = len(prof)
    y0, y1 = -depth / 2, depth / 2
    # (u, v) -> (x, y, z) = (u, y, v)
    front = np.column_stack([prof[:, 0], np.full(n, y0), prof[:, 1]])
    back = np.column_stack([prof[:, 0], np.full(n, y1), prof[:, 1]])
    v = np.vstack([front, back])
    i = np.arange(n)
    j = (i + 1) % n
    f = np.concatenate([np.stack([i, j, n + j], 1), np.stack([i, n + j, n + i], 1)])
    e = prof[j] - prof[i]
    # the profile runs counter-clockwise in (u, v): the inside is on the left, (-e_v, e_u)
    left = np.column_stack([-e[:, 1], np.zeros(n), e[:, 0]])
    parts = [(v, _orient(v, f, np.concatenate([left, left])))]
    if end_plates:
        tri = _ear_clip(prof)
        parts.append((front, _orient(front, tri, np.broadcast_to([0, 1.0, 0], tri.shape))))
        parts.append((back, _orient(back, tri, np.broadcast_to([0, -1.0, 0], tri.shape))))
    m = _mesh(parts, "rotating_drum")
    return m


def wall_from_file(path: str | os.PathLike, units: str = "m", flip_normals: bool = False,
                   max_extent: float = 50.0) -> trimesh.Trimesh:
    """Any surface file (STL, OBJ, PLY, ...) as a wall mesh [m].

    The file's winding decides the normals (``flip_normals`` inverts them); the surface need
    not be closed. A file whose largest extent exceeds ``max_extent`` [m] is refused with a hint
    about millimetres.
    """
    if units not in UNITS:
        raise ParameterError(f"units = {units!r} is not allowed; allowed: one of "
                             + ", ".join(map(repr, UNITS)))
    p = Path(path)
    if not p.is_file():
        raise MeshError(f"wall file {str(p)!r} does not exist")
    try:
        m = trimesh.load(str(p), force="mesh", process=True)
    except Exception as exc:
        raise MeshError(f"could not read wall file {str(p)!r}: {type(exc).__name__}: {exc}"
                        ) from None
    if not isinstance(m, trimesh.Trimesh) or len(m.faces) == 0:
        raise MeshError(f"wall file {str(p)!r} holds no triangles")
    m.apply_scale(UNITS[units])
    m.update_faces(m.nondegenerate_faces())
    if len(m.faces) == 0 or not m.area > 0:
        raise MeshError(f"wall file {str(p)!r} has zero area (degenerate triangles only)")
    ext = float(np.max(m.extents))
    if ext > max_extent:
        raise MeshError(f"wall file {str(p)!r} is {ext:g} m across with units={units!r}, more "
                        f"than max_extent = {max_extent:g} m; if it is in millimetres, load it "
                        f"with units='mm' ({ext * 1e-3:g} m)")
    if flip_normals:
        m.invert()
    m.metadata["name"] = p.stem
    m.metadata["source"] = str(p)
    return m
