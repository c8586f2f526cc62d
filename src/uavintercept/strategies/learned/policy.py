"""The policy file: a trained policy's weights and everything it needs to act, in one file.

A policy file is a NumPy ``.npz`` archive (read with ``allow_pickle=False``) of two arrays:

- ``header``: a 0-d string array holding a JSON object::

      {"format": "uavintercept-policy", "format_version": 1,
       "team": "defenders", "architecture": "gated-linear-tanh",
       "observation": {"mode": "partial", "own_count": 4, "opponent_count": 1,
                       "features": 18},
       "action": {"kind": "turn"},
       "start_strategy": "voronoi-defense",
       "scenario": {"name": "seed-montecarlo", "overrides": {...}, "keys": {...}},
       "package_version": "...", "trained_by": "examples/train_cem.py ..."}

- ``weights``: the parameters, float64, shape (inputs,) for ``gated-linear-tanh``.

``gated-linear-tanh`` (the policy of ``examples/train_cem.py``): each agent's observation row
o (F,) (``strategies.learned.observation``), gated by g = opponent 0's "held" flag, gives the
inputs x = [o, g o, 1] (2F + 1,); the agent's turn action is a = tanh(w . x) in [-1, 1] (the
``"turn"`` convention of ``strategies.learned.actions``). One weight vector is shared by every
agent of the team.

``scenario.keys`` records the training scenario's fields (``Scenario.model_dump``); only the
layout (team, counts) is checked when a policy plays elsewhere: it may be scored on any
scenario of the same observation layout.
"""

from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uavintercept.errors import ScenarioError, shown_path
from uavintercept.files import replacing
from uavintercept.strategies.learned.observation import MATE, OWN, feature_count

FORMAT = "uavintercept-policy"
FORMAT_VERSION = 1
ARCHITECTURES = ("gated-linear-tanh",)
OBSERVATIONS = ("partial",)  # "full-debug" reads the truth, which a strategy never sees
ACTIONS = ("turn",)
TEAMS = ("defenders", "attackers")


def gate_column(own_count: int) -> int:
    """The column of opponent 0's "held" flag in an agent's observation row."""
    return len(OWN) + (own_count - 1) * len(MATE)


def gated_features(obs: np.ndarray, gate_col: int) -> np.ndarray:
    """(..., 2F + 1) inputs of ``gated-linear-tanh``: the observation (..., F), the
    observation times its "held" flag at ``gate_col``, and a constant 1."""
    held = obs[..., gate_col : gate_col + 1]
    ones = np.ones(obs.shape[:-1] + (1,), obs.dtype)
    return np.concatenate([obs, obs * held, ones], axis=-1)


def linear_tanh(x: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Turn actions (B, N) float32 in [-1, 1]: tanh of the linear layer.

    Args:
        x: (B, N, D) inputs (:func:`gated_features`).
        weights: (B, D) one weight vector per row, or (D,) one for every row.
    """
    w = np.asarray(weights, np.float64)
    if w.ndim == 1:
        w = np.broadcast_to(w, (x.shape[0], w.shape[0]))
    return np.tanh(np.einsum("bnd,bd->bn", x, w)).astype(np.float32)


@dataclass(frozen=True, eq=False)
class Policy:
    """A trained policy as a file holds it (see the module notes).

    Attributes:
        team: ``"defenders"`` or ``"attackers"``.
        weights: (inputs,) float64.
        own_count, opponent_count: the agents of its team and of the other team it observes.
        architecture: ``"gated-linear-tanh"``.
        observation: ``"partial"``.
        action: ``"turn"``.
        start_strategy: the strategy whose ``initial_headings`` started the team in training
            (None: the start headings the game draws).
        scenario: the training scenario: ``name``, ``overrides`` and ``keys``.
        package_version: the uavintercept that trained it.
        trained_by: how it was made (free text).
    """

    team: str
    weights: np.ndarray
    own_count: int
    opponent_count: int
    architecture: str = "gated-linear-tanh"
    observation: str = "partial"
    action: str = "turn"
    start_strategy: str | None = None
    scenario: dict[str, Any] = field(default_factory=dict)
    package_version: str = ""
    trained_by: str = ""

    @property
    def features(self) -> int:
        """Features of one agent's observation row."""
        return feature_count(self.own_count, self.opponent_count)

    def turns(self, obs: np.ndarray) -> np.ndarray:
        """Turn actions (B, own_count) float32 from observations (B, own_count, F)."""
        if self.architecture == "gated-linear-tanh":
            x = gated_features(obs, gate_column(self.own_count))
            return linear_tanh(x, self.weights)
        raise ValueError(f"unknown architecture {self.architecture!r}")

    def header(self) -> dict[str, Any]:
        """The JSON header of its file."""
        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "team": self.team,
            "architecture": self.architecture,
            "observation": {
                "mode": self.observation,
                "own_count": self.own_count,
                "opponent_count": self.opponent_count,
                "features": self.features,
            },
            "action": {"kind": self.action},
            "start_strategy": self.start_strategy,
            "scenario": self.scenario,
            "package_version": self.package_version,
            "trained_by": self.trained_by,
        }


