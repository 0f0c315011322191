"""Verdicts on a finite trace: what no continuation, or every one, makes of Phi.

A query ``G(psi -> F(phi W !psi))`` equals ``FG psi -> FG phi`` (``GF !psi |
FG phi``), and Phi, their conjunction, is *prefix-independent*: a finite
prefix can be extended to a word that satisfies Phi iff some word satisfies
Phi at all, and every extension satisfies it iff every word does. So on a
finite trace (the three-valued, LTL3, verdict):

- ``violated`` iff Phi is unsatisfiable (no continuation can satisfy it);
- ``satisfied`` iff Phi is valid (every query is);
- ``inconclusive`` otherwise.

This is exact when the continuation is unconstrained (the environment may
do anything). Robots and sensors do constrain it (two propositions of one
robot's disjoint cells never hold together), so ``inconclusive`` can still
mean "no reachable continuation satisfies Phi"; a verdict given is sound
under any constraint. The same holds query by query: a query is violated iff
``psi`` is valid and ``G phi`` unsatisfiable, satisfied iff
``FG psi & GF !phi`` is unsatisfiable.

Whether Phi is satisfiable is decided on smaller formulas, each step exact:

1. queries that are valid are dropped (they are ``true``);
2. the rest fall into components of queries that share atoms (a
   conjunction of formulas over disjoint atoms is satisfiable iff each is);
3. in a component whose ``psi`` atoms occur in no ``phi`` of it, a word can
   make ``FG psi`` false for every non-valid ``psi`` (its loop visits every
   valuation of the sensors) without touching the ``phi``: the component is
   satisfiable iff ``G(phi_i & phi_j & ...)`` is, over the queries whose
   ``psi`` is valid (none: satisfiable). Other components are decided whole.

The decisions are taken by a :class:`Decider` on the routes of the check:
Spot (:func:`monitors.spot_route.is_unsatisfiable`), the own tableau
(:func:`monitors.tableau.satisfiable`), or both, which must agree.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from monitors import spot_route, tableau
from monitors.bounds import NotFinished
from monitors.errors import RouteDisagreement
from monitors.ltl import Formula, conj, neg, to_spot
from monitors.spec import Query

__all__ = ["Decider", "query_verdict", "phi_verdict", "decide"]


def _F(f: Formula) -> Formula:
    return Formula("F", (f,))


def _G(f: Formula) -> Formula:
    return Formula("G", (f,))


@dataclass
class Decider:
    """Decide LTL satisfiability on ``routes`` ("spot", "own"); collect warnings.

    ``preset``: the answers (by ``to_spot`` text) taken by the routes apart,
    used instead of deciding (a formula not in it is undecided);
    ``on_answer`` is told every answer; past ``deadline`` (a
    :func:`time.monotonic` instant) the next decision raises
    :class:`~monitors.bounds.NotFinished`.
    """

    routes: tuple[str, ...]
    trace: str = "<trace>"
    warnings: list[str] = field(default_factory=list)
    preset: Mapping[str, bool | None] | None = None
    on_answer: Callable[[Formula, bool | None], None] | None = None
    deadline: float | None = None
    _memo: dict[Formula, bool | None] = field(default_factory=dict, repr=False)

    def satisfiable(self, f: Formula) -> bool | None:
        """Return whether some infinite word satisfies ``f``; None when undecided."""
        if f in self._memo:
            return self._memo[f]
        if self.preset is not None:
            got = self._memo[f] = self.preset.get(to_spot(f))
            return got
        if self.deadline is not None and time.monotonic() > self.deadline:
            raise NotFinished(f"the {'/'.join(self.routes)} route ran past its time bound "
                              f"before deciding whether {_short(f)} is satisfiable")
        own: bool | None = None
        if "own" in self.routes:
            try:
                own = tableau.satisfiable(f)
            except tableau.Undecided as exc:
                self.warnings.append(f"{exc}; "
                                     + ("Spot's answer is used" if "spot" in self.routes
                                        else "the verdict stays inconclusive"))
        answer = own
        if "spot" in self.routes:
            theirs = not spot_route.is_unsatisfiable(f)
            if own is not None and own != theirs:
                raise RouteDisagreement(
                    f"Spot says {to_spot(f)} is {'' if theirs else 'un'}satisfiable, the own "
                    f"tableau says it is {'' if own else 'un'}satisfiable (deciding the "
                    f"verdict of the finite trace {self.trace})", file=self.trace)
            answer = theirs
        self._memo[f] = answer
        if self.on_answer is not None:
            self.on_answer(f, answer)
        return answer

    def valid(self, f: Formula) -> bool | None:
        """Return whether every infinite word satisfies ``f``; None when undecided."""
        s = self.satisfiable(neg(f))
        return None if s is None else not s


def _short(f: Formula, width: int = 80) -> str:
    text = to_spot(f)
    return text if len(text) <= width else text[: width - 3] + "..."


def decide(queries: Sequence[Query], d: Decider) -> tuple[list[tuple[str, str | None]],
                                                          tuple[str, str | None]]:
    """Return each query's finite-trace verdict and reason, and Phi's, decided by ``d``."""
    found = [query_verdict(q, d) for q in queries]
    return found, phi_verdict(queries, [v for v, _ in found], d)


def query_verdict(q: Query, d: Decider) -> tuple[str, str | None]:
    """Return the finite-trace verdict of ``q`` and, when violated, why."""
    if d.valid(q.psi) and d.satisfiable(_G(q.phi)) is False:
        return "violated", (f"{q.psi} is always true, so {q.phi} must hold forever from some "
                            f"step on, and no word does that (G({q.phi}) is unsatisfiable): "
                            "no continuation of the trace can satisfy the query")
    if d.satisfiable(conj(_F(_G(q.psi)), _G(_F(neg(q.phi))))) is False:
        return "satisfied", None
    return "inconclusive", None


def phi_verdict(queries: Sequence[Query], verdicts: Sequence[str],
                d: Decider) -> tuple[str, str | None]:
    """Return the finite-trace verdict of Phi (the queries' conjunction) and, if violated, why.

    ``verdicts`` are the queries' own, from :func:`query_verdict`.
    """
    if "violated" in verdicts:
        bad = [q.name for q, v in zip(queries, verdicts, strict=True) if v == "violated"]
        return "violated", (f"query {', '.join(bad)} cannot be satisfied by any continuation "
                            "of the trace")
    rest = [q for q, v in zip(queries, verdicts, strict=True) if v != "satisfied"]
    if not rest:
        return "satisfied", None
    for comp in _components(rest):
        psi_atoms = frozenset().union(*(q.psi.atoms() for q in comp))
        phi_atoms = frozenset().union(*(q.phi.atoms() for q in comp))
        if psi_atoms & phi_atoms:
            goal = conj(*(q.formula for q in comp))
            why = (f"the conjunction of queries {', '.join(q.name for q in comp)} is "
                   "unsatisfiable")
        else:
            always = [q for q in comp if d.valid(q.psi)]
            if not always:  # every FG psi can be made false: the component holds
                continue
            goal = _G(conj(*(q.phi for q in always)))
            why = (f"the 'when' of {', '.join(q.name for q in always)} is always true, so "
                   f"{'their' if len(always) > 1 else 'its'} 'then' must hold "
                   f"{'together ' if len(always) > 1 else ''}forever from some step on, "
                   f"and no word satisfies {goal}")
        if d.satisfiable(goal) is False:  # None (undecided) stays inconclusive
            return "violated", "no continuation of the trace can satisfy Phi: " + why
    return "inconclusive", None


def _components(queries: Sequence[Query]) -> list[list[Query]]:
    """Return the queries grouped by shared atoms (connected components), in order."""
    parent = list(range(len(queries)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    owner: dict[str, int] = {}
    for i, q in enumerate(queries):
        for a in q.psi.atoms() | q.phi.atoms():
            if a in owner:
                parent[find(i)] = find(owner[a])
            else:
                owner[a] = i
    groups: dict[int, list[Query]] = {}
    for i, q in enumerate(queries):
        groups.setdefault(find(i), []).append(q)
    return list(groups.values())
