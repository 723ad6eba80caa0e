"""Built-in plugin module: registered through the ``producedem.plugins`` entry point."""

from producedem.registry import hookimpl


@hookimpl
def producedem_scenarios():
    from producedem.scenarios import (
        drop_test,
        equipment,
        impact,
        pendulum,
        rotating_drum,
        settling_box,
        vibrating_cylinder,
        vibration_box,
    )

    return [drop_test.SCENARIO, impact.SCENARIO, settling_box.SCENARIO, equipment.SCENARIO,
            pendulum.SCENARIO, rotating_drum.SCENARIO, vibrating_cylinder.SCENARIO,
            vibration_box.SCENARIO]
