"""Vibration box (thesis 6.5): placements without overlap, short filled runs stay in the box.

References: the box size and vibration of thesis 6.5 (0.386 x 0.282 x 0.27 m, 8.5 Hz at 3 g,
A = 3 g / (2 pi f)^2 computed here) and plain geometry for the placements.
"""

import math

import numpy as np
import pytest

from producedem.core.errors import ParameterError
from producedem.core.parameters import resolve
from producedem.registry import get_registry
from producedem.results.recorder import open_results
from producedem.scenarios import vibration_box as vb
from producedem.scenarios.scene import diameters, produce_templates

L, W, H = 0.386, 0.282, 0.27
A = 3 * 9.81 / (2 * math.pi * 8.5) ** 2


def params(**given):
    return resolve(vb.PARAMETERS, given, vb.NAME)


def sphere_templates(n):
    apple = get_registry().get("produce", "apple")
    return produce_templates(apple, diameters(apple, n, 0), "sphere", 0)


@pytest.mark.parametrize("packing", ["structured", "random"])
def test_full_placements_fit_the_floor_without_overlap(packing):
    p = params(packing=packing)
    n = vb.fruit_count(p)
    assert n == {"structured": 80, "random": 90}[packing]  # thesis 6.5
    t = sphere_templates(n)
    pos, quat = vb.placement(p, t)
    r = np.array([x.r_eq for x in t])
    assert pos.shape == (n, 3) and quat.shape == (n, 4)
    assert np.all(np.abs(pos[:, 0]) + r <= L / 2 + 1e-12)
    assert np.all(np.abs(pos[:, 1]) + r <= W / 2 + 1e-12)
    assert np.all(pos[:, 2] - r >= 0)
    d = np.linalg.norm(pos[:, None] - pos[None], axis=2)
    gap = d - (r[:, None] + r[None])
    assert gap[~np.eye(n, dtype=bool)].min() >= 0


def test_structured_packing_is_four_layers_of_a_5_by_4_lattice():
    t = sphere_templates(80)
    pos, _ = vb.placement(params(packing="structured"), t)
    xs = np.unique(np.round(pos[:, 0], 9))
    ys = np.unique(np.round(pos[:, 1], 9))
    assert len(xs) == 5 and len(ys) == 4
    # regular: equal spacing, centred on the box
    assert np.allclose(np.diff(xs), np.diff(xs)[0]) and np.allclose(np.diff(ys), np.diff(ys)[0])
    assert xs[0] == pytest.approx(-xs[-1]) and ys[0] == pytest.approx(-ys[-1])
    # every lattice column holds four apples (one per layer)
    cols = {(round(x, 9), round(y, 9)) for x, y in pos[:, :2]}
    assert len(cols) == 20
    for c in cols:
        assert sum(1 for x, y in pos[:, :2] if (round(x, 9), round(y, 9)) == c) == 4


def test_too_many_for_the_structured_lattice_is_refused():
    with pytest.raises(ParameterError, match="n_fruit"):
        vb.placement(params(packing="structured", n_fruit=81), sphere_templates(81))


@pytest.fixture(scope="module", params=["structured", "random"])
def shaken(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("box") / f"{request.param}.nc"
    vb.SCENARIO.run(params(packing=request.param, n_fruit=4, max_pebbles=20, duration=0.2), out)
    return open_results(out, load=True)


def test_short_run_has_units_fill_time_and_stays_in_the_box(shaken):
    for name, var in shaken.variables.items():
        assert "units" in var.attrs, name
    assert shaken.attrs["fill_time"] > 0
    assert float(shaken["time"][-1]) == pytest.approx(0.2, abs=2 * shaken.attrs["dt"])
    p = shaken["position"].values  # (time, fruit, xyz) centres of mass
    assert p.shape[1] == 4
    assert np.all(np.abs(p[..., 0]) < L / 2) and np.all(np.abs(p[..., 1]) < W / 2)
    assert np.all(p[..., 2] > -A) and np.all(p[..., 2] < H + A)
    # the box moves: the fruit do not sit still
    assert np.ptp(p[..., 2], axis=0).min() > 1e-3


def test_cli_lists_parameters_and_runs_with_set(tmp_path, capsys):
    from producedem.cli.main import main

    assert main(["run", vb.NAME, "--list-parameters"]) == 0
    listed = capsys.readouterr().out
    for name in ("packing", "n_fruit", "duration", "box_length", "frequency"):
        assert name in listed
    out = tmp_path / "x.nc"
    assert main(["run", vb.NAME, "--set", "packing=random", "--set", "n_fruit=2",
                 "--set", "representation=sphere", "--set", "duration=0.05",
                 "--output", str(out), "-q"]) == 0
    ds = open_results(out, load=True)
    assert ds.attrs["configuration_dict"]["packing"] == "random"
    assert ds.sizes["fruit"] == 2
