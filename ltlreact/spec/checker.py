"""Load and check spec files, collecting every located error (issue 2).

:func:`check_text` runs the layers in order and stops at the first layer
that fails, reporting every error of that layer at once:

1. size bounds of the file, safe YAML with duplicate-key detection;
2. structure (pydantic: unknown or missing keys, wrong types);
3. names (pattern, uniqueness across robots/propositions/sensors, names
   Spot would misread such as ``Goal`` = ``G(oal)``), references, cells
   inside the workspace, starts and proposition cells on obstacles,
   reachability of every proposition from the start of a robot that may
   make it true, counts against :class:`Limits`;
4. formulas: each query ``G(psi -> F(phi W !psi))`` (``when``/``then`` or a
   whole ``formula`` recognised up to Spot's normalisation), psi Boolean over
   sensors, phi over propositions, phi satisfiable as LTL (translated under a
   time limit), and, when :mod:`ltlreact.planner` provides ``feasible``, the
   product-emptiness check of phi on the robots that can serve it;
5. the environment section and the bundled event file.

Errors are :class:`~ltlreact.errors.SpecError` (or its subclasses
:class:`~ltlreact.errors.FormulaSyntaxError` and
:class:`~ltlreact.errors.NotInFragment`) located by file, 1-based line and
column, and key path such as ``queries[2].then``.
"""

from __future__ import annotations

import difflib
import hashlib
import importlib
import importlib.util
import itertools
import types
import typing
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pydantic
from pydantic import BaseModel

from ltlreact.errors import (
    FormulaSyntaxError,
    Location,
    LtlreactError,
    NotInFragment,
    SpecError,
    SpecErrors,
    TranslationLimit,
)
from ltlreact.logic import spot_adapter as sa
from ltlreact.spec import geometry as geo
from ltlreact.spec.model import (
    NAME_RE,
    Event,
    EventFile,
    Query,
    Robot,
    Sensor,
    Spec,
    SpecFile,
)
from ltlreact.spec.yamlloc import KeyPath as Path_
from ltlreact.spec.yamlloc import Locations, format_path, load_located

__all__ = ["Limits", "check_text", "load_spec", "load_events", "load_event_file",
           "split_conjunction", "did_you_mean"]


def did_you_mean(name: str, known: Iterable[str], hint: str = "") -> str:
    """Return ``hint`` led by the names of ``known`` closest to ``name`` (difflib), if any.

    >>> did_you_mean("sensro", ["sensor", "robot"], "sensors are: sensor")
    "did you mean 'sensor'? sensors are: sensor"
    >>> did_you_mean("zz", ["sensor"], "sensors are: sensor")
    'sensors are: sensor'
    """
    close = difflib.get_close_matches(name, sorted(set(known)), n=3, cutoff=0.6)
    if not close:
        return hint
    lead = "did you mean " + " or ".join(repr(c) for c in close) + "?"
    return f"{lead} {hint}" if hint else lead



@dataclass(frozen=True)
class Limits:
    """Bounds that keep checking (and planning) a spec finite and small."""

    max_bytes: int = 1 << 20
    max_yaml_nodes: int = 200_000
    max_cells: int = 250_000
    max_graph_edges: int = 1_000_000
    max_robots: int = 64
    max_propositions: int = 4096
    max_sensors: int = 1024
    max_queries: int = 512
    max_formula_chars: int = 4096
    max_events: int = 100_000
    translate_timeout: float = 20.0
    translate_memory_mb: int = 1024


@dataclass
class _Ctx:
    file: str | None
    locs: Locations
    errors: list[SpecError] = field(default_factory=list)

    def err(self, path: Path_, message: str, hint: str, *, at_key: bool = False,
            cls: type[SpecError] = SpecError) -> None:
        self.errors.append(cls(message, hint=hint,
                               location=self.locs.location(path, at_key=at_key)))


# ---------------------------------------------------------------- structure


def _unwrap(tp: Any) -> list[Any]:
    """Return the model classes / containers reachable inside annotation ``tp``."""
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        return _unwrap(typing.get_args(tp)[0])
    if origin in (typing.Union, types.UnionType):
        return [x for a in typing.get_args(tp) for x in _unwrap(a)]
    return [tp]


def _model_at(path: Path_, root: type[BaseModel] = SpecFile) -> type[BaseModel] | None:
    """Return the model class that describes the mapping at ``path`` of a ``root`` file."""
    cur: list[Any] = [root]
    for part in path:
        nxt: list[Any] = []
        for tp in cur:
            if isinstance(tp, type) and issubclass(tp, BaseModel):
                if isinstance(part, str) and part in tp.model_fields:
                    nxt += _unwrap(tp.model_fields[part].annotation)
                continue
            origin = typing.get_origin(tp)
            args = typing.get_args(tp)
            if origin is dict and isinstance(part, str):
                nxt += _unwrap(args[1])
            elif origin is tuple and isinstance(part, int) and args:
                nxt += _unwrap(args[0])
        cur = nxt
    for tp in cur:
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            return tp
    return None


