"""``producedem validate``: run the thesis's validation experiments and write a report.

The cases (:func:`cases`) are the drop tests on the steel plate at several heights (thesis 6.2),
the rotating drum at 200 and 400 mm depth (6.4) and the vibration box with structured and random
packing (6.5), plus the box again with spheres instead of clumps (appendix G, table G.2). Every
case runs its registered scenario with the **plugin defaults**: nothing is tuned, a case sets
only what defines it (height, depth, packing, representation). Each run's netCDF file goes into
the output folder, and ``report.md`` there holds

- the mean BV / BA / BD per apple of each equipment case against the thesis's experimental and
  simulated means (SPEC.md §8) with the differences in per cent, and a bar chart of them;
- per-fruit distribution histograms like the thesis's Figures 6.9-6.14;
- the drop tests' peak force and bruise against height;
- clumps against spheres in the vibration box;
- biological variability (issue 10): the 200 mm drum and the random box again with parameters
  drawn per fruit and the random damage split, against the mean-parameter runs;
- the run time of each case and the command that made the report.

``reuse=True`` takes a case's results file already in the output folder instead of running it
again, when that file finished with exactly the case's configuration and the same producedem
version (a long validation can be assembled from runs made one at a time, e.g. in parallel).

``quick=True`` runs small counts for short times (:data:`QUICK`): it checks that the machinery
works end to end in about a minute, and its numbers are not comparable with the thesis.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from producedem.core.errors import ProducedemError
from producedem.validation.experiments import (
    EXPERIMENT,
    EXPERIMENTS,
    QUANTITIES,
    THESIS_SIMULATION,
    UNITS,
    percent_difference,
)

#: Drop heights [m] of the full run (as docs/drop_tests.py) and of the quick run.
DROP_HEIGHTS = (0.05, 0.1, 0.2, 0.3)
QUICK_DROP_HEIGHTS = (0.1, 0.3)

#: What ``--quick`` changes, for every scenario that declares the parameter: a few fruit with
#: coarse clumps for a fraction of a second (fill and sampling shortened to match).
QUICK = {"n_fruit": 6, "max_pebbles": 40, "duration": 0.3, "fill_duration": 0.3,
         "output_interval": 0.05, "checkpoint_interval": 0.3}

#: The cases run again with biological variability (issue 10), and what changes in them.
VARIABILITY_CASES = ("drum-200", "box-random")
DRAWN = {"parameters": "drawn", "damage_split": "random"}

#: Decimals of each quantity in the report's tables.
DECIMALS = {"bv": 1, "ba": 1, "bd": 2, "peak_force": 1}
LABEL = {q: f"{q.upper()} [{UNITS[q]}]" for q in QUANTITIES}


@dataclass(frozen=True)
class Case:
    """One validation run: a scenario with the parameters that define the case.

    ``experiment`` names the thesis case of :data:`EXPERIMENTS` it is compared with (None for
    the drop tests, which report no means); ``group`` is ``"drop"``, ``"equipment"``,
    ``"sphere"`` (the box with spheres instead of clumps) or ``"variability"`` (drawn parameters
    and the random split, compared with the mean-parameter case ``experiment``).
    """

    name: str
    scenario: str
    parameters: dict
    title: str
    experiment: str | None = None
    group: str = "equipment"


@dataclass
class Outcome:
    """What running a case gave: its file and Dataset, or why it did not run."""

    case: Case
    path: Path
    given: dict = field(default_factory=dict)
    runtime: float = float("nan")  # s of wall-clock time
    dataset: object = None
    error: str = ""
    reused: bool = False  # the file was already there (``reuse``), not run now

    @property
    def ok(self) -> bool:
        return self.dataset is not None


def cases(quick: bool = False) -> list[Case]:
    """The validation cases (drop tests, drum, box, box with spheres)."""
    out = [Case(f"drop-plate-{h:g}", "drop-test", {"target": "plate", "height": h},
                f"drop test onto the steel plate from {h:g} m", group="drop")
           for h in (QUICK_DROP_HEIGHTS if quick else DROP_HEIGHTS)]
    for name, exp in EXPERIMENTS.items():
        out.append(Case(name, exp.scenario, dict(exp.parameters), exp.description, name))
    for name, exp in EXPERIMENTS.items():
        if exp.scenario == "vibration-box":
            out.append(Case(f"{name}-sphere", exp.scenario,
                            {**exp.parameters, "representation": "sphere"},
                            exp.description + ", spheres instead of clumps", name, "sphere"))
    for name in VARIABILITY_CASES:
        exp = EXPERIMENTS[name]
        out.append(Case(f"{name}-drawn", exp.scenario, {**exp.parameters, **DRAWN},
                        exp.description + ", parameters drawn per fruit, random damage split",
                        name, "variability"))
    return out


def _given(case: Case, declared: Sequence[str], quick: bool) -> dict:
    given = dict(case.parameters)
    if quick:
        given.update({k: v for k, v in QUICK.items() if k in declared and k not in given})
    return given


def reusable(path: Path, params: Mapping):
    """The finished results Dataset at ``path`` if it was made with exactly ``params`` by this
    producedem code (version and source fingerprint), else None."""
    from producedem.results.provenance import code_version, configuration_differences
    from producedem.results.recorder import open_results

    try:
        ds = open_results(path, load=True)
    except Exception:  # unreadable (a killed writer): run the case again
        return None
    a = ds.attrs
    same = (int(a.get("finished", 0)) == 1
            and a.get("producedem_code") == code_version()
            and not configuration_differences(a.get("configuration"), params))
    return ds if same else None


def run_case(case: Case, output_dir: Path, quick: bool, progress: bool,
             reuse: bool = False) -> Outcome:
    """Run one case into ``output_dir/<name>.nc`` (or, with ``reuse``, take the file there if
    :func:`reusable`); failures are recorded (and a traceback of an unexpected one printed),
    not raised, so one broken case does not stop a long validation."""
    from producedem.registry import get_registry
    from producedem.scenarios.config import scenario_parameters

    path = output_dir / f"{case.name}.nc"
    out = Outcome(case, path)
    reg = get_registry()
    try:
        scenario = reg.get("scenario", case.scenario)
    except ProducedemError as exc:
        out.error = f"not installed: {exc}"
        out.given = dict(case.parameters)
        return out
    out.given = _given(case, [p.name for p in scenario.parameters], quick)
    try:
        _, params = scenario_parameters(case.scenario, out.given)
        ds = reusable(path, params) if reuse and path.exists() else None
        if ds is not None:
            out.dataset, out.reused = ds, True
            out.runtime = float(ds.attrs.get("run_time", float("nan")))
            return out
        if path.exists():
            path.unlink()  # a stale file of an earlier report must not be read as this run's
        t0 = time.perf_counter()
        out.dataset = scenario.run(params, str(path), progress)
        out.runtime = time.perf_counter() - t0
    except ProducedemError as exc:
        out.error = f"{type(exc).__name__}: {exc}"
    except Exception as exc:  # one broken case must not lose hours of the others
        import traceback

        out.error = f"{type(exc).__name__}: {exc} (a bug: please report it)"
        traceback.print_exc(file=sys.stderr)
    return out


def run_command(case: Case, given: Mapping) -> str:
    """The ``producedem run`` command that repeats a case."""
    sets = " ".join(f"--set {k}={v}" for k, v in given.items())
    return f"producedem run {case.scenario} {sets} --output {case.name}.nc".replace("  ", " ")


# -- numbers ---------------------------------------------------------------------------------
def means(ds) -> dict[str, float]:
    """Mean per fruit of bv, ba, bd and peak_force of a results Dataset."""
    return {q: float(np.nanmean(np.asarray(ds[q].values, float)))
            for q in (*QUANTITIES, "peak_force") if q in ds}


def _fmt(value: float, q: str) -> str:
    return "n/a" if not np.isfinite(value) else f"{value:.{DECIMALS.get(q, 2)}f}"


def _pct(value: float) -> str:
    return "n/a" if not np.isfinite(value) else f"{value:+.1f}"


def comparison_rows(outcomes: Sequence[Outcome]) -> list[dict]:
    """One row per (equipment case, quantity): simulated, experiment, thesis simulation and
    the per-cent differences."""
    rows = []
    for o in outcomes:
        if o.case.group != "equipment" or not o.ok:
            continue
        exp = EXPERIMENTS[o.case.experiment]
        sim = means(o.dataset)
        for q in QUANTITIES:
            e, t = exp.experiment[q], exp.thesis_simulation[q]
            rows.append({"case": o.case.name, "quantity": q, "simulated": sim[q],
                         EXPERIMENT: e, "diff_experiment": percent_difference(sim[q], e),
                         THESIS_SIMULATION: t, "diff_thesis": percent_difference(sim[q], t)})
    return rows


def closeness(ds, experiment: str) -> float:
    """Mean absolute difference [%] of the BV, BA, BD means from the experiment's."""
    sim = means(ds)
    exp = EXPERIMENTS[experiment].experiment
    return float(np.mean([abs(percent_difference(sim[q], exp[q])) for q in QUANTITIES]))


