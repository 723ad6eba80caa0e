"""Distribution declarations: seeded draws, their moments against scipy, truncation, errors,
and the apple plugin's table 3.1 spreads."""

import math

import numpy as np
import pytest
from scipy import stats

from producedem.core.errors import ParameterError
from producedem.materials import Distribution, Proportional
from producedem.produce_plugins.apple import produce as apple
from producedem.variability import draw_fruit_parameters

N = 200_000


def rng(seed=1):
    return np.random.default_rng(seed)


def test_draws_are_reproducible_with_a_seed():
    d = Distribution("normal", mean=2.0, sd=0.5, low=1.0, high=3.0)
    assert np.array_equal(d.draw(rng(7), 50), d.draw(rng(7), 50))
    assert not np.array_equal(d.draw(rng(7), 50), d.draw(rng(8), 50))


def test_untruncated_normal_has_the_declared_mean_and_sd():
    x = Distribution("normal", mean=2.87e6, sd=0.99e6).draw(rng(), N)
    # standard errors: sd/sqrt(N) = 2.2e3 Pa for the mean, about sd/sqrt(2N) for the SD
    assert abs(x.mean() - 2.87e6) < 5 * 0.99e6 / math.sqrt(N)
    assert abs(x.std() - 0.99e6) < 5 * 0.99e6 / math.sqrt(2 * N)


def test_truncated_normal_matches_scipy_truncnorm_and_respects_the_range():
    mean, sd, low, high = 3.50e-3, 2.08e-3, 0.0, 9.74e-3
    d = Distribution("normal", mean=mean, sd=sd, low=low, high=high)
    x = d.draw(rng(), N)
    assert x.min() >= low and x.max() <= high
    ref = stats.truncnorm((low - mean) / sd, (high - mean) / sd, loc=mean, scale=sd)
    assert abs(x.mean() - ref.mean()) < 5 * ref.std() / math.sqrt(N)
    assert abs(x.std() - ref.std()) < 5 * ref.std() / math.sqrt(2 * N)
    m, s = d.moments()
    assert m == pytest.approx(ref.mean(), rel=1e-9)
    assert s == pytest.approx(ref.std(), rel=1e-9)
    assert d.reference == pytest.approx(ref.mean(), rel=1e-9)


def test_lognormal_has_the_declared_arithmetic_mean_and_sd():
    d = Distribution("lognormal", mean=2.0, sd=0.8)
    x = d.draw(rng(), N)
    assert x.min() > 0
    assert x.mean() == pytest.approx(2.0, abs=5 * 0.8 / math.sqrt(N))
    assert x.std() == pytest.approx(0.8, rel=0.02)
    s2 = math.log(1 + 0.16)  # scipy: lognorm(s, scale=exp(mu))
    ref = stats.lognorm(math.sqrt(s2), scale=math.exp(math.log(2.0) - s2 / 2))
    assert d.moments() == pytest.approx((ref.mean(), ref.std()), rel=1e-9)
    t = Distribution("lognormal", mean=2.0, sd=0.8, low=1.0, high=3.0)
    y = t.draw(rng(), N)
    assert y.min() >= 1.0 and y.max() <= 3.0
    ref_t = ref.expect(lambda v: v, lb=1.0, ub=3.0, conditional=True)
    assert t.moments()[0] == pytest.approx(ref_t, rel=1e-6)
    assert y.mean() == pytest.approx(ref_t, rel=2e-3)


def test_uniform_and_empirical():
    u = Distribution("uniform", low=1.0, high=3.0).draw(rng(), N)
    assert u.min() >= 1.0 and u.max() <= 3.0
    assert u.mean() == pytest.approx(2.0, abs=0.01)
    assert u.std() == pytest.approx(2 / math.sqrt(12), rel=0.01)
    sample = (1.0, 2.0, 2.0, 5.0)
    e = Distribution("empirical", values=sample).draw(rng(), N)
    assert set(np.unique(e)) == {1.0, 2.0, 5.0}
    assert np.mean(e == 2.0) == pytest.approx(0.5, abs=0.01)
    assert Distribution("empirical", values=sample).moments() == pytest.approx(
        (np.mean(sample), np.std(sample)))


@pytest.mark.parametrize("kwargs, word", [
    ({"kind": "gamma", "mean": 1.0}, "kind"),
    ({"kind": "normal", "mean": 1.0, "sd": -1.0}, "sd"),
    ({"kind": "normal", "mean": 1.0, "sd": 1.0, "low": 2.0, "high": 1.0}, "low"),
    ({"kind": "lognormal", "mean": -1.0, "sd": 1.0}, "mean"),
    ({"kind": "uniform", "low": 0.0}, "uniform"),
    ({"kind": "empirical", "values": ()}, "values"),
])
def test_bad_declarations_raise_parameter_errors_naming_the_parameter(kwargs, word):
    with pytest.raises(ParameterError, match=word):
        Distribution(**kwargs)


