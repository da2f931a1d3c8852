import jax

# Accuracy tests run in float64 (DEVELOPERS.md: float64 in accuracy tests).
jax.config.update("jax_enable_x64", True)

import pytest

_REPORTS: list[str] = []


@pytest.fixture
def report():
    """Record a measured figure that a test reports but does not assert; printed at the end."""
    return _REPORTS.append


def pytest_terminal_summary(terminalreporter):
    if _REPORTS:
        terminalreporter.section("reported figures (measured, not asserted)")
        for line in _REPORTS:
            terminalreporter.write_line(line)
