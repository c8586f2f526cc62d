"""Attacker's velocity-obstacle evasion: the public, validated surface of SPEC §1.

:func:`vo_heading` returns the desired heading theta* (before the turn limit of §0) and the
rule that produced it; :func:`vo_explain` also returns the threat mask and the escape
margins. Both validate their inputs, then call the Numba kernel
:func:`uavintercept.rules.evasion.decide.vo_decide` (one implementation of every
equation; the simulator calls it per episode through ``rules.evasion.batch.vo_episode``).

Units: km, km/s, rad; headings counter-clockwise from +x (SPEC §0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavintercept.config.options import Choice, MultiThreat, ThreatTest
from uavintercept.rules.evasion import decide as _vo
from uavintercept.rules.evasion.cases import VOCase


@dataclass(frozen=True)
class VOExplanation:
    """Everything :func:`vo_explain` decided.

    Attributes:
        heading_rad: theta* in (-pi, pi], before the turn limit.
        case: the rule of SPEC 1.6 that produced it.
        threats: (N,) bool, the threat set T (pass it back as ``prev_threats``).
        dplus_rad: combined CCW margin Delta+ in [0, pi] (SPEC 1.5); NaN when no margin was
            used (NO_THREAT, MIDPOINT).
        dminus_rad: combined CW margin Delta- in [-pi, 0]; NaN likewise.
        side: +1 CCW, -1 CW: the side turned, or the given ``prev_side`` when none was chosen
            (pass it back as ``prev_side``).
    """

    heading_rad: float
    case: VOCase
    threats: np.ndarray
    dplus_rad: float
    dminus_rad: float
    side: int


def _scalar(name: str, value: object, *, low: float | None = None, strict: bool = False,
            allow_inf: bool = False, high: float | None = None) -> float:  # fmt: skip
    """A real number, finite unless ``allow_inf``, within the bounds; ValueError otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a real number; got {value!r}")
    x = float(value)
    if math.isnan(x) or (math.isinf(x) and not (allow_inf and x > 0)):
        allowed = "a finite number or +inf" if allow_inf else "a finite number"
        raise ValueError(f"{name} must be {allowed}; got {value!r}")
    if low is not None and (x < low or (strict and x == low)):
        raise ValueError(f"{name} must be {'>' if strict else '>='} {low}; got {value!r}")
    if high is not None and x >= high:
        raise ValueError(f"{name} must be < {high}; got {value!r}")
    return x


def _numeric(name: str, value: object) -> np.ndarray:
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numeric; got {value!r}") from None


def _array(name: str, value: object, shape: tuple[int, ...]) -> np.ndarray:
    """A finite float64 array of exactly ``shape`` (-1 = any length)."""
    arr = _numeric(name, value)
    if arr.size == 0 and len(shape) == 2:
        arr = arr.reshape(0, shape[1])
    ok = arr.ndim == len(shape) and all(s in (-1, a) for s, a in zip(shape, arr.shape, strict=True))
    if not ok:
        want = "(" + ", ".join("N" if s == -1 else str(s) for s in shape) + ")"
        raise ValueError(f"{name} must have shape {want}; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite; got {arr.tolist()!r}")
    return np.ascontiguousarray(arr)


def _flag(name: str, value: object) -> bool:
    """A strict boolean: ``True``/``False`` (or numpy's), never 0/1 or strings."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False; got {value!r}")
    return bool(value)


def _member(name: str, enum: type[Choice], value: object) -> int:
    """The kernel code of a switch: a member, or its label (``"ray"``)."""
    try:
        return int(enum.parse(value))
    except ValueError:
        choices = ", ".join(repr(k) for k in enum.configurable())
        raise ValueError(f"{name} must be one of {choices}; got {value!r}") from None


def _defender_speeds(value: object, n: int) -> np.ndarray:
    """threats_speed: a scalar or (N,) array, finite and >= 0 km/s (0 = fixed obstacle)."""
    speeds = _numeric("threats_speed", value)
    if speeds.ndim == 0:
        speeds = np.full(n, float(speeds))
    speeds = _array("threats_speed", speeds, (n,))
    if np.any(speeds < 0.0):
        raise ValueError(f"threats_speed must be >= 0 km/s; got {speeds.tolist()!r}")
    return speeds


def _prev_threats(value: object, n: int) -> np.ndarray:
    """The previous step's (N,) threat mask; ``None`` means no previous threats."""
    if value is None:
        return np.zeros(n, dtype=np.bool_)
    mask = np.asarray(value)
    if mask.shape != (n,) or not (mask.dtype == np.bool_ or np.isin(mask, (0, 1)).all()):
        raise ValueError(f"prev_threats must be a (N,) = ({n},) bool mask; got {value!r}")
    return mask.astype(np.bool_)


