"""The kernels of ``voronoi-defense`` (SPEC §2-§4, 10.1, 11.3, 12.3): its options, memory and
scratch, and the per-episode decisions the fused driver plays (``strategies.voronoi_defense``
holds the strategy classes that build them).

:func:`decide` plays the roles of 10.1, :func:`decide_assigned` the assignment methods of
11.3 (two kernels, so that a driver compiles the assignment's solvers only where it plays
them); where the defenders' pictures differ (limited links, SPEC 12.3) each is planned on
every distinct picture (:func:`by_picture`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel
from uavintercept.config.options import Assignment
from uavintercept.config.params import GameParams
from uavintercept.rules.assignment.assign import (
    AssignmentMemory,
    AssignOptions,
    AssignScratch,
    assign_episode,
)
from uavintercept.rules.defense.engagement import combine_episode, engaged_episode
from uavintercept.rules.defense.roles import RoleBook, RoleOptions, RoleScratch, defense_episode
from uavintercept.rules.search.follow import SearchProgress, Waypoints, search_episode
from uavintercept.rules.voronoi.cells import Cells, CellScratch, cells_episode
from uavintercept.strategies.own_picture import (
    PictureScratch,
    group_by_picture,
    load_picture,
    picture_view,
)


class VoronoiOptions(NamedTuple):
    """The defence's constants: the search plan, the Voronoi neighbour threshold eps_len
    (km), the role map and the assignment of defenders to attackers (SPEC 11.3)."""

    plan: Waypoints
    min_edge_km: float
    roles: RoleOptions
    assign: AssignOptions


class VoronoiMemory(NamedTuple):
    """What the defence keeps between steps, (B, ...) each.

    Attributes:
        progress: the SearchProgress of every defender.
        engaged: (B,) bool, the episode defended at the previous step (a lost track sends
            the defenders back to their nearest waypoint).
        book: the RoleBook (hunters, guards).
        role: (B, N) int8 ``RoleCode`` executed (recorded).
        target: (B, N) int64 the attacker each defender acts on (-1; recorded).
        cell_area: (B, M) km^2 of each attacker's cell on the tracks (nan when untracked;
            recorded).
        area_steps, area_growth_steps: (B,) int64 steps with a cell area at both ends, and
            those in which some attacker's area grew (SPEC 2.2 under turn limits).
        assign: the AssignmentMemory of SPEC 11.3 (``defense.assignment`` other than
            ``roles``); ``matched`` (B, N): the defenders it predicts stop their attackers.
    """

    progress: SearchProgress
    engaged: np.ndarray
    book: RoleBook
    role: np.ndarray
    target: np.ndarray
    cell_area: np.ndarray
    area_steps: np.ndarray
    area_growth_steps: np.ndarray
    assign: AssignmentMemory

    @property
    def matched(self) -> np.ndarray:
        """(B, N) bool: the defender stops its attacker by the assignment's prediction (SPEC
        11.3; their sum is the matching's size with ``matching``; False with ``roles``)."""
        return self.assign.stops


class VoronoiScratch(NamedTuple):
    """One thread's scratch: the search and defence headings (B, N), the attackers' Cells
    and the cells', roles', assignment's and pictures' own scratch."""

    wish: np.ndarray
    desired: np.ndarray
    cells: Cells
    cell: CellScratch
    roles: RoleScratch
    assign: AssignScratch
    pictures: PictureScratch


def voronoi_scratch(game: GameParams, batch: int, method: int = 0) -> VoronoiScratch:
    """Scratch for a batch of ``batch`` episodes of ``game`` (assignment ``method``)."""
    N, M, K = game.defenders.count, game.attackers.count, game.region.shape[0]
    return VoronoiScratch(
        np.empty((batch, N)),
        np.empty((batch, N)),
        Cells.empty(batch, M, N, K),
        CellScratch.empty(M, N, K),
        RoleScratch.empty(N, M),
        AssignScratch.empty(N, M, method),
        PictureScratch.empty(batch, N, M),
    )


def scratch_for(method: int):
    """The scratch factory (game, batch) -> VoronoiScratch of an assignment method."""
    return lambda game, batch: voronoi_scratch(game, batch, method)


ROLES = int(Assignment.ROLES)


