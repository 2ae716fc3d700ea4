"""Scenario tables of the forces: pydantic fields with units, converted to SI once."""
from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, BeforeValidator, ConfigDict

from ..units import parse_quantity


def quantity(dimension: str):
    """A float field read from a quantity with units of `dimension` ("0.05 N")."""
    return Annotated[float, BeforeValidator(lambda v: parse_quantity(v, dimension))]


Newton = quantity("[mass]*[length]/[time]**2")
NewtonPerMetre = quantity("[mass]/[time]**2")


class ForceSchema(BaseModel):
    """Base of a force's scenario table: unknown keys are errors, values frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True)
