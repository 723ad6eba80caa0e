"""Per-fruit materials: the Simulation's pair table holds the combined parameters (hand
computation), the kernel runs them, and the results file stores the drawn values with units."""

import numpy as np
import pytest

from producedem.contact_laws import kuwabara_kono, mindlin
from producedem.produce_plugins.apple import produce as apple
from producedem.variability import combine_factors

N_FRUIT = 4


def _index(params, name):
    return [p.name for p in params].index(name)


E, C, SLOPE, INTERCEPT, CMAX = (_index(kuwabara_kono.PARAMETERS, n) for n in
                                ("E_star", "c_n", "slope", "intercept", "c_n_max"))
G, MU = (_index(mindlin.LAW.parameters, n) for n in ("G_star", "friction"))


@pytest.fixture(scope="module")
def scene():
    from variability_cost import box_scene

    sim, fruits, draws = box_scene(N_FRUIT, 1, seed=5, drawn=True, representation="sphere",
                                   dt=2e-5)
    sim.prepare()
    return sim, fruits, draws


def _row(sim, a, b):
    return sim.pair_of[sim.material(a), sim.material(b)]


def test_equal_fruit_give_the_mean_back():
    # 1/E_ab = 1/(2 E_a) + 1/(2 E_b) with E_a = E_b = E gives E
    assert combine_factors("E_star", 1.0, 1.0) == 1.0
    assert combine_factors("G_star", 0.7, 0.7) == pytest.approx(0.7)
    assert combine_factors("c_n", 0.5, 1.5) == 1.0
    # SPEC.md §1 with per-fruit apparent moduli E'_k = 2 (1 - nu^2) E_k
    nu, ea, eb = 0.35, 2.0e6, 3.0e6
    spec = 1 / ((1 - nu ** 2) / (2 * (1 - nu ** 2) * ea) + (1 - nu ** 2) / (2 * (1 - nu ** 2) * eb))
    assert 2.18e6 * combine_factors("E_star", ea / 2.18e6, eb / 2.18e6) == pytest.approx(spec)


def test_fruit_fruit_pairs_hold_the_combined_values(scene):
    sim, _, draws = scene
    e = draws.values["produce.E_star"]
    g = draws.values["produce.G_star"]
    c = draws.values["produce.c_n"]  # fruit's c_n [s]: eq 3.5 scaled by c / 3.50e-3 s
    mean_c = apple.PAIR_C_N_MEAN
    checked = 0
    for a in range(N_FRUIT):
        for b in range(a + 1, N_FRUIT):
            k = _row(sim, draws.materials[a], draws.materials[b])
            assert sim.pn[k, E] == pytest.approx(1 / (1 / (2 * e[a]) + 1 / (2 * e[b])), rel=1e-12)
            assert sim.pt[k, G] == pytest.approx(1 / (1 / (2 * g[a]) + 1 / (2 * g[b])), rel=1e-12)
            f = 0.5 * (c[a] + c[b]) / mean_c
            assert sim.pn[k, SLOPE] == pytest.approx(apple.EQ35_SLOPE * f, rel=1e-9)
            assert sim.pn[k, INTERCEPT] == pytest.approx(apple.EQ35_INTERCEPT * f, rel=1e-9)
            assert sim.pn[k, CMAX] == pytest.approx(apple.EQ35_C_MAX * f, rel=1e-9)
            assert sim.pt[k, MU] == apple.PAIR_FRICTION  # no declared spread
            checked += 1
    assert checked == N_FRUIT * (N_FRUIT - 1) // 2
    assert len({sim.pn[_row(sim, draws.materials[0], m), E] for m in draws.materials[1:]}) > 1


def test_fruit_wall_pairs_hold_the_fruits_own_values(scene):
    sim, _, draws = scene
    for a in range(N_FRUIT):
        k = _row(sim, draws.materials[a], "wall:default")
        assert sim.pn[k, E] == pytest.approx(draws.values["wall.E_star"][a], rel=1e-12)
        assert sim.pn[k, C] == pytest.approx(draws.values["wall.c_n"][a], rel=1e-12)
        assert sim.pt[k, G] == pytest.approx(draws.values["wall.G_star"][a], rel=1e-12)
        assert sim.pt[k, MU] == apple.WALL_FRICTION
    # every fruit's body carries its own material
    assert [sim.b_material[f] for f in range(N_FRUIT)] == [sim.material(m)
                                                          for m in draws.materials]


def test_drawn_run_writes_the_values_per_fruit_with_units(scene, tmp_path):
    from producedem.registry import get_registry
    from producedem.results.recorder import RunRecorder

    sim, fruits, draws = scene
    rec = RunRecorder(tmp_path / "drawn.nc", fruits, fruit_values=draws.result_variables(),
                      checkpoint_every=5)
    rec.start(sim)
    sim.run(steps=300, callback=rec, callback_every=100)
    ds = rec.finish(sim, get_registry().get("overlap", "none"))
    assert ds["drawn_wall_E_star"].dims == ("fruit",)
    assert ds["drawn_wall_E_star"].attrs["units"] == "Pa"
    assert ds["drawn_produce_c_n"].attrs["units"] == "s"
    assert np.allclose(ds["drawn_wall_E_star"].values, draws.values["wall.E_star"])
    assert np.all(np.isfinite(sim.positions))


def test_configure_variability_follows_the_scenario_parameters():
    from producedem.core.errors import ParameterError
    from producedem.core.simulation import Simulation
    from producedem.registry import get_registry
    from producedem.variability import configure_variability

    produce = get_registry().get("produce", "apple")
    mean_sim = Simulation()
    mean = configure_variability(mean_sim, produce, {"seed": 1}, 3)
    assert mean.materials is None and mean.ledger_transform is None
    assert mean.recorder_kwargs() == {"fruit_values": {}, "ledger_transform": None}
    assert len(mean_sim._pairs) == 2  # produce-produce and produce-wall
    drawn_sim = Simulation()
    drawn = configure_variability(drawn_sim, produce, {"seed": 1, "parameters": "drawn",
                                                       "damage_split": "random"}, 3)
    assert drawn.materials == ("produce:apple#0", "produce:apple#1", "produce:apple#2")
    assert len(drawn_sim._pairs) == 3 + 3  # three fruit pairs, three fruit-wall pairs
    assert callable(drawn.ledger_transform)
    assert "drawn_wall_E_star" in drawn.fruit_values
    with pytest.raises(ParameterError, match="parameters"):
        configure_variability(Simulation(), produce, {"parameters": "median"}, 3)
