"""Property-based fuzzing of the closed loop (``ltlreact fuzz``; docs/fuzzing.md).

- :func:`run_campaign` ``(FuzzConfig(...)) -> CampaignResult``: Hypothesis
  schedules through the closed loop, judged by the independent monitor;
- :func:`judge`: the monitor's judgement of one run;
- :class:`ProgressBar`: the text progress bar of the command;
- :mod:`ltlreact.fuzz.cluster`: the campaign's examples on a Dask cluster
  (``FuzzConfig(cluster="tcp://HOST:8786" | "local")``).

May import: ``ltlreact.errors``, ``ltlreact.fileio``, ``ltlreact.children``,
``ltlreact.spec``, ``ltlreact.planner``, ``ltlreact.problem``,
``ltlreact.sim``, ``ltlreact.testing``, the independent ``monitors`` and
``distributed`` (Dask, imported only for a cluster campaign).
"""

from __future__ import annotations

from ltlreact.fuzz.campaign import (
    ENVIRONMENT_KINDS,
    SCHEDULE_KINDS,
    CampaignResult,
    FuzzConfig,
    Judgement,
    judge,
    run_campaign,
    worker_seed,
)
from ltlreact.fuzz.progress import ProgressBar

__all__ = ["ENVIRONMENT_KINDS", "SCHEDULE_KINDS", "CampaignResult", "FuzzConfig", "Judgement",
           "ProgressBar", "judge", "run_campaign", "worker_seed"]
