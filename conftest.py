"""The whole suite's configuration (tests/, the doctests of ltlreact/, monitors/ and docs/):
Hypothesis profiles, and a private translation cache. It sits at the root so that
``pytest ltlreact/...`` alone gets them too.

``dev`` (the default) keeps property tests quick and random; ``ci`` runs more
examples and is chosen with ``HYPOTHESIS_PROFILE=ci``. Under CI (the ``CI``
environment variable set, as ``.ci/run`` is run) without an explicit profile,
``dev`` is loaded derandomised, so a CI verdict does not depend on luck and a
red run can be replayed exactly; the random exploration happens on
developers' machines, whose example database keeps what fails.

Spot's translations are cached on disk (ltlreact.logic.translation_cache);
the suite must not write to the user's home, so ``LTLREACT_CACHE_DIR`` points
at a temporary folder of this session (inherited by the subprocesses the
tests start), removed at exit.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile

from hypothesis import HealthCheck, settings

settings.register_profile("dev", max_examples=25, deadline=None, print_blob=True)
settings.register_profile("dev-ci", parent=settings.get_profile("dev"), derandomize=True,
                          database=None)
settings.register_profile("ci", max_examples=100, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow], print_blob=True)
_default = "dev-ci" if os.environ.get("CI") else "dev"
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", _default))

_CACHE_DIR = tempfile.mkdtemp(prefix="ltlreact-test-cache-")
os.environ["LTLREACT_CACHE_DIR"] = _CACHE_DIR
os.environ.pop("LTLREACT_NO_CACHE", None)
atexit.register(shutil.rmtree, _CACHE_DIR, True)