def test_bad_draw_count_and_empty_truncation_are_refused():
    with pytest.raises(ParameterError, match="n"):
        Distribution("normal", mean=0.0, sd=1.0).draw(rng(), -1)
    with pytest.raises(ParameterError, match="probability"):
        Distribution("normal", mean=0.0, sd=1.0, low=40.0, high=41.0).draw(rng(), 3)


def test_apple_declares_table_3_1_spreads():
    v = apple.APPLE.variability
    assert (v["wall.E_star"].mean, v["wall.E_star"].sd) == (2.87e6, 0.99e6)
    assert (v["produce.E_star"].mean, v["produce.E_star"].sd) == (2.18e6, 0.87e6)
    assert (v["wall.c_n"].mean, v["wall.c_n"].sd) == (3.51e-3, 1.69e-3)
    assert (v["produce.c_n"].mean, v["produce.c_n"].sd) == (3.50e-3, 2.08e-3)
    assert v["wall.G_star"] == Proportional("wall.E_star")
    # table 3.1's k_n row has the relative spread of its E* row (kn = 4/3 E* sqrt(R*), eq 2.3)
    assert 236 / 675 == pytest.approx(0.99 / 2.87, rel=0.03)
    assert 143 / 365 == pytest.approx(0.87 / 2.18, rel=0.03)
    # the radius of curvature the k_n means refer to: R* = (3 kn / (4 E*))^2
    assert (3 * 675e3 / (4 * 2.87e6)) ** 2 == pytest.approx(0.0311, abs=5e-4)
    assert (3 * 365e3 / (4 * 2.18e6)) ** 2 == pytest.approx(0.0158, abs=5e-4)


def test_fruit_draws_are_seeded_per_fruit_and_average_to_the_mean():
    a = draw_fruit_parameters(apple.APPLE, 5, seed=3)
    b = draw_fruit_parameters(apple.APPLE, 20, seed=3)
    c = draw_fruit_parameters(apple.APPLE, 5, seed=4)
    for key in a.values:
        assert np.array_equal(a.values[key], b.values[key][:5])
        assert not np.array_equal(a.values[key], c.values[key])
    big = draw_fruit_parameters(apple.APPLE, 4000, seed=0)
    # the shear modulus follows the elastic modulus (eq 3.4, fixed Poisson's ratio)
    assert np.allclose(big.values["wall.G_star"] / apple.WALL_G_STAR,
                       big.values["wall.E_star"] / apple.WALL_E_STAR, rtol=1e-12)
    sd = apple.WALL_E_STAR_SD
    assert big.values["wall.E_star"].mean() == pytest.approx(apple.WALL_E_STAR,
                                                             abs=5 * sd / math.sqrt(4000))
    ref = stats.truncnorm(-0.8 * 2.87 / 0.99, 3.0, loc=2.87e6, scale=sd)
    assert big.values["wall.E_star"].std() == pytest.approx(
        ref.std() * 2.87e6 / ref.mean(), rel=0.05)
    assert big.values["wall.E_star"].min() >= 0.2 * 2.87e6 * 2.87e6 / ref.mean() * (1 - 1e-12)
    assert big.n == 4000 and all(len(v) == 4000 for v in big.values.values())
    assert set(big.result_variables()) >= {"drawn_wall_E_star", "drawn_produce_c_n"}


def test_a_produce_without_declarations_draws_the_means():
    from producedem.registry import get_registry

    tomato = get_registry().get("produce", "tomato")
    d = draw_fruit_parameters(tomato, 3, seed=0)
    assert d.values == {} and d.factors == {}


@pytest.mark.parametrize("variability, word", [
    ({"wall.youngs": Distribution("normal", mean=1.0, sd=0.1)}, "not allowed"),
    ({"floor.E_star": Distribution("normal", mean=1.0, sd=0.1)}, "not allowed"),
    ({"wall.G_star": Proportional("wall.E_star")}, "not declared"),
    ({"wall.E_star": 2.87e6}, "Distribution"),
])
def test_bad_variability_declarations_are_refused(variability, word):
    import dataclasses

    bad = dataclasses.replace(apple.APPLE, variability=variability)
    with pytest.raises(ParameterError, match=word):
        draw_fruit_parameters(bad, 2, seed=0)


def test_recorder_refuses_undeclared_fruit_values(tmp_path):
    from producedem.results.recorder import RunRecorder

    with pytest.raises(ParameterError, match="fruit_values"):
        RunRecorder(tmp_path / "x.nc", [], fruit_values={"drawn_wall_kn": [1.0]})


def test_scenarios_default_to_mean_parameters_and_the_equal_split():
    from producedem.scenarios.scene import produce_parameters

    p = {x.name: x for x in produce_parameters()}
    assert p["parameters"].default == "mean" and p["parameters"].choices == ("mean", "drawn")
    assert p["damage_split"].default == "equal"
    with pytest.raises(ParameterError, match="split_beta"):
        p["split_beta"].check(0.0)
