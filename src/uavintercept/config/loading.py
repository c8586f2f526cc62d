"""Finding a scenario by name: a built-in preset (``config/presets/*.toml``) or a TOML file
(read with ``config.reading``'s checks), validated into a ``Scenario``."""

from __future__ import annotations

import errno
import os
from importlib import resources
from pathlib import Path

from uavintercept.config.reading import parse_toml, read_config_text
from uavintercept.config.scenario import Scenario
from uavintercept.errors import ScenarioError, shown_path

PRESETS_PACKAGE = "uavintercept.config.presets"


def _names_a_file(text: str) -> bool:
    """``text`` is read as a path (not a preset name): it ends in .toml, has a directory part,
    or something is there (a path too long to look at counts, and is then refused)."""
    if text.endswith(".toml") or os.sep in text:
        return True
    try:
        os.stat(text)
    except OSError as err:
        return err.errno not in (errno.ENOENT, errno.ENOTDIR, errno.EINVAL)
    except ValueError:  # (a NUL byte)
        return False
    return True


def preset_names() -> list[str]:
    """Names of the built-in scenarios shipped with the package."""
    files = resources.files(PRESETS_PACKAGE).iterdir()
    return sorted(f.name.removesuffix(".toml") for f in files if f.name.endswith(".toml"))


def scenario_source(name_or_path: str | Path) -> str:
    """How messages name the scenario ``name_or_path``: the file's path, or ``preset NAME``."""
    text = str(name_or_path)
    return shown_path(text) if _names_a_file(text) else f"preset {text}"


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a built-in preset by name (e.g. ``"seed-fig8"``) or a TOML file by path.

    Raises:
        ScenarioError: unknown preset, missing file, malformed TOML or an invalid field.
    """
    text = str(name_or_path)
    if _names_a_file(text):
        data = parse_toml(read_config_text(text), shown_path(text))
        if not data:
            raise ScenarioError(
                f"{shown_path(text)}: holds no settings (empty, or only comments); write at "
                'least one, such as name = "mine" (`uavintercept scenario show seed-fig8` prints '
                "every field)"
            )
        return Scenario.from_dict(data, source=shown_path(text))
    name = str(name_or_path)
    if name not in preset_names():
        choices = ", ".join(preset_names())
        raise ScenarioError(f"unknown scenario '{name}': not a file, and the presets are {choices}")
    text = resources.files(PRESETS_PACKAGE).joinpath(f"{name}.toml").read_text()
    return Scenario.from_toml(text, source=f"preset {name}")