def _data_path(data: Any, loc: Iterable[Any]) -> tuple[Path_, bool]:
    """Return the part of pydantic's ``loc`` that indexes ``data``, and if it is complete."""
    out: list[str | int] = []
    cur = data
    for part in loc:
        if isinstance(cur, dict) and isinstance(part, str) and part in cur:
            out.append(part)
            cur = cur[part]
        elif isinstance(cur, list) and isinstance(part, int) and 0 <= part < len(cur):
            out.append(part)
            cur = cur[part]
        elif isinstance(cur, dict) and isinstance(part, str):
            return tuple(out) + (part,), False
        # else: a union tag or validator name, not part of the data
    return tuple(out), True


def _structure(ctx: _Ctx, data: Any, model: type[BaseModel], root: Path_ = ()) -> Any:
    """Validate ``data`` against ``model``; record errors; return the model or None."""
    if not isinstance(data, dict):
        ctx.err(root, "the document must be a mapping of keys (workspace, robots, ...)"
                if not root else "expected a mapping here",
                "see docs/spec-format.md for the layout of a spec file")
        return None
    try:
        return model.model_validate(data)
    except pydantic.ValidationError as exc:
        seen: set[tuple[Path_, str]] = set()
        for e in exc.errors(include_url=False):
            path, complete = _data_path(data, e["loc"])
            path = root + path
            kind = e["type"]
            if kind == "extra_forbidden":
                owner = _model_at(path[len(root):-1], model)
                allowed = sorted(owner.model_fields) if owner is not None else []
                key = (path, kind)
                if key in seen:
                    continue
                seen.add(key)
                ctx.err(path, f"unknown key {path[-1]!r}",
                        did_you_mean(str(path[-1]), allowed,
                                     f"allowed keys here: {', '.join(allowed)}" if allowed
                                     else "remove it or check its spelling"), at_key=True)
            elif kind == "missing" or not complete:
                parent = path[:-1]
                key = (path, "missing")
                if key in seen:
                    continue
                seen.add(key)
                ctx.err(parent, f"missing key {path[-1]!r}"
                        + (f" in {format_path(parent)}" if parent else ""),
                        "add it; see docs/spec-format.md", at_key=True)
            else:
                key = (path, "value")
                if key in seen:
                    continue
                seen.add(key)
                msg = e["msg"].removeprefix("Value error, ")
                ctx.err(path, f"{msg} (got {_short(e.get('input'))})",
                        "see docs/spec-format.md for what this key takes")
        return None


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


# -------------------------------------------------------------------- names


def _check_name(ctx: _Ctx, path: Path_, name: str, what: str) -> bool:
    if not NAME_RE.match(name):
        ctx.err(path, f"{what} name {name!r} is not a valid name",
                "use letters, digits and _ and start with a letter or _", at_key=True)
        return False
    if sa.misread_name(name):
        ctx.err(path, f"{what} name {name!r} would be misread by Spot "
                "(a name starting with F, G, X, U, W, R or M followed by letters or digits "
                "reads as a temporal operator)",
                f"rename it, e.g. to {name.lower()!r} or 'x_{name}'", at_key=True)
        return False
    return True


def _names(ctx: _Ctx, f: SpecFile) -> None:
    owner: dict[str, str] = {}
    for section, what in (("robots", "robot"), ("propositions", "proposition"),
                          ("sensors", "sensor")):
        for name in getattr(f, section):
            path: Path_ = (section, name)
            if not _check_name(ctx, path, name, what):
                continue
            if name in owner:
                ctx.err(path, f"name {name!r} is used for a {what} and a {owner[name]}",
                        "robots, propositions and sensors must have distinct names",
                        at_key=True)
            else:
                owner[name] = what
    seen: dict[str, int] = {}
    for i, q in enumerate(f.queries or ()):
        path = ("queries", i, "name")
        if not NAME_RE.match(q.name):
            ctx.err(path, f"query name {q.name!r} is not a valid name",
                    "use letters, digits and _, e.g. phi1")
        elif q.name in seen:
            ctx.err(path, f"duplicate query name {q.name!r} (also queries[{seen[q.name]}])",
                    "give every query its own name")
        else:
            seen[q.name] = i


# ---------------------------------------------------------------- workspace


