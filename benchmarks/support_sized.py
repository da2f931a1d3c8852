"""The kernel-support slots sized to the support (``Config.support_slots`` = 0: 1.25 x a lattice
particle's pairs inside 2h, 25 at h = 1.2 d0, whatever the list's slots) against the former rule
(0.75 x the list's K, never fewer than 25), side by side in one process from developed states
(``materialize.measure``: each variant's chunk compiled apart, then chunk, PPE solve and neighbor
rebuild timed in turn; the rebuild does not depend on the slots: a control for this machine's drift).

  python benchmarks/support_sized.py [--rounds 3] [--steps N] [--small] [--results DIR]

Scenes: PySPH's dam break (d0 = 1 cm, 5-step chunks), the paper's tank (d0 = 0.5 cm, R = 6 cm),
the CADAM flume (d0 = 0.05 m), each from ``common.developed`` (a fresh list with 1.3x its slots, as
a list the driver grew after an overflow). Writes results/support_sized.json
(``--small``: results/support_sized_small.json).
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from materialize import cli, swap  # noqa: E402


def former(k: int, slots: int, h_over_d0: float) -> int:
    """``operators.support_slots`` as it was before 2026-12-21: 0.75 x the list's K slots, never
    fewer than the lattice floor (``slots`` > 0: that many), at most K."""
    from jaxsph import operators as op

    return min(k, slots) if slots > 0 else min(k, max(math.ceil(0.75 * k), op.lattice_support_slots(h_over_d0)))


def _rule(use_former: bool):
    """Sets ``operators.support_slots``: the current rule, or the former one."""
    from jaxsph import operators as op

    swap("support_slots", former if use_former else None, op)


VARIANTS = {"support": ((lambda: _rule(False)), (lambda c: c)), "0.75 K": ((lambda: _rule(True)), (lambda c: c))}


def main(argv=None):
    return cli(argv, __doc__.splitlines()[0], "support_sized", VARIANTS)


if __name__ == "__main__":
    main()
