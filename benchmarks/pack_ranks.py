"""The neighbor pack's ranks by ``jnp.cumsum`` (``neighbors.pack``, since 2026-12-21) against the
work-efficient ``lax.associative_scan`` it used before, side by side in one process from developed
states (``materialize.measure``: each variant's chunk compiled apart, then chunk, PPE solve and
neighbor rebuild timed in turn; the PPE solve does not depend on the pack: a control for this
machine's drift). The pack serves the rebuild and the step's compaction to the support slots.

  python benchmarks/pack_ranks.py [--rounds 3] [--steps N] [--small] [--results DIR]

Scenes: PySPH's dam break (d0 = 1 cm, 5-step chunks), the paper's tank (d0 = 0.5 cm, R = 6 cm),
the CADAM flume (d0 = 0.05 m). Writes results/pack_ranks.json (``--small``:
results/pack_ranks_small.json).
"""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from materialize import cli, swap  # noqa: E402


def _former(cand, keep, k: int):
    """``neighbors.pack`` as it was before 2026-12-21: the ranks by an associative scan."""
    import jax
    import jax.numpy as jnp

    from jaxsph._xla import materialize

    n = cand.shape[0]
    itype = jnp.int32 if n * (k + 1) < 2**31 else jnp.int64
    rank = jax.lax.associative_scan(jnp.add, materialize(keep).astype(itype), axis=1) - 1
    flat = jnp.where(keep & (rank < k), jnp.arange(n, dtype=itype)[:, None] * k + rank, n * k)
    out = jnp.full(n * k, n, cand.dtype).at[flat.reshape(-1)].set(cand.reshape(-1), mode="drop")
    return out.reshape(n, k), rank[:, -1] + 1


def _use(former: bool):
    """Sets ``pack`` where the rebuild and the compaction call it: the current one or the former."""
    from jaxsph import neighbors, operators

    swap("pack", _former if former else None, neighbors, operators)


VARIANTS = {"cumsum": ((lambda: _use(False)), (lambda c: c)), "scan": ((lambda: _use(True)), (lambda c: c))}


def main(argv=None):
    return cli(argv, __doc__.splitlines()[0], "pack_ranks", VARIANTS)


if __name__ == "__main__":
    main()
