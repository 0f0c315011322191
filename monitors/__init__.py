"""Independent trace monitor for ltlreact (never imports ``ltlreact``).

Reads a spec file and a trace file (docs/trace-format.md) on its own, and
gives the verdict of Phi and of every query on a lasso trace by two routes
that must agree: Spot (:mod:`monitors.spot_route`) and an own evaluator of
LTL on ultimately periodic words (:mod:`monitors.lasso`), each within a
time and a size bound (:mod:`monitors.bounds`, :mod:`monitors.routes`: a
route that cannot finish is reported "not finished" and the verdict comes
from the other); on a finite trace,
whether Phi can still be satisfied (:mod:`monitors.finite`, with the own
tableau :mod:`monitors.tableau`). It also runs the safety monitors
(:mod:`monitors.safety`: the robots' faults, and apart from them the events'
breaks of the environment assumption) and measures response times. See
docs/monitor.md.
"""

from __future__ import annotations

from monitors.bounds import Bounds, RouteStatus
from monitors.check import ROUTES, QueryResult, Report, check, check_files
from monitors.errors import (
    FormulaError,
    MalformedSpec,
    MalformedTrace,
    MonitorError,
    RouteDisagreement,
)
from monitors.lasso import Word, evaluate, holds
from monitors.ltl import Formula, parse
from monitors.safety import ENVIRONMENT_KINDS, ROBOT_KINDS, Violation
from monitors.spec import Spec, load_spec
from monitors.trace import Trace, parse_trace, read_trace

__all__ = [
    "Bounds",
    "ENVIRONMENT_KINDS",
    "ROBOT_KINDS",
    "ROUTES",
    "Formula",
    "FormulaError",
    "MalformedSpec",
    "MalformedTrace",
    "MonitorError",
    "QueryResult",
    "Report",
    "RouteDisagreement",
    "RouteStatus",
    "Spec",
    "Trace",
    "Violation",
    "Word",
    "check",
    "check_files",
    "evaluate",
    "holds",
    "load_spec",
    "parse",
    "parse_trace",
    "read_trace",
]
