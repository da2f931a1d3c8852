import os
import tempfile

# One persistent compilation cache for the suite and the subprocesses it starts (benchmark smoke
# runs, notebooks): a program compiled once (the same scene at the same size) is not compiled
# again. JAX keys entries on the program, its flags and the jax version.
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR",
                      os.path.join(tempfile.gettempdir(), f"jaxsph-test-jax-cache-{os.getuid()}"))
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "1")

import jaxsph  # noqa: F401,E402  (first: its XLA CPU options must precede JAX's first compile, jaxsph._xla)
import jax  # noqa: E402

# Accuracy tests run in float64 (float32 accuracy is measured in benchmarks/operators.py).
jax.config.update("jax_enable_x64", True)

import pytest

@pytest.fixture
def report(request):
    """Record a measured figure that a test reports but does not assert; printed at the end.

    Kept in the test's user_properties, so the figures reach the summary from xdist workers too.
    """
    return lambda line: request.node.user_properties.append(("report", str(line)))


def pytest_terminal_summary(terminalreporter):
    lines = [v for reports in terminalreporter.stats.values() for r in reports
             if getattr(r, "when", None) == "call" for k, v in getattr(r, "user_properties", ()) if k == "report"]
    if lines:
        terminalreporter.section("reported figures (measured, not asserted)")
        for line in lines:
            terminalreporter.write_line(line)
