"""The neighbor pack by its rows' bits (``neighbors.pack``, since 2026-12-21) against the pack by
ranks it replaced (a ``jnp.cumsum`` of each row's keep mask and one flat scatter), side by side
in one process from developed states (``materialize.measure``: each variant's chunk compiled
apart, then chunk, PPE solve and neighbor rebuild timed in turn; the PPE solve does not depend on
the pack: a control for this machine's drift). The pack serves the rebuild and the step's
compaction to the support slots.

  python benchmarks/pack_bits.py [--rounds 3] [--steps N] [--small] [--results DIR]

XLA's CPU compiler expands a scatter into a loop of one trip per scattered element: the pack by
ranks sent every candidate, kept or not, PySPH's dam break's rebuild 23,618 x 117 and its
compaction 23,618 x 49 a step. (This script replaced pack_ranks.py, which compared the ranks by
cumsum with the associative scan before them; results/pack_ranks.json is its last run.)
Scenes: PySPH's dam break (d0 = 1 cm, 5-step chunks), the paper's tank (d0 = 0.5 cm, R = 6 cm),
the CADAM flume (d0 = 0.05 m). Writes results/pack_bits.json (``--small``:
results/pack_bits_small.json).
"""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from materialize import cli, swap  # noqa: E402


def by_ranks(cand, keep, k: int):
    """``neighbors.pack`` until 2026-12-21: each kept candidate scattered to its rank's slot."""
    import jax.numpy as jnp

    from jaxsph._xla import materialize

    n = cand.shape[0]
    itype = jnp.int32 if n * (k + 1) < 2**31 else jnp.int64
    rank = jnp.cumsum(materialize(keep).astype(itype), axis=1) - 1  # keep's distance test computed once
    flat = jnp.where(keep & (rank < k), jnp.arange(n, dtype=itype)[:, None] * k + rank, n * k)
    out = jnp.full(n * k, n, cand.dtype).at[flat.reshape(-1)].set(cand.reshape(-1), mode="drop")
    return out.reshape(n, k), rank[:, -1] + 1


def _use(former: bool):
    """Sets ``pack`` where the rebuild and the compaction call it: the current one or the former."""
    from jaxsph import neighbors, operators

    swap("pack", by_ranks if former else None, neighbors, operators)


VARIANTS = {"bits": ((lambda: _use(False)), (lambda c: c)), "ranks": ((lambda: _use(True)), (lambda c: c))}


def main(argv=None):
    return cli(argv, __doc__.splitlines()[0], "pack_bits", VARIANTS)


if __name__ == "__main__":
    main()
