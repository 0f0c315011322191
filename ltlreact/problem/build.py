"""Build the :class:`~ltlreact.problem.model.Problem` of a checked spec.

Uses :func:`ltlreact.workspace.transition_systems` for the robots,
:func:`ltlreact.grouping.create_groups` for *creategroup* (groups named
``omega1``, ``omega2``, ... as in the paper) and the spec's ``environment``
section for the response rules.

>>> from ltlreact.spec import load_spec
>>> pb = problem_from_spec(load_spec("examples/surveillance/spec.yaml"))
>>> [(g.name, [q.name for q in g.queries], g.robots) for g in pb.groups]
[('omega1', ['phi1', 'phi3', 'phi4', 'phi5'], ('r1', 'r2')), ('omega2', ['phi2', 'phi6'], ('r3',))]
"""

from __future__ import annotations

from ltlreact.grouping import create_groups
from ltlreact.logic import spot_adapter
from ltlreact.problem.model import EnvRule, GroupDef, Problem, PropDef, QueryDef, ResponseRule
from ltlreact.spec import geometry as geo
from ltlreact.spec.model import Spec
from ltlreact.ts import Node
from ltlreact.workspace import transition_systems

__all__ = ["problem_from_spec", "located_sensors", "query_defs", "group_defs"]


def located_sensors(spec: Spec) -> set[str]:
    """Return the sensors of ``spec`` that have a location (e.g. an intruder)."""
    out = {n for n, s in spec.sensors.items() if s.location is not None}
    out |= {n for n, e in spec.environment.items() if e.location is not None}
    out |= {p.near_sensor for p in spec.propositions.values() if p.near_sensor}
    return out


def query_defs(spec: Spec) -> tuple[QueryDef, ...]:
    """Return the spec's queries, in spec order, with their conditions compiled."""
    props = set(spec.propositions)
    return tuple(QueryDef.build(q.name, q.psi, q.phi, spot_adapter.atoms(q.phi) & props)
                 for q in spec.queries)


def group_defs(spec: Spec) -> tuple[GroupDef, ...]:
    """Return the groups of *creategroup*, named ``omega1``, ``omega2``, ..."""
    queries = {q.name: q for q in query_defs(spec)}
    return tuple(GroupDef(name=f"omega{g.index + 1}",
                          queries=tuple(queries[n] for n in g.queries), robots=g.robots)
                 for g in create_groups(spec))


def problem_from_spec(spec: Spec) -> Problem:
    """Return the closed-loop problem of ``spec``."""
    robots = transition_systems(spec)
    props = {}
    for name, p in spec.propositions.items():
        props[name] = PropDef(name=name, robots=frozenset(p.robots),
                              cells=frozenset(p.cells or ()), near_sensor=p.near_sensor)
    neighbours: dict[Node, tuple[Node, ...]] = {}
    if any(p.near_sensor for p in props.values()):
        ws = spec.workspace
        cells: list[tuple[int, ...] | str] = [*geo.free_cells(ws), *geo.obstacles(ws)]  # type: ignore[list-item]
        for c in cells:
            neighbours[c] = tuple(geo.adjacent(ws, c))
    queries = {q.name: q for q in query_defs(spec)}
    groups = group_defs(spec)
    env = {}
    for s, e in spec.environment.items():
        steps = tuple(ResponseRule(prop=r.prop,
                                   robots=frozenset(r.robots if r.robots is not None
                                                    else spec.propositions[r.prop].robots),
                                   stay=r.stay) for r in e.response)
        loc = e.location
        env[s] = EnvRule(sensor=s, normal=e.normal, response=steps,
                         entries=tuple(loc.entries) if loc else (),
                         moves=int(loc.moves) if loc else 0)
    located = located_sensors(spec)
    return Problem(name=spec.name or (spec.source.stem if spec.source else "spec"),
                   robots=robots, props=props, neighbours=neighbours,
                   sensors={n: s.initial for n, s in spec.sensors.items()},
                   locations={n: spec.sensors[n].location for n in sorted(located)},
                   queries=tuple(queries[q.name] for q in spec.queries), groups=groups,
                   environment=env, source=str(spec.source) if spec.source else None,
                   sha256=spec.sha256,
                   events_path=str(spec.events_path) if spec.events_path else None)