def _workspace(ctx: _Ctx, f: SpecFile, lim: Limits) -> bool:
    ws = f.workspace
    ok = True
    if ws.grid is not None:
        g = ws.grid
        size = g.size
        cells = 1
        for n in size:
            cells *= n
        if cells > lim.max_cells:
            ctx.err(("workspace", "grid", "size"), f"the grid has {cells} cells, over the "
                    f"limit of {lim.max_cells}", "use a smaller grid or a roadmap graph")
            return False
        for i, c in enumerate(g.obstacles):
            if not geo.is_cell(ws, c):
                ctx.err(("workspace", "grid", "obstacles", i),
                        f"obstacle {_short(c)} is not a cell of the {_dims(size)} grid",
                        f"cells are [x, y{', z' if len(size) == 3 else ''}] with "
                        f"0 <= x < {size[0]}, 0 <= y < {size[1]}")
                ok = False
        if g.map is not None:
            path: Path_ = ("workspace", "grid", "map")
            rows = g.map.splitlines()
            if len(size) != 2:
                ctx.err(path, "a text map describes a 2-D grid only",
                        "list the obstacles of a 3-D grid under obstacles")
                ok = False
            elif len(rows) != size[1] or any(len(r) != size[0] for r in rows):
                bad = [i + 1 for i, r in enumerate(rows) if len(r) != size[0]]
                ctx.err(path, f"the map must have {size[1]} lines of {size[0]} characters "
                        f"(it has {len(rows)} lines"
                        + (f"; line(s) {bad[:5]} have another length" if bad else "") + ")",
                        "draw one character per cell, '#' for an obstacle, '.' for free")
                ok = False
            elif any(ch not in "#. " for r in rows for ch in r):
                ctx.err(path, "the map may contain only '#', '.' and spaces",
                        "use '#' for obstacles and '.' for free cells")
                ok = False
    else:
        gr = ws.graph
        if gr is None:
            return False
        if len(gr.nodes) > lim.max_cells or len(gr.edges) > lim.max_graph_edges:
            ctx.err(("workspace", "graph"), f"the graph has {len(gr.nodes)} nodes and "
                    f"{len(gr.edges)} edges, over the limits ({lim.max_cells}, "
                    f"{lim.max_graph_edges})", "use a smaller roadmap")
            return False
        seen: set[str] = set()
        for i, node in enumerate(gr.nodes):
            if node in seen:
                ctx.err(("workspace", "graph", "nodes", i), f"duplicate node {node!r}",
                        "list every node once")
                ok = False
            seen.add(node)
        for i, (u, v, cost) in enumerate(gr.edges):
            for j, x in ((0, u), (1, v)):
                if x not in seen:
                    ctx.err(("workspace", "graph", "edges", i, j), f"unknown node {x!r}",
                            did_you_mean(x, seen, "list it under nodes first"))
                    ok = False
            if cost < 1:
                ctx.err(("workspace", "graph", "edges", i, 2), f"edge cost {cost} is not positive",
                        "edge costs are integers >= 1 (the paper's w: E -> N>0)")
                ok = False
            if u == v:
                ctx.err(("workspace", "graph", "edges", i), f"self-loop on {u!r}",
                        "staying in place is the robot's stay action; remove the edge")
                ok = False
    return ok


def _dims(size: tuple[int, ...]) -> str:
    return "x".join(map(str, size))


# ------------------------------------------------------------------- robots


def _motion(f: SpecFile, r: Robot) -> geo.Motion:
    if r.motion is not None:
        return r.motion
    if f.workspace.graph is not None:
        return "graph"
    return 4 if f.workspace.grid is not None and len(f.workspace.grid.size) == 2 else 6


def _robots(ctx: _Ctx, f: SpecFile, lim: Limits) -> dict[str, Robot]:
    """Check the robots and return them with starts resolved and motions defaulted."""
    ws = f.workspace
    blocked = geo.obstacles(ws)
    out: dict[str, Robot] = {}
    starts: dict[tuple[str, Any], str] = {}
    if len(f.robots) > lim.max_robots:
        ctx.err(("robots",), f"{len(f.robots)} robots, over the limit of {lim.max_robots}",
                "split the system into several specs")
        return out
    for name, r in f.robots.items():
        base: Path_ = ("robots", name)
        motion = _motion(f, r)
        if ws.graph is not None and motion != "graph":
            ctx.err(base + ("motion",), f"motion {motion!r} needs a grid workspace",
                    "on a graph workspace use motion: graph (the default)")
            continue
        if ws.grid is not None:
            dims = len(ws.grid.size)
            if motion == "graph" or (dims == 2 and motion in (6, 26)):
                ctx.err(base + ("motion",), f"motion {motion!r} does not fit a "
                        f"{dims}-D grid", "use 4 or 8 in 2-D, 6 or 26 (or 4/8, planar) in 3-D")
                continue
        start = r.start
        spath = base + ("start",)
        if isinstance(start, str) and not (ws.graph is not None and start in ws.graph.nodes):
            prop = f.propositions.get(start)
            if prop is None:
                known = [*f.propositions, *(ws.graph.nodes if ws.graph is not None else ())]
                ctx.err(spath, f"start {start!r} is neither a cell nor a proposition",
                        did_you_mean(start, known, "give a cell [x, y] or the name of a "
                                     "proposition with one cell"))
                continue
            if prop.cells is None or len(prop.cells) != 1:
                ctx.err(spath, f"start proposition {start!r} must have exactly one cell",
                        "give the start as a cell [x, y] instead")
                continue
            start = prop.cells[0]
        if not geo.is_cell(ws, start):
            ctx.err(spath, f"start {_short(start)} is outside the workspace"
                    + (f" ({_dims(ws.grid.size)} grid)" if ws.grid is not None else ""),
                    "give a cell inside the grid (0-based coordinates) or a graph node")
            continue
        if start in blocked:
            ctx.err(spath, f"robot {name} starts on the obstacle {_short(start)}",
                    "move the start to a free cell or remove the obstacle")
            continue
        first = starts.get((r.layer, start))
        if first is not None:
            # the dispatcher keeps robots of one layer on distinct cells (it keys
            # (layer, cell, t)); two that start on one cell are a collision at step 0
            via = f" (its start {r.start!r})" if r.start != start else ""
            at = ctx.locs.value(("robots", first, "start"))
            there = f" ({first}'s start is at line {at[0]})" if at is not None else ""
            ctx.err(spath, f"robots {first} and {name} of layer {r.layer!r} both start on "
                    f"the cell {_cell_text(start)}{via}{there}",
                    f"give {name} a free start cell of its own: robots of one layer may not "
                    "share a cell (robots of different layers, e.g. ground and air, may)")
            continue
        starts[(r.layer, start)] = name
        out[name] = r.model_copy(update={"start": start, "motion": motion})
    return out


