"""Import of scanned meshes (STL/OBJ/PLY), safe repair, and scaling to a diameter."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from producedem import lazy
from producedem.core.errors import ParameterError, ProducedemError

trimesh = lazy.module("trimesh")

#: Length units accepted by :func:`load_mesh`, as metres per file unit.
UNITS = {"m": 1.0, "cm": 1e-2, "mm": 1e-3}


class MeshError(ProducedemError, ValueError):
    """A mesh that cannot be used as produce or as a wall (the message says what was found)."""


def equivalent_diameter(mesh: trimesh.Trimesh) -> float:
    """Volume-equivalent diameter ``(6 V / pi)^(1/3)`` [m] of a closed mesh."""
    return float((6.0 * abs(mesh.volume) / np.pi) ** (1.0 / 3.0))


def check_diameter_value(diameter: float, name: str = "diameter") -> float:
    """``diameter`` [m] as a float, or a :class:`ParameterError` naming it (must be > 0)."""
    try:
        d = float(diameter)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {diameter!r} must be a number > 0 [m]") from None
    if not (d > 0 and np.isfinite(d)):
        raise ParameterError(f"{name} = {diameter!r} is out of range; allowed: 0 < {name} < inf "
                             "[m]")
    if d > 5.0:
        raise ParameterError(f"{name} = {diameter!r} m is out of range for produce; allowed: "
                             f"0 < {name} <= 5 [m] (did you give millimetres? "
                             f"{d:g} mm = {d * 1e-3:g} m)")
    return d


def scale_to_diameter(mesh: trimesh.Trimesh, diameter: float) -> trimesh.Trimesh:
    """A copy of a closed mesh scaled about its centre of mass to a volume-equivalent
    ``diameter`` [m]."""
    d = check_diameter_value(diameter)
    if not mesh.is_watertight:
        raise MeshError("scale_to_diameter needs a closed mesh (it is not watertight)")
    out = mesh.copy()
    c = out.center_mass
    out.apply_translation(-c)
    out.apply_scale(d / equivalent_diameter(out))
    out.apply_translation(c)
    return out


def _boundary_loops(faces: np.ndarray) -> list[list[int]]:
    """Closed loops of boundary edges (edges used by one face), in face orientation."""
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    key = np.sort(e, axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    boundary = e[cnt[inv.ravel()] == 1]
    nxt: dict[int, int] = {}
    for a, b in boundary:
        if int(a) in nxt:
            raise MeshError("the mesh boundary is not manifold (a vertex starts two boundary "
                            "edges); repair it in a mesh editor")
        nxt[int(a)] = int(b)
    loops = []
    seen: set[int] = set()
    for start in list(nxt):
        if start in seen:
            continue
        loop = [start]
        seen.add(start)
        v = nxt[start]
        while v != start:
            if v in seen or v not in nxt:
                raise MeshError("the mesh boundary does not form closed loops; repair it in a "
                                "mesh editor")
            loop.append(v)
            seen.add(v)
            v = nxt[v]
        loops.append(loop)
    return loops


def fill_small_holes(mesh: trimesh.Trimesh, max_edges: int = 64,
                     max_fraction: float = 0.02) -> tuple[trimesh.Trimesh, int]:
    """Close holes of at most ``max_edges`` boundary edges whose fan area is at most
    ``max_fraction`` of the surface area, with a fan from the loop's centroid.

    Returns the (possibly) repaired mesh and the number of holes filled. Bigger holes are left
    open, so the caller's watertightness check refuses the mesh.
    """
    loops = _boundary_loops(np.asarray(mesh.faces))
    if not loops:
        return mesh, 0
    v = np.asarray(mesh.vertices, float)
    new_v = [v]
    new_f = [np.asarray(mesh.faces)]
    n_v = len(v)
    filled = 0
    area = mesh.area
    for loop in loops:
        if len(loop) > max_edges:
            continue
        ring = v[loop]
        c = ring.mean(axis=0)
        a, b = np.array(loop), np.roll(np.array(loop), -1)
        fan_area = 0.5 * np.linalg.norm(np.cross(v[a] - c, v[b] - c), axis=1).sum()
        if fan_area > max_fraction * area:
            continue
        # boundary edges run a->b in the existing faces: the patch must run b->a
        tri = np.stack([b, a, np.full(len(a), n_v)], axis=1)
        new_v.append(c[None, :])
        new_f.append(tri)
        n_v += 1
        filled += 1
    if not filled:
        return mesh, 0
    out = trimesh.Trimesh(np.concatenate(new_v), np.concatenate(new_f), process=True)
    return out, filled


def load_mesh(path: str | os.PathLike, units: str = "m", repair: bool = True,
              center: bool = True, max_hole_edges: int = 64, min_diameter: float = 0.005,
              max_diameter: float = 0.5) -> trimesh.Trimesh:
    """Load a scanned produce surface (STL, OBJ, PLY, ...) as a closed mesh in metres.

    Repairs only what is safe: merges duplicate vertices, drops degenerate and duplicate faces,
    closes small holes (at most ``max_hole_edges`` boundary edges and 2 % of the area) and makes
    the winding consistent and outward. Refuses, with a :class:`MeshError` saying what was found,
    a file with several bodies, a surface still open after repair, a zero volume, or a size that
    looks like the wrong unit (a 65 m apple: millimetres read as metres).

    Parameters
    ----------
    path : path-like
        Mesh file; the format follows the suffix.
    units : {"m", "cm", "mm"}
        Length unit of the file's coordinates.
    repair : bool
        Apply the safe repairs above (otherwise the file must already be closed).
    center : bool
        Translate the mesh so that its centre of mass is at the origin.
    min_diameter, max_diameter : float
        Allowed volume-equivalent diameter [m] after unit conversion.

    Returns
    -------
    trimesh.Trimesh
        Watertight, outward-oriented mesh [m].
    """
    if units not in UNITS:
        raise ParameterError(f"units = {units!r} is not allowed; allowed: one of "
                             + ", ".join(map(repr, UNITS)))
    p = Path(path)
    if not p.is_file():
        raise MeshError(f"mesh file {str(p)!r} does not exist")
    try:
        loaded = trimesh.load(str(p), force="mesh", process=True)
    except Exception as exc:
        raise MeshError(f"could not read mesh file {str(p)!r}: {type(exc).__name__}: {exc}"
                        ) from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise MeshError(f"mesh file {str(p)!r} holds no triangles")
    mesh = loaded
    mesh.apply_scale(UNITS[units])
    if repair:
        mesh.merge_vertices()
        mesh.update_faces(mesh.nondegenerate_faces())
        mesh.update_faces(mesh.unique_faces())
        mesh.remove_unreferenced_vertices()
    labels = trimesh.graph.connected_components(mesh.face_adjacency, nodes=np.arange(
        len(mesh.faces)), min_len=1)
    if len(labels) > 1:
        sizes = sorted((len(c) for c in labels), reverse=True)
        raise MeshError(f"mesh file {str(p)!r} holds {len(labels)} separate bodies (faces per "
                        f"body: {', '.join(map(str, sizes[:6]))}{', ...' if len(sizes) > 6 else ''}"
                        "); one produce item per file is needed: split the file")
    filled = 0
    if repair and not mesh.is_watertight:
        mesh, filled = fill_small_holes(mesh, max_edges=max_hole_edges)
    if not mesh.is_watertight:
        loops = _boundary_loops(np.asarray(mesh.faces))
        sizes = sorted((len(lo) for lo in loops), reverse=True)
        raise MeshError(
            f"mesh file {str(p)!r} is not watertight after repair: {len(loops)} hole(s) left "
            f"with {', '.join(map(str, sizes[:6]))} boundary edges (holes up to "
            f"{max_hole_edges} edges are filled; close larger ones in a mesh editor)")
    with np.errstate(divide="ignore", invalid="ignore"):  # a flat body: refused just below
        if repair:
            trimesh.repair.fix_normals(mesh)
        vol = float(mesh.volume)
    if not abs(vol) > 0 or not np.isfinite(vol):
        raise MeshError(f"mesh file {str(p)!r} encloses zero volume (a flat or degenerate "
                        "surface)")
    if vol < 0:
        mesh.invert()
    d = equivalent_diameter(mesh)
    if d > max_diameter:
        hint = ""
        # try the smaller units: a 65 m "apple" read as metres is a 65 mm apple
        for u in ("mm", "cm"):
            d_u = d * UNITS[u] / UNITS[units]
            if UNITS[u] < UNITS[units] and min_diameter <= d_u <= max_diameter:
                hint = (f"; the file is probably in {'millimetres' if u == 'mm' else 'centimetres'}"
                        f": load it with units={u!r} (that gives {d_u * 1e3:.3g} mm)")
                break
        raise MeshError(f"mesh file {str(p)!r} has a volume-equivalent diameter of {d:.4g} m "
                        f"with units={units!r}, larger than max_diameter = {max_diameter:g} m"
                        + hint)
    if d < min_diameter:
        raise MeshError(f"mesh file {str(p)!r} has a volume-equivalent diameter of {d:.4g} m "
                        f"with units={units!r}, smaller than min_diameter = {min_diameter:g} m; "
                        "check the units argument (the file may already be in metres)")
    if center:
        mesh.apply_translation(-mesh.center_mass)
    mesh.metadata["repair_holes_filled"] = filled
    mesh.metadata["source"] = str(p)
    return mesh
