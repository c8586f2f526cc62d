"""The base of every configuration model (``Frozen``) and the float types its fields use."""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

Finite = Annotated[float, Field(allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]


class Frozen(BaseModel):
    """Base for every configuration model: immutable, unknown keys rejected, strict types (a
    string or a boolean is never read as a number, nor a number as a boolean), finite floats.

    Strict here means: TOML's and JSON's types as they are. A scenario is validated in
    pydantic's JSON mode (``Scenario.from_dict``), where a list is a tuple and a string names
    an enum member, as in a TOML file.
    """

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True, allow_inf_nan=False)