# -- figures ---------------------------------------------------------------------------------
def _means_figure(outcomes: Sequence[Outcome], output: Path):
    from matplotlib.figure import Figure

    done = [o for o in outcomes if o.case.group == "equipment" and o.ok]
    fig = Figure(figsize=(12.0, 3.8), layout="constrained")
    axes = fig.subplots(1, 3)
    x = np.arange(len(done))
    w = 0.27
    for ax, q in zip(axes, QUANTITIES, strict=True):
        sim = [means(o.dataset)[q] for o in done]
        exp = [EXPERIMENTS[o.case.experiment].experiment[q] for o in done]
        ths = [EXPERIMENTS[o.case.experiment].thesis_simulation[q] for o in done]
        ax.bar(x - w, sim, w, color="tab:red", label="producedem")
        ax.bar(x, exp, w, color="0.3", label=EXPERIMENT)
        ax.bar(x + w, ths, w, color="tab:blue", label=THESIS_SIMULATION)
        for xi, s, e in zip(x, sim, exp, strict=True):
            ax.annotate(_pct(percent_difference(s, e)) + " %", (xi - w, s), ha="center",
                        va="bottom", fontsize=7)
        ax.set_xticks(x, [o.case.name for o in done], rotation=20)
        ax.set_ylabel(f"mean {LABEL[q]} per apple")
        ax.legend(fontsize=7)
    fig.suptitle("Mean bruise per apple: producedem against thesis chapter 6 (SPEC.md §8)")
    fig.savefig(output, dpi=100)
    return output


