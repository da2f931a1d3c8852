"""The multigrid's coarsest level chosen by the cells a level keeps (``multigrid.depth``: the first
level with at most COARSEST of them, solved densely) against the grid's own last level (every level
down to a whole grid of at most COARSEST cells, the former hierarchy), side by side in one process
(``materialize.measure``: each variant's chunk compiled apart, then chunk, PPE solve and neighbor
rebuild timed in turn).

  python benchmarks/mg_coarsest.py [--rounds 3] [--steps N] [--small] [--results DIR]

Scenes: PySPH's dam break (d0 = 1 cm, 5-step chunks) and the paper's tank (d0 = 0.5 cm, R = 6 cm),
both preconditioned by the multigrid (CADAM's flume takes Jacobi). Writes results/mg_coarsest.json
(``--small``: results/mg_coarsest_small.json).
"""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from materialize import cli, swap  # noqa: E402


def _dense_max(value):
    """Sets ``multigrid.DENSE_MAX`` (the next trace sees it), the PPE's vectors materialized."""
    from jaxsph import multigrid

    swap("DENSE_MAX", value, multigrid)


def _variants():
    from jaxsph import multigrid

    return {"capacity": ((lambda: _dense_max(multigrid.COARSEST)), (lambda c: c)),
            "grid": ((lambda: _dense_max(0)), (lambda c: c))}


def main(argv=None):
    return cli(argv, __doc__.splitlines()[0], "mg_coarsest", _variants(), skip=("CADAM",))


if __name__ == "__main__":
    main()
