"""The planning methods of the ``fast`` portfolio, one package each, behind one interface.

Each method package (:mod:`.gf_cover`, :mod:`.keys`, :mod:`.product`) holds
its Python code and, when it has one, a compiled backend in ``_kernels.py``
(numba), and exports one :class:`Method`: ``applies(problem)`` checks the
cheap preconditions (the objective, the formula's shape), ``solve(problem)``
returns a :class:`~ltlreact.planner.model.Plan` or raises
:class:`~ltlreact.errors.NotApplicable` when a deeper one fails (the
portfolio then tries the next method), :class:`~ltlreact.errors.NoPlan` or
:class:`~ltlreact.errors.PlannerLimit`.

:func:`kernels` is the one way compiled code is loaded: it returns a
method's ``_kernels`` functions. For the methods listed in
:data:`INTERPRET_MAX_WORK` each call is dispatched by its size: a call
whose estimated work (array elements, times ``2^k`` over conjunct sets)
is at most that, while the process has run less than
:data:`INTERPRET_BUDGET` interpreted, runs the kernel's own source in the
interpreter (numba's decorators read as the
identity, as ``NUMBA_DISABLE_JIT`` does, but without importing numba at
all), a larger one runs the numba-compiled function, compiled on first use
or loaded from numba's on-disk cache (``cache=True``). Importing numba and
loading the machine code cost 0.5-1 s per process, while the small calls of
a small instance take milliseconds interpreted, so a small instance never
loads numba. Both routes run the same code on the same arrays, so they
return the same values (tests/test_startup.py plans the same optimum both
ways). Once a method's compiled module is loaded in the process (a large
call, or :mod:`ltlreact.planner.warmup`) every call of it is compiled.
Loaded code is process-wide, like any import; it holds no planning results
(those live in a :class:`~ltlreact.planner.cache.PlannerCache`).

May import: ``ltlreact.errors``, ``ltlreact.logic``, ``ltlreact.ts`` and
the planner's own ``model``, ``cache`` and ``graphs``; never the packages
after the planner (manager, sim, cli) nor spec, workspace or grouping.
"""

from __future__ import annotations

import builtins
import contextlib
import functools
import importlib
import importlib.machinery
import importlib.util
import inspect
import operator
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import Any, Protocol

from ltlreact.errors import NotApplicable
from ltlreact.logic.buchi import Buchi
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.model import Limits, Objective, Plan
from ltlreact.ts import Node, RobotTS

__all__ = ["Problem", "Method", "NotApplicable", "kernels", "compiled_kernels",
           "INTERPRET_MAX_WORK", "INTERPRET_BUDGET", "lasso_costs", "paths_plan"]

ENGINE = "fast"


@dataclass(frozen=True)
class Problem:
    """One planning question: robots (each with a proposition of the formula) and a formula.

    ``buchi`` is None when the formula has not been translated (``gf-cover``
    works from the text).
    """

    robots: tuple[RobotTS, ...]
    formula: str
    buchi: Buchi | None
    objective: Objective
    limits: Limits
    cache: PlannerCache
    deadline: float | None = None


class Method(Protocol):
    """A planning method: ``name`` (``Plan.stats["method"]``), ``applies`` and ``solve``."""

    name: str

    def applies(self, problem: Problem) -> bool:
        """Return whether the method's cheap preconditions hold (no search)."""
        ...

    def solve(self, problem: Problem) -> Plan:
        """Return the method's plan; raise NotApplicable if a deeper precondition fails."""
        ...


#: Per method, the largest call (in :func:`_work`'s units: array elements, times
#: ``2^k`` for a kernel over conjunct sets, times the sources of a search) that runs
#: interpreted while the method's compiled module is not loaded. One unit costs
#: about 1 us interpreted on this machine kind at load 8 (docs/benchmarks.md,
#: "Start-up"): MT*'s 50x50 maps make calls of at most 71,538 units, 0.07 s, and
#: 0.3 s for a whole plan, against 1.0-1.1 s to import numba and load machine code.
#: ``keys`` is not listed: its search explores an abstract graph its tables do not
#: bound (14,523 abstract states from tables of a few hundred entries on MT*'s
#: ws9_r3 phi2), so it is always compiled.
INTERPRET_MAX_WORK: dict[str, int] = {"gf_cover": 200_000}
#: Per method, the units a process runs interpreted in all; past them every call is
#: compiled (a long-running process, such as the manager re-planning, pays numba's
#: load once and then runs at full speed).
INTERPRET_BUDGET: dict[str, int] = {"gf_cover": 2_000_000}
_SPENT: dict[str, int] = {}

