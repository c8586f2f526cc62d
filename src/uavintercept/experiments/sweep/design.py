"""Design expansion: a sweep file's cells, each a validated scenario with a seed of its own.

A cell is one point of the design: a value for every axis key. Its scenario is the base
scenario with ``sweep.set`` and then the cell's values applied by ``Scenario.replace``; the
attacker-start keys (``attacker_start.x_km`` and ``.y_km``, or ``.bearing_deg`` and
``.distance_km`` from the protected area's centre O, degrees counter-clockwise from +x)
become ``attackers.start_km``. Every cell, in every arm of a paired design, is built and
validated before anything runs; the first invalid one is refused with its index, its values
and the field.

Seeds (``cell_seed``): a cell's seed is the first 8 bytes of
``sha256("uavintercept-sweep:<sweep seed>:<cell values as canonical JSON>")`` read as a
big-endian integer and shifted right by one bit (63 bits). It depends on the sweep's seed and
the cell's values only, not on the cell's place in the design, so the same cell in another
sweep with the same seed plays the same episodes. Episode k of the cell draws from
``SeedSequence([cell_seed, k])`` (``simulate``), in both arms of a paired design (common
random numbers, SPEC 6(c)-2).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uavintercept.config.loading import load_scenario
from uavintercept.config.reading import flatten
from uavintercept.config.scenario import Scenario, ScenarioError
from uavintercept.experiments.sweep.model import START_KEYS, Sweep, SweepError
from uavintercept.experiments.sweep.size import check_size

UNPAIRED_ARM = "run"


@dataclass(frozen=True)
class Axis:
    """One swept key as the outputs see it: where it came from, its scale and grid values."""

    key: str
    kind: str  # "grid" or "sample"
    scale: str  # "linear" or "log"
    values: tuple | None  # a grid axis's values in order; None for a sampled key
    group: str  # the zip label of a zipped grid axis, else the key (one dimension per group)


@dataclass(frozen=True)
class Cell:
    """One point of the design: its axis values, its seed, and its scenario in each arm."""

    index: int
    values: dict[str, Any]
    seed: int
    arms: tuple[tuple[str, Scenario], ...]

    def describe(self) -> str:
        """``cell 3 (capture_radius_km = 2.0, ...)``."""
        inner = ", ".join(f"{k} = {v!r}" for k, v in self.values.items())
        return f"cell {self.index} ({inner})"


@dataclass(frozen=True)
class Design:
    """An expanded sweep: the file's table, the base scenario, the axes and the cells."""

    sweep: Sweep
    base: Scenario
    axes: tuple[Axis, ...]
    cells: tuple[Cell, ...]
    arms: tuple[str, ...]

    @property
    def is_map(self) -> bool:
        """Whether the cells sweep the attackers' start (an outcome map)."""
        return any(a.key in START_KEYS for a in self.axes)


def cell_seed(sweep_seed: int, values: dict[str, Any]) -> int:
    """The cell's seed from the sweep's seed and the cell's values (see the module notes)."""
    canonical = json.dumps(values, sort_keys=True, separators=(",", ":"))
    digest = hashlib.sha256(f"uavintercept-sweep:{sweep_seed}:{canonical}".encode()).digest()
    return int.from_bytes(digest[:8], "big") >> 1


def check_key(fields: dict, key: str, where: str) -> None:
    """Raise SweepError unless ``key`` names a field of the scenario (``fields``: its dump)."""
    node, parts = fields, key.split(".")
    for depth, part in enumerate(parts):
        if not isinstance(node, dict) or part not in node:
            parent = ".".join(parts[:depth]) or "the scenario"
            raise SweepError(
                f"{where}: '{key}' is not a scenario key (no '{part}' in {parent}; see "
                "`uavintercept scenario show`)"
            )
        node = node[part]


def grid_points(sweep: Sweep) -> list[dict[str, Any]]:
    """The grid's points in order, the first axis (or zipped group) varying slowest."""
    groups: list[list] = []
    seen: dict[str, int] = {}
    for axis in sweep.axis:
        if axis.zip is not None and axis.zip in seen:
            groups[seen[axis.zip]].append(axis)
            continue
        if axis.zip is not None:
            seen[axis.zip] = len(groups)
        groups.append([axis])
    columns = [
        list(zip(*[[(a.key, v) for v in a.points()] for a in g], strict=True)) for g in groups
    ]
    return [dict(itertools.chain(*combo)) for combo in itertools.product(*columns)]


def sample_points(sweep: Sweep) -> list[dict[str, Any]]:
    """The sample's points in order (one dict per point), or ``[{}]`` without a sample."""
    if sweep.sample is None:
        return [{}]
    unit = sweep.sample.unit_points()
    columns = [a.values(unit[:, j]) for j, a in enumerate(sweep.sample.axis)]
    keys = [a.key for a in sweep.sample.axis]
    return [dict(zip(keys, row, strict=True)) for row in zip(*columns, strict=True)]