@kernel
def decide(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: search where no attacker is tracked, the Voronoi roles elsewhere.

    (The strategy kernel contract: ``game`` GameParams, ``view`` DefenderView, ``memory``
    VoronoiMemory, ``options`` VoronoiOptions, ``scratch`` VoronoiScratch, ``heading``
    (B, N) out, rad.) The roles of SPEC 2.6 and 10.1 (``defense.assignment = "roles"``);
    :func:`decide_assigned` plays the other methods: two kernels, so that a driver compiles
    the assignment's solvers only where it plays them. Where the defenders' pictures differ
    (limited links, SPEC 12.3) the roles are planned on each picture (:func:`by_picture`).
    """
    if not view.pictures_shared[b]:
        by_picture(b, game, view, memory, options, scratch, heading, None)
        return
    engaged = search_or_cells(b, game, view, memory, options, scratch)
    roles_and_headings(b, game, view, memory, options, scratch, heading, engaged, False)


@kernel
def by_picture(b, game, view, memory, options, scratch, heading, assignment):
    """The roles planned once per distinct picture of episode ``b`` (``own_picture``), each
    defender flying its part of the plan made on its own picture; with ``assignment`` (the
    AssignOptions of SPEC 11.3; None: the roles, and the assignment's solvers are not
    compiled in) each picture's plan assigns the defenders to the attackers it holds.

    The team's memory is shared by the plans, in the order of their lowest-numbered
    defender ([INTERP] the role book of 10.1, the search progress, the assignment's memory of
    11.3): each plan starts from the previous step's engagement; the episode is engaged when
    some plan is; a step counts once in the cell-area record (the areas recorded are the
    last plan's).
    """
    ps = scratch.pictures
    pv = picture_view(view, ps)
    was, steps, grew = memory.engaged[b], memory.area_steps[b], memory.area_growth_steps[b]
    engaged_any, counted, grown = False, False, False
    group_by_picture(b, view, ps.leader)
    for i in range(ps.leader.shape[1]):
        if ps.leader[b, i] == i:
            group_begin(b, i, view, memory, ps, was)
            engaged = search_or_cells(b, game, pv, memory, options, scratch)
            grouped = False
            if assignment is not None:
                assigned(b, game, pv, memory, options, scratch)
                grouped = assignment.method != ROLES and pv.tracked.shape[1] > 1
            roles_and_headings(b, game, pv, memory, options, scratch, ps.heading_out, engaged,
                               grouped)  # fmt: skip
            c, g = group_end(b, i, memory, ps, heading)
            engaged_any, counted, grown = engaged_any or engaged, counted or c, grown or g
    pictures_end(b, memory, ps, engaged_any, steps + counted, grew + grown)


@kernel
def group_begin(b, i, view, memory, ps, was) -> None:
    """Before the plan of defender ``i``'s picture: the picture loaded, the previous step's
    engagement, the cell-area counters at zero."""
    load_picture(b, i, view, ps)
    memory.engaged[b] = was
    memory.area_steps[b], memory.area_growth_steps[b] = 0, 0


@kernel
def group_end(b, i, memory, ps, heading):
    """After the plan of defender ``i``'s picture: each defender holding that picture takes
    its heading, role and target from it; returns whether it counted and grew a cell area."""
    for k in range(i, ps.leader.shape[1]):
        if ps.leader[b, k] == i:
            heading[b, k] = ps.heading_out[b, k]
            ps.role[b, k] = memory.role[b, k]
            ps.target[b, k] = memory.target[b, k]
    return memory.area_steps[b] > 0, memory.area_growth_steps[b] > 0


@kernel
def pictures_end(b, memory, ps, engaged, area_steps, area_growth_steps) -> None:
    """After every plan: each defender's own role and target, the team's engagement and
    cell-area counters."""
    for k in range(ps.leader.shape[1]):
        memory.role[b, k] = ps.role[b, k]
        memory.target[b, k] = ps.target[b, k]
    memory.engaged[b] = engaged
    memory.area_steps[b] = area_steps
    memory.area_growth_steps[b] = area_growth_steps


@kernel
def decide_assigned(b, game, view, memory, options, scratch, heading):
    """:func:`decide` with ``defense.assignment`` (SPEC 11.3): each attacker's roles played
    by the defenders assigned to it (with one attacker, the roles of 10.1); planned on each
    picture where they differ (:func:`by_picture`)."""
    if not view.pictures_shared[b]:
        by_picture(b, game, view, memory, options, scratch, heading, options.assign)
        return
    engaged = search_or_cells(b, game, view, memory, options, scratch)
    assigned(b, game, view, memory, options, scratch)
    grouped = options.assign.method != ROLES and view.tracked.shape[1] > 1
    roles_and_headings(b, game, view, memory, options, scratch, heading, engaged, grouped)


@kernel
def assigned(b, game, view, memory, options, scratch) -> None:
    """The assignment of SPEC 11.3 on the view's tracks (none with the roles)."""
    if options.assign.method != ROLES:
        assign_episode(
            b, view.time_s[b], view.own, view.tracked, view.target_pos, view.target_heading,
            game.defenders, game.attackers.speed, game.center, game.radius, game.dt,
            options.assign, memory.assign, scratch.assign,
        )  # fmt: skip


@kernel
def search_or_cells(b, game, view, memory, options, scratch) -> bool:
    """The search's headings where no attacker is tracked, else the attackers' cells; returns
    whether the episode defends."""
    own = view.own
    wish, cells = scratch.wish, scratch.cells
    engaged = engaged_episode(b, view.tracked)
    for i in range(own.heading.shape[1]):
        wish[b, i] = own.heading[b, i]
    if not engaged:  # returning to the search after a lost track: the nearest waypoint first
        search_episode(b, own, options.plan, memory.engaged[b], memory.progress, wish)
    else:
        cells_episode(
            b, view.target_pos, view.tracked, own, game.region, game.center,
            options.min_edge_km, cells, scratch.cell,
        )  # fmt: skip
    return engaged


@kernel
def roles_and_headings(b, game, view, memory, options, scratch, heading, engaged, grouped):
    """The roles' desired headings (``grouped``: by the assignment), merged with the search's."""
    desired, cells = scratch.desired, scratch.cells
    defense_episode(
        b, view, cells, game.center, game.radius, options.roles, memory.book, scratch.roles,
        desired, memory.role, memory.target, grouped, memory.assign.target, memory.assign.rank,
    )  # fmt: skip
    combine_episode(
        b, engaged, view.tracked, desired, scratch.wish, cells.area, memory.cell_area,
        memory.area_steps, memory.area_growth_steps, heading, memory.cell_area,
    )  # fmt: skip
    memory.engaged[b] = engaged
