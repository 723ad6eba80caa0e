"""First-call compile time of a drop test with every cache empty, and the next process's time.

Runs ``producedem.scenarios.drop_test.drop_test(height=0.1)`` in a new process with
``XDG_CACHE_HOME``, ``NUMBA_CACHE_DIR`` and ``PRODUCEDEM_CACHE_DIR`` pointed at new empty
folders ("cold"), then again in another new process with the same folders ("warm"), and prints
a table: CPU time (user + sys of the child process, so other jobs on the machine do not count)
of the whole process, of the imports, of building the clump template, of the rest of the drop
test, Numba's cache writes and reads, and its compile time per function (exclusive: a
caller's compile minus the compiles and cache writes of the functions it triggered), grouped
by module, with the number of signatures each
dispatcher ended up with (more than one means it was compiled more than once).

    python benchmarks/compile_time.py                      # cold, then warm
    python benchmarks/compile_time.py --top 40 --json out.json
    python benchmarks/compile_time.py --representation sphere

Numba compiles on one thread, but a cold first run compiles the force pass in a second
process meanwhile (``core/precompile.py``; ``PRODUCEDEM_PRECOMPILE=0`` turns it off): the
whole-process CPU time includes that child, the wall time is what a user waits, and the
per-function table shows the main process's compiles only.
``PRODUCEDEM_PRECOMPILE=0 python benchmarks/compile_time.py`` measures the one-core first run.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _child(args: argparse.Namespace) -> dict:
    """Run one drop test in this process and return the measurements."""
    t_start = time.process_time()
    import numba  # noqa: F401  (imported first so its own import is counted separately)
    from numba.core import event

    t_numba = time.process_time()
    from producedem.scenarios import drop_test as dt_mod

    t_import = time.process_time()

    stack: list[list] = []
    records: dict[str, dict] = {}

    class Listener(event.Listener):
        """Exclusive CPU time per compiled function (nested compiles subtracted)."""

        def on_start(self, ev):
            stack.append([ev.data["dispatcher"], time.process_time(), 0.0])

        def on_end(self, ev):
            disp, t0, nested = stack.pop()
            total = time.process_time() - t0
            if stack:
                stack[-1][2] += total
            py = disp.py_func
            key = f"{py.__module__}.{py.__qualname__}"
            r = records.setdefault(key, {"module": py.__module__, "exclusive": 0.0,
                                         "inclusive": 0.0, "compiles": 0,
                                         "parallel": bool(disp.targetoptions.get("parallel")),
                                         "dispatcher": disp})
            r["exclusive"] += total - nested
            r["inclusive"] += total
            r["compiles"] += 1

    phases = {}
    from numba.core import caching

    def timed_cache(name, real_fn):
        """Time Numba's cache writes and reads (outside the compile events: a callee's cache
        file is written inside its caller's compile and would count as the caller's)."""
        def wrapper(self, *a, **k):
            t0 = time.process_time()
            try:
                return real_fn(self, *a, **k)
            finally:
                dt = time.process_time() - t0
                phases[name] = phases.get(name, 0.0) + dt
                if stack:
                    stack[-1][2] += dt
        return wrapper

    caching.Cache.save_overload = timed_cache("cache_save", caching.Cache.save_overload)
    caching.Cache.load_overload = timed_cache("cache_load", caching.Cache.load_overload)
    real = dt_mod.produce_templates

    def timed_templates(*a, **k):
        t0 = time.process_time()
        out = real(*a, **k)
        phases["templates"] = phases.get("templates", 0.0) + time.process_time() - t0
        return out

    dt_mod.produce_templates = timed_templates
    t0 = time.process_time()
    with event.install_listener("numba:compile", Listener()):
        dt_mod.drop_test(height=0.1, representation=args.representation,
                         max_pebbles=args.max_pebbles)
    t_drop = time.process_time() - t0
    hits = 0
    for r in records.values():
        disp = r.pop("dispatcher")
        r["signatures"] = len(disp.signatures)
    import gc

    from numba.core.registry import CPUDispatcher
    for obj in gc.get_objects():
        try:
            if isinstance(obj, CPUDispatcher):
                hits += sum(obj._cache_hits.values())
        except ReferenceError:  # a dead weak proxy among the objects
            continue
    return {
        "import_numba": t_numba - t_start,
        "import_producedem": t_import - t_numba,
        "templates": phases.get("templates", 0.0),
        "drop_test": t_drop,
        "compile": sum(r["exclusive"] for r in records.values()),
        "cache_save": phases.get("cache_save", 0.0),
        "cache_load": phases.get("cache_load", 0.0),
        "cache_hits": hits,
        "functions": records,
    }


def _run_child(env: dict, args: argparse.Namespace) -> dict:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    cmd = [sys.executable, __file__, "--child", "--representation", args.representation,
           "--max-pebbles", str(args.max_pebbles)]
    out = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    res = json.loads(out.stdout.strip().splitlines()[-1])
    res["process_cpu"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    res["process_wall"] = time.perf_counter() - w0
    return res


def _table(cold: dict, warm: dict, top: int) -> str:
    lines = ["| phase | cold CPU [s] | warm CPU [s] |", "|---|---:|---:|"]
    for key, label in (("process_cpu", "whole process (user + sys)"),
                       ("import_numba", "import numba"),
                       ("import_producedem", "import producedem.scenarios.drop_test"),
                       ("templates", "produce_templates (clump build, incl. its compiles)"),
                       ("drop_test", "drop_test() in all"),
                       ("compile", "Numba compiling (sum of exclusive times)"),
                       ("cache_save", "Numba writing its cache (object code)"),
                       ("cache_load", "Numba reading its cache")):
        lines.append(f"| {label} | {cold[key]:.2f} | {warm[key]:.2f} |")
    lines.append(f"| Numba cache hits (functions loaded) | {cold['cache_hits']} | "
                 f"{warm['cache_hits']} |")
    lines.append(f"| wall time of the process | {cold['process_wall']:.2f} | "
                 f"{warm['process_wall']:.2f} |")
    lines.append("")
    by_mod: dict[str, list] = {}
    for r in cold["functions"].values():
        m = r["module"]
        if m.startswith("producedem_kernel_"):
            m = "generated kernel (core/kernel_template.py)"
        by_mod.setdefault(m, [0.0, 0])
        by_mod[m][0] += r["exclusive"]
        by_mod[m][1] += r["compiles"]
    lines += ["| module (cold) | compile CPU [s] | compiles |", "|---|---:|---:|"]
    for m, (t, n) in sorted(by_mod.items(), key=lambda kv: -kv[1][0]):
        lines.append(f"| {m} | {t:.2f} | {n} |")
    lines.append("")
    lines += ["| function (cold) | exclusive [s] | inclusive [s] | compiles | signatures "
              "| parallel |", "|---|---:|---:|---:|---:|---|"]
    rows = sorted(cold["functions"].items(), key=lambda kv: -kv[1]["exclusive"])
    for name, r in rows[:top]:
        name = name.split(".", 1)[1] if name.startswith("producedem_kernel_") else name
        lines.append(f"| {name} | {r['exclusive']:.2f} | {r['inclusive']:.2f} | "
                     f"{r['compiles']} | {r['signatures']} | "
                     f"{'yes' if r['parallel'] else ''} |")
    if len(rows) > top:
        rest = sum(r["exclusive"] for _, r in rows[top:])
        lines.append(f"| {len(rows) - top} more | {rest:.2f} | | | | |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--representation", default="clump", choices=("clump", "sphere"))
    ap.add_argument("--max-pebbles", type=int, default=375)
    ap.add_argument("--top", type=int, default=25, help="functions listed")
    ap.add_argument("--json", help="also write the raw measurements here")
    args = ap.parse_args()
    if args.child:
        print(json.dumps(_child(args)))
        return
    with tempfile.TemporaryDirectory(prefix="pdem-compile-") as root:
        env = dict(os.environ)
        for var in ("XDG_CACHE_HOME", "NUMBA_CACHE_DIR", "PRODUCEDEM_CACHE_DIR"):
            env.pop(var, None)
        env["XDG_CACHE_HOME"] = str(Path(root) / "xdg")
        env["NUMBA_CACHE_DIR"] = str(Path(root) / "numba")
        cold = _run_child(env, args)
        warm = _run_child(env, args)
    print(_table(cold, warm, args.top))
    if args.json:
        Path(args.json).write_text(json.dumps({"cold": cold, "warm": warm}, indent=1))


if __name__ == "__main__":
    main()
