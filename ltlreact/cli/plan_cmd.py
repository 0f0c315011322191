"""``ltlreact plan SPEC [--sensors ..] [--locations ..] [--engine ..] [--json] [--plot FILE]``.

Plans every group of the spec (the paper's creategroup) for the given sensor
values (default: the initial ones): the reduced spec ``Phi_redc`` of each
group goes to :func:`ltlreact.planner.plan`. Exit 0 when every group has a
plan, 1 when some group has none (the message names the active queries and
why) or a bound stopped the planner, 2 for a usage error. ``--json`` prints a
list with one object per group: ``group``, ``active``, ``formula``,
``robots``, ``cost`` (``prefix``, ``suffix``), ``prefix``, ``suffix``,
``engine``, ``objective``, ``optimal``, ``gap``, ``lower_bound`` (proven bounds
``suffix`` and ``prefix``), ``unproven`` (what is not proven, in words, or
null), ``time_s`` (and ``error``
for a group without plan). ``--plot FILE`` draws the grid, obstacles,
propositions and every robot's prefix (dashed) and suffix (solid).
"""

from __future__ import annotations

import argparse
import difflib
import json
import sys
from pathlib import Path
from typing import Any

from ltlreact.errors import LtlreactError, NoPlan, PlannerLimit
from ltlreact.planner import ENGINES, Limits, Objective, Plan, PlannerCache

__all__ = ["HELP", "add_arguments", "run", "parse_sensors", "parse_locations"]

HELP = "plan every group of a spec for given sensor values (optimal prefix-suffix lassos)"


def parse_sensors(text: str | None) -> dict[str, bool]:
    """Return ``{"b1": True, ...}`` from ``"b1=1,intrusion=0"`` (1/0, true/false, on/off).

    >>> parse_sensors("b1=1, intrusion=false")
    {'b1': True, 'intrusion': False}
    """
    out: dict[str, bool] = {}
    if not text:
        return out
    for item in text.split(","):
        item = item.strip()
        if not item:
            continue
        name, sep, value = item.partition("=")
        v = value.strip().lower()
        if not sep or v not in ("1", "0", "true", "false", "on", "off", "t", "f"):
            raise LtlreactError(f"--sensors: cannot read {item!r}",
                                hint="write NAME=1 or NAME=0, separated by commas")
        out[name.strip()] = v in ("1", "true", "on", "t")
    return out


def parse_locations(text: str | None) -> dict[str, tuple[int, ...] | str]:
    """Return sensor locations from ``"intrusion=3,7;other=dock"`` (cells or node names).

    >>> parse_locations("intrusion=3,7")
    {'intrusion': (3, 7)}
    >>> parse_locations("s=dock; t=1,2,0")
    {'s': 'dock', 't': (1, 2, 0)}
    """
    out: dict[str, tuple[int, ...] | str] = {}
    for item in (text or "").split(";"):
        item = item.strip()
        if not item:
            continue
        name, sep, value = item.partition("=")
        parts = [x.strip() for x in value.split(",")]
        if not sep or not name.strip() or not value.strip():
            raise LtlreactError(f"--locations: cannot read {item!r}",
                                hint="write NAME=X,Y (a cell) or NAME=node, separated by ';'")
        if all(x.lstrip("-").isdigit() for x in parts):
            out[name.strip()] = tuple(int(x) for x in parts)
        elif len(parts) == 1:
            out[name.strip()] = parts[0]
        else:
            raise LtlreactError(f"--locations: cannot read {item!r}",
                                hint="a cell is integers separated by commas, e.g. intrusion=3,7")
    return out


def _closest(word: str, known: Any) -> str:
    close = difflib.get_close_matches(word, list(known), n=3)
    return f"did you mean {' or '.join(close)}? " if close else ""


def check_sensors(spec: Any, values: dict[str, bool], source: Path) -> None:
    """Raise unless every name of ``--sensors`` is a sensor of ``spec``."""
    for name in values:
        if name not in spec.sensors:
            raise LtlreactError(f"--sensors: {name!r} is not a sensor of {source}",
                                hint=_closest(name, spec.sensors)
                                + f"sensors are: {', '.join(spec.sensors) or 'none'}")