def _cell_text(c: Any) -> str:
    """Return a cell as written in a spec file: ``[x, y]`` or a node name."""
    return f"[{', '.join(map(str, c))}]" if isinstance(c, tuple) else repr(c)


# ------------------------------------------------------------- propositions


def _propositions(ctx: _Ctx, f: SpecFile, robots: Mapping[str, Robot], lim: Limits) -> None:
    ws = f.workspace
    blocked = geo.obstacles(ws)
    if len(f.propositions) > lim.max_propositions:
        ctx.err(("propositions",), f"{len(f.propositions)} propositions, over the limit of "
                f"{lim.max_propositions}", "split the spec")
        return
    reach: dict[str, frozenset[Any]] = {}
    for name, p in f.propositions.items():
        base: Path_ = ("propositions", name)
        ok = True
        for i, rn in enumerate(p.robots):
            if rn not in f.robots:
                ctx.err(base + ("robots", i), f"unknown robot {rn!r}",
                        did_you_mean(rn, f.robots, f"robots are: {', '.join(f.robots)}"))
                ok = False
        if p.near_sensor is not None:
            s = f.sensors.get(p.near_sensor)
            if s is None:
                ctx.err(base + ("near_sensor",), f"unknown sensor {p.near_sensor!r}",
                        did_you_mean(p.near_sensor, f.sensors,
                                     f"sensors are: {', '.join(f.sensors) or '(none)'}"))
            elif s.location is None and not (
                    p.near_sensor in f.environment
                    and f.environment[p.near_sensor].location is not None):
                ctx.err(base + ("near_sensor",), f"sensor {p.near_sensor!r} has no location",
                        "give the sensor a location ({initial: false, location: [x, y]}) "
                        "or an environment location model")
            continue
        cells = p.cells or ()
        if not cells:
            ctx.err(base + ("cells",), f"proposition {name} has no cells",
                    "list at least one cell")
            continue
        for i, c in enumerate(cells):
            if not geo.is_cell(ws, c):
                ctx.err(base + ("cells", i), f"cell {_short(c)} of {name} is outside the "
                        "workspace", "give cells inside the grid (0-based) or graph nodes")
                ok = False
            elif c in blocked:
                ctx.err(base + ("cells", i), f"cell {_short(c)} of {name} is an obstacle",
                        "move the proposition to a free cell or remove the obstacle")
                ok = False
        if not ok:
            continue
        serving = [rn for rn in p.robots if rn in robots]
        if len(serving) != len(p.robots):
            continue  # a robot failed its own checks; reachability would mislead
        hit = False
        for rn in serving:
            r = robots[rn]
            if rn not in reach:
                reach[rn] = geo.reachable(ws, r.start, r.motion or 4)
            if any(c in reach[rn] for c in cells):
                hit = True
                break
        if not hit:
            ctx.err(base + ("cells",), f"no cell of {name} is reachable from the start of "
                    f"any robot that may make it true ({', '.join(p.robots)})",
                    "open a path through the obstacles, or let another robot serve it")


# ------------------------------------------------------------------ sensors


def _sensors(ctx: _Ctx, f: SpecFile, lim: Limits) -> dict[str, Sensor]:
    if len(f.sensors) > lim.max_sensors:
        ctx.err(("sensors",), f"{len(f.sensors)} sensors, over the limit of {lim.max_sensors}",
                "split the spec")
    ws = f.workspace
    for name, s in f.sensors.items():
        if s.location is not None:
            if not geo.is_cell(ws, s.location):
                ctx.err(("sensors", name, "location"), f"location {_short(s.location)} of "
                        f"{name} is outside the workspace", "give a cell of the workspace")
            elif s.location in geo.obstacles(ws):
                ctx.err(("sensors", name, "location"), f"location {_short(s.location)} of "
                        f"{name} is an obstacle", "give a free cell")
    return dict(f.sensors)


# ------------------------------------------------------------------ queries


