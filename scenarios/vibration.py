"""The vertical sine vibration of the thesis's shaker experiments (6.3 cylinder, 6.5 box).

Both experiments shake their container vertically, ``z(t) = A sin(2 pi f t)`` with
``f = 8.5 Hz`` at a peak acceleration of about 3 g, so ``A = 3 g / (2 pi f)^2 = 10.3 mm`` and the
peak wall speed ``A 2 pi f = 0.55 m/s``. The motion starts with the timed part (after filling),
at ``z = 0`` moving up at the peak speed: the thesis's signal as written, without a ramp.
"""

from __future__ import annotations

import math

from producedem.core.motion import Motion, sine
from producedem.core.parameters import Parameter

G = 9.81

#: Parameters of the vibration (SI units; the thesis's values as defaults).
VIBRATION = (
    Parameter("frequency", "Hz", 8.5, low=0.0, low_open=True, high=1000.0,
              description="frequency of the vertical sine (thesis 6.3, 6.5: 8.5 Hz)"),
    Parameter("peak_acceleration", "m/s^2", 3.0 * G, low=0.0, low_open=True, high=1000.0,
              description="peak acceleration of the sine (thesis: about 3 g = 29.43 m/s^2)"),
)


def vertical_sine(params) -> Motion:
    """The container's motion ``A e_z sin(2 pi f t)`` from ``frequency`` and
    ``peak_acceleration``."""
    return sine((0.0, 0.0, 1.0), float(params["frequency"]),
                peak_acceleration=float(params["peak_acceleration"]))


def amplitude(params) -> float:
    """Displacement amplitude A [m] = peak acceleration / (2 pi f)^2."""
    return float(params["peak_acceleration"]) / (2.0 * math.pi * float(params["frequency"])) ** 2


def closing_speed(params) -> float:
    """Largest expected impact speed [m/s]: a fruit thrown up at the wall's peak speed meeting
    the wall moving up at the peak speed again, ``2 A 2 pi f`` (1.1 m/s at 8.5 Hz, 3 g)."""
    return 2.0 * amplitude(params) * 2.0 * math.pi * float(params["frequency"])
