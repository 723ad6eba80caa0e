"""Every scenario that declares ``parameters`` honours ``parameters = "drawn"``: its fruit get
their own drawn values (the wall contact of fruit k uses fruit k's drawn E*, not the produce's
mean) and the recorder receives the drawn values for the results file. Scenes are only built
(spheres, few fruit), not run."""

import importlib

import pytest

from producedem.produce_plugins.apple.produce import WALL_E_STAR
from producedem.scenarios.config import scenario_parameters

TOML_WALL = [{"builtin": "open_box", "material": "steel", "motion": "fixed"}]

MODULES = {"rotating-drum": "rotating_drum", "vibration-box": "vibration_box",
           "vibrating-cylinder": "vibrating_cylinder", "pendulum": "pendulum",
           "equipment": "equipment"}
CASES = {
    "rotating-drum": {"n_fruit": 3},
    "vibration-box": {"n_fruit": 3},
    "vibrating-cylinder": {"n_fruit": 2},
    "pendulum": {"impactor": "plate"},
    "equipment": {"n_fruit": 2, "wall": TOML_WALL,
                  "fill.lo": [-0.1, -0.1, 0.05], "fill.hi": [0.1, 0.1, 0.25]},
}


def _build(name, mode):
    _, params = scenario_parameters(
        name, {"representation": "sphere", "parameters": mode, **CASES[name]})
    module = importlib.import_module(f"producedem.scenarios.{MODULES[name]}")
    return module.build(params, None, False)


@pytest.mark.parametrize("name", sorted(CASES))
def test_scenario_gives_each_fruit_its_drawn_values(name):
    scene = _build(name, "drawn")
    values = scene.recorder_kwargs["fruit_values"]
    drawn = values["drawn_wall_E_star"]
    assert len(drawn) == len(scene.fruits)
    mean = WALL_E_STAR
    assert all(abs(v / mean - 1.0) > 1e-6 for v in drawn)  # a spread of 35 %: never the mean
    sim = scene.sim
    walls = [m for m in sim._materials if m.startswith("wall:")]
    for k, fruit in enumerate(scene.fruits):
        e = sim.contact_parameters(fruit.body, walls[0])["normal"]["E_star"]
        assert e == pytest.approx(drawn[k], rel=1e-12)
    mean_scene = _build(name, "mean")
    assert mean_scene.recorder_kwargs.get("fruit_values", {}) == {}
    e0 = mean_scene.sim.contact_parameters(mean_scene.fruits[0].body, walls[0])
    assert e0["normal"]["E_star"] == pytest.approx(mean, rel=1e-12)
