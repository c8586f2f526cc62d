"""The links between the defenders, and between the attackers (SPEC 12.3): ``[comms]``."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from uavintercept.config import limits
from uavintercept.config.base import Frozen, NonNegative, Positive


class CommsOptions(Frozen):
    """Communication between the agents of a team (SPEC 12.3).

    ``range_km``: a link joins two defenders within this distance (unset: any distance);
    ``delay_s``: a message arrives this long after it is sent, rounded up to whole steps;
    ``loss``: the probability that a message is lost, drawn per message and step;
    ``attackers_range_km``: the range over which the attackers share what they know
    (``attackers.share_knowledge``, SPEC 10.1; unset: any distance). The defaults are perfect
    links: every picture is the network's track of 5(b), bit for bit.
    """

    range_km: Positive | None = None
    delay_s: NonNegative = 0.0
    loss: Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)] = 0.0
    attackers_range_km: Positive | None = None

    def delay_steps(self, dt_s: float) -> int:
        """The delay in whole steps of ``dt_s`` (s): ``limits.delay_steps``."""
        return limits.delay_steps(self.delay_s, dt_s)

    @property
    def limited(self) -> bool:
        """Whether the defenders' links are anything but perfect (each defender then keeps
        a picture of its own)."""
        return self.range_km is not None or self.delay_s > 0 or self.loss > 0
