"""Shared test settings.

Hypothesis runs derandomized (the same examples every run) so that CI is
repeatable; each property sets its own number of examples. No deadline: a
loaded CI machine must not turn a slow example into a failure.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "sbl",
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("explore", deadline=None, derandomize=False, max_examples=2000)
settings.load_profile(os.environ.get("SBL_HYPOTHESIS_PROFILE", "sbl"))
