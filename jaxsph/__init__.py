"""jaxsph: differentiable incompressible SPH with SPH(2) over curved bottoms, in JAX.

Modules, one concept each: kernels, neighbors, operators (Table 1 + SPH(2)), bathymetry,
coordinates (the bottom-fitted transformation), krylov, pressure (the PPE), stabilization,
solver (the step and the pure time loop), driver (chunks, output, resume), io (HDF5), scenes.

Importing jaxsph enables float64 in JAX (``jax_enable_x64``): accuracy runs and the PPE need it;
float32 runs ask for it per scene (``dtype="float32"``). ``jaxsph.compilation_cache()`` keeps
compiled programs on disk, as ``jaxsph run`` does (call it first in a notebook). Importing
jaxsph also sets XLA's CPU options (``jaxsph._xla``: YNN fusions off, 2-5x slower on these
programs, and the MLIR fusion emitters off, slower to compile; ``JAXSPH_XLA_YNN=on``,
``JAXSPH_XLA_FUSION_EMITTERS=on`` keep them): import jaxsph before running other JAX code.
"""
from . import _xla

_xla.configure()

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

from . import accuracy, bathymetry, coordinates, kernels, krylov, neighbors, operators  # noqa: E402
from . import pressure, scenes, solver, stabilization, state  # noqa: E402
from .cli import compilation_cache  # noqa: E402
from .config import FAST_DAMBREAK, LONG_STEP, PRESETS, STILL_WATER, Config, Params  # noqa: E402
from .driver import SimulationError, restore, run  # noqa: E402
from .operators import second_derivatives  # noqa: E402
from .solver import simulate_jit as simulate  # noqa: E402
from .state import State  # noqa: E402

__version__ = "0.1.0"

__all__ = ["accuracy", "bathymetry", "coordinates", "kernels", "krylov", "neighbors", "operators",
           "pressure", "scenes", "solver", "stabilization", "state", "Config", "Params", "State", "STILL_WATER", "LONG_STEP", "FAST_DAMBREAK", "PRESETS",
           "SimulationError", "run", "simulate", "compilation_cache", "second_derivatives", "__version__"]