def vo_explain(
    *,
    attacker_xy: np.ndarray,
    attacker_heading_rad: float,
    attacker_speed: float,
    threats_xy: np.ndarray,
    threats_heading_rad: np.ndarray,
    threats_speed: float | np.ndarray,
    threat_radius: float,
    goal_xy: np.ndarray,
    multi_factor: float = 4.0,
    threat_test: ThreatTest = ThreatTest.RAY,
    multi_threat: MultiThreat = MultiThreat.FOUR_D_RULE,
    horizon_s: float = math.inf,
    clear_margin_rad: float = 0.0,
    side_switch_rad: float = 0.0,
    lookahead: bool = False,
    max_turn_step_rad: float | None = None,
    avoid_all_known: bool = False,
    prev_side: int = 0,
    prev_threats: np.ndarray | None = None,
) -> VOExplanation:
    """Desired heading of one attacker with its full explanation (SPEC 1.6, 1.7).

    Args:
        attacker_xy: (2,) attacker position, km.
        attacker_heading_rad: current heading, rad (any value; CCW from +x).
        attacker_speed: attacker speed v_a > 0, km/s.
        threats_xy: (N, 2) positions of the defenders the attacker knows (set K), km.
        threats_heading_rad: (N,) their headings, rad.
        threats_speed: scalar or (N,) their speeds >= 0, km/s (rho_i = v_i / v_a).
        threat_radius: threat-circle radius d > 0, km.
        goal_xy: (2,) goal, the centre O of the protected area, km.
        multi_factor: the "4" of the seed's 4d rule for |T| >= 3 (> 0).
        threat_test: forward cone (RAY, default) or the whole line (LINE), 1(c)-1.
        multi_threat: FOUR_D_RULE (the seed) or UNION for |T| >= 3.
        horizon_s: ignore threats whose closest approach is later than this, s (> 0;
            ``math.inf`` = no horizon, the default), SPEC 1.2.
        clear_margin_rad: H1, in [0, pi/2); 0 = off. A defender in ``prev_threats`` stays a
            threat until alpha >= gamma + margin (the attacker holds its heading meanwhile).
        side_switch_rad: H2, >= 0 (``math.inf`` allowed); 0 = off. While a defender of the
            escape set was already a threat, keep ``prev_side`` unless the other side is
            cheaper by at least this.
        lookahead: H3 (off by default): hold the heading instead of turning toward the goal
            when the heading after one turn-limited step would be a threat.
        max_turn_step_rad: omega_max * dt in (0, pi], rad; required when ``lookahead``.
        avoid_all_known: 1(c)-13 (off by default): extend the escape until the heading is safe
            from every known defender; without such a heading, the faithful rule applies.
        prev_side: side of the previous decision (+1 CCW, -1 CW, 0 none yet): ties and H2.
        prev_threats: (N,) bool threat mask of the previous step (H1, H2); default none.

    Returns:
        A :class:`VOExplanation`.

    Raises:
        ValueError: naming the argument, the value and what is allowed.
    """
    axy = _array("attacker_xy", attacker_xy, (2,))
    heading = _scalar("attacker_heading_rad", attacker_heading_rad)
    speed = _scalar("attacker_speed", attacker_speed, low=0.0, strict=True)
    def_xy = _array("threats_xy", threats_xy, (-1, 2))
    n_def = def_xy.shape[0]
    def_heading = _array("threats_heading_rad", threats_heading_rad, (n_def,))
    def_speed = _defender_speeds(threats_speed, n_def)
    radius = _scalar("threat_radius", threat_radius, low=0.0, strict=True)
    goal = _array("goal_xy", goal_xy, (2,))
    factor = _scalar("multi_factor", multi_factor, low=0.0, strict=True)
    test = _member("threat_test", ThreatTest, threat_test)
    multi = _member("multi_threat", MultiThreat, multi_threat)
    horizon = _scalar("horizon_s", horizon_s, low=0.0, strict=True, allow_inf=True)
    margin = _scalar("clear_margin_rad", clear_margin_rad, low=0.0, high=0.5 * math.pi)
    switch = _scalar("side_switch_rad", side_switch_rad, low=0.0, allow_inf=True)
    look = _flag("lookahead", lookahead)
    avoid = _flag("avoid_all_known", avoid_all_known)
    if max_turn_step_rad is None:
        if look:
            raise ValueError("max_turn_step_rad is required when lookahead=True; got None")
        step = 0.0
    else:
        step = _scalar("max_turn_step_rad", max_turn_step_rad, low=0.0, strict=True)
        if step > math.pi:
            raise ValueError(f"max_turn_step_rad must be <= pi; got {max_turn_step_rad!r}")
    if isinstance(prev_side, bool) or prev_side not in (-1, 0, 1):
        raise ValueError(f"prev_side must be -1, 0 or +1; got {prev_side!r}")
    prev = _prev_threats(prev_threats, n_def)
    threats = np.zeros(n_def, dtype=np.bool_)
    new_heading, case, dplus, dminus, side = _vo.vo_decide(
        axy[0], axy[1], heading, speed, def_xy, def_heading, def_speed,
        np.ones(n_def, dtype=np.bool_), radius, goal[0], goal[1], step, test, horizon, multi,
        factor, margin, switch, look, avoid, int(prev_side), prev, threats,
    )  # fmt: skip
    return VOExplanation(
        heading_rad=float(new_heading),
        case=VOCase(case),
        threats=threats,
        dplus_rad=float(dplus),
        dminus_rad=float(dminus),
        side=int(side),
    )


