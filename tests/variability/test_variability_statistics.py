"""Statistics of repeated runs against known samples: numpy percentiles, a hand-counted discard
fraction, bootstrap intervals covering the true mean, and ``repeat`` on a toy scenario."""

import numpy as np
import pytest
import xarray as xr

from producedem.core.errors import ParameterError
from producedem.variability import bootstrap_ci, discard_fraction, summary, variability_statistics


def test_discard_fraction_by_hand():
    assert discard_fraction([50.0, 150.0, 99.9, 100.0, 101.0]) == pytest.approx(2 / 5)
    assert discard_fraction([50.0, 150.0, np.nan], threshold=40.0) == 1.0
    assert discard_fraction([10.0, 20.0, 30.0, 40.0], threshold=25.0) == 0.5


def test_summary_matches_numpy_on_a_padded_sample():
    runs = np.array([[1.0, 2.0, 3.0, np.nan], [10.0, 20.0, 30.0, 40.0], [5.0, 6.0, 7.0, 8.0]])
    pooled = np.array([1, 2, 3, 10, 20, 30, 40, 5, 6, 7, 8], float)
    s = summary(runs, percentiles=(10, 50, 90), n_boot=200, threshold=6.5)
    assert s["fruit_count"] == 11 and s["run_count"] == 3
    assert s["fruit_mean"] == pytest.approx(pooled.mean())
    assert s["fruit_sd"] == pytest.approx(pooled.std(ddof=1))
    assert np.allclose(s["fruit_percentile"], np.percentile(pooled, [10, 50, 90]))
    assert np.allclose(s["run_mean"], [2.0, 25.0, 6.5])
    assert s["runs_mean"] == pytest.approx(np.mean([2.0, 25.0, 6.5]))
    assert s["runs_sd"] == pytest.approx(np.std([2.0, 25.0, 6.5], ddof=1))
    assert s["discard_fraction"] == pytest.approx(6 / 11)  # 10 20 30 40 7 8
    assert np.allclose(s["run_discard_fraction"], [0.0, 1.0, 0.5])
    lo, hi = s["fruit_mean_ci"]
    assert lo <= pooled.mean() <= hi


def test_bootstrap_interval_covers_the_true_mean_with_the_right_width():
    x = np.random.default_rng(42).normal(10.0, 2.0, 500)
    lo, hi = bootstrap_ci(x, np.mean, n_boot=2000, level=0.95, seed=1)
    assert lo < 10.0 < hi
    assert hi - lo == pytest.approx(2 * 1.96 * 2.0 / np.sqrt(500), rel=0.15)
    assert (lo, hi) == bootstrap_ci(x, np.mean, n_boot=2000, level=0.95, seed=1)


def test_bootstrap_coverage_over_many_samples_is_near_the_level():
    rng = np.random.default_rng(0)
    hits = 0
    for k in range(100):
        x = rng.normal(5.0, 1.0, 80)
        lo, hi = bootstrap_ci(x, np.mean, n_boot=300, level=0.9, seed=k)
        hits += lo < 5.0 < hi
    assert 80 <= hits <= 98  # binomial(100, 0.9): mean 90, SD 3


def test_cluster_bootstrap_resamples_runs():
    # runs that differ by a run-level shift: the interval must reflect the few runs, not the
    # many fruit (a fruit bootstrap would give a far narrower interval)
    rng = np.random.default_rng(3)
    runs = rng.normal(0.0, 1.0, (6, 200)) + rng.normal(0.0, 5.0, (6, 1))
    lo, hi = bootstrap_ci(runs, np.mean, n_boot=1000, seed=0)
    fruit_lo, fruit_hi = bootstrap_ci(runs.ravel(), np.mean, n_boot=1000, seed=0)
    assert (hi - lo) > 5 * (fruit_hi - fruit_lo)