#: Test switch: when False, neither a loaded compiled module nor the spent budget
#: forces the compiled route (so a test can run both routes in one process).
USE_LOADED = True


def _module_name(method: str) -> str:
    if method not in ("gf_cover", "keys"):
        raise ValueError(f"no compiled kernels for method {method!r} (gf_cover or keys)")
    return f"ltlreact.planner.methods.{method}._kernels"


def compiled_kernels(method: str) -> ModuleType:
    """Return the numba-compiled ``_kernels`` module of ``method`` (imports numba)."""
    return importlib.import_module(_module_name(method))


class _NumbaStandIn(ModuleType):
    """What ``import numba`` gives the interpreted kernels: decorators that change nothing."""

    def __init__(self) -> None:
        super().__init__("numba")

    @staticmethod
    def njit(*args: Any, **kwargs: Any) -> Any:
        """Return the function itself (``@njit`` and ``@njit(cache=True)`` alike)."""
        if len(args) == 1 and callable(args[0]) and not kwargs:
            return args[0]
        return lambda fn: fn

    @staticmethod
    def objmode(**types: str) -> contextlib.AbstractContextManager[None]:
        """Return a context that does nothing (the code inside is Python already)."""
        return contextlib.nullcontext()


_STAND_IN = _NumbaStandIn()


def _import(name: str, globals: Any = None, locals: Any = None,  # noqa: A002
            fromlist: Sequence[str] = (), level: int = 0) -> Any:
    if level == 0 and (name == "numba" or name.startswith("numba.")):
        return _STAND_IN
    return builtins.__import__(name, globals, locals, fromlist, level)


@functools.cache
def _interpreted(method: str) -> ModuleType:
    """Return ``method``'s ``_kernels`` source executed as plain Python (numba not imported)."""
    name = _module_name(method)
    found = importlib.util.find_spec(name)
    if found is None or found.origin is None:  # pragma: no cover - an installation fault
        raise ImportError(f"cannot find {name}")
    # the module's own bytecode (its __pycache__ file when current, as an import reads it)
    code = importlib.machinery.SourceFileLoader(name, found.origin).get_code(name)
    if code is None:  # pragma: no cover - a source loader always returns code
        raise ImportError(f"no code for {name}")
    mod = ModuleType(f"{name}[interpreted]")
    mod.__file__ = found.origin
    mod.__dict__["__builtins__"] = dict(vars(builtins), __import__=_import)
    exec(code, mod.__dict__)  # noqa: S102 - our own installed module, run without numba
    return mod


def _elements(args: Sequence[Any]) -> int:
    n = 0
    for a in args:
        size = getattr(a, "size", None)
        if isinstance(size, int):
            n += size
        elif isinstance(a, (list, tuple)):
            n += len(a)
    return n


def _work(params: Sequence[str], args: Sequence[Any]) -> int:
    """Return an upper estimate of a kernel call's steps: its elements, times 2^k and sources.

    A kernel over conjunct sets (a parameter ``k``) may loop over all ``2^k``
    sets for each element, and a search from several sources (``srcs``) once
    per source; over-estimating only sends a call to the compiled route.
    """
    work = max(1, _elements(args))
    for name, a in zip(params, args, strict=False):
        if name == "k":
            try:
                k = operator.index(a)
            except TypeError:
                continue
            work <<= max(0, min(k, 62))
        elif name == "srcs":
            work *= max(1, _elements((a,)))
    return work


def _dispatcher(method: str, fname: str) -> Callable[..., Any]:
    name = _module_name(method)
    interpreted = getattr(_interpreted(method), fname)
    params = tuple(inspect.signature(interpreted).parameters)

    def call(*args: Any) -> Any:
        loaded = USE_LOADED and name in sys.modules
        work = _work(params, args)
        spent = _SPENT.get(method, 0) + work
        if loaded or work > INTERPRET_MAX_WORK[method] or (
                USE_LOADED and spent > INTERPRET_BUDGET[method]):
            return getattr(compiled_kernels(method), fname)(*args)
        _SPENT[method] = spent
        return interpreted(*args)

    call.__name__ = fname
    call.__doc__ = interpreted.__doc__
    return call


