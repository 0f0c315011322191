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

from collections.abc import Iterator, Mapping

from ltlreact.grouping import create_groups
from ltlreact.logic import spot_adapter
from ltlreact.problem.model import EnvRule, GroupDef, Problem, PropDef, QueryDef, ResponseRule
from ltlreact.spec import geometry as geo
from ltlreact.spec.model import Spec, Workspace
from ltlreact.ts import Node
from ltlreact.workspace import transition_systems

__all__ = ["problem_from_spec", "located_sensors", "query_defs", "group_defs", "Adjacency"]


def located_sensors(spec: Spec) -> set[str]:
    """Return the sensors of ``spec`` that have a location (e.g. an intruder)."""
    out = {n for n, s in spec.sensors.items() if s.location is not None}
    out |= {n for n, e in spec.environment.items() if e.location is not None}
    out |= {p.near_sensor for p in spec.propositions.values() if p.near_sensor}
    return out


class Adjacency(Mapping[Node, tuple[Node, ...]]):
    """The cells next to each cell of a workspace (obstacles included), found on first look-up.

    A 500x500 grid has 250,000 cells, and a run looks up the few its located
    sensors visit: computing them all up front cost seconds in every check.
    Read-only: a look-up always gives the same tuple.
    """

    def __init__(self, workspace: Workspace) -> None:
        self._ws = workspace
        self._cells: tuple[Node, ...] = (*geo.free_cells(workspace),
                                         *geo.obstacles(workspace))
        self._known = frozenset(self._cells)
        self._memo: dict[Node, tuple[Node, ...]] = {}

    def __getitem__(self, cell: Node) -> tuple[Node, ...]:
        got = self._memo.get(cell)
        if got is None:
            if cell not in self._known:
                raise KeyError(cell)
            got = self._memo[cell] = tuple(geo.adjacent(self._ws, cell))  # type: ignore[arg-type]
        return got

    def __contains__(self, cell: object) -> bool:
        return cell in self._known

    def __iter__(self) -> Iterator[Node]:
        return iter(self._cells)

    def __len__(self) -> int:
        return len(self._cells)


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
    neighbours: Mapping[Node, tuple[Node, ...]] = {}
    if any(p.near_sensor for p in props.values()):
        neighbours = Adjacency(spec.workspace)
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
