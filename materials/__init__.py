"""Produce types and equipment/packaging surface materials.

:mod:`producedem.materials.resolve` holds the rule that picks a contact model from a produce
type, the kind of contact and a wall's surface material (with the fallback to the produce's own
``"wall"`` contact), and the per-scenario override helpers.
"""

from producedem.materials.base import PairContact, ProduceType, SizeDistribution, SurfaceMaterial
from producedem.materials.distributions import Distribution, Proportional
from producedem.materials.resolve import (
    override_produce,
    pair_contact,
    resolve_pair_contact,
    with_overrides,
)

__all__ = ["Distribution", "PairContact", "Proportional", "ProduceType", "SizeDistribution",
           "SurfaceMaterial", "override_produce", "pair_contact", "resolve_pair_contact",
           "with_overrides"]
