"""Strategies that installed packages declare under the entry-point group
``uavintercept.strategies`` (``name = "package.module:factory"``): this package's own, which
name its extras' strategies (``hj-*``, each marked with the extra it needs), and plug-ins.
Read through ``importlib.metadata``; a factory is imported only when it is loaded.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import re
from importlib import metadata
from importlib.metadata import entry_points
from typing import Any

from uavintercept.config.scenario import ScenarioError
from uavintercept.strategies.strategy_info import TEAMS, StrategyInfo

GROUP = "uavintercept.strategies"
DISTRIBUTION = "uavintercept"  # this package: its own entry points name its extras' strategies


def extras() -> dict[str, StrategyInfo]:
    """The strategies of the package's extras (``hj-*``), named like the built-ins: this
    package's own entry points in the group (``pyproject.toml``), each marked with the extra
    it needs (``[hj]``); their origin says whether that extra is installed (importing one
    imports none of the extra's packages)."""
    out = {}
    for ep in own_entry_points():
        extra = (ep.extras or ["?"])[0]
        if extra_installed(ep.dist, extra):
            origin = f"built-in (extra {extra})"
        else:
            origin = f'needs the {extra} extra: pip install "{DISTRIBUTION}[{extra}]"'
        out[ep.name] = dataclasses.replace(own_strategy(ep.name), origin=origin)
    return out


@functools.cache
def own_entry_points() -> tuple:
    """This package's own entry points in the group (its extras' strategies)."""
    found = []
    for ep in entry_points(group=GROUP):
        dist = getattr(ep, "dist", None)
        if dist is not None and dist.name == DISTRIBUTION:
            found.append(ep)
    return tuple(found)


@functools.cache
def own_strategy(name: str) -> StrategyInfo:
    """The extra's strategy ``name``, loaded from this package's entry point."""
    ep = next(ep for ep in own_entry_points() if ep.name == name)
    return load_entry_point(name, ep, "built-in")


def extra_installed(dist, extra: str) -> bool:
    """Whether every requirement of ``dist``'s extra ``extra`` is installed (read from the
    packages' metadata: nothing is imported)."""
    for line in dist.requires or ():
        name, _, marker = line.partition(";")
        if not re.search(rf"""extra\s*==\s*["']{re.escape(extra)}["']""", marker):
            continue
        try:
            metadata.version(re.match(r"[A-Za-z0-9._-]+", name.strip()).group(0))
        except metadata.PackageNotFoundError:
            return False
    return True


def describe_factory(factory: Any) -> tuple[str | None, str]:
    """A factory's ``team`` attribute (None without one) and its docstring's first line."""
    team = getattr(factory, "team", None)
    doc = inspect.getdoc(factory) or ""
    return team, doc.splitlines()[0] if doc else ""


def plugin_entry_points() -> dict[str, tuple]:
    """The installed plug-ins' entry points by name, each with its origin (not loaded)."""
    found = {}
    for ep in entry_points(group=GROUP):
        dist = getattr(ep, "dist", None)
        if dist is not None and dist.name == DISTRIBUTION:
            continue  # the extras' (``_extras``)
        origin = f"plug-in {dist.name} {dist.version}" if dist is not None else "plug-in"
        found[ep.name] = (ep, origin)
    return found


def load_entry_point(name: str, ep, origin: str) -> StrategyInfo:
    """The strategy an entry point names, loaded.

    Raises:
        ScenarioError: the entry point fails to load, or its factory has no team.
    """
    try:
        factory = ep.load()
    except Exception as err:  # a broken plug-in is the user's to fix: say which one
        raise ScenarioError(
            f"strategy '{name}': the plug-in entry point {ep.value!r} ({origin}) fails to "
            f"load: {type(err).__name__}: {err}"
        ) from None
    team, summary = describe_factory(factory)
    if team not in TEAMS:
        raise ScenarioError(
            f"strategy '{name}': the plug-in {ep.value!r} ({origin}) has no team attribute "
            "('defenders' or 'attackers')"
        )
    return StrategyInfo(name, team, summary, factory, origin)
