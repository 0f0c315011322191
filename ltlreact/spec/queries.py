"""The query rules: each query in the fragment, over the right names, satisfiable.

A query is ``G(psi -> F(phi W !psi))``, written as ``when``/``then`` or as a
whole ``formula`` (recognised up to Spot's normalisation), or as a top-level
conjunct of ``phi``. ``psi`` must be Boolean over sensors, ``phi`` over
propositions, and ``FG phi`` (what the planner must achieve while ``psi``
holds) satisfiable as LTL, decided under the time limit of
:class:`~ltlreact.spec.limits.Limits`. Every formula text is measured
(:mod:`~ltlreact.spec.bounds`: length, nesting, bounded operators) before
Spot reads it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ltlreact.errors import FormulaSyntaxError, NotInFragment, TranslationLimit
from ltlreact.logic import spot_adapter as sa
from ltlreact.spec.bounds import problem as formula_problem
from ltlreact.spec.collector import Collector, did_you_mean
from ltlreact.spec.limits import Limits
from ltlreact.spec.model import Query, SpecFile
from ltlreact.spec.yamlloc import KeyPath

__all__ = ["check_queries", "split_conjunction"]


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
    path: KeyPath
    when: str | None
    then: str | None
    formula: str | None


def _raw_queries(ctx: Collector, f: SpecFile, lim: Limits) -> list[_RawQuery]:
    if f.queries is not None:
        return [_RawQuery(q.name, ("queries", i), q.when, q.then, q.formula)
                for i, q in enumerate(f.queries)]
    text = f.phi or ""
    if len(text) > lim.max_formula_chars * max(1, lim.max_queries):
        ctx.err(("phi",), "phi is too long", "split it into queries")
        return []
    bad = formula_problem(text, lim.max_depth)
    if bad is not None:
        ctx.err(("phi",), *bad, cls=FormulaSyntaxError)
        return []
    parts = split_conjunction(text)
    try:
        # canonical texts: process-independent, so a cached answer compares with a fresh one
        whole = sa.canonical(text)
        joined = sa.canonical(" & ".join(f"({p})" for p in parts))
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


def _parse_at(ctx: Collector, path: KeyPath, text: str, lim: Limits) -> str | None:
    if len(text) > lim.max_formula_chars:
        ctx.err(path, f"the formula has {len(text)} characters, over the limit of "
                f"{lim.max_formula_chars}", "split the query into smaller ones")
        return None
    bad = formula_problem(text, lim.max_depth)
    if bad is not None:
        ctx.err(path, *bad, cls=FormulaSyntaxError)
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
    """Return whether the Büchi automaton of ``text`` accepts no word (time-bounded).

    It accepts a word iff an accepting edge reachable from the initial state
    closes a cycle, i.e. stays inside one strongly connected component.
    """
    b = sa.translate(text, timeout=lim.translate_timeout, memory_mb=lim.translate_memory_mb)
    comp = _components([[e.dst for e in es] for es in b.edges], b.init)
    return not any(e.accepting and comp[e.dst] == comp[q] for q in comp for e in b.edges[q])


def _components(succ: Sequence[Sequence[int]], init: int) -> dict[int, int]:
    """Return a component id for every state reachable from ``init`` (Kosaraju's SCCs).

    >>> _components([[1], [0, 2], [2]], 0) == {0: 0, 1: 0, 2: 2}
    True
    """
    order: list[int] = []  # states by finishing time of a depth-first search from init
    seen = {init}
    stack = [(init, iter(succ[init]))]
    while stack:
        q, todo = stack[-1]
        for d in todo:
            if d not in seen:
                seen.add(d)
                stack.append((d, iter(succ[d])))
                break
        else:
            stack.pop()
            order.append(q)
    pred: dict[int, list[int]] = {q: [] for q in seen}
    for q in seen:
        for d in succ[q]:
            pred[d].append(q)
    comp: dict[int, int] = {}
    for root in reversed(order):  # each search of the reversed graph is one component
        if root in comp:
            continue
        comp[root] = root
        frontier = [root]
        while frontier:
            for p in pred[frontier.pop()]:
                if p not in comp:
                    comp[p] = root
                    frontier.append(p)
    return comp


def check_queries(ctx: Collector, f: SpecFile, lim: Limits) -> list[tuple[Query, KeyPath]]:
    """Return each valid query with the key path of its phi; record errors for the others."""
    raws = _raw_queries(ctx, f, lim)
    if len(raws) > lim.max_queries:
        ctx.err(("queries",), f"{len(raws)} queries, over the limit of {lim.max_queries}",
                "split the spec")
        return []
    sensors = set(f.sensors)
    props = set(f.propositions)
    out: list[tuple[Query, KeyPath]] = []
    for rq in raws:
        got = _psi_phi(ctx, f, rq, lim)
        if got is None:
            continue
        psi, phi, ppath, tpath = got
        ok = _psi_names(ctx, rq.name, psi, ppath, sensors, props)
        ok = _phi_names(ctx, rq.name, phi, tpath, sensors, props) and ok
        if ok and _serviceable(ctx, rq.name, phi, tpath, lim):
            out.append((Query(name=rq.name, psi=psi, phi=phi), tpath))
    return out


def _psi_phi(ctx: Collector, f: SpecFile, rq: _RawQuery, lim: Limits
             ) -> tuple[str, str, KeyPath, KeyPath] | None:
    """Return psi, phi and their key paths of a query in the fragment, or None."""
    if rq.formula is None:
        ppath, tpath = rq.path + ("when",), rq.path + ("then",)
        psi = _parse_at(ctx, ppath, rq.when or "", lim)
        phi = _parse_at(ctx, tpath, rq.then or "", lim)
        if psi is None or phi is None:
            return None
        return psi, phi, ppath, tpath
    fpath = rq.path + (("formula",) if f.queries is not None else ())
    whole = _parse_at(ctx, fpath, rq.formula, lim)
    if whole is None:
        return None
    m = sa.match_fragment(whole)
    if m is None:
        ctx.err(fpath, f"query {rq.name} is not of the form G(psi -> F(phi W !psi)): "
                f"{whole}", "write it as when: psi and then: phi, or as "
                "G(psi -> F(phi W !psi)) with psi Boolean over sensors",
                cls=NotInFragment)
        return None
    return m[0], m[1], fpath, fpath


def _psi_names(ctx: Collector, name: str, psi: str, ppath: KeyPath, sensors: set[str],
               props: set[str]) -> bool:
    """Check that psi is Boolean over sensors."""
    ok = True
    if not sa.is_boolean(psi):
        ctx.err(ppath, f"psi of {name} ({psi}) is not Boolean", "psi is a condition on "
                "the current sensor values: no G, F, X, U, W", cls=NotInFragment)
        ok = False
    for a in sorted(sa.atoms(psi)):
        if a in props:
            ctx.err(ppath, f"psi of {name} uses the proposition {a!r}",
                    "psi may use sensors only; move robot conditions to then",
                    cls=NotInFragment)
            ok = False
        elif a not in sensors:
            ctx.err(ppath, f"psi of {name} uses the unknown name {a!r}",
                    did_you_mean(a, sensors,
                                 f"sensors are: {', '.join(sorted(sensors)) or '(none)'}"))
            ok = False
    return ok


def _phi_names(ctx: Collector, name: str, phi: str, tpath: KeyPath, sensors: set[str],
               props: set[str]) -> bool:
    """Check that phi is over propositions."""
    ok = True
    for a in sorted(sa.atoms(phi)):
        if a in sensors:
            ctx.err(tpath, f"phi of {name} uses the sensor {a!r}",
                    "phi may use robot propositions only; move sensor conditions to when",
                    cls=NotInFragment)
            ok = False
        elif a not in props:
            ctx.err(tpath, f"phi of {name} uses the unknown name {a!r}",
                    did_you_mean(a, props, "declare it under propositions, or fix its spelling"))
            ok = False
    return ok


def _serviceable(ctx: Collector, name: str, phi: str, tpath: KeyPath, lim: Limits) -> bool:
    """Check that some word keeps phi from some step on (``FG phi`` is satisfiable)."""
    try:
        if not _never_forever(phi, lim):
            return True
        if _buchi_empty(phi, lim):
            ctx.err(tpath, f"phi of {name} is unsatisfiable: no infinite word "
                    f"satisfies {phi}", "the query can never be served; fix the formula")
        else:
            ctx.err(tpath, f"phi of {name} can hold, but FG({phi}) is unsatisfiable: "
                    "no run keeps phi from some step on, which is what the planner "
                    "must achieve while psi holds",
                    "the query can never be served; fix the formula")
    except TranslationLimit as exc:
        ctx.err(tpath, f"phi of {name}: {exc.message}",
                exc.hint or "split the query into smaller ones")
    return False
