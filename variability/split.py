"""How a produce-produce bruise is shared between the two fruit: ``equal`` or ``random``.

The apple-apple correlations (thesis eq 4.5-4.7) give each apple half of the contact's total
damage (``equal``, the thesis's choice and the default). Pang et al. (1992) and the thesis (4.2)
saw the damage "distributed at random between the two apples"; ``random`` keeps the contact's
total ``T = row_a + row_b`` of BV, BA and BD and gives fruit ``a`` (the lower fruit index) the
fraction ``u`` and fruit ``b`` the rest, ``u ~ Beta(a, a)`` (symmetric: mean 1/2, SD
``1 / (2 sqrt(2 a + 1))``; ``a = 1`` is uniform, large ``a`` tends to the equal split). One
``u`` per contact, used for BV, BA and BD alike (the fruit that takes more of the volume takes
more of the area and depth), drawn from ``SeedSequence([seed, SPLIT_STREAM, contact id])`` so the
result does not depend on the order of the ledger rows.

The split acts on the ledger rows before the bruise-overlap step (thesis 5.6): totals over all
fruit *before overlap* are the same under both strategies; the overlap step then acts on each
fruit's own bruises.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from producedem.core.errors import ParameterError

STRATEGIES = ("equal", "random")
#: Stream tag of the split fractions in the run's seed sequence.
SPLIT_STREAM = 0x5B11_7000
#: Ledger kind of a contact between two bodies (``Simulation.ledger``).
BODY_CONTACT = 1
COLUMNS = ("bv", "ba", "bd")


def split_fraction(seed: int, contact: int, beta: float) -> float:
    """The share ``u`` [-] of contact ``contact``'s damage given to its lower-index fruit."""
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), SPLIT_STREAM, int(contact)]))
    return float(rng.beta(beta, beta))


def split_rows(rows: Mapping[str, np.ndarray], strategy: str = "equal", beta: float = 2.0,
               seed: int = 0) -> dict[str, np.ndarray]:
    """The ledger rows with produce-produce damage shared by ``strategy``.

    Parameters
    ----------
    rows : mapping
        Ledger rows as ``RunRecorder`` collects them: ``fruit`` (index, per row), ``contact``
        (id), ``kind`` (0 wall, 1 body) and ``bv`` [mm^3], ``ba`` [mm^2], ``bd`` [mm]; other
        columns are passed through.
    strategy : {"equal", "random"}
        ``equal`` returns the rows unchanged (each row already holds the per-fruit half).
    beta : float
        Shape ``a > 0`` of the symmetric Beta(a, a).
    seed : int
        The run seed.

    Only contacts with exactly two rows on two fruit are split (a body contact with a body that
    is not a recorded fruit keeps its row).
    """
    if strategy not in STRATEGIES:
        raise ParameterError(f"damage_split = {strategy!r} is not allowed; allowed: "
                             + ", ".join(map(repr, STRATEGIES)))
    if not (np.isfinite(beta) and beta > 0):
        raise ParameterError(f"split_beta = {beta!r} is not allowed; allowed: 0 < split_beta")
    out = {k: (np.array(v, copy=True) if isinstance(v, np.ndarray) else v)
           for k, v in rows.items()}
    if strategy == "equal" or len(out["fruit"]) == 0:
        return out
    kind = np.asarray(out["kind"])
    contact = np.asarray(out["contact"])
    fruit = np.asarray(out["fruit"])
    body = np.nonzero(kind == BODY_CONTACT)[0]
    order = body[np.lexsort((fruit[body], contact[body]))]
    ids, start, count = np.unique(contact[order], return_index=True, return_counts=True)
    cols = {col: np.array(out[col], float) for col in COLUMNS}
    for cid, s, c in zip(ids, start, count, strict=True):
        if c != 2:
            continue
        ra, rb = order[s], order[s + 1]  # sorted by fruit within the contact: ra is the lower
        if fruit[ra] == fruit[rb]:
            continue
        u = split_fraction(seed, int(cid), float(beta))
        for v in cols.values():
            total = v[ra] + v[rb]
            v[ra] = u * total
            v[rb] = total - v[ra]
    out.update(cols)
    return out


def ledger_split(strategy: str, beta: float, seed: int):
    """A ``RunRecorder(ledger_transform=...)`` hook applying :func:`split_rows`, or None for the
    equal split (nothing to do)."""
    if strategy not in STRATEGIES:
        raise ParameterError(f"damage_split = {strategy!r} is not allowed; allowed: "
                             + ", ".join(map(repr, STRATEGIES)))
    if strategy == "equal":
        return None

    def transform(rows):
        return split_rows(rows, strategy, beta, seed)

    return transform
