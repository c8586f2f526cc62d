"""Initial states: fixed starts, or the stratified, jittered bearing sampler of protocol P1.

Every episode k draws from its own generator ``default_rng(SeedSequence([seed, k]))``, so an
episode's start does not depend on the batch size, the chunking or the number of workers.
The start's draws are computed for the whole batch at once (``seeding``); the
generators themselves are made only for a strategy that draws more (``EpisodeRngs``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from uavintercept.config.options import Spread
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.game.seeding import first_uniforms, stream_keys
from uavintercept.libm import arctan2
from uavintercept.rules.launch import launched_at_start
from uavintercept.rules.search.partition import chord_anchors
from uavintercept.state import GameState, Outcome, TeamState


def episode_rng(seed: int, k: int) -> np.random.Generator:
    """Episode k's generator, ``default_rng(SeedSequence([seed, k]))``."""
    return np.random.default_rng(np.random.SeedSequence([seed, int(k)]))


SENSING_STREAM = 1  # episode k's sensing stream: SeedSequence([seed, k, 1]) (SPEC 12.1)


class EpisodeRngs(Sequence):
    """Each episode's generator, made on first use, past the ``drawn`` doubles that the
    initial state took from it: the same stream as one generator used throughout.

    Its ``sense_keys`` are the episodes' sensing streams: (B,) uint64, the first word of
    ``SeedSequence([seed, k, 1])``, which keys the counter-based draws of detection and
    measurement (``rules.sensing.draws``), apart from the start draws."""

    def __init__(self, seed: int, episodes: np.ndarray, drawn: int) -> None:
        self.seed, self.episodes, self.drawn = seed, episodes, drawn
        self._made: dict[int, np.random.Generator] = {}

    @property
    def sense_keys(self) -> np.ndarray:
        """(B,) uint64: each episode's sensing stream key."""
        return stream_keys(self.seed, np.asarray(self.episodes), SENSING_STREAM)

    def __len__(self) -> int:
        return len(self.episodes)

    def __getitem__(self, b):
        if isinstance(b, slice):
            return [self[i] for i in range(*b.indices(len(self)))]
        b = range(len(self))[b]  # (an IndexError for a bad b, as a list gives)
        if b not in self._made:
            rng = episode_rng(self.seed, self.episodes[b])
            if self.drawn:
                rng.random(self.drawn)
            self._made[b] = rng
        return self._made[b]


def attacker_bearings(scenario: Scenario, episodes: np.ndarray, total: int, u: np.ndarray):
    """Start bearings (B, M), rad, on the approach arc [lo, hi].

    ``attackers.spread = "independent"``: attacker 0 stratified and jittered (SPEC 6(c)-1),
    beta_k = lo + (hi - lo)(k + U_k)/total; further attackers uniform on [lo, hi].
    ``"even"`` (SPEC 11.1): the M bearings evenly spaced, lo + (hi - lo)(j + 1/2)/M, all
    turned by one jitter per episode and wrapped into the arc: the fraction of attacker j is
    (j + 1/2)/M + s - 1/2 modulo 1, with s = (k + U_k)/total the stratified draw of attacker
    0 (so one attacker starts exactly where ``independent`` starts it) [INTERP].

    ``u``: (B, M) each episode's first M uniform draws."""
    lo, hi = np.radians(scenario.attackers.approach_bearing_deg)
    if scenario.attackers.spread == Spread.EVEN:
        M = u.shape[1]
        first = (episodes + u[:, 0]) / total
        frac = np.mod((np.arange(M) + 0.5) / M + first[:, None] - 0.5, 1.0)
        return lo + (hi - lo) * frac
    beta = lo + (hi - lo) * u
    beta[:, 0] = lo + (hi - lo) * (episodes + u[:, 0]) / total
    return beta


def initial_state(
    s: Scenario, game: GameParams, episodes: np.ndarray, total: int, seed: int
) -> tuple[GameState, EpisodeRngs]:
    """The state at t = 0 for the given episode indices, and each episode's generator.

    Args:
        s: the scenario.
        game: the same scenario compiled.
        episodes: (B,) episode indices k.
        total: the number of episodes of the whole run (for the stratification).
        seed: the run's seed.
    """
    B = len(episodes)
    M = s.attackers.count
    drawn = 0
    if s.attackers.start_km is not None:
        a_pos = np.broadcast_to(np.asarray(s.attackers.start_km, float), (B, M, 2))
    else:
        drawn = M
        u = first_uniforms(seed, episodes, M)
        beta = attacker_bearings(s, episodes, total, u)
        r0 = s.attackers.start_radius_km
        a_pos = game.center + r0 * np.stack([np.cos(beta), np.sin(beta)], axis=-1)
    a_pos = np.ascontiguousarray(a_pos, dtype=np.float64)
    d_start = s.defenders.start_km
    if d_start is not None:
        d_xy = np.asarray(d_start, float)
    else:  # SPEC 4.2: evenly spaced on the protected area's chord
        lo, hi = s.attackers.approach_bearing_deg
        d_xy = chord_anchors(game.center, game.radius, lo, hi, s.defenders.count)
    d_pos = np.ascontiguousarray(np.broadcast_to(d_xy, (B, s.defenders.count, 2)), np.float64)
    a_heading = _headings(s.attackers.start_heading_deg, a_pos, game.center, toward=True)
    d_heading = _headings(s.defenders.start_heading_deg, d_pos, game.center, toward=False)
    state = GameState(
        defenders=TeamState(d_pos, d_heading, np.ones(d_pos.shape[:2], np.bool_)),
        attackers=TeamState(a_pos, a_heading, _in_play(game, B)),
        time_s=np.zeros(B),
        done=np.zeros(B, np.bool_),
        outcome=np.full(B, Outcome.RUNNING, np.int8),
    )
    return state, EpisodeRngs(seed, episodes, drawn)


def _in_play(game: GameParams, B: int) -> np.ndarray:
    """(B, M) bool: the attackers in play at t = 0 (the others wait for their launch)."""
    at_start = launched_at_start(game.launch_s, game.time_tol)
    return np.ascontiguousarray(np.broadcast_to(at_start, (B, len(at_start))))


def _headings(given_deg, pos: np.ndarray, center: np.ndarray, toward: bool) -> np.ndarray:
    """Configured headings, else toward O (attackers, SPEC 6(b)) or away from O (defenders)."""
    if given_deg is not None:
        h = np.radians(np.asarray(given_deg, float))
        h = arctan2(np.sin(h), np.cos(h))  # into (-pi, pi]
        return np.ascontiguousarray(np.broadcast_to(h, pos.shape[:2]), np.float64)
    d = (center - pos) if toward else (pos - center)
    return arctan2(d[..., 1], d[..., 0])
