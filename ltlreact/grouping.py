"""Grouping of queries: the paper's ``creategroup`` (Sec. III-A1).

``Sigma_i`` is the set of robots that can contribute to query ``i``: the
robots ``r`` with a proposition of ``phi_i`` in ``Pi^r`` (a proposition's
``robots`` in the spec). Queries whose ``Sigma`` overlap are linked in an
undirected graph (the paper builds a directed graph with edges both ways and
takes strongly connected components; that is the same partition), and each
connected component is one group. The components are found by union-find
through the shared robots (two queries are linked exactly when some robot is
in both Sigma), so planning does not import networkx (about 0.1 s per
process); :func:`overlap_graph` builds the networkx graph for figures and
tests. Groups come in the order of their
first query in the spec, and the queries of a group in spec order, so the
output is stable. A query whose phi uses no proposition has ``Sigma = {}``
and forms a group of its own.

Public API: :func:`sigma` (query name -> robots), :func:`create_groups`
(-> tuple of :class:`Group`, each with ``.queries`` (names) and ``.robots``
(the union of their Sigma, in spec order)).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ltlreact.logic import spot_adapter
from ltlreact.spec.model import Spec

if TYPE_CHECKING:
    import networkx as nx

__all__ = ["Group", "sigma", "overlap_graph", "create_groups"]


@dataclass(frozen=True)
class Group:
    """One group of queries and the robots that serve them."""

    index: int
    queries: tuple[str, ...]
    robots: tuple[str, ...]


def sigma(spec: Spec) -> dict[str, frozenset[str]]:
    """Return ``Sigma_i`` for every query: the robots owning a proposition of its phi."""
    out: dict[str, frozenset[str]] = {}
    for q in spec.queries:
        robots: set[str] = set()
        for ap in spot_adapter.atoms(q.phi):
            prop = spec.propositions.get(ap)
            if prop is not None:
                robots.update(prop.robots)
        out[q.name] = frozenset(robots)
    return out


def overlap_graph(spec: Spec) -> nx.Graph:
    """Return the graph on query names with an edge where two Sigma overlap."""
    import networkx as nx

    sig = sigma(spec)
    g = nx.Graph()
    names = [q.name for q in spec.queries]
    g.add_nodes_from(names)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if sig[a] & sig[b]:
                g.add_edge(a, b)
    return g


def create_groups(spec: Spec) -> tuple[Group, ...]:
    """Return the groups of ``spec``'s queries (connected components of the overlap graph)."""
    sig = sigma(spec)
    order = {q.name: i for i, q in enumerate(spec.queries)}
    robot_order = {r: i for i, r in enumerate(spec.robots)}
    comps = sorted((sorted(c, key=order.__getitem__) for c in _components(sig)),
                   key=lambda c: order[c[0]])
    groups = []
    for k, comp in enumerate(comps):
        robots = set().union(*(sig[q] for q in comp))
        groups.append(Group(index=k, queries=tuple(comp),
                            robots=tuple(sorted(robots, key=robot_order.__getitem__))))
    return tuple(groups)


def _components(sig: dict[str, frozenset[str]]) -> list[list[str]]:
    """Return the connected components of the overlap graph of ``sig``, by union-find.

    Two queries share an edge iff a robot is in both Sigma, so joining every
    query to the first query seen with each of its robots gives the same
    components.
    """
    parent = {q: q for q in sig}

    def find(q: str) -> str:
        while parent[q] != q:
            parent[q] = parent[parent[q]]
            q = parent[q]
        return q

    first: dict[str, str] = {}
    for q, robots in sig.items():
        for r in robots:
            if r in first:
                a, b = find(first[r]), find(q)
                if a != b:
                    parent[b] = a
            else:
                first[r] = q
    comps: dict[str, list[str]] = {}
    for q in sig:
        comps.setdefault(find(q), []).append(q)
    return list(comps.values())
