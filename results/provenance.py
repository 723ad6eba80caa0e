"""What every results file records about how it was made: configuration, versions, seed."""

from __future__ import annotations

import json
import platform
import sys
from collections.abc import Iterable, Mapping

import producedem


def plugin_versions(used: Iterable[tuple[str, str]], registry=None) -> dict[str, str]:
    """``{"kind:name": "package version"}`` for the plugins a run used."""
    if registry is None:
        from producedem.registry import get_registry

        registry = get_registry()
    out = {}
    for kind, name in used:
        if name is None:
            continue
        e = registry.entry(kind, name)
        out[f"{kind}:{name}"] = f"{e.package} {e.version}".strip()
    return out


def run_attributes(scenario: str, params: Mapping[str, object], seed: int | None,
                   used: Iterable[tuple[str, str]] = (), title: str | None = None) -> dict:
    """Global attributes of a results file (CF ``title``/``source``/``history`` + ours)."""
    import numba
    import numpy

    return {
        "title": title or f"producedem {scenario} run",
        "source": f"producedem {producedem.__version__}",
        "scenario": scenario,
        "configuration": json.dumps(dict(params), sort_keys=True, default=str),
        "seed": -1 if seed is None else int(seed),
        "producedem_version": producedem.__version__,
        "plugin_versions": json.dumps(plugin_versions(used), sort_keys=True),
        "python_version": sys.version.split()[0],
        "numpy_version": numpy.__version__,
        "numba_version": numba.__version__,
        "platform": platform.platform(),
    }


def configuration_differences(stored: str | None, params: Mapping[str, object]) -> list[str]:
    """What differs between a file's ``configuration`` attribute and ``params``: one
    ``"key: file X, now Y"`` per differing key (sorted), or ``["no configuration"]``."""
    if stored is None:
        return ["no configuration"]
    old = json.loads(stored)
    new = json.loads(json.dumps(dict(params), sort_keys=True, default=str))
    return [f"{k}: file {old.get(k)!r}, now {new.get(k)!r}"
            for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]