@functools.cache
def _dispatching(method: str) -> ModuleType:
    src = _interpreted(method)
    mod = ModuleType(f"{_module_name(method)}[dispatch]", src.__doc__)
    for key in getattr(src, "__all__", ()):
        value = getattr(src, key)
        setattr(mod, key, _dispatcher(method, key) if callable(value) else value)
    return mod


def kernels(method: str) -> ModuleType:
    """Return the kernels of ``method`` (``"gf_cover"`` or ``"keys"``), loaded once.

    For ``gf_cover``, a module whose functions run interpreted or compiled by
    the size of each call (:data:`INTERPRET_MAX_WORK`, :data:`INTERPRET_BUDGET`); for ``keys``, the
    compiled module. Numba is imported only when a call is compiled.
    """
    if method in INTERPRET_MAX_WORK and not (USE_LOADED
                                                 and _module_name(method) in sys.modules):
        return _dispatching(method)
    return compiled_kernels(method)


def _cost(ts: RobotTS, a: Node, b: Node) -> int:
    for v, c in ts.successors(a):
        if v == b:
            return c
    raise NotApplicable(f"internal: illegal step {a!r} -> {b!r} of {ts.name}")


def lasso_costs(robots: Sequence[RobotTS], prefixes: Sequence[Sequence[Node]],
                suffixes: Sequence[Sequence[Node]]) -> tuple[int, int]:
    """Return ``(prefix cost, suffix cost)`` of per-robot paths, recomputed from the moves."""
    cost_pre = cost_suf = 0
    for r, pre, suf in zip(robots, prefixes, suffixes, strict=True):
        path = list(pre) + [suf[0]]
        cost_pre += sum(_cost(r, a, b) for a, b in zip(path, path[1:], strict=False))
        cyc = list(suf) + [suf[0]]
        cost_suf += sum(_cost(r, a, b) for a, b in zip(cyc, cyc[1:], strict=False))
    return cost_pre, cost_suf


def paths_plan(problem: Problem, prefix: Sequence[Sequence[Node]],
               suffix: Sequence[Sequence[Node]], *, proven_prefix: bool,
               stats: dict[str, Any], unproven_note: str, t0: float,
               suffix_lower_bound: float | None = None) -> Plan:
    """Return the plan of per-robot paths (suffix-then-prefix objective).

    Costs are recomputed from the robots' moves. The suffix cost is proven
    optimal unless ``suffix_lower_bound`` (a proven bound) is below it: then
    the plan is not optimal and ``gap`` is the difference. A prefix of cost 0
    meets its only proven lower bound (0), so it is optimal too.
    """
    robots, objective = problem.robots, problem.objective
    cost_pre, cost_suf = lasso_costs(robots, prefix, suffix)
    lower = float(cost_suf) if suffix_lower_bound is None else min(float(cost_suf),
                                                                   suffix_lower_bound)
    stats = dict(stats, prefix_optimal=int(proven_prefix), lower_bound=lower,
                 suffix_lower_bound=lower, search_s=time.monotonic() - t0)
    optimal = (proven_prefix or cost_pre == 0) and lower >= cost_suf
    stats["prefix_lower_bound"] = float(cost_pre) if optimal or proven_prefix else 0.0
    if not optimal:
        stats["note"] = unproven_note if lower >= cost_suf else (
            f"suffix cost not proven optimal: proven lower bound {lower:g} "
            f"(product cycle / {stats.get('rounds_bound', '?')} rounds); prefix lower bound 0")
    return Plan.build(robots=[r.name for r in robots],
                      prefix={r.name: p for r, p in zip(robots, prefix, strict=True)},
                      suffix={r.name: s for r, s in zip(robots, suffix, strict=True)},
                      cost_prefix=cost_pre, cost_suffix=cost_suf, objective=objective.kind,
                      engine=ENGINE, optimal=optimal, gap=float(cost_suf) - lower,
                      time_s=time.monotonic() - t0, stats=stats, beta=objective.beta)
