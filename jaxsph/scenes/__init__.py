"""Scenes: ready-made initial states with their configuration and parameters.

A scene builder validates its arguments (ValueError naming the parameter, before any
compilation) and returns a ``Scene``. ``SCENES`` maps names to builders for the command line.
"""
from __future__ import annotations

from typing import Any, Callable, NamedTuple

from ..config import Config, Params
from ..state import State


class Scene(NamedTuple):
    """name; config (static); params (traced); state (initial); parameters: the builder's
    arguments as given (JSON-able); units: a description of the unit system; t_end: the
    scene's default end time [s]; output_interval: default snapshot interval [s]."""

    name: str
    config: Config
    params: Params
    state: State
    parameters: dict
    units: str
    t_end: float
    output_interval: float


from .hydrostatic import hydrostatic  # noqa: E402

SCENES: dict[str, Callable[..., Scene]] = {"hydrostatic": hydrostatic}


def parameter_table(builder) -> list[tuple[str, Any, str]]:
    """(name, default, description) for each parameter of a scene builder."""
    return list(builder.PARAMETERS)