def split_conjunction(text: str) -> list[str]:
    """Return the top-level ``&`` operands of ``text`` in written order.

    >>> split_conjunction("G(a -> F(b W !a)) & G(c -> F(d W !c))")
    ['G(a -> F(b W !a))', 'G(c -> F(d W !c))']
    """
    norm = sa.normalize_symbols(text)
    parts: list[str] = []
    depth = 0
    cur = ""
    i = 0
    while i < len(norm):
        ch = norm[i]
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if depth == 0 and ch == "&":
            parts.append(cur)
            cur = ""
            i += 2 if norm[i:i + 2] == "&&" else 1
            continue
        if depth == 0 and norm[i:i + 2] == "/\\":
            parts.append(cur)
            cur = ""
            i += 2
            continue
        cur += ch
        i += 1
    parts.append(cur)
    return [p.strip() for p in parts]


@dataclass(frozen=True)
class _RawQuery:
    name: str
    path: Path_
    when: str | None
    then: str | None
    formula: str | None


def _raw_queries(ctx: _Ctx, f: SpecFile, lim: Limits) -> list[_RawQuery]:
    if f.queries is not None:
        return [_RawQuery(q.name, ("queries", i), q.when, q.then, q.formula)
                for i, q in enumerate(f.queries)]
    text = f.phi or ""
    if len(text) > lim.max_formula_chars * max(1, lim.max_queries):
        ctx.err(("phi",), "phi is too long", "split it into queries")
        return []
    parts = split_conjunction(text)
    try:
        whole = sa.parse(text)
        joined = sa.parse(" & ".join(f"({p})" for p in parts))
    except FormulaSyntaxError as exc:
        ctx.err(("phi",), exc.message, exc.hint or "", cls=FormulaSyntaxError)
        return []
    except ValueError:
        joined = ""
        whole = "?"
    if whole != joined:
        ctx.err(("phi",), "phi is not a conjunction of queries at its top level",
                "write phi as G(psi1 -> F(phi1 W !psi1)) & G(psi2 -> ...), or use queries:",
                cls=NotInFragment)
        return []
    return [_RawQuery(f"phi{i + 1}", ("phi",), None, None, p) for i, p in enumerate(parts)]


def _parse_at(ctx: _Ctx, path: Path_, text: str, lim: Limits) -> str | None:
    if len(text) > lim.max_formula_chars:
        ctx.err(path, f"the formula has {len(text)} characters, over the limit of "
                f"{lim.max_formula_chars}", "split the query into smaller ones")
        return None
    try:
        return sa.parse(text)
    except FormulaSyntaxError as exc:
        ctx.err(path, exc.message, exc.hint or "", cls=FormulaSyntaxError)
    except (ValueError, RuntimeError) as exc:  # defensive: Spot's own parser failures
        ctx.err(path, f"formula {text!r} does not parse: {exc}",
                "use Spot's syntax or the paper's symbols", cls=FormulaSyntaxError)
    return None


def _never_forever(phi: str, lim: Limits) -> bool:
    """Return whether ``FG(phi)`` is unsatisfiable (what the planner of a query must achieve).

    Conjunctions of ``GF`` over positive disjunctions (patrol, follow, charge
    queries) are satisfiable without building their automaton, whose size is
    exponential in the number of conjuncts; other formulas are translated
    under the time limit.
    """
    fg = f"F G ({phi})"
    gf = sa.gf_conjuncts(fg)
    if gf is not None:
        return False  # every D_j is a non-empty positive disjunction: all-true satisfies it
    return _buchi_empty(fg, lim)


def _buchi_empty(text: str, lim: Limits) -> bool:
    """Return whether the Büchi automaton of ``text`` accepts no word (time-bounded)."""
    import networkx as nx

    b = sa.translate(text, timeout=lim.translate_timeout, memory_mb=lim.translate_memory_mb)
    g = nx.DiGraph()
    g.add_node(b.init)
    for q, es in enumerate(b.edges):
        for e in es:
            g.add_edge(q, e.dst)
    live = nx.descendants(g, b.init) | {b.init}
    comp: dict[int, int] = {}
    for k, scc in enumerate(nx.strongly_connected_components(g.subgraph(live))):
        for q in scc:
            comp[q] = k
    for q, es in enumerate(b.edges):
        if q not in live:
            continue
        for e in es:
            if e.accepting and (e.dst == q or comp.get(e.dst) == comp.get(q)):
                return False
    return True


