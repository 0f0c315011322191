"""Property-based fuzzing of the closed loop (``ltlreact fuzz``; docs/fuzzing.md).

- :func:`run_campaign` ``(FuzzConfig(...)) -> CampaignResult``: Hypothesis
  schedules through the closed loop, judged by the independent monitor;
- :func:`judge`: the monitor's judgement of one run;
- :class:`ProgressBar`: the text progress bar of the command.

May import: ``ltlreact.errors``, ``ltlreact.fileio``, ``ltlreact.children``,
``ltlreact.spec``, ``ltlreact.planner``, ``ltlreact.problem``,
``ltlreact.sim``, ``ltlreact.testing`` and the independent ``monitors``.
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
