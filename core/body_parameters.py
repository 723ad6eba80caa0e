"""Per-body contact parameters: checking them when set and turning them into parameter rows.

A body may carry its own values of some of its material pair's law parameters against one
counterpart material (:meth:`Simulation.set_body_parameters`): its *pair-equivalent* values,
the values a contact between two bodies like this one (or between this body and the wall)
would have. Against a wall the body's values are used as they are; between two bodies they are
combined per parameter by the rule the law declares (``Parameter.combine``: harmonic for moduli,
arithmetic otherwise), a body without own values taking the material pair's value. Memory is
O(bodies): one row per body and counterpart here, one row per near body pair at each rebuild
(:mod:`producedem.core.pair_rows`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from producedem.core.errors import ParameterError
from producedem.core.parameters import COMBINE_RULES

SIDES = ("normal", "tangential")


def body_indices(body, n_bodies: int) -> np.ndarray:
    """``body`` (an index or a sequence of indices) as an int64 array, each checked to be a
    body added so far (``0 <= body < n_bodies``)."""
    arr = np.atleast_1d(np.asarray(body, dtype=object))
    if arr.ndim != 1 or len(arr) == 0:
        raise ParameterError(f"body = {body!r} must be a body index or a non-empty sequence of "
                             "them")
    out = np.empty(len(arr), dtype=np.int64)
    for k, b in enumerate(arr):
        if isinstance(b, bool) or not isinstance(b, int | np.integer) or not 0 <= b < n_bodies:
            raise ParameterError(f"body = {b!r} is not allowed; allowed: the index of an added "
                                 f"body, an integer 0 <= body < {n_bodies}")
        out[k] = int(b)
    if len(np.unique(out)) != len(out):
        raise ParameterError(f"body = {body!r} lists a body more than once")
    return out


def checked_values(law, given: Mapping | None, n: int, owner: str) -> dict[str, np.ndarray]:
    """``given`` (name -> a value or ``n`` values) checked against ``law``'s declarations:
    known names, float parameters only (a flag or a law option is the material pair's), every
    value in the declared range. Returns name -> (n,) float array."""
    declared = {p.name: p for p in law.parameters}
    allowed = [p.name for p in law.parameters if p.type is float]
    out = {}
    for name, value in dict(given or {}).items():
        p = declared.get(name)
        if p is None or p.type is not float:
            what = "unknown" if p is None else f"a {p.type.__name__} parameter"
            raise ParameterError(
                f"parameter {name!r} = {value!r} of {owner} is {what}; per-body values are "
                f"allowed for the float parameters of law {law.name!r}: "
                + (", ".join(allowed) or "(none)"))
        vals = np.atleast_1d(np.asarray(value, dtype=object))
        if vals.ndim != 1 or len(vals) not in (1, n):
            raise ParameterError(f"parameter {name!r} of {owner}: {len(vals)} values for {n} "
                                 f"bodies; allowed: one value or {n}")
        checked = np.array([p.check(v, owner) for v in vals], dtype=float)
        out[name] = np.broadcast_to(checked, (n,)).copy()
    return out


class BodyParameters:
    """The per-body values set so far: (body, counterpart material) -> {side: {name: value}}."""

    def __init__(self) -> None:
        self.values: dict[tuple[int, int], dict[str, dict[str, float]]] = {}

    def __bool__(self) -> bool:
        return bool(self.values)

    def set(self, bodies: np.ndarray, counterpart: int, normal: dict, tangential: dict) -> None:
        """Merge checked values (name -> (n,) arrays, one per body of ``bodies``)."""
        for k, b in enumerate(bodies.tolist()):
            entry = self.values.setdefault((b, counterpart), {s: {} for s in SIDES})
            for side, vals in (("normal", normal), ("tangential", tangential)):
                for name, v in vals.items():
                    entry[side][name] = float(v[k])

    def rows(self, b_material: np.ndarray, pair_of: np.ndarray, plist: list, pn: np.ndarray,
             pt: np.ndarray, names: Mapping[int, str]) -> tuple[np.ndarray, list]:
        """The own rows (part 2 of the pair table, see :mod:`producedem.core.pair_rows`).

        Returns ``(b_own, rows)``: ``b_own`` (bodies, materials) the row index (from
        ``len(plist)``) of each body's own values against a counterpart material, -1 for none;
        ``rows`` a list of ``(pair index, normal row, tangential row)`` in row order. A law
        replaced by a later ``set_pair`` is checked again here.
        """
        nmat = pair_of.shape[0]
        b_own = np.full((len(b_material), nmat), -1, dtype=np.int64)
        rows = []
        for (b, cm), entry in sorted(self.values.items()):
            k = int(pair_of[b_material[b], cm])
            if k < 0:
                raise ParameterError(
                    f"body {b} has own values against material {names[cm]!r}, but there is no "
                    f"contact model for {names[int(b_material[b])]!r} and {names[cm]!r}")
            pm = plist[k][1]
            rn, rt = pn[k].copy(), pt[k].copy()
            for side, law, row in (("normal", pm.normal, rn), ("tangential", pm.tangential, rt)):
                if not entry[side]:
                    continue
                order = [p.name for p in law.parameters]
                checked_values(law, entry[side], 1, f"body {b} against {names[cm]!r}")
                for name, v in entry[side].items():
                    row[order.index(name)] = v
            b_own[b, cm] = len(plist) + len(rows)
            rows.append((k, rn, rt))
        return b_own, rows


def combine_rules(plist: list, wn: int, wt: int) -> tuple[np.ndarray, np.ndarray]:
    """(pairs, wn) and (pairs, wt) rule codes of every column of each material pair's normal
    and tangential parameters (padding columns arithmetic: they hold zeros)."""
    rule_n = np.zeros((len(plist), wn), dtype=np.int64)
    rule_t = np.zeros((len(plist), wt), dtype=np.int64)
    for k, (_, pm) in enumerate(plist):
        for arr, law in ((rule_n, pm.normal), (rule_t, pm.tangential)):
            for j, p in enumerate(law.parameters):
                arr[k, j] = COMBINE_RULES[p.combine]
    return rule_n, rule_t


def as_dict(law, row: np.ndarray) -> dict[str, object]:
    """A parameter row of ``law`` back as name -> value (declared types restored)."""
    out = {}
    for j, p in enumerate(law.parameters):
        v = float(row[j])
        out[p.name] = bool(v) if p.type is bool else int(v) if p.type is int else v
    return out