def _queries(ctx: _Ctx, f: SpecFile, lim: Limits) -> list[tuple[Query, Path_]]:
    raws = _raw_queries(ctx, f, lim)
    if len(raws) > lim.max_queries:
        ctx.err(("queries",), f"{len(raws)} queries, over the limit of {lim.max_queries}",
                "split the spec")
        return []
    sensors = set(f.sensors)
    props = set(f.propositions)
    out: list[tuple[Query, Path_]] = []
    for rq in raws:
        if rq.formula is not None:
            fpath = rq.path + (("formula",) if f.queries is not None else ())
            whole = _parse_at(ctx, fpath, rq.formula, lim)
            if whole is None:
                continue
            m = sa.match_fragment(whole)
            if m is None:
                ctx.err(fpath, f"query {rq.name} is not of the form G(psi -> F(phi W !psi)): "
                        f"{whole}", "write it as when: psi and then: phi, or as "
                        "G(psi -> F(phi W !psi)) with psi Boolean over sensors",
                        cls=NotInFragment)
                continue
            psi, phi = m
            ppath = tpath = fpath
        else:
            ppath, tpath = rq.path + ("when",), rq.path + ("then",)
            p1 = _parse_at(ctx, ppath, rq.when or "", lim)
            p2 = _parse_at(ctx, tpath, rq.then or "", lim)
            if p1 is None or p2 is None:
                continue
            psi, phi = p1, p2
        ok = True
        if not sa.is_boolean(psi):
            ctx.err(ppath, f"psi of {rq.name} ({psi}) is not Boolean", "psi is a condition on "
                    "the current sensor values: no G, F, X, U, W", cls=NotInFragment)
            ok = False
        for a in sorted(sa.atoms(psi)):
            if a in props:
                ctx.err(ppath, f"psi of {rq.name} uses the proposition {a!r}",
                        "psi may use sensors only; move robot conditions to then",
                        cls=NotInFragment)
                ok = False
            elif a not in sensors:
                ctx.err(ppath, f"psi of {rq.name} uses the unknown name {a!r}",
                        did_you_mean(a, sensors,
                                     f"sensors are: {', '.join(sorted(sensors)) or '(none)'}"))
                ok = False
        for a in sorted(sa.atoms(phi)):
            if a in sensors:
                ctx.err(tpath, f"phi of {rq.name} uses the sensor {a!r}",
                        "phi may use robot propositions only; move sensor conditions to when",
                        cls=NotInFragment)
                ok = False
            elif a not in props:
                ctx.err(tpath, f"phi of {rq.name} uses the unknown name {a!r}",
                        did_you_mean(a, props,
                                     "declare it under propositions, or fix its spelling"))
                ok = False
        if not ok:
            continue
        try:
            if _never_forever(phi, lim):
                if _buchi_empty(phi, lim):
                    ctx.err(tpath, f"phi of {rq.name} is unsatisfiable: no infinite word "
                            f"satisfies {phi}", "the query can never be served; fix the formula")
                else:
                    ctx.err(tpath, f"phi of {rq.name} can hold, but FG({phi}) is unsatisfiable: "
                            "no run keeps phi from some step on, which is what the planner "
                            "must achieve while psi holds",
                            "the query can never be served; fix the formula")
                continue
        except TranslationLimit as exc:
            ctx.err(tpath, f"phi of {rq.name}: {exc.message}",
                    exc.hint or "split the query into smaller ones")
            continue
        out.append((Query(name=rq.name, psi=psi, phi=phi), tpath))
    return out


# -------------------------------------------------------------- environment


def _environment(ctx: _Ctx, f: SpecFile) -> None:
    for name, env in f.environment.items():
        base: Path_ = ("environment", name)
        if name not in f.sensors:
            ctx.err(base, f"unknown sensor {name!r}",
                    did_you_mean(name, f.sensors, f"sensors are: {', '.join(f.sensors)}"),
                    at_key=True)
            continue
        for i, step in enumerate(env.response):
            sp = base + ("response", i)
            prop = f.propositions.get(step.prop)
            if prop is None:
                ctx.err(sp + ("prop",), f"unknown proposition {step.prop!r}",
                        did_you_mean(step.prop, f.propositions, "a response step names a "
                                     "proposition the robots make true"))
                continue
            for j, rn in enumerate(step.robots or ()):
                if rn not in f.robots:
                    ctx.err(sp + ("robots", j), f"unknown robot {rn!r}",
                            did_you_mean(rn, f.robots, f"robots are: {', '.join(f.robots)}"))
                elif rn not in prop.robots:
                    ctx.err(sp + ("robots", j), f"robot {rn} cannot make {step.prop} true",
                            f"{step.prop} is served by {', '.join(prop.robots)}")
        if env.location is not None:
            if f.sensors[name].location is None and not any(
                    p.near_sensor == name for p in f.propositions.values()):
                ctx.err(base + ("location",), f"sensor {name} has no location to move",
                        "give the sensor a location, or remove this location model")
            for i, c in enumerate(env.location.entries):
                lp = base + ("location", "entries", i)
                if not geo.is_cell(f.workspace, c):
                    ctx.err(lp, f"entry {_short(c)} is outside the workspace",
                            "give a cell of the workspace")
                elif c in geo.obstacles(f.workspace):
                    ctx.err(lp, f"entry {_short(c)} is an obstacle", "give a free cell")


# ------------------------------------------------------------- feasibility


def _planner_feasible() -> Callable[..., bool] | None:
    """Return ``ltlreact.planner.feasible`` when the planner package provides it."""
    if importlib.util.find_spec("ltlreact.planner") is None:
        return None
    mod = importlib.import_module("ltlreact.planner")
    fn = getattr(mod, "feasible", None)
    return fn if callable(fn) else None


def _candidate_locations(spec: Spec, phi: str) -> list[dict[str, Any]]:
    """Return sensor locations to check a phi with ``near_sensor`` propositions at.

    For each sensor bound to a proposition of ``phi``: its environment
    ``entries`` (where the target may appear) or else its spec location; at
    most 16 combinations.
    """
    per: list[list[tuple[str, Any]]] = []
    for a in sorted(sa.atoms(phi)):
        s = spec.propositions[a].near_sensor
        if s is None or any(x[0][0] == s for x in per if x):
            continue
        env = spec.environment.get(s)
        if env is not None and env.location is not None:
            per.append([(s, c) for c in env.location.entries])
        else:
            per.append([(s, spec.sensors[s].location)])
    return [dict(combo) for combo in itertools.islice(itertools.product(*per), 16)]


