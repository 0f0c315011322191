"""The per-section rules of a spec file (all but the queries).

Each ``check_*`` function reads the structurally valid :class:`SpecFile` and
records located errors in a :class:`~ltlreact.spec.collector.Collector`:
names (pattern, uniqueness across robots/propositions/sensors, names Spot
would misread such as ``Goal`` = ``G(oal)``), references, cells inside the
workspace, starts and proposition cells on obstacles, reachability of every
proposition from the start of a robot that may make it true, and the counts
of :class:`~ltlreact.spec.limits.Limits`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from ltlreact.logic import spot_adapter as sa
from ltlreact.spec import geometry as geo
from ltlreact.spec.collector import Collector, cell_text, did_you_mean, short
from ltlreact.spec.limits import Limits
from ltlreact.spec.model import NAME_RE, Graph, Grid, Robot, Sensor, SpecFile, Workspace
from ltlreact.spec.yamlloc import KeyPath

__all__ = ["check_environment", "check_names", "check_propositions", "check_robots",
           "check_sensors", "check_workspace"]


# -------------------------------------------------------------------- names


def _check_name(ctx: Collector, path: KeyPath, name: str, what: str) -> bool:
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


def check_names(ctx: Collector, f: SpecFile) -> None:
    """Check the names of robots, propositions, sensors and queries."""
    owner: dict[str, str] = {}
    for section, what in (("robots", "robot"), ("propositions", "proposition"),
                          ("sensors", "sensor")):
        for name in getattr(f, section):
            path: KeyPath = (section, name)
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


def check_workspace(ctx: Collector, f: SpecFile, lim: Limits) -> bool:
    """Check the grid or graph; return whether the workspace is usable."""
    ws = f.workspace
    if ws.grid is not None:
        return _check_grid(ctx, ws, ws.grid, lim)
    return _check_graph(ctx, ws.graph, lim)


def _check_grid(ctx: Collector, ws: Workspace, g: Grid, lim: Limits) -> bool:
    """Check the size, obstacles and text map of a grid."""
    ok = True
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
                    f"obstacle {short(c)} is not a cell of the {_dims(size)} grid",
                    f"cells are [x, y{', z' if len(size) == 3 else ''}] with "
                    f"0 <= x < {size[0]}, 0 <= y < {size[1]}")
            ok = False
    if g.map is not None:
        path: KeyPath = ("workspace", "grid", "map")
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
    return ok


def _check_graph(ctx: Collector, gr: Graph | None, lim: Limits) -> bool:
    """Check the nodes and edges of a roadmap graph."""
    if gr is None:
        return False
    ok = True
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


def check_robots(ctx: Collector, f: SpecFile, lim: Limits) -> dict[str, Robot]:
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
        base: KeyPath = ("robots", name)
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
            ctx.err(spath, f"start {short(start)} is outside the workspace"
                    + (f" ({_dims(ws.grid.size)} grid)" if ws.grid is not None else ""),
                    "give a cell inside the grid (0-based coordinates) or a graph node")
            continue
        if start in blocked:
            ctx.err(spath, f"robot {name} starts on the obstacle {short(start)}",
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
                    f"the cell {cell_text(start)}{via}{there}",
                    f"give {name} a free start cell of its own: robots of one layer may not "
                    "share a cell (robots of different layers, e.g. ground and air, may)")
            continue
        starts[(r.layer, start)] = name
        out[name] = replace(r, start=start, motion=motion)
    return out


# ------------------------------------------------------------- propositions


def check_propositions(ctx: Collector, f: SpecFile, robots: Mapping[str, Robot],
                       lim: Limits) -> None:
    """Check each proposition's robots, sensor or cells, and that a robot can reach it."""
    ws = f.workspace
    blocked = geo.obstacles(ws)
    if len(f.propositions) > lim.max_propositions:
        ctx.err(("propositions",), f"{len(f.propositions)} propositions, over the limit of "
                f"{lim.max_propositions}", "split the spec")
        return
    reach: dict[str, frozenset[Any]] = {}
    for name, p in f.propositions.items():
        base: KeyPath = ("propositions", name)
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
                ctx.err(base + ("cells", i), f"cell {short(c)} of {name} is outside the "
                        "workspace", "give cells inside the grid (0-based) or graph nodes")
                ok = False
            elif c in blocked:
                ctx.err(base + ("cells", i), f"cell {short(c)} of {name} is an obstacle",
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


def check_sensors(ctx: Collector, f: SpecFile, lim: Limits) -> dict[str, Sensor]:
    """Check the sensors' locations; return the sensors."""
    if len(f.sensors) > lim.max_sensors:
        ctx.err(("sensors",), f"{len(f.sensors)} sensors, over the limit of {lim.max_sensors}",
                "split the spec")
    ws = f.workspace
    for name, s in f.sensors.items():
        if s.location is not None:
            if not geo.is_cell(ws, s.location):
                ctx.err(("sensors", name, "location"), f"location {short(s.location)} of "
                        f"{name} is outside the workspace", "give a cell of the workspace")
            elif s.location in geo.obstacles(ws):
                ctx.err(("sensors", name, "location"), f"location {short(s.location)} of "
                        f"{name} is an obstacle", "give a free cell")
    return dict(f.sensors)


# -------------------------------------------------------------- environment


def check_environment(ctx: Collector, f: SpecFile) -> None:
    """Check the environment models against the sensors, propositions and workspace."""
    for name, env in f.environment.items():
        base: KeyPath = ("environment", name)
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
                    ctx.err(lp, f"entry {short(c)} is outside the workspace",
                            "give a cell of the workspace")
                elif c in geo.obstacles(f.workspace):
                    ctx.err(lp, f"entry {short(c)} is an obstacle", "give a free cell")

