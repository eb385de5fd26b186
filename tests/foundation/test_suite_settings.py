"""The suite's Hypothesis profile (tests/conftest.py): no example is failed for the time it took or
the time its inputs took to draw (timed checks, which a loaded machine fails)."""

from __future__ import annotations

from hypothesis import HealthCheck, settings


def test_the_suite_profile_times_nothing():
    assert settings.default.deadline is None
    assert HealthCheck.too_slow in settings.default.suppress_health_check
