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
    state_for: Callable | None = None


from .collapse import column_collapse, surge_front, surge_front_data  # noqa: E402
from .dambreak import cadam_bump, dambreak_sill  # noqa: E402
from .hydrostatic import hydrostatic  # noqa: E402
from .sloshing import sloshing  # noqa: E402

SCENES: dict[str, Callable[..., Scene]] = {"hydrostatic": hydrostatic, "sloshing": sloshing,
                                           "dambreak_sill": dambreak_sill, "cadam_bump": cadam_bump,
                                           "column_collapse": column_collapse}


def cadam_data() -> dict[str, dict]:
    """The CADAM bump test's measured depths: {gauge: {"x": [m], "t": (n,) [s], "depth": (n,) [m]}},
    sorted in time (jaxsph/data/cadam_bump/README.md gives the provenance)."""
    from pathlib import Path

    import numpy as np

    from .dambreak import CADAM_GAUGES

    root = Path(__file__).resolve().parent.parent / "data" / "cadam_bump"
    out = {}
    for name, x in CADAM_GAUGES:
        t, d = np.loadtxt(root / f"{name}_Experimental.csv", delimiter=",", skiprows=1, unpack=True)
        order = np.argsort(t, kind="stable")
        out[name] = {"x": x, "t": t[order], "depth": d[order]}
    return out


def parameter_table(builder) -> list[tuple[str, Any, str]]:
    """(name, default, description) for each parameter of a scene builder."""
    return list(builder.PARAMETERS)