def save_policy(policy: Policy, path: str | os.PathLike) -> Path:
    """Write ``policy`` to ``path`` (an ``.npz``; written whole or not at all).

    Raises:
        ValueError: weights of the wrong shape for the architecture.
    """
    check_weights(policy, "policy")
    path = Path(path)
    header = np.array(json.dumps(policy.header(), sort_keys=True))
    with replacing(path) as tmp, open(tmp, "wb") as f:
        np.savez(f, header=header, weights=np.asarray(policy.weights, np.float64))
    return path


def check_weights(policy: Policy, where: str) -> None:
    """Raise ValueError unless the weights fit the architecture and the layout."""
    want = (2 * policy.features + 1,)
    got = np.shape(policy.weights)
    if got != want:
        raise ValueError(
            f"{where}: {policy.architecture} for {policy.own_count} {policy.team} against "
            f"{policy.opponent_count} needs weights of shape {want} (got {got})"
        )


def load_policy(path: str | os.PathLike) -> Policy:
    """Read a policy file.

    Raises:
        ScenarioError: no such file, not a policy file (not an ``.npz``, no header, another
            format or version, an unknown team, architecture, observation or action), or
            weights that do not fit; the message names the file.
    """
    path = Path(path)
    where = f"policy file {shown_path(path)}"
    if not path.is_file():
        raise ScenarioError(f"{where}: no such file")
    try:
        with np.load(path, allow_pickle=False) as data:
            if "header" not in data or "weights" not in data:
                raise ScenarioError(
                    f"{where}: not a uavintercept policy file (no header or weights)"
                )
            header = json.loads(str(data["header"][()]))
            weights = np.array(data["weights"], np.float64)
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as err:
        if isinstance(err, ScenarioError):
            raise
        raise ScenarioError(
            f"{where}: not a uavintercept policy file (not a NumPy .npz with a JSON header: "
            f"{type(err).__name__})"
        ) from None
    return _from_header(header, weights, where)


def _from_header(header: Any, weights: np.ndarray, where: str) -> Policy:
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise ScenarioError(f"{where}: not a uavintercept policy file (format is not {FORMAT!r})")
    version = header.get("format_version")
    if version != FORMAT_VERSION:
        raise ScenarioError(
            f"{where}: policy format version {version!r}; this uavintercept reads version "
            f"{FORMAT_VERSION}"
        )
    obs, action = header.get("observation") or {}, header.get("action") or {}
    for name, value, allowed in (
        ("team", header.get("team"), TEAMS),
        ("architecture", header.get("architecture"), ARCHITECTURES),
        ("observation.mode", obs.get("mode"), OBSERVATIONS),
        ("action.kind", action.get("kind"), ACTIONS),
    ):
        if value not in allowed:
            raise ScenarioError(
                f"{where}: {name} = {value!r} is not one this uavintercept plays "
                f"({', '.join(allowed)})"
            )
    counts = obs.get("own_count"), obs.get("opponent_count")
    if not all(isinstance(c, int) and c >= 1 for c in counts):
        raise ScenarioError(f"{where}: observation counts {list(counts)} are not positive integers")
    policy = Policy(
        team=header["team"],
        weights=weights,
        own_count=counts[0],
        opponent_count=counts[1],
        architecture=header["architecture"],
        observation=obs["mode"],
        action=action["kind"],
        start_strategy=header.get("start_strategy"),
        scenario=header.get("scenario") or {},
        package_version=str(header.get("package_version", "")),
        trained_by=str(header.get("trained_by", "")),
    )
    if obs.get("features") != policy.features:
        raise ScenarioError(
            f"{where}: observation.features = {obs.get('features')!r}, but this uavintercept's "
            f"observation of {policy.own_count} against {policy.opponent_count} has "
            f"{policy.features} features (another observation layout)"
        )
    try:
        check_weights(policy, where)
    except ValueError as err:
        raise ScenarioError(str(err)) from None
    return policy