def vo_heading(
    *,
    attacker_xy: np.ndarray,
    attacker_heading_rad: float,
    attacker_speed: float,
    threats_xy: np.ndarray,
    threats_heading_rad: np.ndarray,
    threats_speed: float | np.ndarray,
    threat_radius: float,
    goal_xy: np.ndarray,
    multi_factor: float = 4.0,
    threat_test: ThreatTest = ThreatTest.RAY,
    multi_threat: MultiThreat = MultiThreat.FOUR_D_RULE,
    horizon_s: float = math.inf,
    clear_margin_rad: float = 0.0,
    side_switch_rad: float = 0.0,
    lookahead: bool = False,
    max_turn_step_rad: float | None = None,
    avoid_all_known: bool = False,
    prev_side: int = 0,
    prev_threats: np.ndarray | None = None,
) -> tuple[float, VOCase]:
    """Desired heading theta* in (-pi, pi] (rad, before the turn limit) and its rule.

    Same arguments as :func:`vo_explain`, which documents them; e.g. the SPEC 1(c)-8 case
    (defender at the origin heading +x, attacker at (20, 0) km heading 190 deg, d = 5 km)
    gives a CCW turn of +18.96 deg and ``VOCase.ONE_THREAT``.
    """
    explanation = vo_explain(
        attacker_xy=attacker_xy,
        attacker_heading_rad=attacker_heading_rad,
        attacker_speed=attacker_speed,
        threats_xy=threats_xy,
        threats_heading_rad=threats_heading_rad,
        threats_speed=threats_speed,
        threat_radius=threat_radius,
        goal_xy=goal_xy,
        multi_factor=multi_factor,
        threat_test=threat_test,
        multi_threat=multi_threat,
        horizon_s=horizon_s,
        clear_margin_rad=clear_margin_rad,
        side_switch_rad=side_switch_rad,
        lookahead=lookahead,
        max_turn_step_rad=max_turn_step_rad,
        avoid_all_known=avoid_all_known,
        prev_side=prev_side,
        prev_threats=prev_threats,
    )
    return explanation.heading_rad, explanation.case
