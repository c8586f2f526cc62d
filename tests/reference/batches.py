"""Batch loops over single rules, for tests only (the drivers call the per-episode rules
inside their own loops): one team's fan test, one team's move."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from uavintercept.config.params import GameParams, TeamParams
from uavintercept.rules.evasion.batch import VODecision, VOOptions, VOScratch, vo_episode
from uavintercept.rules.motion import move_episode
from uavintercept.rules.sensing.fan import fan_detect_episode
from uavintercept.state import AttackerView, TeamState


def sensor(range_km, half_angle) -> TeamParams:
    """TeamParams of a team of fans (only the sensor fields matter to the fan test)."""
    half = np.asarray(half_angle, np.float64)
    cos_half = np.where(half < math.pi, np.cos(half), np.nan)
    nan = np.full(half.shape, np.nan)
    one = np.ones(half.shape)
    return TeamParams(nan, nan, np.asarray(range_km, np.float64), half, cos_half, one, one,
                      np.zeros(half.shape))  # fmt: skip


_NO_GOALS = np.zeros((1, 1, 2))


@njit(cache=True)
def _fan_loop(observers, params, memo, targets, skip, seen):
    for b in range(seen.shape[0]):
        if not skip[b]:
            fan_detect_episode(b, observers, params, memo, targets, seen)


def fan_detect_batch(obs_pos, obs_heading, obs_active, range_km, half_angle, tgt_pos, tgt_active,
                     skip, memo=None):  # fmt: skip
    """(B, P, Q) bool: observer p of episode b sees target q (no memo: the atan2 test)."""
    B, P = np.shape(obs_heading)
    Q = np.shape(tgt_pos)[1]
    observers = TeamState(np.asarray(obs_pos, float), np.asarray(obs_heading, float),
                          np.asarray(obs_active, bool))  # fmt: skip
    targets = TeamState(np.asarray(tgt_pos, float), np.zeros((B, Q)), np.asarray(tgt_active, bool))
    memo = np.full((B, P, 3), np.nan) if memo is None else memo
    seen = np.zeros((B, P, Q), np.bool_)
    _fan_loop(observers, sensor(range_km, half_angle), memo, targets, np.asarray(skip), seen)
    return seen


@njit(cache=True)
def _move_loop(game, team, params, desired, moved, memo, skip):
    for b in range(desired.shape[0]):
        if not skip[b]:
            move_episode(b, game, team, params, desired, moved, memo)


def move_team(game: GameParams, team: TeamState, params: TeamParams, desired, skip):
    """One team's move (SPEC §0 steps 3-4) for every episode not skipped: a new TeamState."""
    moved = TeamState(team.pos.copy(), team.heading.copy(), team.active)
    memo = np.full((*team.heading.shape, 3), np.nan)
    _move_loop(game, team, params, np.ascontiguousarray(desired, float), moved, memo, skip)
    return moved


def minimal_game(region, *, dt: float = 1.0, boundary: int = 0, center=(0.0, 0.0),
                 radius: float = 1.0) -> GameParams:  # fmt: skip
    """GameParams with the fields a single rule reads; the rest are placeholders (no team)."""
    none = TeamParams(*(np.zeros(0) for _ in range(8)))
    return GameParams(
        region=np.ascontiguousarray(region, np.float64),
        center=np.asarray(center, np.float64),
        radius=float(radius),
        dt=float(dt),
        steps=1,
        t_max=float(dt),
        time_tol=1e-9,
        capture_radius=1.0,
        threat_radius=5.0,
        on_breach=1,
        boundary=int(boundary),
        defender_tracks=0,
        coast_s=0.0,
        attacker_memory=0,
        launch_s=np.zeros(0),
        velocity=0,
        share_knowledge=True,
        track_filter=0,
        process_noise=1e-4,
        comms_limited=False,
        comms_range=np.inf,
        comms_delay=0,
        comms_loss=0.0,
        attackers_comms_range=np.inf,
        defenders=none,
        attackers=none,
    )


def move_batch(pos, heading, active, desired, speed, turn_step, dt, region, boundary, skip):
    """One team's move as the old batch kernel took it: new positions and headings."""
    game = minimal_game(region, dt=dt, boundary=boundary)
    n = np.shape(heading)[1]
    params = TeamParams(np.asarray(speed, float), np.asarray(turn_step, float), np.zeros(n),
                        np.zeros(n), np.zeros(n), np.ones(n), np.ones(n), np.zeros(n))  # fmt: skip
    team = TeamState(np.asarray(pos, float), np.asarray(heading, float), np.asarray(active, bool))
    moved = move_team(game, team, params, desired, np.asarray(skip, bool))
    return moved.pos, moved.heading


@njit(cache=True)
def _vo_loop(game, view, opt, prev_side, prev_threats, scratch, out, skip):
    for b in range(skip.shape[0]):
        if not skip[b]:
            vo_episode(b, game, view, opt, prev_side, prev_threats, scratch, out, False, _NO_GOALS)


def vo_decide_batch(att_pos, att_heading, att_speed, att_active, def_pos, def_heading, def_speed,
                    known, goal_xy, threat_radius, max_turn_step_rad, threat_test, horizon_s,
                    multi_mode, multi_factor, clear_margin_rad, side_switch_rad, lookahead,
                    avoid_all_known, prev_side, prev_threats, skip):  # fmt: skip
    """``rules.evasion.batch.vo_episode`` for every episode not skipped, as the old batch
    kernel took its arguments: (heading, case, threats, dplus, dminus, side)."""
    B, M = np.shape(att_heading)
    N = len(def_speed)
    zeros = np.zeros(0)
    attackers = TeamParams(np.asarray(att_speed, float), np.asarray(max_turn_step_rad, float),
                           zeros, zeros, zeros, zeros, zeros, zeros)  # fmt: skip
    defenders = TeamParams(np.asarray(def_speed, float), *([zeros] * 7))
    game = minimal_game(np.zeros((3, 2)), center=goal_xy)._replace(
        attackers=attackers, defenders=defenders
    )
    own = TeamState(np.asarray(att_pos, float), np.asarray(att_heading, float),
                    np.asarray(att_active, bool))  # fmt: skip
    view = AttackerView(
        own, np.full((B, M, 3), np.nan), np.zeros(B), np.asarray(skip, bool),
        np.asarray(known, bool), np.asarray(def_pos, float), np.asarray(def_heading, float),
        np.full((B, M, N, 3), np.nan), np.zeros((B, M, N), bool),
    )  # fmt: skip
    opt = VOOptions(float(threat_radius), int(threat_test), float(horizon_s), int(multi_mode),
                    float(multi_factor), float(clear_margin_rad), float(side_switch_rad),
                    bool(lookahead), bool(avoid_all_known))  # fmt: skip
    out = VODecision(
        own.heading.copy(), np.full((B, M), -1, np.int64), np.zeros((B, M, N), bool),
        np.full((B, M), np.nan), np.full((B, M), np.nan), np.asarray(prev_side).copy(),
    )  # fmt: skip
    _vo_loop(game, view, opt, np.asarray(prev_side), np.asarray(prev_threats, bool),
             VOScratch.empty(N), out, np.asarray(skip, bool))  # fmt: skip
    return tuple(out)