def product_check(spec: Spec, queries: Iterable[tuple[Query, Path_]],
                  ctx: _Ctx | None = None) -> list[str]:
    """Check that each query's phi has an infinite run on the robots that can serve it.

    Uses ``ltlreact.planner.feasible(robots, formula)`` on ``F G phi`` (what
    the manager plans for while psi holds, Sec. III-A2) for the robots of
    ``Sigma_i``. A phi with ``near_sensor`` propositions is checked with the
    sensor at each of its environment entry cells (or its spec location).
    Return notes about checks that were skipped or not concluded; record an
    error in ``ctx`` for every infeasible query.
    """
    feasible = _planner_feasible()
    if feasible is None:
        # TODO(integrator): ltlreact.planner.feasible(robots, formula) -> bool is
        # what this check calls; it is skipped while the planner is absent.
        return ["product-emptiness check skipped: ltlreact.planner.feasible is not available"]
    from ltlreact.grouping import sigma
    from ltlreact.workspace import transition_systems

    notes: list[str] = []
    sig = sigma(spec)
    cache: dict[tuple[tuple[str, Any], ...], dict[str, Any]] = {}
    for q, path in queries:
        robots_of = [r for r in spec.robots if r in sig[q.name]]
        if not robots_of:
            continue  # phi names no proposition: satisfiable as LTL means trivially served
        for locs in _candidate_locations(spec, q.phi):
            key = tuple(sorted(locs.items()))
            if key not in cache:
                cache[key] = transition_systems(spec, locs)
            ts = cache[key]
            try:
                ok = bool(feasible([ts[r] for r in robots_of], f"F G ({q.phi})"))
            except LtlreactError as exc:
                notes.append(f"{q.name}: product check not concluded: {exc.message}")
                break
            if not ok:
                if ctx is not None:
                    at = "".join(f" with {s} at {_short(c)}" for s, c in locs.items())
                    ctx.err(path, f"phi of {q.name} is satisfiable, but no infinite run of "
                            f"the robots that can serve it ({', '.join(robots_of)}) "
                            f"satisfies it{at}",
                            "check the cells, obstacles and motions of its propositions, "
                            "and which robots serve them")
                break
    return notes


# ---------------------------------------------------------------- top level


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def check_text(text: str, *, file: str | None = None, base_dir: Path | None = None,
               limits: Limits | None = None, sha256: str | None = None,
               product: bool = True) -> tuple[Spec | None, list[SpecError], list[str]]:
    """Check spec ``text``; return ``(spec or None, errors, notes)``; never raise for bad input.

    ``base_dir`` resolves the ``events`` path (default: the file's directory).
    """
    lim = limits or Limits()
    ctx = _Ctx(file=file, locs=Locations(file=file))
    notes: list[str] = []
    raw = text.encode("utf-8", "surrogatepass")
    if len(raw) > lim.max_bytes:
        ctx.err((), f"the spec has {len(raw)} bytes, over the limit of {lim.max_bytes}",
                "split it, or describe large obstacle areas with a map")
        return None, ctx.errors, notes
    try:
        data, locs = load_located(text, file=file, max_nodes=lim.max_yaml_nodes)
    except SpecError as exc:
        return None, [exc], notes
    ctx.locs = locs
    f = _structure(ctx, data, SpecFile)
    if f is None:
        return None, ctx.errors, notes
    _names(ctx, f)
    ws_ok = _workspace(ctx, f, lim)
    if ctx.errors or not ws_ok:
        return None, ctx.errors, notes
    robots = _robots(ctx, f, lim)
    _propositions(ctx, f, robots, lim)
    sensors = _sensors(ctx, f, lim)
    _environment(ctx, f)
    if ctx.errors:
        return None, ctx.errors, notes
    queries = _queries(ctx, f, lim)
    events_path: Path | None = None
    if f.events is not None:
        root = base_dir if base_dir is not None else (
            Path(file).parent if file else Path.cwd())
        events_path = (root / f.events)
        if not events_path.is_file():
            ctx.err(("events",), f"event file {f.events!r} not found (looked for {events_path})",
                    "give a path relative to the spec file")
    if ctx.errors:
        return None, ctx.errors, notes
    spec = Spec(name=f.name, workspace=f.workspace, robots=robots,
                propositions=dict(f.propositions), sensors=sensors,
                queries=tuple(q for q, _ in queries), environment=dict(f.environment),
                events_path=events_path, source=Path(file) if file else None,
                sha256=sha256 or _digest(raw))
    if events_path is not None:
        try:
            events = load_events(events_path, spec, limits=lim)
        except SpecErrors as exc:
            ctx.errors.extend(exc.errors)
            return None, ctx.errors, notes
        if len(events) > lim.max_events:
            ctx.err(("events",), f"the event file has {len(events)} events, over the limit",
                    "split the scenario")
    if product:
        notes += product_check(spec, queries, ctx)
    if ctx.errors:
        return None, ctx.errors, notes
    return spec, [], notes