def axes_of(sweep: Sweep) -> tuple[Axis, ...]:
    """The swept keys, grid axes first, then the sampled ones."""
    grid = [
        Axis(a.key, "grid", a.scale, tuple(a.points()), f"zip:{a.zip}" if a.zip else a.key)
        for a in sweep.axis
    ]
    sampled = [
        Axis(a.key, "sample", a.scale, None, a.key)
        for a in (sweep.sample.axis if sweep.sample else [])
    ]
    return tuple(grid + sampled)


def changes_of(values: dict[str, Any], base: Scenario) -> dict[str, Any]:
    """The cell's scenario changes: its values, the attacker-start keys made ``start_km``."""
    changes = {k: v for k, v in values.items() if k not in START_KEYS}
    if "attacker_start.x_km" in values:
        x, y = values["attacker_start.x_km"], values["attacker_start.y_km"]
        changes["attackers.start_km"] = [[float(x), float(y)]]
    elif "attacker_start.bearing_deg" in values:
        beta = math.radians(values["attacker_start.bearing_deg"])
        r = values["attacker_start.distance_km"]
        cx, cy = base.protected_area.center_km
        changes["attackers.start_km"] = [[cx + r * math.cos(beta), cy + r * math.sin(beta)]]
    return changes


def resolve_base(name: str, sweep_file: Path | None) -> Scenario:
    """The base scenario: a path relative to the sweep file's folder if one is there, else a
    preset name or a path as ``load_scenario`` takes it."""
    if sweep_file is not None and not Path(name).is_absolute():
        beside = Path(sweep_file).parent / name
        if beside.is_file():
            return load_scenario(beside)
    return load_scenario(name)


def expand(sweep: Sweep, base: Scenario, source: str) -> Design:
    """Every cell of the sweep, validated in every arm.

    Raises:
        SweepError: more cells, tasks or episodes than the limits (``size``), a key that is
            not a scenario field, or the first cell whose scenario is invalid (its index,
            values and the field), before anything has run.
    """
    from uavintercept.experiments.paired import DESIGN_ATTACKERS, DESIGNS

    check_size(sweep, source)  # (before a single point is made)
    fields = base.model_dump(mode="python")
    fixed = flatten(sweep.set)
    for key in fixed:
        check_key(fields, key, f"{source}: sweep.set")
    for axis in axes_of(sweep):
        if axis.key not in START_KEYS:
            check_key(fields, axis.key, f"{source}: sweep axis")
        if axis.key in fixed:
            raise SweepError(f"{source}: '{axis.key}' is both in sweep.set and swept")
    arms = DESIGNS[sweep.paired] if sweep.paired else ()
    try:
        common = base.replace(**fixed)
    except ScenarioError as err:
        raise SweepError(f"{source}: sweep.set: {_field_part(err, base)}") from None
    if sweep.paired and common.attackers.strategy not in DESIGN_ATTACKERS[sweep.paired]:
        raise SweepError(
            f"{source}: sweep.paired = {sweep.paired!r}: the attacker strategy "
            f"'{common.attackers.strategy}' ignores the design's switch; use "
            + " or ".join(DESIGN_ATTACKERS[sweep.paired])
        )
    cells = []
    points = [g | s for g in grid_points(sweep) for s in sample_points(sweep)]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for index, values in enumerate(points):
            cells.append(_cell(index, values, sweep.seed, common, arms, source))
    _report(caught, len(cells))
    _check_strategies(cells, source)
    names = tuple(a.name for a in arms) or (UNPAIRED_ARM,)
    return Design(sweep, base, axes_of(sweep), tuple(cells), names)


def _cell(index, values, seed, common: Scenario, arms, source) -> Cell:
    try:
        scenario = common.replace(**changes_of(values, common))
        made = [(a.name, scenario.replace(**a.changes)) for a in arms] or [(UNPAIRED_ARM, scenario)]
    except ScenarioError as err:
        cell = Cell(index, values, 0, ())
        raise SweepError(f"{source}: {cell.describe()}: {_field_part(err, common)}") from None
    return Cell(index, values, cell_seed(seed, values), tuple(made))


def _field_part(err: ScenarioError, scenario: Scenario) -> str:
    """A ``replace`` error without its leading scenario name."""
    return str(err).removeprefix(f"{scenario.name}: ")


def _report(caught: list, cells: int) -> None:
    """Each distinct warning of the cells' validation once, with how many cells gave it."""
    counts: dict[str, int] = {}
    for w in caught:
        counts[str(w.message)] = counts.get(str(w.message), 0) + 1
    for message, n in counts.items():
        warnings.warn(f"{message} ({n} of {cells} cell-arms)", UserWarning, stacklevel=3)


def _check_strategies(cells: list[Cell], source: str) -> None:
    """Build each distinct pair of strategy names once (a bad name or setting fails here)."""
    from uavintercept.strategies import build_strategy

    seen = set()
    for cell in cells:
        for _, sc in cell.arms:
            pair = (sc.defenders.strategy, sc.attackers.strategy)
            if pair not in seen:
                seen.add(pair)
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        build_strategy(sc.defenders.strategy, "defenders", sc)
                        build_strategy(sc.attackers.strategy, "attackers", sc)
                except ScenarioError as err:
                    raise SweepError(f"{source}: {cell.describe()}: {err}") from None
