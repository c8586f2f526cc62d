"""The table a strategy plays: found in the cache for a scenario's kinematics, or one line that
says how to get it (the extra to install, or the exact ``uavintercept hj solve`` command)."""

from __future__ import annotations

from uavintercept.config.loading import load_scenario, preset_names
from uavintercept.config.scenario import Scenario
from uavintercept.defaults import DEFAULT_SCENARIO
from uavintercept.hj import HJError
from uavintercept.hj.spec import GridSpec, Kinematics, SolveSpec
from uavintercept.hj.table import ValueTable

KINEMATIC_KEYS = (  # the scenario fields of Kinematics, for ``--set``
    ("defenders.speed_km_s", "defender_speed_km_s"),
    ("defenders.max_turn_rate_deg_s", "defender_turn_rate_deg_s"),
    ("attackers.speed_km_s", "attacker_speed_km_s"),
    ("attackers.max_turn_rate_deg_s", "attacker_turn_rate_deg_s"),
    ("capture_radius_km", "capture_radius_km"),
)


def solve_command(scenario: Scenario, spec: SolveSpec) -> str:
    """The ``uavintercept hj solve`` command line that caches the solution of ``spec`` for
    ``scenario``: the scenario's preset when its kinematics are the preset's, else the default
    preset with ``--set`` for each value that differs; then every option of the solve."""
    name = scenario.name.removeprefix("preset ")
    base = name if name in preset_names() else DEFAULT_SCENARIO
    own = Kinematics.from_scenario(load_scenario(base))
    sets = [
        f"--set {key}={float(getattr(spec.kinematics, attr))!r}"
        for key, attr in KINEMATIC_KEYS
        if getattr(spec.kinematics, attr) != getattr(own, attr)
    ]
    g = spec.grid
    return " ".join(
        [
            "uavintercept hj solve",
            base,
            *sets,
            f"--horizon {spec.horizon_s:g}",
            f"--grid {','.join(map(str, g.shape))}",
            f"--box {g.box_km:g}",
            f"--accuracy {spec.accuracy}",
        ]
    )


def find_table(scenario: Scenario, strategy: str, team: str) -> ValueTable:
    """The cached solution for ``scenario``'s kinematics (the default grid preferred, else the
    one with the most nodes), or an error saying how to make it.

    Raises:
        HJError: the hj extra is missing, the kinematics differ within a team, or no
            solution is cached for them (the message names the command that solves it).
    """
    from uavintercept.hj import cache

    where = f"{team}.strategy: '{strategy}'"
    try:
        kin = Kinematics.from_scenario(scenario)
        wanted = SolveSpec(kin, grid=GridSpec())
        table = cache.find(kin, prefer=wanted)
    except HJError as err:
        raise HJError(f"{where}: {err}") from None
    if table is None:
        raise HJError(
            f"{where} needs an HJ solution for {kin.describe()}, and none is cached in "
            f"{cache.cache_dir()}: solve it with `{solve_command(scenario, wanted)}`"
        )
    return table
