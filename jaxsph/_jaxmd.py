"""jax-md's cell lists without the rest of jax-md at import time.

jax-md's package ``__init__`` imports every module it has (energy, neural networks, rigid bodies);
on this project's 2-core CPU ``import jax_md`` took 8-11 s, against 2.6 s for the two modules
jaxsph uses, ``partition`` and ``space`` (``rigid_body`` alone computes shapes for 5 s at import).
When jax_md has not been imported yet, its package is registered without running ``__init__``,
with a module ``__getattr__`` that imports a submodule on first use: ``import jax_md`` anywhere
after still gives every submodule (``jax_md.energy`` ...), loaded when first touched. A jax_md
imported before jaxsph is left as it is.
"""
from __future__ import annotations

import importlib
import importlib.util
import sys


def _lazy_package():
    spec = importlib.util.find_spec("jax_md")
    if spec is None:
        raise ImportError("jaxsph needs jax-md (pip install jax-md)")
    pkg = importlib.util.module_from_spec(spec)

    def __getattr__(name):
        if name.startswith("__"):
            raise AttributeError(f"module 'jax_md' has no attribute {name!r}")
        try:
            return importlib.import_module(f"jax_md.{name}")
        except ModuleNotFoundError as e:
            raise AttributeError(f"module 'jax_md' has no attribute {name!r}") from e

    pkg.__getattr__ = __getattr__
    sys.modules["jax_md"] = pkg


if "jax_md" not in sys.modules:
    _lazy_package()

from jax_md import partition, space  # noqa: E402

__all__ = ["partition", "space"]
