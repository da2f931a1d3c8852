"""XLA's CPU options for jaxsph, set before JAX starts its CPU backend.

jax 0.10's CPU compiler hands dot products, reductions and elementwise chains to YNNPACK
fusions. On jaxsph's programs (per-particle stencils of 25-40 pairs and batched 3 x 3 algebra)
they run 2-5x slower than XLA's own loops (benchmarks/README.md, "XLA's YNN fusions"): the PPE
matvec 0.37 against 1.0 ms, SPH(2)'s batched products 2.7 against 13 ms on PySPH's dam break.
Importing jaxsph therefore adds ``--xla_cpu_experimental_ynn_fusion_type=`` (an empty list: none)
to ``XLA_FLAGS``, unless XLA_FLAGS already names that option or ``JAXSPH_XLA_YNN=on`` is set. The
flag is read once, when JAX first compiles or places an array: in a process that has already run
JAX code, import jaxsph before that (``ynn_disabled()`` says whether it took effect).
"""
from __future__ import annotations

import os

OPTION = "xla_cpu_experimental_ynn_fusion_type"
FLAG = f"--{OPTION}="


def configure() -> bool:
    """Adds FLAG to XLA_FLAGS (see the module docstring); True if it is there afterwards."""
    flags = os.environ.get("XLA_FLAGS", "")
    if OPTION in flags:
        return FLAG in flags.split()
    if os.environ.get("JAXSPH_XLA_YNN", "").strip().lower() in ("1", "on", "true", "yes"):
        return False
    os.environ["XLA_FLAGS"] = f"{flags} {FLAG}".strip()
    return True


def ynn_disabled() -> bool:
    """Whether this process's CPU programs are compiled without YNN fusions (compiles, without
    running it, a batched product that YNNPACK takes, and looks for its fusions)."""
    import jax
    import jax.numpy as jnp

    a = jax.ShapeDtypeStruct((2000, 3, 3), jnp.float32)
    t = jax.ShapeDtypeStruct((2000, 25, 3), jnp.float32)
    text = jax.jit(lambda m, v: jnp.einsum("nce,nke->nkc", m, v)).lower(a, t).compile().as_text()
    return "__ynn_fusion" not in text
