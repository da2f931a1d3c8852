"""The PPE's start: the last pressure against its extrapolation (``Config.ppe_guess``), side by side
in one process (``materialize.measure``: each variant's chunk compiled apart from one developed
state, then chunk, PPE solve and neighbor rebuild timed in turn).

  python benchmarks/ppe_guess.py [--rounds 3] [--steps N] [--small] [--results DIR]

Scenes (each developed with the extrapolated start, STILL_WATER's own, so that ``State.p_rate`` is the last step's):
PySPH's dam break (d0 = 1 cm, V-cycle, 5-step chunks), the paper's tank (d0 = 0.5 cm, R = 6 cm)
with ``STILL_WATER`` at the paper's fixed step and with ``LONG_STEP`` at the adaptive step, and
the CADAM flume (d0 = 0.05 m) with ``FAST_DAMBREAK``. Writes results/ppe_guess.json (``--small``:
results/ppe_guess_small.json).
"""
from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import long_step_tank  # noqa: E402
from materialize import _setting, cli  # noqa: E402

GUESSES = {g: ((lambda: _setting("on")), (lambda config, g=g: dataclasses.replace(config, ppe_guess=g)))
           for g in ("extrapolated", "previous")}


def scenes(small: bool) -> dict:
    """{label: (scene maker, steps to develop, steps a chunk)}."""
    import pysph_compare
    from jaxsph import scenes as sc
    from jaxsph.config import FAST_DAMBREAK, STILL_WATER

    x = dict(ppe_guess="extrapolated")
    if small:
        return {"tank d0=2.5 cm R=6 STILL_WATER fixed dt": (lambda: sc.hydrostatic(rsin=6.0, d0=2.5, **STILL_WATER), 10, 5)}
    return {"PySPH dam break d0=1 cm": (lambda: pysph_compare.scene(0.01, 1e-3, "multigrid", **x), 60, 5),
            "tank d0=0.5 cm R=6 STILL_WATER fixed dt": (
                lambda: sc.hydrostatic(rsin=6.0, d0=0.5, **STILL_WATER), 40, 10),
            "tank d0=0.5 cm R=6 STILL_WATER+LONG_STEP adaptive": (long_step_tank, 40, 10),
            "CADAM d0=0.05 m FAST_DAMBREAK": (
                lambda: sc.cadam_bump(d0=0.05, adaptive_dt=True, **FAST_DAMBREAK, **x), 300, 10)}


def main(argv=None):
    return cli(argv, __doc__.splitlines()[0], "ppe_guess", GUESSES, scenes_of=scenes)


if __name__ == "__main__":
    main()
