"""The benchmark's run order and paired ratios (benchmarks/run.py), on fake codes: no timings."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))

import run  # noqa: E402


def test_codes_run_in_turn_and_ratios_pair_neighbouring_runs():
    order = []
    # the machine is twice as slow during the second repeat: both codes see it
    speed = iter([1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0])

    def code(name, per_step, start, loop_per_step):
        def fn(n):
            order.append((name, n))
            f = next(speed)
            return {"wall": f * (start + per_step * n), "cpu": f * 2 * per_step * n,
                    "loop": f * loop_per_step * n}
        return fn

    done = run.interleaved({"a": (code("a", 3e-4, 1.0, 2.5e-4), (10, 30)),
                            "b": (code("b", 2e-4, 0.2, 2e-4), (100, 300))}, repeats=2)
    assert order == [("a", 10), ("b", 100), ("a", 30), ("b", 300)] * 2
    runs_a, info_a = done["a"]
    assert [r["wall"] for r in runs_a[10]] == pytest.approx([1.003, 2.006])
    assert [x["steps"] for x in info_a] == [10, 30, 10, 30]
    p = run.paired_ratios(done["a"], done["b"], (10, 30), (100, 300))
    # every repeat: (3e-4 per step) / (2e-4 per step), whatever the speed of that repeat
    assert p["wall_all"] == pytest.approx([1.5, 1.5])
    assert p["wall"] == pytest.approx(1.5)
    assert p["cpu"] == pytest.approx(1.5)
    assert p["loop"] == pytest.approx(1.25)
    assert run.per_step(runs_a, 10, 30)["per_step"] == pytest.approx(3e-4)


def test_median_interval_is_the_binomial_order_statistics():
    # n = 9: P(B <= 1) = 10/512 <= 0.025 < P(B <= 2) = 46/512, so (x_(2), x_(8)) with
    # coverage 1 - 2 * 10/512
    lo, hi, cov = run.median_interval([9, 1, 8, 2, 7, 3, 6, 4, 5])
    assert (lo, hi) == (2, 8)
    assert cov == pytest.approx(1 - 20 / 512)
    # n = 5 cannot reach 95 %: (min, max) with 1 - 2/32
    assert run.median_interval([5, 1, 4, 2, 3]) == (1, 5, pytest.approx(1 - 2 / 32))
    # n = 20: P(B <= 5) = 21700/2^20 = 0.0207 <= 0.025 < P(B <= 6) = 0.0577: (x_(6), x_(15))
    lo, hi, cov = run.median_interval(list(range(20)))
    assert (lo, hi) == (5, 14)
    assert cov == pytest.approx(1 - 2 * 21700 / 2 ** 20)
    assert run.median_interval([]) is None


def test_outside_loop_spread_and_verdict():
    # start-up 2.0-2.6 s around a loop of 1e-4 s a step: over 4000 steps a spread of 0.6 s
    # is 150 us a step, more than the loop's own 100 us: the wall ratios are flagged
    runs = {2000: [{"wall": 2.0 + 0.2}, {"wall": 2.6 + 0.2}],
            6000: [{"wall": 2.3 + 0.6}, {"wall": 2.1 + 0.6}]}
    info = [{"steps": 2000, "loop": 0.2}, {"steps": 6000, "loop": 0.6},
            {"steps": 2000, "loop": 0.2}, {"steps": 6000, "loop": 0.6}]
    o = run.outside_loop(runs, info, (2000, 6000))
    assert (o["min"], o["max"]) == pytest.approx((2.0, 2.6))
    assert o["per_step"] == pytest.approx(0.6 / 4000)
    peer = {"min": 0.30, "max": 0.34, "per_step": 0.04 / 4000}
    r = {"producedem": {"per_step": 1e-4, "per_step_loop": 1e-4, "cpu_per_step": 2e-4,
                        "outside_loop": o},
         "liggghts": {"per_step": 1e-4, "per_step_loop": 1e-4, "cpu_per_step": 2e-4,
                      "outside_loop": peer}}
    text = run._ratio("LIGGGHTS", r, 1.0)
    assert "producedem 2.00-2.60 s, i.e. up to 150 µs a step (150% of" in text
    assert "LIGGGHTS 0.30-0.34 s, i.e. up to 10 µs a step (10% of" in text
    assert "not to be trusted in this run" in text
    r["producedem"]["outside_loop"] = {"min": 2.0, "max": 2.04, "per_step": 0.04 / 4000}
    assert "small enough for the whole-process ratios" in run._ratio("LIGGGHTS", r, 1.0)
    # a code without a loop timer has no such line
    assert run.outside_loop(runs, [dict(x, loop=None) for x in info], (2000, 6000)) is None
