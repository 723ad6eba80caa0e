"""Biological variability of a material parameter: the distribution a fruit draws its value from.

A produce plugin declares, in :attr:`ProduceType.variability`, a :class:`Distribution` (or a
:class:`Proportional` link to another declared parameter) for each contact parameter that varies
from fruit to fruit, keyed ``"<kind>.<law parameter>"`` (``"wall.E_star"``, ``"produce.c_n"``).
Mean-value runs ignore the declarations; runs with ``parameters = "drawn"`` give every fruit its
own values (``producedem.variability.draws``, ``docs/variability.md``).

Kinds of distribution (values in the parameter's SI unit):

- ``normal``: mean, sd, optionally truncated to ``[low, high]`` (drawn by rejection, so the
  shape inside the range is the normal's; the truncated mean and SD are :meth:`Distribution.mean`
  and :meth:`Distribution.sd`);
- ``lognormal``: a positive variable whose *arithmetic* mean and SD are ``mean`` and ``sd``
  (``log X ~ N(mu, s^2)`` with ``s^2 = ln(1 + sd^2/mean^2)``, ``mu = ln mean - s^2/2``),
  optionally truncated like ``normal``;
- ``uniform``: between ``low`` and ``high``;
- ``empirical``: the measured ``values``, drawn with replacement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from producedem.core.errors import ParameterError

KINDS = ("normal", "lognormal", "uniform", "empirical")

#: Rejection rounds before a truncation range that holds (almost) no probability is refused.
_MAX_ROUNDS = 1000


def _phi(z: float) -> float:
    return math.exp(-0.5 * z * z) / math.sqrt(2.0 * math.pi)


def _cdf(z: float) -> float:
    return 0.5 * math.erfc(-z / math.sqrt(2.0))


@dataclass(frozen=True)
class Distribution:
    """Where one fruit's value of a material parameter comes from.

    Parameters
    ----------
    kind : {"normal", "lognormal", "uniform", "empirical"}
    mean, sd : float
        ``normal``: the normal's mean and standard deviation; ``lognormal``: the arithmetic mean
        and SD of the (untruncated) variable. Unit: the parameter's.
    low, high : float
        Truncation range (``normal``, ``lognormal``; default unbounded) or the range of
        ``uniform``.
    values : tuple of float
        The sample of ``empirical``.
    source : str
        Where the numbers come from (thesis table, measurement).

    Raises
    ------
    ParameterError
        An unknown kind, a negative SD, an empty or inverted range, a lognormal with a mean
        <= 0, an empty or non-finite empirical sample.
    """

    kind: str
    mean: float = math.nan
    sd: float = 0.0
    low: float = -math.inf
    high: float = math.inf
    values: tuple[float, ...] = ()
    source: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ParameterError(f"distribution kind = {self.kind!r} is not allowed; allowed: "
                                 + ", ".join(repr(k) for k in KINDS))
        if math.isnan(self.low) or math.isnan(self.high) or not self.low < self.high:
            raise ParameterError(f"distribution range low = {self.low!r}, high = {self.high!r} "
                                 "is not allowed; allowed: low < high")
        if self.kind in ("normal", "lognormal"):
            if not math.isfinite(self.mean):
                raise ParameterError(f"{self.kind} distribution mean = {self.mean!r} must be a "
                                     "finite number")
            if not (math.isfinite(self.sd) and self.sd >= 0.0):
                raise ParameterError(f"{self.kind} distribution sd = {self.sd!r} is not "
                                     "allowed; allowed: 0 <= sd < inf")
            if self.kind == "lognormal" and self.mean <= 0.0:
                raise ParameterError(f"lognormal distribution mean = {self.mean!r} must be > 0")
            if self.sd == 0.0 and not self.low <= self.mean <= self.high:
                raise ParameterError(f"{self.kind} distribution with sd = 0 has its mean "
                                     f"{self.mean!r} outside [{self.low!r}, {self.high!r}]")
        elif self.kind == "uniform":
            if not (math.isfinite(self.low) and math.isfinite(self.high)):
                raise ParameterError(f"uniform distribution needs finite low and high, got "
                                     f"low = {self.low!r}, high = {self.high!r}")
        else:
            v = np.asarray(self.values, float)
            if v.ndim != 1 or v.size == 0 or not np.all(np.isfinite(v)):
                raise ParameterError(f"empirical distribution values = {self.values!r} must be "
                                     "a non-empty sequence of finite numbers")

    # -- sampling ---------------------------------------------------------------------------
    def _raw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        if self.kind == "normal":
            return rng.normal(self.mean, self.sd, n)
        s2 = math.log1p((self.sd / self.mean) ** 2)
        return rng.lognormal(math.log(self.mean) - 0.5 * s2, math.sqrt(s2), n)

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` values [the parameter's unit] from ``rng`` (a ``numpy.random.Generator``).

        Truncated kinds redraw the values outside ``[low, high]`` until every one is inside.
        """
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
            raise ParameterError(f"number of draws n = {n!r} must be an integer >= 0")
        n = int(n)
        if self.kind == "uniform":
            return rng.uniform(self.low, self.high, n)
        if self.kind == "empirical":
            return rng.choice(np.asarray(self.values, float), size=n, replace=True)
        out = self._raw(rng, n)
        for _ in range(_MAX_ROUNDS):
            bad = (out < self.low) | (out > self.high)
            if not bad.any():
                return out
            out[bad] = self._raw(rng, int(bad.sum()))
        raise ParameterError(f"{self.kind} distribution (mean {self.mean!r}, sd {self.sd!r}) "
                             f"has almost no probability inside [{self.low!r}, {self.high!r}]")

    # -- moments ----------------------------------------------------------------------------
    @property
    def reference(self) -> float:
        """The mean of the values :meth:`draw` gives (:meth:`moments`). A fruit's drawn value
        divided by it is the fruit's *factor* on the produce type's (possibly overridden)
        parameter, so factors average 1 and drawn runs keep the mean-value runs' mean even
        where truncation shifts the declared normal's mean."""
        return self.moments()[0]

    def moments(self) -> tuple[float, float]:
        """Mean and SD of the values :meth:`draw` gives (truncation included).

        Analytic for ``normal`` (truncated normal), ``uniform`` and ``empirical`` (population
        SD); for a truncated ``lognormal`` computed from the partial moments of the lognormal.
        """
        if self.kind == "uniform":
            return 0.5 * (self.low + self.high), (self.high - self.low) / math.sqrt(12.0)
        if self.kind == "empirical":
            v = np.asarray(self.values, float)
            return float(v.mean()), float(v.std())
        if self.sd == 0.0:
            return float(self.mean), 0.0
        if self.kind == "normal":
            a = (self.low - self.mean) / self.sd
            b = (self.high - self.mean) / self.sd
            pa = 0.0 if math.isinf(a) else _phi(a)
            pb = 0.0 if math.isinf(b) else _phi(b)
            z = _cdf(b) - _cdf(a)
            ta = 0.0 if math.isinf(a) else a * pa
            tb = 0.0 if math.isinf(b) else b * pb
            m = self.mean + self.sd * (pa - pb) / z
            var = self.sd ** 2 * (1.0 + (ta - tb) / z - ((pa - pb) / z) ** 2)
            return m, math.sqrt(max(var, 0.0))
        # lognormal: E[X^k; a < X < b] = exp(k mu + k^2 s^2/2) [Phi(d_b - k s) - Phi(d_a - k s)]
        s2 = math.log1p((self.sd / self.mean) ** 2)
        s, mu = math.sqrt(s2), math.log(self.mean) - 0.5 * s2

        def d(x: float) -> float:
            if x <= 0.0:
                return -math.inf
            return math.inf if math.isinf(x) else (math.log(x) - mu) / s

        da, db = d(self.low), d(self.high)

        def part(k: int) -> float:
            return math.exp(k * mu + 0.5 * k * k * s2) * (_cdf(db - k * s) - _cdf(da - k * s))

        z = part(0)
        m = part(1) / z
        return m, math.sqrt(max(part(2) / z - m * m, 0.0))


@dataclass(frozen=True)
class Proportional:
    """A parameter that varies with another declared one: its factor is the other's factor.

    The thesis derived the shear moduli from the elastic moduli with a fixed Poisson's ratio
    (eq 3.4, table 3.2), so a fruit's G* moves with its E*: ``Proportional("wall.E_star")``
    gives ``G*_k = G* E*_k / E*``.
    """

    to: str
