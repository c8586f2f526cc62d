"""Actions: from a learner's action to the desired headings theta* the game takes (SPEC §0).

Defined once, for the environments (``envs.actions`` adds their spaces) and the learned
policies that ``simulate`` plays (``strategies.learned``).

Three conventions (``docs/environments.md``), per agent:

- ``"turn"`` (default): a in [-1, 1], the desired heading change as a fraction of the turn
  limit: theta* = theta + a * s, with s the agent's turn step per time step
  (``max_turn_rate * dt``, at most pi). Values outside [-1, 1] act as -1 or 1 (the turn
  limit allows no more).
- ``"discrete"``: an index 0..levels-1 into ``levels`` turns evenly spaced from -1 to 1.
- ``"heading"``: theta* itself, rad (any real; the exact interface of a scripted strategy,
  whose headings it plays bit for bit).
"""

from __future__ import annotations

import math

import numpy as np


def turn_scale(turn_step: np.ndarray) -> np.ndarray:
    """(count,) the heading change of a = 1, rad: the turn step, at most pi (an unlimited
    turn rate turns at most half a circle toward the wish)."""
    return np.minimum(np.asarray(turn_step, np.float64), math.pi)


def desired_headings(
    kind: str, action, heading: np.ndarray, scale: np.ndarray, levels: int, where: str
) -> np.ndarray:
    """theta* (B, count) rad from actions of shape (B, count).

    Args:
        kind: the action convention.
        action: (B, count) actions.
        heading: (B, count) current headings, rad.
        scale: (count,) :func:`turn_scale`.
        levels: discrete levels.
        where: the caller, for messages.

    Raises:
        ValueError: a wrong shape, a non-finite value or a discrete index out of range.
    """
    a = np.asarray(action)
    if a.shape != heading.shape:
        raise ValueError(f"{where}: expected actions of shape {heading.shape} (got {a.shape})")
    if kind == "discrete":
        if not np.issubdtype(a.dtype, np.integer) or a.min() < 0 or a.max() >= levels:
            raise ValueError(
                f"{where}: discrete actions are integers 0..{levels - 1} (got {a.ravel()[:8]})"
            )
        frac = np.linspace(-1.0, 1.0, levels)[a]
        return heading + frac * scale
    a = a.astype(np.float64)
    if not np.isfinite(a).all():
        raise ValueError(f"{where}: actions must be finite (got {a.ravel()[:8]})")
    if kind == "heading":
        return a
    return heading + np.clip(a, -1.0, 1.0) * scale


def action_of_heading(
    kind: str, desired: np.ndarray, heading: np.ndarray, scale: np.ndarray, levels: int
) -> np.ndarray:
    """The action that asks for ``desired`` headings (B, count): the reference's action.

    ``"turn"``: clip(wrap(theta* - theta) / s, -1, 1) (float32); ``"discrete"``: the nearest
    level; ``"heading"``: theta* itself.
    """
    if kind == "heading":
        return np.asarray(desired, np.float64).copy()
    err = _wrap(np.asarray(desired, np.float64) - heading)
    frac = np.clip(err / scale, -1.0, 1.0)
    if kind == "turn":
        return frac.astype(np.float32)
    return np.rint((frac + 1.0) * (levels - 1) / 2.0).astype(np.int64)


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Angles into (-pi, pi] (as ``rules.primitives.wrap_angle``, on arrays)."""
    out = np.mod(angle + math.pi, 2.0 * math.pi) - math.pi
    return np.where(out <= -math.pi, out + 2.0 * math.pi, out)
