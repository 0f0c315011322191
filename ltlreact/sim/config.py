"""How one closed-loop run goes: :class:`LoopConfig`, checked when it is made.

>>> LoopConfig(steps=400, policy="preempt").policy
'preempt'
>>> LoopConfig(steps=0)
Traceback (most recent call last):
...
ltlreact.errors.LtlreactError: steps=0 is invalid
  hint: pass an integer >= 1
"""

from __future__ import annotations

from dataclasses import dataclass

from ltlreact.errors import LtlreactError
from ltlreact.manager import POLICIES
from ltlreact.planner import ENGINES, Limits
from ltlreact.sim.environment import check_rates

__all__ = ["LoopConfig", "DEFAULT_CONFIG", "DEFAULT_ENGINE"]

#: The planner engine of a run that names none.
DEFAULT_ENGINE = "fast"


def _is_int(x: object) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


@dataclass(frozen=True)
class LoopConfig:
    """The settings of :func:`ltlreact.sim.simulate` (docs/closed-loop.md).

    ``policy``: ``wait`` or ``preempt``; ``seed``: of a random schedule;
    ``steps``: the horizon of a run that has not settled; ``max_steps`` (None,
    or at least ``steps``): how far the horizon may grow from the plans;
    ``engine``: the planner engine; ``workers``: planner processes (0: plan
    in-process); ``plan_latency``: steps from a request to its plan's use;
    ``limits``: the planner's bounds (None: its defaults); ``random_rate``
    and ``random_last`` (default ``steps // 2``): of a random schedule;
    ``deadlock_after``: the dispatcher's deadlock window;
    ``detect_lasso=False`` runs all ``steps``; ``product_lasso`` may close the
    trace as a product of robot cycles; ``kill_worker_at`` kills the first
    planner worker at that step (fault injection).
    """

    policy: str = "wait"
    seed: int | None = 0
    steps: int = 1000
    max_steps: int | None = None
    engine: str = DEFAULT_ENGINE
    workers: int = 0
    plan_latency: int = 1
    limits: Limits | None = None
    random_rate: float = 0.01
    random_last: int | None = None
    deadlock_after: int = 8
    detect_lasso: bool = True
    product_lasso: bool = True
    kill_worker_at: int | None = None

    def __post_init__(self) -> None:
        if not _is_int(self.steps) or self.steps < 1:
            raise LtlreactError(f"steps={self.steps!r} is invalid", hint="pass an integer >= 1")
        if self.max_steps is not None and (not _is_int(self.max_steps)
                                           or self.max_steps < self.steps):
            raise LtlreactError(f"max_steps={self.max_steps!r} is invalid",
                                hint=f"pass an integer >= steps ({self.steps})")
        if self.policy not in POLICIES:
            raise LtlreactError(f"policy={self.policy!r} is invalid",
                                hint=f"pass one of {', '.join(POLICIES)}")
        if not _is_int(self.plan_latency) or self.plan_latency < 0:
            raise LtlreactError(f"plan_latency={self.plan_latency!r} is invalid",
                                hint="pass an integer >= 0 (steps)")
        if self.engine not in ENGINES:
            raise LtlreactError(f"engine={self.engine!r} is invalid",
                                hint=f"pass one of {', '.join(ENGINES)}")
        self._check_counts()
        check_rates(self.random_rate)

    def _check_counts(self) -> None:
        """Raise unless the integer settings are in range."""
        if not _is_int(self.workers) or self.workers < 0:
            raise LtlreactError(f"workers={self.workers!r} is invalid", hint="pass 0 or more")
        if self.seed is not None and not _is_int(self.seed):
            raise LtlreactError(f"seed={self.seed!r} is invalid", hint="pass an integer or None")
        if self.random_last is not None and not _is_int(self.random_last):
            raise LtlreactError(f"random_last={self.random_last!r} is invalid",
                                hint="pass an integer (a step) or None")
        if not _is_int(self.deadlock_after) or self.deadlock_after < 1:
            raise LtlreactError(f"deadlock_after={self.deadlock_after!r} is invalid",
                                hint="pass an integer deadlock_after >= 1")
        if self.kill_worker_at is not None and not _is_int(self.kill_worker_at):
            raise LtlreactError(f"kill_worker_at={self.kill_worker_at!r} is invalid",
                                hint="pass a step or None")
        if self.limits is not None and not isinstance(self.limits, Limits):
            raise LtlreactError(f"limits={self.limits!r} is invalid",
                                hint="pass an ltlreact.planner.Limits or None")


#: The settings of a run that passes none (module-level so signatures can share it).
DEFAULT_CONFIG = LoopConfig()