def _drop_figure(outcomes: Sequence[Outcome], output: Path):
    from matplotlib.figure import Figure

    done = [o for o in outcomes if o.case.group == "drop" and o.ok]
    h = [float(o.case.parameters["height"]) for o in done]
    m = [means(o.dataset) for o in done]
    fig = Figure(figsize=(12.0, 3.4), layout="constrained")
    axes = fig.subplots(1, 4)
    for ax, q in zip(axes, ("peak_force", *QUANTITIES), strict=True):
        ax.plot(h, [v[q] for v in m], "o-", color="tab:red")
        ax.set_xlabel("drop height [m]")
        ax.set_ylabel("peak force [N]" if q == "peak_force" else LABEL[q])
    fig.suptitle("Drop tests onto the steel plate (thesis 6.2)")
    fig.savefig(output, dpi=100)
    return output


def figures(outcomes: Sequence[Outcome], output_dir: Path) -> dict[str, Path]:
    """Write the report's PNGs; returns ``{what: path}``."""
    from producedem.visual.plots import bruise_histograms

    out = {}
    if any(o.case.group == "equipment" and o.ok for o in outcomes):
        out["means"] = _means_figure(outcomes, output_dir / "means.png")
    if any(o.case.group == "drop" and o.ok for o in outcomes):
        out["drop"] = _drop_figure(outcomes, output_dir / "drop_tests.png")
    for o in outcomes:
        if o.ok and o.case.group in ("equipment", "sphere"):
            path = output_dir / f"{o.case.name}_histograms.png"
            bruise_histograms(o.dataset, reference=EXPERIMENTS[o.case.experiment].means(),
                              bins=10, title=o.case.title, output=path)
            out[o.case.name] = path
    return out


# -- report ----------------------------------------------------------------------------------
def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header),
            *("| " + " | ".join(r) + " |" for r in rows)]


def _sim_time(ds) -> float:
    return float(ds.attrs.get("simulated_time", float("nan")))


