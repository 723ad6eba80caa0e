"""``producedem validate --quick``: the report's numbers are the results files' means."""

import dataclasses
import re

import numpy as np
import pytest

from producedem.cli.main import main
from producedem.results.recorder import open_results
from producedem.validation import report
from producedem.validation.experiments import EXPERIMENTS

#: A tiny drum (the thesis's 1.0 m drum with six lifters, 200 mm deep, 3.5 rpm about y) built
#: with the equipment scenario, so the test needs no drum scenario and stays small.
TINY_DRUM = report.Case(
    "drum-200", "equipment",
    {"wall": [{"builtin": "rotating_drum", "depth": 0.2, "motion": "rotation",
               "axis": [0, 1, 0], "rpm": 3.5}],
     "n_fruit": 3, "max_pebbles": 20, "duration": 0.1, "fill_duration": 0.1,
     "fill.lo": [-0.2, -0.1, -0.5], "fill.hi": [0.2, 0.1, -0.3]},
    "tiny drum", "drum-200")
#: The real drum scenario, as small as it goes.
REAL_DRUM = report.Case("drum-400", "rotating-drum",
                        {"depth": 0.4, "n_fruit": 3, "max_pebbles": 20, "duration": 0.1,
                         "fill_duration": 0.1}, "tiny real drum", "drum-400")
DROP = report.Case("drop-plate-0.1", "drop-test",
                   {"target": "plate", "height": 0.1, "representation": "sphere"},
                   "drop test", group="drop")


def _rows(text: str, first: str) -> list[list[str]]:
    return [[c.strip() for c in line.strip("|").split("|")]
            for line in text.splitlines() if line.startswith(f"| {first} |")]


def _num(cell: str) -> float:
    return float(cell.replace("+", ""))


