"""Attacker ``saturation``: a swarm that arrives together from its spread of bearings (SPEC 11.4).

Each attacker j aims at the point g_j of the protected area's boundary on its own start
bearing from O. With L_j its straight path from its start to g_j and v_j its speed, the
swarm's arrival time is T* = max_j (launch_j + L_j / v_j). An attacker that would arrive
earlier flies a dogleg: its desired heading is the bearing phi_j to g_j turned by +-delta,
the side alternating every ``saturation.leg_s`` seconds from its launch, with
delta = arccos(D_j / (v_j (T* - t))) (D_j = |g_j - x_j|: the zigzag of constant offset
delta is D_j / cos(delta) long, so it arrives at T*), capped at ``saturation.max_offset_deg``;
it turns straight for g_j once D_j / v_j >= T* - t - dt (no dogleg for less than a step,
[INTERP]). Threatened, it evades by SPEC §1 (its
known set, 10.1) exactly as ``vo-evasion`` does, with the dogleg's heading as its intent
(the velocity-obstacle goal is the point D_j ahead on that heading), then resumes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.config.tables import SaturationOptions
from uavintercept.libm import arctan2
from uavintercept.state import GameState
from uavintercept.strategies.base import StrategyKernel
from uavintercept.strategies.vo_evasion import (
    EvasionKernelOptions,
    EvasionMemory,
    VOEvasionAttacker,
    evade_episode,
)


class SaturationKernelOptions(NamedTuple):
    """The evasion's options and the dogleg's: ``leg_s`` (s) and ``max_offset`` (rad)."""

    evasion: EvasionKernelOptions
    leg_s: float
    max_offset: float


class SaturationMemory(NamedTuple):
    """``vo-evasion``'s memory and the swarm's plan, (B, ...) each.

    Attributes:
        evasion: the EvasionMemory (recorded: its ``case``, ``threats``, ``dplus``,
            ``dminus``, ``desired``).
        aim: (B, M, 2) km, each attacker's point g_j of the protected area's boundary.
        arrive_s: (B,) T*, s, the swarm's planned arrival.
        offset: (B, M) the dogleg's signed offset delta this step, rad (0: straight;
            recorded).
        goals: (B, M, 2) km, this step's velocity-obstacle goal points.
    """

    evasion: EvasionMemory
    aim: np.ndarray
    arrive_s: np.ndarray
    offset: np.ndarray
    goals: np.ndarray

    @property
    def case(self) -> np.ndarray:
        """(B, M) int64 the VOCase that decided (NOT_DECIDED when not evading)."""
        return self.evasion.decision.case

    @property
    def threats(self) -> np.ndarray:
        """(B, M, N) bool, the threat sets T."""
        return self.evasion.decision.threats

    @property
    def dplus(self) -> np.ndarray:
        """(B, M) combined CCW escape margin, rad (nan: none used)."""
        return self.evasion.decision.dplus

    @property
    def dminus(self) -> np.ndarray:
        """(B, M) combined CW escape margin, rad (nan: none used)."""
        return self.evasion.decision.dminus

    @property
    def desired(self) -> np.ndarray:
        """(B, M) theta*, rad."""
        return self.evasion.desired


@kernel
def decide_saturation(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: each active attacker's dogleg toward its aim point, then the
    velocity-obstacle evasion with that intent (the module docstring).

    (The strategy kernel contract: ``view`` AttackerView, ``memory`` SaturationMemory,
    ``options`` SaturationKernelOptions, ``scratch`` VOScratch, ``heading`` (B, M) out, rad.)
    """
    own = view.own
    t = view.time_s[b]
    for j in range(own.heading.shape[1]):
        memory.offset[b, j] = 0.0
        if not own.active[b, j]:
            continue
        x, y = own.pos[b, j, 0], own.pos[b, j, 1]
        ax, ay = memory.aim[b, j, 0], memory.aim[b, j, 1]
        gap = math.hypot(ax - x, ay - y)
        left = memory.arrive_s[b] - t  # T* - t
        reach = game.attackers.speed[j] * left
        delta = 0.0
        if gap > 0.0 and reach > gap + game.attackers.speed[j] * game.dt:  # a step early
            delta = min(math.acos(gap / reach), options.max_offset)
            leg = math.floor((t - game.launch_s[j]) / options.leg_s + 1e-9)
            if leg % 2 == 1:
                delta = -delta
        phi = math.atan2(ay - y, ax - x) + delta
        memory.offset[b, j] = delta
        memory.goals[b, j, 0] = x + gap * math.cos(phi)
        memory.goals[b, j, 1] = y + gap * math.sin(phi)
    evade_episode(
        b, game, view, memory.evasion, options.evasion, scratch, heading, True, memory.goals
    )


@dataclass(frozen=True)
class SaturationAttacker(VOEvasionAttacker):
    """Attackers arriving together from their spread of bearings, evading by SPEC §1
    (``[evasion]``) and flying the dogleg of ``[saturation]`` (SPEC 11.4).

    Recorded per step: ``vo-evasion``'s ``case``, ``threats``, ``dplus``, ``dminus``,
    ``desired``, and ``offset`` (the dogleg's signed offset, rad; 0 flying straight).
    Per episode: ``vo-evasion``'s columns and ``saturation_arrival_s`` (T*).
    """

    team: ClassVar[str] = "attackers"
    record: ClassVar[tuple[str, ...]] = (*VOEvasionAttacker.record, "offset")
    saturation: SaturationOptions = SaturationOptions()

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> SaturationAttacker:
        """Read ``[evasion]``, the threat radius d and ``[saturation]``."""
        return cls(
            options=scenario.evasion,
            threat_radius_km=scenario.threat_radius_km,
            saturation=scenario.saturation,
        )

    def kernel(self, game: GameParams) -> StrategyKernel:
        """:func:`decide_saturation` with ``vo-evasion``'s options and the dogleg's."""
        evasion = super().kernel(game)
        options = SaturationKernelOptions(
            evasion.options,
            float(self.saturation.leg_s),
            math.radians(self.saturation.max_offset_deg),
        )
        return StrategyKernel(decide_saturation, options, evasion.scratch)

    def init_memory(self, game: GameParams, start: GameState, rngs) -> SaturationMemory:
        """``vo-evasion``'s memory, each attacker's aim point and the swarm's arrival T*."""
        pos = start.attackers.pos  # (B, M, 2): where each attacker enters at its launch
        rel = pos - game.center
        bearing = arctan2(rel[..., 1], rel[..., 0])
        aim = game.center + game.radius * np.stack([np.cos(bearing), np.sin(bearing)], -1)
        path = np.linalg.norm(aim - pos, axis=-1)  # (B, M) L_j
        arrive = (game.launch_s + path / game.attackers.speed).max(axis=1)
        B, M = bearing.shape
        return SaturationMemory(
            super().init_memory(game, start, rngs),
            np.ascontiguousarray(aim),
            np.ascontiguousarray(arrive),
            np.zeros((B, M)),
            np.ascontiguousarray(aim.copy()),
        )

    def episode_columns(self, memory: SaturationMemory) -> dict[str, np.ndarray]:
        """``vo-evasion``'s columns and the planned arrival T*, s."""
        return {
            **super().episode_columns(memory.evasion),
            "saturation_arrival_s": memory.arrive_s,
        }