def _clumps_vs_spheres(outcomes: Sequence[Outcome], quick: bool) -> list[str]:
    lines = ["## Clumps vs spheres in the vibration box", "",
             "The thesis (appendix G, table G.2) found spheres over-predicting the box's bruise "
             "damage greatly (BV by 780 %, BA by 300 %, BD by 67 % over its clumps): spheres "
             "roll freely and scatter contacts over the whole surface, so fewer bruises "
             "overlap. Here both representations run with the same defaults; closeness is the "
             "mean absolute difference of the BV, BA and BD means from the experiment.", ""]
    by_name = {o.case.name: o for o in outcomes}
    rows, verdicts = [], []
    for name, exp in EXPERIMENTS.items():
        if exp.scenario != "vibration-box":
            continue
        pair = [by_name.get(name), by_name.get(f"{name}-sphere")]
        if any(p is None for p in pair):
            continue
        for rep, o in zip(("clump", "sphere"), pair, strict=True):
            if not o.ok:
                rows.append([name, rep] + ["n/a"] * 4)
                continue
            m = means(o.dataset)
            rows.append([name, rep, *(_fmt(m[q], q) for q in QUANTITIES),
                         f"{closeness(o.dataset, name):.1f}"])
        if all(p.ok for p in pair):
            c, s = (closeness(p.dataset, name) for p in pair)
            closer = "clumps" if c < s else "spheres" if s < c else "neither"
            verdicts.append(f"- {name}: {closer} closer to the experiment (clumps "
                            f"{c:.1f} %, spheres {s:.1f} % mean absolute difference).")
        else:
            why = ", ".join(p.case.name for p in pair if not p.ok)
            verdicts.append(f"- {name}: no comparison: {why} did not run (see above).")
    if not rows:
        return lines + ["Not run: the vibration-box cases are not in this report.", ""]
    lines += _table(["case", "representation", *(f"mean {LABEL[q]}" for q in QUANTITIES),
                     "mean abs. difference from experiment [%]"], rows)
    lines += ["", *verdicts, ""]
    if quick:
        lines += ["With `--quick` (a few fruit for a fraction of a second) this says nothing "
                  "about the thesis's finding; only the full run can confirm or refute it.", ""]
    return lines


def _variability(outcomes: Sequence[Outcome], output_dir: Path, quick: bool) -> list[str]:
    from producedem.variability.report import variability_section

    lines = ["## Biological variability (issue 10)", "",
             "The thesis used the mean contact parameters and split apple-apple damage equally, "
             "and found its simulated distributions narrower than the experiments' (thesis "
             "6.4). Here the same cases run again with every apple's contact parameters drawn "
             "from table 3.1's spreads (`parameters = drawn`) and each apple-apple bruise "
             "shared by a Beta(2, 2) fraction (`damage_split = random`); docs/variability.md "
             "gives the combination rules. Same seed as the mean-parameter run: same sizes, "
             "shapes and filling positions.", ""]
    by_name = {o.case.name: o for o in outcomes}
    var = [o for o in outcomes if o.case.group == "variability"]
    if not var:
        return lines + ["Not run: the variability cases are not in this report.", ""]
    for o in var:
        base = by_name.get(o.case.experiment)
        if base is None or not base.ok or not o.ok:
            why = ", ".join(f"{p.case.name} did not run" for p in (base, o)
                            if p is not None and not p.ok) or f"{o.case.experiment} not in it"
            lines += [f"### Variability: {o.case.experiment}", "", f"No comparison: {why}.", ""]
            continue
        lines.append(variability_section(
            o.case.experiment, base.dataset, o.dataset,
            reference=EXPERIMENTS[o.case.experiment].means(),
            figure=output_dir / f"{o.case.experiment}_variability.png"))
    if quick:
        lines += ["With `--quick` the spreads say nothing about the thesis's finding.", ""]
    return lines


