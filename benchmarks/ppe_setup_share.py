"""The re-projections' multigrid set-up shared with the step's PPE (``solver.ppe_setup``) against a
set-up of its own for every solve, side by side in one process (``materialize.measure``: each
variant's chunk compiled apart from one developed state, then chunk, PPE solve and neighbor
rebuild timed in turn).

  python benchmarks/ppe_setup_share.py [--rounds 3] [--steps N] [--small] [--results DIR]

Scene: the paper's tank (d0 = 0.5 cm, R = 6 cm) with ``STILL_WATER`` + ``LONG_STEP`` at the force
limit (four re-projections a step); ``--small``: d0 = 2.5 cm, one re-projection, the multigrid
forced. "own" traces
the step with ``solver.ppe_setup`` returning None (each solve then sets its hierarchy up itself,
the code before). Writes results/ppe_setup_share.json (``--small``: _small.json).
"""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import long_step_tank  # noqa: E402
from materialize import _setting, cli  # noqa: E402

_SHARED = None


def _sharing(on: bool):
    """solver.ppe_setup as shipped (on) or returning None (off), for the next trace."""
    global _SHARED
    from jaxsph import solver

    _SHARED = _SHARED or solver.ppe_setup
    _setting("on")
    solver.ppe_setup = _SHARED if on else (lambda config: (lambda ppe, xi, zeta: None))


VARIANTS = {"shared": ((lambda: _sharing(True)), (lambda c: c)), "own": ((lambda: _sharing(False)), (lambda c: c))}


def scenes(small: bool) -> dict:
    """{label: (scene maker, steps to develop, steps a chunk)}."""
    if small:
        return {"tank d0=2.5 cm R=6 LONG_STEP, one re-projection": (
            lambda: long_step_tank(2.5, ppe_precond="multigrid", reproject=1), 5, 3)}
    return {"tank d0=0.5 cm R=6 LONG_STEP": (long_step_tank, 20, 10)}


def main(argv=None):
    return cli(argv, __doc__.splitlines()[0], "ppe_setup_share", VARIANTS, scenes_of=scenes)


if __name__ == "__main__":
    main()