def _read(path: Path, lim: Limits) -> tuple[str, bytes]:
    """Return the text and bytes of ``path``; raise a located SpecError if unreadable."""
    where = Location(file=str(path))
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise SpecError(f"cannot read {path}: {exc.strerror}", hint="check the path",
                        location=where) from None
    if size > lim.max_bytes:
        raise SpecError(f"the file has {size} bytes, over the limit of {lim.max_bytes}",
                        hint="split it", location=where)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise SpecError(f"cannot read {path}: {exc.strerror}", hint="check the path",
                        location=where) from None
    try:
        return data.decode("utf-8"), data
    except UnicodeDecodeError as exc:
        raise SpecError(f"the file is not UTF-8 text (byte {exc.start})",
                        hint="save it as UTF-8", location=where) from None


def load_spec(path: str | Path, *, limits: Limits | None = None, product: bool = False) -> Spec:
    """Return the checked spec of ``path``; raise :class:`SpecErrors` with every located error.

    Every check of ``ltlreact check`` runs except, unless ``product`` is set,
    the product-emptiness check, which explores the robots' product with
    each query's automaton and is left to ``check_file`` / ``ltlreact check``.
    """
    lim = limits or Limits()
    p = Path(path)
    try:
        text, data = _read(p, lim)
    except SpecError as exc:
        raise SpecErrors([exc]) from None
    spec, errors, _ = check_text(text, file=str(p), limits=lim, sha256=_digest(data),
                                 product=product)
    if spec is None:
        raise SpecErrors(errors)
    return spec


def load_events(path: str | Path, spec: Spec, *, limits: Limits | None = None
                ) -> tuple[Event, ...]:
    """Return the events of the event file ``path``, checked against ``spec``.

    The file is ``{events: [...]}`` or a bare list; steps strictly increase;
    every sensor exists; locations only for sensors with a location and inside
    the workspace. Raise :class:`SpecErrors` with every located error.
    """
    return load_event_file(path, spec, limits=limits).events


def load_event_file(path: str | Path, spec: Spec, *, limits: Limits | None = None
                    ) -> EventFile:
    """Return the event file ``path`` (events and ``repeat``), checked like :func:`load_events`.

    With ``repeat: {start, period}`` every event must lie before ``start + period``.
    """
    lim = limits or Limits()
    p = Path(path)
    try:
        text, _ = _read(p, lim)
        data, locs = load_located(text, file=str(p), max_nodes=lim.max_yaml_nodes)
    except SpecError as exc:
        raise SpecErrors([exc]) from None
    ctx = _Ctx(file=str(p), locs=locs)
    root: Path_ = ()
    if isinstance(data, list):
        data = {"events": data}
        locs.values[("events",)] = locs.values.get((), (1, 1))
        for k in list(locs.values):
            if k and isinstance(k[0], int):
                locs.values[("events",) + k] = locs.values[k]
        for k in list(locs.keys):
            if k and isinstance(k[0], int):
                locs.keys[("events",) + k] = locs.keys[k]
    ef = _structure(ctx, data, EventFile, root)
    if ef is None:
        raise SpecErrors(ctx.errors)
    located = {n for n, s in spec.sensors.items() if s.location is not None} | {
        n for n, e in spec.environment.items() if e.location is not None}
    last = -1
    for i, ev in enumerate(ef.events):
        base: Path_ = ("events", i)
        if ev.step <= last:
            ctx.err(base + ("step",), f"step {ev.step} does not come after step {last}",
                    "list events in strictly increasing steps; merge events of one step")
        last = max(last, ev.step)
        for s in ev.set:
            if s not in spec.sensors:
                ctx.err(base + ("set", s), f"unknown sensor {s!r}",
                        did_you_mean(s, spec.sensors, f"sensors are: {', '.join(spec.sensors)}"),
                        at_key=True)
        for s, c in ev.location.items():
            if s not in spec.sensors:
                ctx.err(base + ("location", s), f"unknown sensor {s!r}",
                        did_you_mean(s, spec.sensors, f"sensors are: {', '.join(spec.sensors)}"),
                        at_key=True)
            elif s not in located:
                ctx.err(base + ("location", s), f"sensor {s!r} has no location",
                        "give the sensor a location in the spec", at_key=True)
            elif c is not None and not geo.is_cell(spec.workspace, c):
                ctx.err(base + ("location", s), f"location {_short(c)} is outside the "
                        "workspace", "give a cell of the workspace")
    if ef.repeat is not None:
        end = ef.repeat.start + ef.repeat.period
        for i, ev in enumerate(ef.events):
            if ev.step >= end:
                ctx.err(("events", i, "step"), f"step {ev.step} is after the first period "
                        f"[{ef.repeat.start}, {end}) of repeat",
                        "list the prefix and one period only; the period repeats itself")
    if ctx.errors:
        raise SpecErrors(ctx.errors)
    return ef
