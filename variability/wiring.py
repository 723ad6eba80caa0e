"""One call for a scenario to honour ``parameters``, ``damage_split`` and ``split_beta``.

A produce scenario replaces its ``configure_pairs(...)`` call by :func:`configure_variability`
and passes the result on::

    var = configure_variability(sim, produce, params, n_fruit, walls=..., reduction=...,
                                proximity_radius=...)
    fruits = add_fruits(sim, produce, templates, positions, orientations, poses,
                        materials=var.materials)
    rec = RunRecorder(output, fruits, ..., **var.recorder_kwargs())

With the defaults (``parameters = "mean"``, ``damage_split = "equal"``) this is exactly
``configure_pairs`` and a plain recorder.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from producedem.core.errors import ParameterError
from producedem.materials import ProduceType
from producedem.variability.draws import configure_fruit_pairs, draw_fruit_parameters
from producedem.variability.split import ledger_split

PARAMETER_MODES = ("mean", "drawn")


@dataclass(frozen=True)
class Variability:
    """What the rest of a scene needs from :func:`configure_variability`.

    ``materials``: per-fruit material names for ``add_fruits(..., materials=...)`` (None: the
    produce's one material); ``used``: the plugins used (as ``configure_pairs`` returns);
    ``fruit_values`` and ``ledger_transform``: for the ``RunRecorder``.
    """

    materials: tuple[str, ...] | None
    used: list
    fruit_values: dict = field(default_factory=dict)
    ledger_transform: Callable | None = None

    def recorder_kwargs(self) -> dict:
        return {"fruit_values": dict(self.fruit_values),
                "ledger_transform": self.ledger_transform}


def configure_variability(sim, produce: ProduceType, params: Mapping, n_fruit: int,
                          walls: Sequence[str | None] = (None,), impactor: bool = False,
                          reduction: str = "proximity", proximity_radius: float | None = None,
                          registry=None) -> Variability:
    """Set the produce's pairs on ``sim`` by ``params["parameters"]`` (mean or drawn per fruit,
    seeded by ``params["seed"]``) and prepare the damage split of ``params["damage_split"]``
    (Beta shape ``params["split_beta"]``). Missing keys take the defaults (mean, equal, 2)."""
    from producedem.scenarios.scene import configure_pairs

    mode = params.get("parameters", "mean")
    if mode not in PARAMETER_MODES:
        raise ParameterError(f"parameters = {mode!r} is not allowed; allowed: "
                             + ", ".join(map(repr, PARAMETER_MODES)))
    seed = int(params.get("seed", 0))
    split = ledger_split(params.get("damage_split", "equal"),
                         float(params.get("split_beta", 2.0)), seed)
    kw = {"walls": walls, "impactor": impactor, "reduction": reduction,
          "proximity_radius": proximity_radius, "registry": registry}
    if mode == "mean":
        return Variability(None, configure_pairs(sim, produce, **kw), {}, split)
    draws = draw_fruit_parameters(produce, int(n_fruit), seed)
    used = configure_fruit_pairs(sim, produce, draws, **kw)
    return Variability(draws.materials, used, draws.result_variables(), split)