def test_bad_statistics_settings_are_refused():
    with pytest.raises(ParameterError, match="level"):
        bootstrap_ci([1.0, 2.0], np.mean, level=1.5)
    with pytest.raises(ParameterError, match="n_boot"):
        bootstrap_ci([1.0, 2.0], np.mean, n_boot=3)
    with pytest.raises(ParameterError, match="bv"):
        variability_statistics(xr.Dataset({"ba": ("fruit", [1.0])}))


def dataset(runs):
    return xr.Dataset({k: (("repeat", "fruit"), v, {"units": u}) for (k, u), v in
                       zip((("bv", "mm3"), ("ba", "mm2"), ("bd", "mm")), runs, strict=True)})


def test_dataset_statistics_have_units_and_match_numpy():
    rng = np.random.default_rng(5)
    runs = [rng.normal(m, s, (4, 25)) for m, s in ((300, 100), (120, 40), (2, 0.5))]
    out = variability_statistics(dataset(runs), discard_area=150.0, n_boot=200)
    assert out["ba_fruit_mean"].attrs["units"] == "mm2"
    assert out["discard_fraction"].attrs["units"] == "1"
    assert float(out["bv_fruit_sd"]) == pytest.approx(runs[0].std(ddof=1))
    assert np.allclose(out["bd_fruit_percentile"], np.percentile(runs[2], [5, 25, 50, 75, 95]))
    assert np.allclose(out["ba_run_mean"], runs[1].mean(axis=1))
    assert float(out["discard_fraction"]) == pytest.approx(np.mean(runs[1] > 150.0))
    assert out["bv_fruit_mean_ci"].dims == ("bound",)
    for name in out.data_vars:
        assert "units" in out[name].attrs, name


def test_repeat_runs_seeds_and_reports_statistics():
    import toy_scenario as toy
    from distributed import Client

    from producedem.sweeps.design import repeat_seed
    from producedem.variability import repeat

    with Client(processes=False, n_workers=1, threads_per_worker=1,
                dashboard_address=None) as client:
        ds = repeat(toy.SCENARIO, {"n_fruit": 40}, repeats=5, client=client, seed=2,
                    n_boot=300)
    assert ds["seed"].values.tolist() == [repeat_seed(2, r) for r in range(5)]
    expected = np.array([toy.run({"seed": repeat_seed(2, r), "n_fruit": 40})["ba"].values
                         for r in range(5)])
    assert np.allclose(ds["ba"].values, expected)
    assert float(ds["ba_fruit_mean"]) == pytest.approx(expected.mean())
    assert float(ds["discard_fraction"]) == pytest.approx(np.mean(expected > 100.0))
    lo, hi = ds["bv_fruit_mean_ci"].values
    assert lo < toy.MEANS["bv"] < hi


def test_report_section_compares_the_widths(tmp_path):
    from producedem.variability.report import variability_comparison, variability_section

    rng = np.random.default_rng(8)
    narrow = dataset([rng.normal(m, s, (3, 30)) for m, s in ((300, 50), (120, 20), (2, 0.2))])
    wide = dataset([rng.normal(m, s, (3, 30)) for m, s in ((300, 150), (120, 60), (2, 0.6))])
    c = variability_comparison(narrow, wide, n_boot=100)
    sd = [np.std(d["ba"].values, ddof=1) for d in (narrow, wide)]
    assert float(c["ba_sd_ratio"]) == pytest.approx(sd[1] / sd[0])
    p = [np.percentile(d["bv"].values, [5, 95]) for d in (narrow, wide)]
    assert np.allclose(c["bv_width"].values, [q[1] - q[0] for q in p])
    text = variability_section("toy", narrow, wide, {"experiment": {"bv": 280.0, "ba": 110.0,
                                                                    "bd": 1.9}},
                               figure=tmp_path / "var.png", n_boot=100)
    assert "BA > 100 mm2" in text and "var.png" in text
    assert (tmp_path / "var.png").stat().st_size > 0
