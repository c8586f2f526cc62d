"""An attacker that weaves on its way to the protected area (an example uavintercept plug-in).

theta* = atan2(O - x) + amplitude sin(2 pi t / period): straight at O on average, swinging
``amplitude_deg`` either side over ``period_s``. Written as a per-episode kernel, so any
pairing with a kernel strategy runs in the fused driver.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

from uavintercept import StrategyBase, StrategyKernel, kernel


class WeaveOptions(NamedTuple):
    """The weave's amplitude, rad, and angular frequency, rad/s."""

    amplitude_rad: float
    omega_rad_s: float


@kernel
def weave(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: every attacker's heading, rad."""
    own = view.own
    swing = options.amplitude_rad * math.sin(options.omega_rad_s * view.time_s[b])
    for j in range(own.heading.shape[1]):
        dx = game.center[0] - own.pos[b, j, 0]
        dy = game.center[1] - own.pos[b, j, 1]
        heading[b, j] = math.atan2(dy, dx) + swing


@dataclass(frozen=True)
class WeavingAttacker(StrategyBase):
    """Fly at the protected area, weaving amplitude_deg either side over period_s."""

    team: ClassVar[str] = "attackers"
    amplitude_deg: float = 20.0
    period_s: float = 90.0

    @classmethod
    def from_scenario(cls, scenario, amplitude_deg: float = 20.0, period_s: float = 90.0):
        """The strategy (``amplitude_deg`` and ``period_s`` from ``strategy_options``)."""
        if not (0.0 <= amplitude_deg <= 90.0 and period_s > 0.0):
            raise ValueError(
                f"weave: amplitude_deg must be in [0, 90] and period_s > 0 (got "
                f"{amplitude_deg}, {period_s})"
            )
        return cls(amplitude_deg=float(amplitude_deg), period_s=float(period_s))

    def kernel(self, game):
        """:func:`weave` with its two constants."""
        omega = 2.0 * math.pi / self.period_s
        return StrategyKernel(weave, WeaveOptions(math.radians(self.amplitude_deg), omega))
