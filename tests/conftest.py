"""Shared test configuration: Hypothesis profiles.

``dev`` (the default) keeps property tests quick; ``ci`` runs more examples
and is chosen with ``HYPOTHESIS_PROFILE=ci``. Seeds are derandomised in
``ci`` so a red run can be replayed.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile("dev", max_examples=25, deadline=None)
settings.register_profile("ci", max_examples=100, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))