def check_locations(spec: Any, locations: dict[str, tuple[int, ...] | str],
                    source: Path) -> None:
    """Raise unless each ``--locations`` entry names a located sensor and a workspace cell."""
    from ltlreact.problem import located_sensors
    from ltlreact.spec import geometry as geo

    located = located_sensors(spec)
    for name, cell in locations.items():
        if name not in spec.sensors:
            raise LtlreactError(f"--locations: {name!r} is not a sensor of {source}",
                                hint=_closest(name, spec.sensors)
                                + f"sensors are: {', '.join(spec.sensors) or 'none'}")
        if name not in located:
            raise LtlreactError(
                f"--locations: sensor {name!r} of {source} has no location",
                hint=(f"located sensors are: {', '.join(sorted(located))}" if located else
                      "no sensor of this spec has a location (give one a `location` or a "
                      "near_sensor proposition)"))
        if not geo.is_cell(spec.workspace, cell):
            shown = ",".join(map(str, cell)) if isinstance(cell, tuple) else cell
            grid = spec.workspace.grid
            where = (f"cells are 0..{grid.size[0] - 1} x 0..{grid.size[1] - 1}"
                     if grid is not None and len(grid.size) == 2 else
                     "give a cell (X,Y) of the grid" if grid is not None else
                     "give a node of the graph")
            raise LtlreactError(f"--locations: {name}={shown} is not in the workspace of "
                                f"{source}", hint=where)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``plan``."""
    parser.add_argument("spec", type=Path, metavar="SPEC", help="the spec file (YAML)")
    parser.add_argument("--sensors", default=None, metavar="NAME=V,...",
                        help="sensor values (1/0), the others at their initial values")
    parser.add_argument("--locations", default=None, metavar="NAME=X,Y;...",
                        help="where location sensors (e.g. an intruder) are, for near_sensor "
                             "propositions such as follow (default: none known)")
    parser.add_argument("--engine", choices=ENGINES, default="fast",
                        help="planning engine (default: fast)")
    parser.add_argument("--objective", choices=("suffix-then-prefix", "weighted"),
                        default="suffix-then-prefix",
                        help="minimum suffix cost then prefix cost (default), or "
                             "prefix + beta * suffix")
    parser.add_argument("--beta", type=float, default=1.0, help="beta of --objective weighted")
    parser.add_argument("--max-states", type=int, default=Limits().max_states,
                        help="bound on stored product states (default: %(default)s)")
    parser.add_argument("--time-limit", type=float, default=Limits().time_limit_s,
                        help="seconds per group (default: %(default)s)")
    parser.add_argument("--translate-timeout", type=float, default=Limits().translate_timeout_s,
                        help="seconds for Spot's translation (default: %(default)s)")
    parser.add_argument("--json", action="store_true", help="print a JSON list, one per group")
    parser.add_argument("--plot", type=Path, default=None, metavar="FILE",
                        help="draw the plans (PNG/SVG/PDF by extension)")


def _cells(path: tuple[Any, ...]) -> list[Any]:
    return [list(n) if isinstance(n, tuple) else n for n in path]


def _group_json(name: str, queries: tuple[str, ...], active: tuple[str, ...], formula: str,
                robots: tuple[str, ...], p: Plan | None, error: str | None) -> dict[str, Any]:
    out: dict[str, Any] = {"group": name, "queries": list(queries), "active": list(active),
                           "formula": formula, "robots": list(robots)}
    if p is not None:
        out.update({
            "cost": {"prefix": p.cost_prefix, "suffix": p.cost_suffix},
            "prefix": {r: _cells(p.prefix[r]) for r in p.robots},
            "suffix": {r: _cells(p.suffix[r]) for r in p.robots},
            "engine": p.engine, "objective": p.objective, "optimal": p.optimal,
            "gap": p.gap, "time_s": round(p.time_s, 6),
            "lower_bound": _bounds(p), "unproven": _unproven(p),
        })
    if error is not None:
        out["error"] = error
    return out


def _bounds(p: Plan) -> dict[str, float]:
    """Return the proven lower bounds on the suffix and prefix costs (the costs when optimal)."""
    suf = p.stats.get("suffix_lower_bound", p.cost_suffix if p.optimal else 0.0)
    pre = p.stats.get("prefix_lower_bound", p.cost_prefix if p.optimal else 0.0)
    return {"suffix": float(suf), "prefix": float(pre)}


def _unproven(p: Plan) -> str | None:
    """Return what is not proven optimal about ``p`` in words, or None when it is optimal."""
    if p.optimal:
        return None
    bounds = _bounds(p)
    if bounds["suffix"] < p.cost_suffix:
        return (f"the suffix cost {p.cost_suffix} is the best found; the optimum is at least "
                f"{bounds['suffix']:g} (proven lower bound), and the prefix cost "
                f"{p.cost_prefix} at least {bounds['prefix']:g}")
    if p.gap > 0:
        return f"the objective value is at most {p.gap:g} above the optimum (proven bound)"
    # the objective's value (the suffix cost, or the weighted sum) is proven optimal; what is
    # unproven is the tie-break on the prefix
    return (f"the {'suffix cost' if p.objective == 'suffix-then-prefix' else 'objective value'}"
            f" is proven optimal; the prefix cost {p.cost_prefix} is the best found, not "
            f"proven minimal (proven lower bound {bounds['prefix']:g})")


def _text(g: dict[str, Any]) -> str:
    head = (f"{g['group']} {{{', '.join(g['queries'])}}}  active: {{{', '.join(g['active'])}}}"
            f"  robots: {{{', '.join(g['robots'])}}}")
    lines = [head, f"  formula: {g['formula']}"]
    if "cost" in g:
        opt = "optimal" if g["optimal"] else f"not proven optimal: {g['unproven']}"
        lines.append(f"  cost: prefix {g['cost']['prefix']}, suffix {g['cost']['suffix']} "
                     f"({g['objective']}, {opt}, engine {g['engine']}, {g['time_s']:.3f} s)")
        for r in g["robots"]:
            pre = " ".join(map(str, g["prefix"][r])) or "-"
            suf = " ".join(map(str, g["suffix"][r]))
            lines.append(f"  {r}: prefix {pre} | suffix {suf}")
    if "error" in g:
        lines.append("  " + g["error"].replace("\n", "\n  "))
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Plan every group; print text or JSON; return the exit code."""
    from ltlreact.cli.common import imports_without_gc

    with imports_without_gc():
        from ltlreact.problem import (
            active_names,
            plan_group,
            plan_request,
            problem_from_spec,
            query_status,
            sensor_values,
        )
        from ltlreact.spec import load_spec

    if not args.spec.is_file():
        print(f"ltlreact plan: no such file: {args.spec}", file=sys.stderr)
        return 2
    spec = load_spec(args.spec)
    values = parse_sensors(args.sensors)
    objective = Objective(args.objective, beta=args.beta)
    limits = Limits(max_states=args.max_states, time_limit_s=args.time_limit,
                    translate_timeout_s=args.translate_timeout)
    check_sensors(spec, values, args.spec)
    locations = parse_locations(args.locations)
    check_locations(spec, locations, args.spec)
    if args.plot is not None:
        from ltlreact.fileio import check_output_file
        from ltlreact.report.plan_figure import check_plottable
        check_plottable(spec, args.plot)
        check_output_file(args.plot, flag="--plot")
    problem = problem_from_spec(spec)
    values = sensor_values(problem, values)
    results: list[dict[str, Any]] = []
    plans: list[Plan] = []
    failed = False
    cache = PlannerCache()
    for group in problem.groups:
        status = query_status(group, values)
        active = active_names(group, status)
        request = plan_request(problem, group, status, locations=locations, engine=args.engine,
                               starts=[problem.robots[r].start for r in group.robots])
        formula = request.formula
        p: Plan | None = None
        error = None
        try:
            p = plan_group(problem, request, objective=objective, limits=limits, cache=cache)
            plans.append(p)
        except NoPlan as exc:
            failed = True
            error = (f"no plan: the conjunction of {{{', '.join(active)}}} has no run of the "
                     f"robots {{{', '.join(group.robots)}}}: {exc.message}")
            if not locations and any(p.near_sensor for p in spec.propositions.values()):
                error += " (a near_sensor proposition has no cells until --locations gives "\
                         "its sensor's cell)"
        except PlannerLimit as exc:
            failed = True
            error = f"planner limit: {exc}"
            if isinstance(exc.best, Plan):
                p = exc.best
                plans.append(p)
        results.append(_group_json(group.name, tuple(q.name for q in group.queries), active,
                                   formula, group.robots, p, error))
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        print("\n".join(_text(g) for g in results))
    if args.plot is not None:
        from ltlreact.report.plan_figure import plot_plans
        plot_plans(spec, dict(problem.robots), plans, args.plot)
        if not args.json:
            print(f"plot written to {args.plot}")
    if failed:
        for g in results:
            if "error" in g:
                print(f"ltlreact plan: {g['group']}: {g['error']}", file=sys.stderr)
        return 1
    return 0