def test_quick_report_matches_the_results_files(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(report, "cases", lambda quick=False: [DROP, TINY_DRUM, REAL_DRUM])
    out = tmp_path / "val"
    assert main(["validate", "--quick", "--quiet", "--output-dir", str(out)]) == 0
    captured = capsys.readouterr()
    err = captured.err
    assert f"report written to {out / 'report.md'}" in captured.out
    assert "[1/3] drop-plate-0.1" in err and "[2/3] drum-200: done" in err
    assert "[3/3] drum-400: done" in err
    text = (out / "report.md").read_text()
    assert f"`producedem validate --quick --output-dir {out} --quiet`" in text
    assert "not comparable with the thesis" in text

    for case in ("drum-200", "drum-400"):
        drum = open_results(out / f"{case}.nc", load=True)
        rows = {r[1]: r for r in _rows(text, case)}
        exp = EXPERIMENTS[case]
        for q, label in (("bv", "BV [mm3]"), ("ba", "BA [mm2]"), ("bd", "BD [mm]")):
            mean = float(np.mean(drum[q].values))
            row = rows[label]
            tol = 0.051 if q != "bd" else 0.0051  # one unit in the last printed decimal
            assert _num(row[2]) == pytest.approx(mean, abs=tol)
            assert _num(row[3]) == exp.experiment[q]
            assert _num(row[4]) == pytest.approx(100 * (mean - exp.experiment[q]) /
                                                 exp.experiment[q], abs=0.051)
            assert _num(row[5]) == exp.thesis_simulation[q]
            assert _num(row[6]) == pytest.approx(100 * (mean - exp.thesis_simulation[q]) /
                                                 exp.thesis_simulation[q], abs=0.051)
    assert float(np.mean(open_results(out / "drum-200.nc", load=True)["bv"].values)) > 0

    drop = open_results(out / "drop-plate-0.1.nc", load=True)
    [row] = _rows(text, "0.1")
    for cell, q in zip(row[1:], ("peak_force", "bv", "ba", "bd"), strict=True):
        assert _num(cell) == pytest.approx(float(drop[q].values[0]), abs=0.051)

    # the runs table has each case's command and run time
    [drum_run] = _rows(text, "drum-200")[-1:]
    assert drum_run[1].startswith("`producedem run equipment") and drum_run[2] == "3"
    assert re.fullmatch(r"\d+\.\d", drum_run[4])
    [real_run] = _rows(text, "drum-400")[-1:]
    assert real_run[1].startswith("`producedem run rotating-drum --set depth=0.4")

    import matplotlib.image as mpimg

    pngs = sorted(out.glob("*.png"))
    assert {p.name for p in pngs} == {"means.png", "drop_tests.png", "drum-200_histograms.png",
                                      "drum-400_histograms.png"}
    for p in pngs:
        assert f"]({p.name})" in text
        img = mpimg.imread(p)[..., :3]
        assert img.std() > 0.05, p.name  # drawn on, not a blank canvas


def test_unknown_case_is_refused(tmp_path, capsys):
    assert main(["validate", "--quick", "--only", "drum-300", "--output-dir",
                 str(tmp_path)]) == 2
    assert "unknown validation case(s) 'drum-300'" in capsys.readouterr().err


def test_quick_cases_use_the_plugin_defaults():
    # --quick only shrinks counts and times; a case sets nothing else but what defines it
    quick = {c.name: c for c in report.cases(quick=True)}
    full = {c.name: c for c in report.cases(quick=False)}
    assert set(full) - set(quick) == {"drop-plate-0.05", "drop-plate-0.2"}
    assert full["drum-400"].parameters == {"depth": 0.4}
    assert full["box-random-sphere"].parameters == {"packing": "random",
                                                    "representation": "sphere"}
    assert report._given(full["drum-200"], ["depth", "n_fruit", "duration"], True) == {
        "depth": 0.2, "n_fruit": 6, "duration": 0.3}


#: The real drum, tiny, with its variability twin (drawn parameters, random split).
TINY_200 = report.Case("drum-200", "rotating-drum",
                       {"depth": 0.2, "n_fruit": 4, "max_pebbles": 20, "duration": 0.15,
                        "fill_duration": 0.1}, "tiny drum", "drum-200")
TINY_200_DRAWN = report.Case("drum-200-drawn", "rotating-drum",
                             {**TINY_200.parameters, **report.DRAWN}, "tiny drum, drawn",
                             "drum-200", "variability")


def test_reuse_takes_only_files_of_the_same_configuration(tmp_path, monkeypatch, capsys):
    todo = [TINY_200, TINY_200_DRAWN]
    monkeypatch.setattr(report, "cases", lambda quick=False: todo)
    out = tmp_path / "val"
    assert main(["validate", "--quiet", "--output-dir", str(out)]) == 0
    first = (out / "report.md").read_text()
    assert "## Biological variability (issue 10)" in first
    assert "### Variability: drum-200" in first and "](drum-200_variability.png)" in first
    assert (out / "drum-200_variability.png").is_file()
    drawn = open_results(out / "drum-200-drawn.nc", load=True)
    assert "drawn_wall_E_star" in drawn and drawn.attrs["run_time"] > 0
    # the table's mean per fruit is the results file's mean
    row = [r for r in _rows(first, "BV [mm3]") if "drawn" in r[1]][0]
    assert float(row[2].split()[0]) == pytest.approx(float(drawn["bv"].mean()), rel=1e-3)
    mtime = (out / "drum-200.nc").stat().st_mtime_ns
    capsys.readouterr()

    assert main(["validate", "--quiet", "--reuse", "--output-dir", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"drum-200: reused {out / 'drum-200.nc'}" in err and "drum-200-drawn: reused" in err
    assert (out / "drum-200.nc").stat().st_mtime_ns == mtime
    again = (out / "report.md").read_text()
    assert "(reused file)" in again and "--reuse" in again
    assert _rows(again, "BV [mm3]") == _rows(first, "BV [mm3]")

    # a file made by other code (another source fingerprint) is run again, not reused
    from producedem.results import provenance
    monkeypatch.setattr(provenance, "code_version", lambda: "0.1.0+src.0000000000000000")
    assert main(["validate", "--quiet", "--reuse", "--only", "drum-200",
                 "--output-dir", str(out)]) == 0
    err = capsys.readouterr().err
    assert "drum-200: done in" in err and "reused" not in err
    monkeypatch.undo()
    monkeypatch.setattr(report, "cases", lambda quick=False: todo)

    # another configuration under the same name is run again, not reused
    todo[0] = dataclasses.replace(TINY_200, parameters={**TINY_200.parameters,
                                                         "duration": 0.1})
    assert main(["validate", "--quiet", "--reuse", "--only", "drum-200",
                 "--output-dir", str(out)]) == 0
    err = capsys.readouterr().err
    assert "drum-200: done in" in err and "reused" not in err
    assert open_results(out / "drum-200.nc").attrs["simulated_time"] == pytest.approx(0.1,
                                                                                      abs=1e-3)
