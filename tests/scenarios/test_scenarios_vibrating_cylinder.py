"""Vibrating cylinder (thesis 6.3): short runs; the bolted apple follows the wall's sine exactly.

References: the thesis's vibration, z = A sin(2 pi f t) with A = 3 g / (2 pi f)^2 at 8.5 Hz
(computed here, not taken from the code).
"""

import math

import numpy as np
import pytest

from producedem.core.parameters import resolve
from producedem.results.recorder import open_results
from producedem.scenarios import vibrating_cylinder as vc

F = 8.5
A = 3 * 9.81 / (2 * math.pi * F) ** 2  # 10.3 mm


def shake(tmp_path_factory, n_fruit):
    out = tmp_path_factory.mktemp("cyl") / f"cyl{n_fruit}.nc"
    params = resolve(vc.PARAMETERS, {"n_fruit": n_fruit, "max_pebbles": 30, "duration": 0.3},
                     vc.NAME)
    vc.SCENARIO.run(params, out)
    return open_results(out, load=True)


@pytest.fixture(scope="module")
def one(tmp_path_factory):
    return shake(tmp_path_factory, 1)


@pytest.fixture(scope="module")
def two(tmp_path_factory):
    return shake(tmp_path_factory, 2)


def test_file_has_units_and_the_run_length(one):
    for name, var in one.variables.items():
        assert "units" in var.attrs, name
    assert float(one["time"][-1]) == pytest.approx(0.3, abs=2 * one.attrs["dt"])
    assert one.attrs["fill_time"] > 0


def test_loose_apple_leaves_the_floor(one):
    # On the floor the apple would move with it (z - A sin = const); at 3 g the floor pulls
    # away faster than g, so the apple flies and its height above the floor varies.
    t = one["time"].values
    z = one["position"].values[:, 0, 2]
    gap = z - A * np.sin(2 * math.pi * F * t)
    assert gap.max() - gap.min() > 2e-3
    r = np.hypot(*one["position"].values[:, 0, :2].T)
    assert r.max() < 0.07  # inside the 140 mm cylinder


def test_bolted_apple_follows_the_cylinder_exactly(two):
    assert list(two["fixed"].values) == [0, 1]
    t = two["time"].values
    p = two["position"].values[:, 1, :]
    assert np.allclose(p[:, 2] - p[0, 2], A * np.sin(2 * math.pi * F * t), rtol=0, atol=1e-9)
    assert np.allclose(p[:, :2], p[0, :2], rtol=0, atol=1e-12)


def test_apples_touch_each_other_through_the_produce_contact(two):
    # The bolted apple only moves with the floor (never touches it), so any force on it comes
    # from the loose apple; both feel the same contact, and its damage rows use apple_apple.
    peak = two["peak_force"].values
    assert peak[1] > 0 and peak[0] >= peak[1]
    fruit = two["bruise_fruit"].values
    sets = [str(s) for s in two["bruise_set"].values[fruit == 1]]
    assert all(s == "apple_apple" for s in sets)


def test_cli_lists_parameters_and_runs_with_set(tmp_path, capsys):
    from producedem.cli.main import main

    assert main(["run", vc.NAME, "--list-parameters"]) == 0
    listed = capsys.readouterr().out
    for name in ("n_fruit", "duration", "frequency", "peak_acceleration", "fill_duration"):
        assert name in listed
    out = tmp_path / "x.nc"
    assert main(["run", vc.NAME, "--set", "max_pebbles=30", "--set", "duration=0.05",
                 "--set", "representation=sphere", "--output", str(out), "-q"]) == 0
    ds = open_results(out, load=True)
    assert ds.attrs["scenario"] == vc.NAME
    assert ds.attrs["configuration_dict"]["duration"] == 0.05


def test_killed_run_resumes_to_the_uninterrupted_result(tmp_path):
    # The bolted apple is kinematic: its pose must come back from the checkpoint too.
    from producedem.scenarios import timed

    p = resolve(vc.PARAMETERS, {"n_fruit": 2, "max_pebbles": 30, "duration": 0.15,
                                "checkpoint_interval": 0.05}, vc.NAME)
    whole = vc.SCENARIO.run(p, tmp_path / "whole.nc")
    build = vc.build

    def killed(params, poses, filling):
        scene = build(params, poses, filling)
        if not filling and poses is not None:
            def stop(s):
                if s.time > 0.08:
                    raise KeyboardInterrupt("killed")
                return False
            scene.stop = stop
        return scene

    with pytest.raises(KeyboardInterrupt):
        timed.execute(vc.NAME, p, killed, tmp_path / "cut.nc", False, fills=True)
    cut = open_results(tmp_path / "cut.nc", load=True)
    assert float(cut["time"][-1]) < 0.1  # the file ends where the run was killed
    resumed = vc.SCENARIO.resume(p, tmp_path / "cut.nc")
    assert np.array_equal(resumed["position"].values, whole["position"].values)
    assert np.array_equal(resumed["peak_force"].values, whole["peak_force"].values)
