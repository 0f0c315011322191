"""Shared test configuration: Hypothesis profiles.

``dev`` (the default) keeps property tests quick and random; ``ci`` runs more
examples and is chosen with ``HYPOTHESIS_PROFILE=ci``. Under CI (the ``CI``
environment variable set, as ``.ci/run`` is run) without an explicit profile,
``dev`` is loaded derandomised, so a CI verdict does not depend on luck and a
red run can be replayed exactly; the random exploration happens on
developers' machines, whose example database keeps what fails.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile("dev", max_examples=25, deadline=None, print_blob=True)
settings.register_profile("dev-ci", parent=settings.get_profile("dev"), derandomize=True,
                          database=None)
settings.register_profile("ci", max_examples=100, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow], print_blob=True)
_default = "dev-ci" if os.environ.get("CI") else "dev"
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", _default))
