import jax

# Accuracy tests run in float64 (DEVELOPERS.md: float64 in accuracy tests).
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
