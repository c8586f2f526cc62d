"""``hj-pursuit`` (defenders) and ``hj-evasion`` (attackers): optimal 1v1 play from a solved table.

Both read the cached solution for the scenario's kinematics (``uavintercept hj solve``) and
interpolate it at every step (``table.ValueTable.interpolate``, NumPy, the whole batch at
once). The relative state of attacker a against defender d is (x, y, psi): a's position in
d's frame and theta_a - theta_d. With g the gradient of the time to reach R inside the capture
set (V <= 0: capture can be forced; the defender hurries, the attacker delays) and of the value
V outside it, the Hamiltonian's optimal turn rates are bang-bang (``dynamics``):

    u_d = -omega_d sign(g_x y - g_y x - g_psi),    u_a = +omega_a sign(g_psi),

sent to the simulator as the desired heading theta* = theta + sign(u) * turn_step (SPEC §0
step 3 then applies the same limit).

Rules beyond the 1v1 game (documented in ``docs/optimal-play.md``):

- Defenders act only on attackers the network tracks (``view.tracked``). Until one is tracked
  they fly the search of ``voronoi-defense`` (SPEC §4). Each defender then plays its own 1v1
  against the tracked attacker of lowest value V (the one it is best placed to capture);
  an attacker outside the table's box counts after every one inside it, nearest first, and is
  chased by pure pursuit until it comes inside the box.
- Attackers act only on defenders they know (``view.known``). Each flies at the centre O of
  the protected area while every known defender's value exceeds ``margin_km``; otherwise it
  plays the optimal evasion against the known defender of lowest value (a least-restrictive
  safety filter). The default margin is two steps of the largest closing, 2 (v_d + v_a) dt.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.game.state import GameState
from uavintercept.hj import HJError
from uavintercept.hj import decide as hd
from uavintercept.hj.spec import GridSpec, Kinematics, SolveSpec
from uavintercept.hj.table import ValueTable
from uavintercept.rules.defense import engagement as ke
from uavintercept.rules.search.follow import search_batch
from uavintercept.rules.search.plan import SearchPlan, pass_radius_km
from uavintercept.rules.sensing.views import AttackerView, DefenderView

# hj_mode codes, recorded per agent and step (``decide``'s MODE_*):
# 0 idle (defenders: searching; attackers: flying at O), 1 chase (defenders only: the target is
# outside the table's box, pure pursuit), 2 outside (optimal play on V: outside the capture
# set), 3 inside (optimal play on R: inside the capture set)

Memory = dict[str, np.ndarray]  # (the protocol's, ``strategies.base``; not imported from there
# so that the registry in ``uavintercept.strategies`` can import this module)


def find_table(scenario: Scenario, strategy: str, team: str) -> ValueTable:
    """The cached solution for ``scenario``'s kinematics, or an error saying how to make it.

    Raises:
        HJError: the hj extra is missing, the kinematics differ within a team, or no
            solution is cached for them.
    """
    from uavintercept.hj import cache

    try:
        kin = Kinematics.from_scenario(scenario)
        table = cache.find(kin, prefer=SolveSpec(kin, grid=GridSpec()))
    except HJError as err:
        raise HJError(f"{team}.strategy: '{strategy}': {err}") from None
    if table is None:
        raise HJError(
            f"{team}.strategy: '{strategy}' needs an HJ solution for {kin.describe()}, and "
            f"none is cached in {cache.cache_dir()}; solve it with "
            f"`uavintercept hj solve {scenario_hint(scenario)}`"
        )
    return table


def scenario_hint(scenario: Scenario) -> str:
    """The name to pass to ``hj solve``: the preset's name, else a placeholder."""
    from uavintercept.config.scenario import preset_names

    return scenario.name if scenario.name in preset_names() else "<scenario file>"


