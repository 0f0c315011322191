"""Per-route bounds of the lasso verdicts, and what each route did within them.

Each verdict route works within a time bound and a size bound:

- **time**: ``timeout_s[route]`` seconds per trace (``None``: no time bound).
  The Spot route then runs in a child process (:mod:`monitors.spot_worker`)
  that is killed when its time is up, because Spot's C++ calls cannot be
  interrupted from Python; the own route (numpy, one bounded array operation
  per subformula) checks its deadline between subformulas, in this process;
- **size**: the Spot route refuses a product of an automaton with a lasso of
  more than ``max_product_states`` states (automaton states times lasso
  positions), the own route an evaluation of more than ``max_own_cells``
  values (subformulas times positions of the lasso unrolled by one lap);
  a Spot worker's address space is limited to ``worker_memory_mb``, so an
  automaton that grows past it ends the route (Spot's ``std::bad_alloc``)
  instead of the machine's memory;
- **loop**: on a product or parts lasso each query is decided on its own
  lasso, whose loop is the lcm of its components' periods; ``max_loop``
  bounds it (positions). Past it a parts lasso's query is inconclusive, with
  the reason; a product lasso's is refused (an error).

A route that hits a bound stops and says so (:class:`RouteStatus`,
``status = "not finished"``, with the bound and the reason); the verdicts it
gave before are kept. The report's verdict then comes from the route that
finished (docs/monitor.md, "Route bounds").

>>> Bounds.parse_timeouts(["30"]) == {"spot": 30.0, "own": 30.0}
True
>>> Bounds.parse_timeouts(["30", "spot=0.5"]) == {"spot": 0.5, "own": 30.0}
True
>>> Bounds.parse_timeouts(["own=none"])["own"] is None
True
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from monitors.errors import MonitorError

__all__ = ["DEFAULT_TIMEOUT_S", "MAX_PRODUCT_STATES", "MAX_OWN_CELLS", "WORKER_MEMORY_MB",
           "MAX_LOOP",
           "VERDICT_ROUTES",
           "Bounds", "RouteStatus", "NotFinished"]

#: The command line's time bound per trace per route (seconds).
DEFAULT_TIMEOUT_S = 30.0
#: The Spot route's size bound: automaton states times lasso positions of one product.
MAX_PRODUCT_STATES = 10**7
#: The own route's size bound: subformulas times unrolled positions of one lasso.
MAX_OWN_CELLS = 2 * 10**8
#: The longest loop of one query's own lasso on a product or parts lasso (positions).
MAX_LOOP = 10**6
#: The address space of a Spot worker (MiB).
WORKER_MEMORY_MB = 4096
#: The routes that give lasso verdicts.
VERDICT_ROUTES = ("spot", "own")


class NotFinished(Exception):
    """A route stopped at one of its bounds; ``reason`` says which and where."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


@dataclass(frozen=True)
class Bounds:
    """The bounds of the verdict routes (see the module docstring).

    The default has no time bound (the library's ``check`` runs both routes in
    this process); the command line gives each route :data:`DEFAULT_TIMEOUT_S`.
    """

    timeout_s: Mapping[str, float | None] = field(
        default_factory=lambda: MappingProxyType({r: None for r in VERDICT_ROUTES}))
    max_product_states: int = MAX_PRODUCT_STATES
    max_own_cells: int = MAX_OWN_CELLS
    worker_memory_mb: int = WORKER_MEMORY_MB
    max_loop: int = MAX_LOOP

    def __post_init__(self) -> None:
        unknown = sorted(set(self.timeout_s) - set(VERDICT_ROUTES))
        if unknown:
            raise MonitorError(f"route bound for unknown route {', '.join(unknown)}",
                               hint=f"bound the routes {' and '.join(VERDICT_ROUTES)}")
        full = {r: self.timeout_s.get(r) for r in VERDICT_ROUTES}
        for r, s in full.items():
            if s is not None and not (isinstance(s, (int, float)) and math.isfinite(s)
                                      and s > 0):
                raise MonitorError(f"the time bound of route {r} must be a positive number "
                                   f"of seconds, got {s!r}")
        for name in ("max_product_states", "max_own_cells", "worker_memory_mb", "max_loop"):
            v = getattr(self, name)
            if type(v) is not int or v < 1:
                raise MonitorError(f"{name} must be an integer >= 1, got {v!r}")
        object.__setattr__(self, "timeout_s", MappingProxyType(
            {r: None if s is None else float(s) for r, s in full.items()}))

    @classmethod
    def uniform(cls, timeout_s: float | None, **sizes: int) -> Bounds:
        """Return bounds giving every route ``timeout_s`` seconds."""
        return cls(timeout_s={r: timeout_s for r in VERDICT_ROUTES}, **sizes)

    @staticmethod
    def parse_timeouts(values: Iterable[str]) -> dict[str, float | None]:
        """Return the time bounds of ``--route-timeout`` values, later ones winning.

        ``S`` bounds both routes, ``ROUTE=S`` one of them; ``none`` is no bound.
        Raises :class:`MonitorError` on anything else.
        """
        out: dict[str, float | None] = {r: DEFAULT_TIMEOUT_S for r in VERDICT_ROUTES}
        for text in values:
            route, _, raw = text.rpartition("=")
            routes = (route,) if route else VERDICT_ROUTES
            if route and route not in VERDICT_ROUTES:
                raise MonitorError(f"--route-timeout {text}: unknown route {route!r}",
                                   hint="write S, spot=S or own=S (seconds, or none)")
            seconds: float | None
            if raw.strip().lower() == "none":
                seconds = None
            else:
                try:
                    seconds = float(raw)
                except ValueError:
                    seconds = -1.0
                if not (math.isfinite(seconds) and seconds > 0):
                    raise MonitorError(f"--route-timeout {text}: expected a positive number "
                                       "of seconds or none",
                                       hint="e.g. --route-timeout 30, or spot=5")
            for r in routes:
                out[r] = seconds
        return out


@dataclass(frozen=True)
class RouteStatus:
    """What one verdict route did on a trace.

    ``status``: ``finished`` (every decision taken), ``not finished`` (it
    stopped at a bound, or failed: ``reason``), or ``not run`` (not asked
    for, or Spot is missing). ``decided`` of ``total`` decisions were taken
    (``total`` None on a finite trace, whose questions depend on the
    answers); ``seconds`` is the route's wall time, ``bound_s`` its time bound.
    """

    route: str
    status: str
    seconds: float
    bound_s: float | None
    decided: int
    total: int | None
    reason: str | None = None

    @property
    def finished(self) -> bool:
        """Return whether the route took every decision."""
        return self.status == "finished"

    def as_dict(self) -> dict[str, Any]:
        """Return the status as JSON-ready data."""
        return {"status": self.status, "seconds": round(self.seconds, 6),
                "bound_s": self.bound_s, "decided": self.decided, "total": self.total,
                "reason": self.reason}
