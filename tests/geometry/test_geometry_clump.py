"""Clump builder: fidelity on apple and tomato (checked with trimesh's own inside test), body
frame, mesh mass properties, scaling, templates and the on-disk cache."""

import time

import numpy as np
import pytest

from producedem.core.errors import ParameterError
from producedem.geometry import (
    build_clump,
    load_clump_template,
    mesh_mass_properties,
    shape,
)
from producedem.geometry.voxels import voxelize


@pytest.fixture
def cache_tmp(tmp_path, monkeypatch):
    monkeypatch.setenv("PRODUCEDEM_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache" / "clumps"


def _iou_monte_carlo(clump, n=500, seed=0):
    """IoU of clump and mesh by sampling the joint bounding box, with trimesh's inside test
    (rtree ray casting, independent of the builder's voxeliser)."""
    lo = np.minimum(clump.mesh.bounds[0], (clump.centers - clump.radii[:, None]).min(0))
    hi = np.maximum(clump.mesh.bounds[1], (clump.centers + clump.radii[:, None]).max(0))
    p = np.random.default_rng(seed).uniform(lo, hi, size=(n, 3))
    in_mesh = clump.mesh.contains(p)
    d = np.linalg.norm(p[:, None, :] - clump.centers[None, :, :], axis=2)
    in_clump = (d <= clump.radii[None, :]).any(axis=1)
    return (in_mesh & in_clump).sum() / (in_mesh | in_clump).sum()


@pytest.mark.parametrize("name", ["apple", "tomato"])
def test_clump_fidelity_target_met_with_375_pebbles(name, cache_tmp):
    mesh = shape(name, seed=4, diameter=0.07, subdivisions=4)
    t0 = time.process_time()
    cl = build_clump(mesh, max_pebbles=375)
    cpu = time.process_time() - t0
    assert cl.n_pebbles <= 375
    assert cl.fidelity.iou >= 0.90
    # sym = (1 - IoU) (1 + O / V) with O the clump volume outside the mesh (a few % of V)
    f = cl.fidelity
    assert (1 - f.iou) <= f.symmetric_difference <= 1.1 * (1 - f.iou) + 1e-12
    # the builder's own figure agrees with an independent Monte-Carlo estimate
    iou_mc = _iou_monte_carlo(cl)
    assert iou_mc >= 0.90
    assert abs(iou_mc - cl.fidelity.iou) < 0.03
    assert cl.fidelity.surface_gap < 0.05 * cl.equivalent_diameter
    assert cl.fidelity.max_protrusion < 0.03 * cl.equivalent_diameter
    assert cpu < 60  # includes the first Numba compilation in a fresh cache
    if name == "apple":
        _assert_concave_ends(cl)


def _assert_concave_ends(cl):
    """The clump keeps the stem cavity and calyx dimple: along the stem axis (input +z, mapped
    to the principal frame) the union ends short of its extreme points by at least 60 % of the
    amount the mesh does (and the stem cavity by more than 4 mm)."""
    for sign in (1.0, -1.0):
        axis = sign * (cl.rotation @ np.array([0.0, 0.0, 1.0]))
        along = cl.centers @ axis
        off2 = np.sum(cl.centers ** 2, axis=1) - along ** 2
        hit = off2 <= cl.radii ** 2
        on_axis = np.max(along[hit] + np.sqrt(cl.radii[hit] ** 2 - off2[hit]))
        clump_depth = np.max(along + cl.radii) - on_axis
        locs, _, _ = cl.mesh.ray.intersects_location([[0.0, 0.0, 0.0]], [axis])
        mesh_depth = np.max(cl.mesh.vertices @ axis) - np.max(locs @ axis)
        assert clump_depth > 0.6 * mesh_depth
        if sign > 0:
            assert mesh_depth > 4e-3 and clump_depth > 4e-3


def test_clump_frame_and_mass_properties_come_from_the_mesh(cache_tmp):
    mesh = shape("apple", seed=1, diameter=0.065, subdivisions=3)
    mesh.apply_translation([0.3, -0.1, 0.2])
    cl = build_clump(mesh, max_pebbles=120, resolution=50)
    mp = mesh_mass_properties(mesh)
    assert cl.volume == pytest.approx(mp.volume, rel=1e-12)
    assert np.allclose(cl.principal_inertia_per_density, mp.principal, rtol=1e-9)
    # the clump's mesh is in the principal frame: centre of mass at 0, diagonal inertia
    body = mesh_mass_properties(cl.mesh)
    assert np.allclose(body.center, 0, atol=1e-9)
    off = body.inertia - np.diag(np.diag(body.inertia))
    assert np.abs(off).max() < 1e-9 * np.abs(body.inertia).max()
    assert np.allclose(np.diag(body.inertia), cl.principal_inertia_per_density, rtol=1e-9)
    # rotation maps the input mesh onto the clump's mesh
    mapped = (mesh.vertices - cl.input_center) @ cl.rotation.T
    assert np.allclose(mapped, cl.mesh.vertices, atol=1e-12)
    # pebbles overlap, so their summed volume is not the body's volume
    assert np.sum(4 / 3 * np.pi * cl.radii ** 3) > 1.2 * cl.volume
    assert cl.mass(778) == pytest.approx(778 * mp.volume)
    assert np.allclose(cl.principal_inertia(778), 778 * mp.principal)


def test_scaled_clump_scales_pebbles_and_mass_properties(cache_tmp):
    cl = build_clump(shape("tomato", seed=0, subdivisions=3), max_pebbles=60, resolution=40)
    big = cl.scaled(0.090)
    s = 0.090 / cl.equivalent_diameter
    assert big.equivalent_diameter == pytest.approx(0.090)
    assert np.allclose(big.centers, cl.centers * s)
    assert np.allclose(big.radii, cl.radii * s)
    assert big.volume == pytest.approx(cl.volume * s ** 3)
    assert np.allclose(big.principal_inertia_per_density, cl.principal_inertia_per_density * s ** 5)
    assert mesh_mass_properties(big.mesh).volume == pytest.approx(big.volume, rel=1e-9)
    assert big.fidelity.iou == cl.fidelity.iou
    with pytest.raises(ParameterError, match="diameter"):
        cl.scaled(0)
    with pytest.raises(ParameterError, match="millimetres"):
        cl.scaled(70.0)


def test_cache_is_reused_and_keyed_by_settings(cache_tmp):
    mesh = shape("apple", seed=5, subdivisions=3)
    first = build_clump(mesh, max_pebbles=80, resolution=40)
    assert first.settings["cache"] == "built"
    files = list(cache_tmp.glob("*.npz"))
    assert len(files) == 1
    t0 = time.perf_counter()
    second = build_clump(mesh, max_pebbles=80, resolution=40)
    assert time.perf_counter() - t0 < 1.0
    assert second.settings["cache"] == "hit"
    assert np.array_equal(first.centers, second.centers)
    assert np.array_equal(first.radii, second.radii)
    assert second.fidelity == first.fidelity
    other = build_clump(mesh, max_pebbles=81, resolution=40)
    assert other.settings["cache"] == "built"
    assert len(list(cache_tmp.glob("*.npz"))) == 2
    # a different mesh (another seed) is a different key
    build_clump(shape("apple", seed=6, subdivisions=3), max_pebbles=80, resolution=40)
    assert len(list(cache_tmp.glob("*.npz"))) == 3


def test_cache_key_ignores_rounding_but_not_shape():
    """The same recipe gives vertices some ulps apart on another CPU (numpy's SIMD sin/cos,
    the BLAS): the key must not see that, or shipped templates miss everywhere else."""
    from producedem.geometry.cache import mesh_key

    mesh = shape("apple", seed=0)
    settings = {"max_pebbles": 375}
    key = mesh_key(mesh, settings)
    jittered = mesh.copy()
    v = np.asarray(mesh.vertices)
    rng = np.random.default_rng(0)
    jittered.vertices = v + rng.choice([-4, 4], size=v.shape) * np.spacing(v)
    assert not np.array_equal(jittered.vertices, mesh.vertices)
    assert mesh_key(jittered, settings) == key
    moved = mesh.copy()
    moved.vertices = v + np.array([1e-7, 0.0, 0.0])  # 0.1 um: another mesh
    assert mesh_key(moved, settings) != key
    assert mesh_key(mesh, {"max_pebbles": 374}) != key


@pytest.mark.parametrize("seed", [0, 1])
def test_shipped_templates_are_found_with_an_empty_cache(seed, cache_tmp):
    """The drop test's default apples load from geometry/templates/ on a new machine (no build,
    no compile of the builder); a miss here means the recipe or the builder changed without
    ``python -m producedem.geometry.cache`` being run."""
    clump = build_clump(shape("apple", seed=seed), max_pebbles=375)
    assert clump.settings["cache"] == "hit"
    assert len(clump.radii) == 375
    assert not list(cache_tmp.glob("*.npz"))


def test_fewer_pebbles_lower_fidelity_and_tolerance_stops_early(cache_tmp):
    mesh = shape("apple", seed=2, subdivisions=3)
    few = build_clump(mesh, max_pebbles=10, resolution=40, use_cache=False)
    many = build_clump(mesh, max_pebbles=150, resolution=40, use_cache=False)
    assert few.fidelity.iou < many.fidelity.iou
    tol = build_clump(mesh, max_pebbles=400, tolerance=0.06, resolution=40, use_cache=False)
    assert tol.n_pebbles < 400
    assert tol.fidelity.iou > 0.92
    # the Bubble-Pack order (largest first) needs more pebbles for the same fidelity
    lf = build_clump(mesh, max_pebbles=150, method="largest_first", resolution=40,
                     use_cache=False)
    assert lf.n_pebbles == 150
    assert 0.80 < lf.fidelity.iou < many.fidelity.iou


def test_template_round_trip_with_and_without_mesh(tmp_path, cache_tmp):
    cl = build_clump(shape("apple", seed=3, subdivisions=3), max_pebbles=100, resolution=40)
    path = cl.to_template(tmp_path / "apple.txt")
    text = path.read_text()
    assert text.startswith("# producedem clump template")
    rows = np.loadtxt(path)
    assert rows.shape == (cl.n_pebbles, 4)
    again = load_clump_template(path, mesh=cl.mesh)
    assert again.volume == pytest.approx(cl.volume, rel=1e-9)
    assert np.allclose(again.centers, cl.centers, atol=1e-8)
    assert again.fidelity.iou == pytest.approx(cl.fidelity.iou, abs=1e-6)
    # without the mesh: union of spheres -- smaller than the body where pebbles fall short
    union = load_clump_template(path)
    assert union.fidelity is None
    assert union.volume == pytest.approx(cl.volume * (cl.fidelity.iou), rel=0.03)
    assert union.mesh.is_watertight


def test_template_errors_name_the_line(tmp_path):
    p = tmp_path / "bad.txt"
    p.write_text("# x y z r\n0 0 0 0.01\n0 0 0.01\n")
    with pytest.raises(ParameterError, match="line 3: expected 4 numbers"):
        load_clump_template(p)
    p.write_text("0 0 0 -0.01\n")
    with pytest.raises(ParameterError, match="radius"):
        load_clump_template(p)
    with pytest.raises(ParameterError, match="does not exist"):
        load_clump_template(tmp_path / "missing.txt")


def test_bad_builder_arguments_are_refused_by_name():
    mesh = shape("sphere", subdivisions=2)
    with pytest.raises(ParameterError, match="'max_pebbles' = 0"):
        build_clump(mesh, max_pebbles=0)
    with pytest.raises(ParameterError, match="'method' = 'magic'.*'greedy'"):
        build_clump(mesh, method="magic")
    with pytest.raises(ParameterError, match="'tolerance'"):
        build_clump(mesh, tolerance=-0.1)
    open_mesh = mesh.copy()
    open_mesh.update_faces(np.arange(len(mesh.faces) - 1))
    with pytest.raises(Exception, match="watertight"):
        build_clump(open_mesh)


def test_voxelizer_agrees_with_trimesh_contains():
    mesh = shape("apple", seed=8, subdivisions=3)
    grid = voxelize(mesh, h=mesh.extents.max() / 30)
    rng = np.random.default_rng(1)
    idx = np.column_stack([rng.integers(0, n, 400) for n in grid.shape])
    pts = grid.centres(idx)
    ref = mesh.contains(pts)
    assert np.mean(grid.inside[idx[:, 0], idx[:, 1], idx[:, 2]] == ref) >= 0.995
    # the cell count holds the volume
    assert grid.inside.sum() * grid.h ** 3 == pytest.approx(mesh.volume, rel=0.02)