@dataclass(frozen=True)
class HJPursuit:
    """Defenders: search, then each plays the optimal 1v1 pursuit (see the module's docstring).

    Recorded per step: ``hj_mode`` (``decide.MODE_*``), ``target`` (attacker index, -1:
    none) and ``value`` (V of the defender against its target, km; nan when none or outside
    the box). ``kernel``: play the Numba kernels (``decide``); False: the NumPy reference.
    """

    team: ClassVar[str] = "defenders"
    record: ClassVar[tuple[str, ...]] = ("hj_mode", "target", "value")
    table: ValueTable = field(repr=False, default=None)  # type: ignore[assignment]
    kernel: bool = True
    memo: dict = field(repr=False, compare=False, default_factory=dict)

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> HJPursuit:
        """The cached table for the kinematics (the search plan is laid on first use)."""
        return cls(table=find_table(scenario, "hj-pursuit", "defenders"))

    def search_plan(self, params: GameParams) -> SearchPlan:
        """``voronoi-defense``'s search plan for the scenario, laid once."""
        if "plan" not in self.memo:
            self.memo["plan"] = SearchPlan.from_scenario(params.scenario)
        return self.memo["plan"]

    def kernel_args(self) -> tuple:
        """The table as the kernels take it (``decide.kernel_args``), made once."""
        if "args" not in self.memo:
            self.memo["args"] = hd.kernel_args(self.table)
        return self.memo["args"]

    def initial_headings(self, params: GameParams, state: GameState) -> np.ndarray:
        """Each defender starts heading at its first search waypoint (as ``voronoi-defense``)."""
        delta = self.search_plan(params).waypoints[None, :, 0, :] - state.defenders.pos
        return np.arctan2(delta[..., 1], delta[..., 0])

    def init_memory(self, params: GameParams, state: GameState, rngs) -> Memory:
        """Search progress, engagement flags, the record and the first-inside time."""
        B, N = state.defenders.active.shape
        return {
            "wp_index": np.zeros((B, N), np.int64),
            "wp_direction": np.ones((B, N), np.int64),
            "engaged": np.zeros(B, np.bool_),
            "was_done": np.zeros(B, np.bool_),
            "hj_mode": np.zeros((B, N), np.int8),
            "target": np.full((B, N), -1, np.int64),
            "value": np.full((B, N), np.nan),
            "first_inside_s": np.full(B, np.nan),
        }

    def act(self, params: GameParams, view: DefenderView, memory: Memory):
        """Search headings where nothing is tracked; optimal pursuit headings elsewhere."""
        own = view.own
        engaged, resume, searching, _, _ = ke.engagement_batch(
            view.tracked, view.done, memory["engaged"], memory["was_done"]
        )
        wish = own.heading
        if searching.any():
            plan = self.search_plan(params)
            wish = search_batch(
                own.pos, own.heading, own.active, plan.waypoints, plan.counts,
                1.5 * params.defenders.speed * params.dt, pass_radius_km(params.scenario),
                searching, resume, memory["wp_index"], memory["wp_direction"],
            )  # fmt: skip
        play = engaged[:, None] & own.active
        args = (
            own.pos, own.heading, play, view.target_pos, view.target_heading, view.tracked,
            params.defenders.turn_step,
        )  # fmt: skip
        if self.kernel:
            heading, mode, target, value = hd.pursuit_batch(*self.kernel_args(), *args)
        else:
            heading, mode, target, value = hd.pursuit_numpy(self.table, *args)
        heading = np.where(play, heading, wish)
        hit = (value < -self.table.spec.grid.resolution_km).any(axis=1)  # (nan: False)
        first = memory["first_inside_s"]
        memory.update(
            engaged=engaged,
            was_done=view.done,
            hj_mode=mode,
            target=target,
            value=value,
            first_inside_s=np.where(np.isnan(first) & hit, view.time_s, first),
        )
        return heading, memory

    def episode_columns(self, memory: Memory) -> dict[str, np.ndarray]:
        """``hj_first_inside_s``: when a defender first held its target clearly inside its
        capture set (V below minus the grid's resolution; nan: never)."""
        return {"hj_first_inside_s": memory["first_inside_s"]}


@dataclass(frozen=True)
class HJEvasion:
    """Attackers: fly at O, evading optimally when a known defender comes near its capture set.

    Attributes:
        table: the solved game.
        margin_km: evade when some known defender's V is below this, km (None: two steps of
            the largest closing, 2 (v_d + v_a) dt).
        kernel: play the Numba kernels (``decide``); False: the NumPy reference (the same
            numbers, slower).

    Recorded per step: ``hj_mode`` (``decide.MODE_*``), ``threat`` (the defender evaded, -1: none),
    ``value`` (its V, km; nan when no known defender is inside the box).
    """

    team: ClassVar[str] = "attackers"
    record: ClassVar[tuple[str, ...]] = ("hj_mode", "threat", "value")
    table: ValueTable = field(repr=False, default=None)  # type: ignore[assignment]
    margin_km: float | None = None
    kernel: bool = True
    memo: dict = field(repr=False, compare=False, default_factory=dict)

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> HJEvasion:
        """The cached table for the kinematics."""
        return cls(table=find_table(scenario, "hj-evasion", "attackers"))

    def init_memory(self, params: GameParams, state: GameState, rngs) -> Memory:
        """The record and a per-episode count of evading steps."""
        B, M = state.attackers.active.shape
        return {
            "hj_mode": np.zeros((B, M), np.int8),
            "threat": np.full((B, M), -1, np.int64),
            "value": np.full((B, M), np.nan),
            "evasion_steps": np.zeros(B, np.int64),
        }

    def kernel_args(self) -> tuple:
        """The table as the kernels take it (``decide.kernel_args``), made once."""
        if "args" not in self.memo:
            self.memo["args"] = hd.kernel_args(self.table)
        return self.memo["args"]

    def margin(self, params: GameParams) -> float:
        """The filter's margin, km."""
        if self.margin_km is not None:
            return self.margin_km
        k = self.table.spec.kinematics
        return 2.0 * (k.defender_speed_km_s + k.attacker_speed_km_s) * params.dt

    def act(self, params: GameParams, view: AttackerView, memory: Memory):
        """theta* at O, or the optimal evasion of the most dangerous known defender."""
        own = view.own
        args = (
            own.pos, own.heading, own.active, view.threat_pos, view.threat_heading, view.known,
            params.center, self.margin(params), params.attackers.turn_step,
        )  # fmt: skip
        if self.kernel:
            heading, mode, threat, value = hd.evasion_batch(*self.kernel_args(), *args)
        else:
            heading, mode, threat, value = hd.evasion_numpy(self.table, *args)
        evade = threat >= 0
        memory.update(
            hj_mode=mode,
            threat=threat,
            value=value,
            evasion_steps=memory["evasion_steps"] + (evade.any(axis=1) & ~view.done),
        )
        return heading, memory

    def episode_columns(self, memory: Memory) -> dict[str, np.ndarray]:
        """``hj_evasion_steps``: steps in which some attacker evaded."""
        return {"hj_evasion_steps": memory["evasion_steps"]}
