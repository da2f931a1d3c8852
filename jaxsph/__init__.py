"""jaxsph: differentiable incompressible SPH with SPH(2) over curved bottoms, in JAX.

Modules (one concept each): kernels, neighbors, operators, bathymetry, coordinates, accuracy.
"""
from . import accuracy, bathymetry, coordinates, kernels, neighbors, operators
from .operators import second_derivatives

__version__ = "0.1.0"

__all__ = ["accuracy", "bathymetry", "coordinates", "kernels", "neighbors", "operators",
           "second_derivatives", "__version__"]
