"""The velocity-obstacle decision of one episode's attackers (SPEC §1.6), and the threat
counters of protocol P1 (SPEC 6(c)-3): the per-episode entry of the evasion rules."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel
from uavintercept.config.params import GameParams
from uavintercept.rules.evasion.decide import NOT_DECIDED, _decide
from uavintercept.rules.evasion.fallback import WORK_ROWS
from uavintercept.rules.evasion.vo_geometry import TABLE_COLS
from uavintercept.state import AttackerView


class VOOptions(NamedTuple):
    """The ``[evasion]`` options as the kernels take them (SPEC §0.5, 1(c)).

    Attributes:
        threat_radius_km: d, km.
        threat_test: ``ThreatTest`` code.
        horizon_s: closest-approach horizon tau_max, s (inf: none).
        multi_mode: ``MultiThreat`` code; multi_factor: the "4d" rule's factor.
        clear_margin_rad: H1, rad (0: off); side_switch_rad: H2, rad (0: off).
        lookahead: H3; avoid_all_known: 1(c)-13.
    """

    threat_radius_km: float
    threat_test: int
    horizon_s: float
    multi_mode: int
    multi_factor: float
    clear_margin_rad: float
    side_switch_rad: float
    lookahead: bool
    avoid_all_known: bool


class VOScratch(NamedTuple):
    """Scratch of :func:`vo_episode` (the attackers are decided one after the other):
    ``table`` (N, TABLE_COLS), ``work`` (``fallback.work_array``), ``flags`` (N,) bool."""

    table: np.ndarray
    work: np.ndarray
    flags: np.ndarray

    @classmethod
    def empty(cls, N: int) -> VOScratch:
        """Scratch for N defenders (``work`` is ``fallback.work_array(N)``'s array, made here
        without compiling it: a scenario's loading calls this before any kernel)."""
        work = np.empty((WORK_ROWS, max(N, 2)))
        return cls(np.empty((N, TABLE_COLS)), work, np.empty(N, np.bool_))


class VODecision(NamedTuple):
    """What :func:`vo_episode` decides for each attacker, (B, M, ...) each.

    Attributes:
        heading: (B, M) theta*, rad.
        case: (B, M) int64 ``VOCase`` (NOT_DECIDED for an inactive attacker).
        threats: (B, M, N) bool, the threat sets T.
        dplus, dminus: (B, M) the combined escape margins, rad (nan: none used).
        side: (B, M) int64 the side turned (+1 CCW, -1 CW), or the previous one.
    """

    heading: np.ndarray
    case: np.ndarray
    threats: np.ndarray
    dplus: np.ndarray
    dminus: np.ndarray
    side: np.ndarray


@kernel
def vo_episode(
    b: int,
    game: GameParams,
    view: AttackerView,
    opt: VOOptions,
    prev_side: np.ndarray,
    prev_threats: np.ndarray,
    scratch: VOScratch,
    out: VODecision,
    use_goals: bool,
    goals: np.ndarray,
) -> None:
    """The velocity-obstacle decision of each active attacker of episode ``b`` (SPEC 1.6),
    written into row ``b`` of ``out`` (reset first).

    Args:
        b: the episode's row.
        game: the compiled scenario (the attackers' and defenders' speeds, O as the goal,
            the attackers' turn steps for H3).
        view: the attackers' view (their known sets and estimates).
        opt: VOOptions.
        prev_side: (B, M) int64, the side of the previous decision (0: none yet).
        prev_threats: (B, M, N) bool, the previous threat sets (must not be
            ``out.threats``).
        scratch: VOScratch.
        out: VODecision, written at row ``b``.
        use_goals: each attacker heads for its own point of ``goals`` (B, M, 2) km (the
            ``saturation`` strategy, SPEC 11.4) instead of O.
    """
    own = view.own
    for j in range(own.heading.shape[1]):
        out.heading[b, j] = own.heading[b, j]
        out.case[b, j] = NOT_DECIDED
        out.dplus[b, j] = np.nan
        out.dminus[b, j] = np.nan
        out.side[b, j] = prev_side[b, j]
        for i in range(game.defenders.speed.shape[0]):
            out.threats[b, j, i] = False
        if not own.active[b, j]:
            continue
        gx, gy = game.center[0], game.center[1]
        if use_goals:
            gx, gy = goals[b, j, 0], goals[b, j, 1]
        h, c, dp, dm, s = _decide(
            scratch.table, scratch.work, scratch.flags, own.pos[b, j, 0], own.pos[b, j, 1],
            own.heading[b, j], game.attackers.speed[j], view.threat_pos[b, j],
            view.threat_heading[b, j], game.defenders.speed, view.known[b, j],
            opt.threat_radius_km, gx, gy, game.attackers.turn_step[j],
            opt.threat_test, opt.horizon_s, opt.multi_mode, opt.multi_factor,
            opt.clear_margin_rad, opt.side_switch_rad, opt.lookahead, opt.avoid_all_known,
            prev_side[b, j], prev_threats[b, j], out.threats[b, j], view.heading_memo[b, j],
            view.threat_memo[b, j],
        )  # fmt: skip
        out.heading[b, j] = h
        out.case[b, j] = c
        out.dplus[b, j] = dp
        out.dminus[b, j] = dm
        out.side[b, j] = s


@kernel
def count_threats_episode(
    b: int,
    threats: np.ndarray,
    time_s: float,
    steps_1: np.ndarray,
    steps_2: np.ndarray,
    steps_3: np.ndarray,
    first_evasion_s: np.ndarray,
) -> None:
    """Episode ``b``'s threat counters (SPEC 6(c)-3), updated in place.

    Args:
        b: the episode's row.
        threats: (B, M, N) bool, this step's threat sets T.
        time_s: the episode's time, s.
        steps_1, steps_2, steps_3: (B,) int64, steps in which some attacker had at least
            1, 2 and 3 threats.
        first_evasion_s: (B,) first time some attacker had a threat (nan: not yet).
    """
    M, N = threats.shape[1], threats.shape[2]
    most = 0
    for j in range(M):
        n = 0
        for i in range(N):
            n += threats[b, j, i]
        most = max(most, n)
    steps_1[b] += most >= 1
    steps_2[b] += most >= 2
    steps_3[b] += most >= 3
    if math.isnan(first_evasion_s[b]) and most >= 1:
        first_evasion_s[b] = time_s