def write_report(outcomes: Sequence[Outcome], output_dir: Path, command: str,
                 quick: bool) -> Path:
    """Write ``report.md`` and its PNGs into ``output_dir``; returns the report's path."""
    import producedem

    figs = figures(outcomes, output_dir)
    now = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    lines = ["# Validation against the thesis's experiments (chapter 6)", "",
             f"Made by `{command}` with producedem {producedem.__version__} on {now}.", ""]
    if quick:
        lines += ["> **Quick run (`--quick`)**: a few fruit with coarse clumps for a fraction of "
                  "a second of simulated time (" + ", ".join(f"{k} = {v}" for k, v in
                                                          QUICK.items()) +
                  "). It checks the machinery; **its numbers are not comparable with the "
                  "thesis's**. Run `producedem validate --output-dir DIR` for the real "
                  "comparison.", ""]
    lines += ["Every case runs its scenario with the plugin defaults (nothing tuned); the "
              "parameters a case sets are listed under *Runs*. Means are per apple, after "
              "bruise overlap (thesis 5.6); differences are 100 (producedem − reference) / "
              "reference. References: SPEC.md §8 (thesis Figures 6.9, 6.10, 6.13, 6.14).", ""]
    missing = [o for o in outcomes if not o.ok]
    if missing:
        lines += ["**Not run** (no numbers for these cases):", ""]
        lines += [f"- {o.case.name}: {o.error}" for o in missing]
        lines += [""]

    lines += ["## Mean bruise per apple against the thesis", ""]
    rows = comparison_rows(outcomes)
    if rows:
        lines += _table(["case", "quantity", "producedem", "experiment", "difference [%]",
                         "thesis simulation", "difference [%]"],
                        [[r["case"], LABEL[r["quantity"]], _fmt(r["simulated"], r["quantity"]),
                          _fmt(r[EXPERIMENT], r["quantity"]), _pct(r["diff_experiment"]),
                          _fmt(r[THESIS_SIMULATION], r["quantity"]), _pct(r["diff_thesis"])]
                         for r in rows])
        lines += ["", "![means](means.png)", ""]
    else:
        lines += ["No drum or box case ran.", ""]

    lines += ["## Distributions per fruit (thesis Figures 6.9-6.14)", ""]
    hist = [o for o in outcomes if o.ok and o.case.group in ("equipment", "sphere")]
    for o in hist:
        lines += [f"### {o.case.name}: {o.case.title}", "",
                  f"![{o.case.name}]({figs[o.case.name].name})", ""]
    if not hist:
        lines += ["No drum or box case ran.", ""]

    drops = [o for o in outcomes if o.case.group == "drop" and o.ok]
    lines += ["## Drop tests onto the steel plate (thesis 6.2)", ""]
    if drops:
        lines += ["The thesis reports no per-height means for the drop tests; the peak force "
                  "decides the bruise through the apple-wall correlations (SPEC.md §4).", ""]
        lines += _table(["height [m]", "peak force [N]", *(LABEL[q] for q in QUANTITIES)],
                        [[f"{o.case.parameters['height']:g}",
                          *(_fmt(means(o.dataset)[q], q) for q in ("peak_force", *QUANTITIES))]
                         for o in drops])
        lines += ["", "![drop tests](drop_tests.png)", ""]
    else:
        lines += ["No drop test ran.", ""]

    lines += _clumps_vs_spheres(outcomes, quick)
    lines += _variability(outcomes, output_dir, quick)

    lines += ["## Runs", ""]
    run_rows = []
    for o in outcomes:
        n = str(o.dataset.sizes.get("fruit", 0)) if o.ok else "-"
        sim_t = f"{_sim_time(o.dataset):.3g}" if o.ok else "-"
        rt = f"{o.runtime:.1f}" if math.isfinite(o.runtime) else "not run"
        if o.reused:
            rt += " (reused file)"
        run_rows.append([o.case.name, f"`{run_command(o.case, o.given)}`", n, sim_t, rt])
    lines += _table(["case", "command", "fruit", "simulated [s]", "run time [s]"], run_rows)
    total = sum(o.runtime for o in outcomes if math.isfinite(o.runtime))
    lines += ["", f"Total run time {total:.1f} s. Run times are the wall-clock time of the "
              "process that made each file (filling included); *reused file* marks a file "
              "that was already in the folder with this case's exact configuration "
              "(`--reuse`). Results files: `<case>.nc` next to this report (open with "
              "`producedem.open_results`).", ""]
    path = output_dir / "report.md"
    path.write_text("\n".join(lines))
    return path


def validate(output_dir: str | Path, quick: bool = False, progress: bool = True,
             only: Sequence[str] | None = None, command: str = "producedem validate",
             log: Callable[[str], None] | None = None,
             reuse: bool = False) -> tuple[Path, list[Outcome]]:
    """Run the validation cases into ``output_dir`` and write ``report.md`` there.

    ``only`` restricts the run to the named cases; ``reuse`` takes finished files already
    there (:func:`reusable`). ``log`` receives one progress line per
    case (default: printed to stderr). Returns the report's path and the outcomes.
    """
    from producedem.core.errors import ParameterError

    if log is None:
        def log(msg):
            print(msg, file=sys.stderr, flush=True)
    output_dir = Path(output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    todo = cases(quick)
    if only:
        names = [c.name for c in todo]
        bad = [n for n in only if n not in names]
        if bad:
            raise ParameterError(f"unknown validation case(s) {', '.join(map(repr, bad))}; "
                                 f"allowed: {', '.join(names)}")
        todo = [c for c in todo if c.name in only]
    outcomes = []
    for i, case in enumerate(todo, 1):
        log(f"[{i}/{len(todo)}] {case.name}: {case.title}")
        o = run_case(case, output_dir, quick, progress, reuse)
        done = (f"reused {o.path}" if o.reused else f"done in {o.runtime:.1f} s -> {o.path}")
        log(f"[{i}/{len(todo)}] {case.name}: " + (done if o.ok else f"not run: {o.error}"))
        outcomes.append(o)
    return write_report(outcomes, output_dir, command, quick), outcomes
