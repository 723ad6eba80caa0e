"""Declared parameters: name, unit, default and allowed range, checked when set.

Contact laws, damage sets, produce types and scenarios all declare their parameters with
:class:`Parameter`, so that bad input is refused before any compilation with a message that names
the parameter, the value given and the allowed range.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from producedem.core.errors import ParameterError

#: Combination rules of per-body values in a body-body contact, by the code the kernel-side
#: row builder (:mod:`producedem.core.pair_rows`) uses.
COMBINE_RULES = {"arithmetic": 0, "harmonic": 1}


@dataclass(frozen=True)
class Parameter:
    """One declared numeric parameter.

    Parameters
    ----------
    name : str
        Identifier used in code, TOML files and ``--set name=value``.
    unit : str
        SI unit ("Pa", "s", "m", "-" for dimensionless).
    default : float, int, str, bool or None
        Value used when none is given; ``None`` makes the parameter required.
    low, high : float
        Allowed closed range ``low <= value <= high``.
    description : str
        One line for documentation and error messages.
    low_open, high_open : bool
        Make the corresponding bound exclusive (e.g. a modulus must be > 0).
    type : {float, int, str, bool}
        Value type; ``str`` parameters (plugin names, file paths) skip the range check.
    choices : tuple or None
        The allowed values, when only a few are (e.g. ``("clump", "sphere")``).
    combine : {"arithmetic", "harmonic"}
        How two bodies' own values combine in a body-body contact when bodies carry per-body
        values (:meth:`producedem.core.simulation.Simulation.set_body_parameters`). Values are
        *pair-equivalent* (the value a pair of two bodies like this one has), so both rules
        return the common value for equal bodies: ``harmonic`` ``2 / (1/x_a + 1/x_b)`` for
        moduli and stiffnesses (SPEC.md §1: ``1/E* = 1/(2 E_a) + 1/(2 E_b)``), ``arithmetic``
        ``(x_a + x_b) / 2`` (the default) for damping constants, friction and the rest.
    """

    name: str
    unit: str
    default: object
    low: float = -math.inf
    high: float = math.inf
    description: str = ""
    low_open: bool = False
    high_open: bool = False
    type: type = float
    choices: tuple | None = None
    combine: str = "arithmetic"

    def __post_init__(self):
        if self.combine not in COMBINE_RULES:
            raise ParameterError(f"parameter {self.name!r}: combine = {self.combine!r} is not "
                                 "allowed; allowed: " + ", ".join(map(repr, COMBINE_RULES)))

    def allowed(self) -> str:
        """What is allowed, as text, e.g. ``0 < E_star <= inf [Pa]`` or ``one of 'a', 'b'``."""
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.type is str:
            return "a string"
        if self.type is bool:
            return "true or false"
        lo = "<" if self.low_open else "<="
        hi = "<" if self.high_open else "<="
        kind = "an integer, " if self.type is int else ""
        return f"{kind}{self.low:g} {lo} {self.name} {hi} {self.high:g} [{self.unit}]"

    def check(self, value, owner: str = ""):
        """Return ``value`` converted to ``type``, or raise :class:`ParameterError` naming it."""
        where = f" of {owner}" if owner else ""
        if self.type is bool:
            if isinstance(value, str) and value.lower() in ("true", "1", "yes", "on"):
                return True
            if isinstance(value, str) and value.lower() in ("false", "0", "no", "off"):
                return False
            if isinstance(value, bool | int) and value in (0, 1):
                return bool(value)
            raise ParameterError(f"parameter {self.name!r}{where} = {value!r} is not a "
                                 f"boolean; allowed: {self.allowed()}")
        if self.type is str:
            x = str(value)
            if self.choices is not None and x not in self.choices:
                raise ParameterError(f"parameter {self.name!r}{where} = {value!r} is not "
                                     f"allowed; allowed: {self.allowed()}")
            return x
        try:
            x = float(value)
            if self.type is int:
                if x != int(x):
                    raise ValueError
                x = int(x)
        except (TypeError, ValueError, OverflowError):
            raise ParameterError(
                f"parameter {self.name!r}{where} must be "
                f"{'an integer' if self.type is int else 'a number'}, got {value!r}; "
                f"allowed: {self.allowed()}"
            ) from None
        bad_low = x <= self.low if self.low_open else x < self.low
        bad_high = x >= self.high if self.high_open else x > self.high
        if math.isnan(x) or bad_low or bad_high or (
                self.choices is not None and x not in self.choices):
            raise ParameterError(
                f"parameter {self.name!r}{where} = {value!r} is out of range; "
                f"allowed: {self.allowed()}"
            )
        return x


def resolve(declared: Sequence[Parameter], given: Mapping[str, object] | None,
            owner: str) -> dict[str, object]:
    """Check ``given`` against ``declared`` and fill defaults.

    Unknown names and missing required values raise :class:`ParameterError` listing the
    declared parameters.
    """
    given = dict(given or {})
    names = [p.name for p in declared]
    unknown = sorted(set(given) - set(names))
    if unknown:
        raise ParameterError(
            f"unknown parameter(s) {', '.join(map(repr, unknown))} for {owner}; "
            f"its parameters are: {', '.join(names) or '(none)'}"
        )
    out: dict[str, float] = {}
    for p in declared:
        if p.name in given:
            out[p.name] = p.check(given[p.name], owner)
        elif p.default is None:
            raise ParameterError(
                f"parameter {p.name!r} of {owner} is required ({p.description}); "
                f"allowed: {p.allowed()}"
            )
        else:
            out[p.name] = p.default
    return out
