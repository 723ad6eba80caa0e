"""Scenario ``equipment``: produce in an STL wall from a TOML file, run through the CLI."""

import math

import numpy as np
import pytest
import trimesh

from producedem.cli.main import main
from producedem.results.recorder import open_results

SINE = """
motion = "sine"
direction = [0, 0, 1]
frequency = 8.5
peak_acceleration = 29.4
"""


def _config(tmp_path, wall_extra=SINE, file="bin.stl", head=""):
    # A closed 200 mm box in millimetres, floor at z = 0 (trimesh's box is centred).
    box = trimesh.creation.box(extents=(200.0, 200.0, 200.0))
    box.apply_translation((0.0, 0.0, 100.0))
    (tmp_path / "meshes").mkdir(exist_ok=True)
    box.export(tmp_path / "meshes" / "bin.stl")
    cfg = tmp_path / "cfg" / "box.toml"
    cfg.parent.mkdir(exist_ok=True)
    cfg.write_text(f"""scenario = "equipment"
n_fruit = 3
duration = 0.2
max_pebbles = 20
fill_duration = 0.2
output_interval = 0.02
{head}
[[wall]]
file = "../meshes/{file}"   # relative to this file, not to the working directory
material = "steel"
units = "mm"
{wall_extra}
[fill]
lo = [-0.1, -0.1, 0.0]
hi = [0.1, 0.1, 0.2]
""")
    return cfg


def test_fruit_stay_in_a_vibrating_stl_box(tmp_path, monkeypatch):
    cfg = _config(tmp_path)
    out = tmp_path / "out.nc"
    monkeypatch.chdir(tmp_path / "meshes")  # the path must not depend on the working dir
    assert main(["run", str(cfg), "-q", "--output", str(out)]) == 0
    ds = open_results(out, load=True)
    assert ds.sizes["fruit"] == 3
    assert ds["position"].attrs["units"] == "m" and ds["bv"].attrs["units"] == "mm3"
    assert ds["ba"].attrs["units"] == "mm2" and ds["bd"].attrs["units"] == "mm"
    # the STL was read in millimetres: the wall spans 0.2 m
    w = ds["wall_vertex_xyz"].values
    np.testing.assert_allclose(w.min(axis=0), [-0.1, -0.1, 0.0])
    np.testing.assert_allclose(w.max(axis=0), [0.1, 0.1, 0.2])
    # the sine's amplitude a / (2 pi f)^2 = 29.4 / (2 pi 8.5)^2 = 10.3 mm: every centre stays
    # inside the box moved by that much, at least one radius from its faces
    amp = 29.4 / (2 * math.pi * 8.5) ** 2
    pos = ds["position"].values  # (time, fruit, xyz)
    r = 0.5 * ds["diameter"].values.min()
    margin = 0.5 * r  # clumps reach up to their bounding radius, not the equivalent one
    assert np.all(np.abs(pos[..., :2]) < 0.1 - margin)
    assert np.all(pos[..., 2] > -amp + margin) and np.all(pos[..., 2] < 0.2 + amp - margin)
    assert ds.attrs["fill_time"] > 0 and ds.attrs["simulated_time"] == pytest.approx(0.2,
                                                                                    abs=1e-3)
    wall = ds.attrs["configuration_dict"]["wall"][0]
    assert wall["motion"] == "sine" and wall["frequency"] == 8.5
    assert wall["file"] == str((tmp_path / "meshes" / "bin.stl").resolve())


def _error(tmp_path, capsys, **kw):
    cfg = _config(tmp_path, **kw)
    assert main(["run", str(cfg), "-q", "--output", str(tmp_path / "x.nc")]) == 2
    assert not (tmp_path / "x.nc").exists()
    return capsys.readouterr().err


def test_missing_file_is_named(tmp_path, capsys):
    err = _error(tmp_path, capsys, file="nope.stl")
    assert "wall[0]: file = " in err and "nope.stl" in err and "does not exist" in err


def test_unknown_motion_lists_the_motions(tmp_path, capsys):
    err = _error(tmp_path, capsys, wall_extra='motion = "wobble"\n')
    assert "wall[0]: motion = 'wobble' is not allowed" in err
    assert "'fixed', 'constant_velocity', 'sine', 'rotation'" in err


def test_bad_key_is_named_with_its_value(tmp_path, capsys):
    err = _error(tmp_path, capsys, wall_extra=SINE + "rpm = 3.5\n")
    assert "wall[0]: unknown key 'rpm' (= 3.5)" in err
    assert "belongs to motion 'rotation', not 'sine'" in err
    err = _error(tmp_path, capsys, wall_extra=SINE.replace("8.5", '"fast"'))
    assert "wall[0]: frequency = 'fast' is not allowed; allowed: a number" in err
    err = _error(tmp_path, capsys, head="[[wall]]\nbuiltin = \"open_box\"\nlenght = 0.3\n")
    assert "wall[0]: unknown key 'lenght' (= 0.3)" in err and "length, width, height" in err


def test_scalar_parameters_still_take_set(tmp_path, capsys):
    cfg = _config(tmp_path)
    assert main(["run", str(cfg), "-q", "--set", "fill.lo=0,0", "--output",
                 str(tmp_path / "x.nc")]) == 2
    assert "parameter 'fill.lo' of scenario 'equipment' = '0,0' is not allowed" in \
        capsys.readouterr().err
    assert main(["run", str(cfg), "-q", "--set", "wall=bin.stl"]) == 2
    assert "tables cannot be given with --set" in capsys.readouterr().err
