"""Reduced ordered binary decision diagrams, small and in pure Python.

``ltlreact check`` decides which queries of a group can be active together
(docs/spec-format.md, "ltlreact check") by projecting the queries' Boolean
conditions ``psi`` through a BDD instead of enumerating the ``2^K`` sensor
valuations. This module is that BDD: a :class:`BDD` manager with its own
unique table, the operations the check needs (``ite``, ``exists``, the
downward closure and the maximal elements of a set of sets), counting,
enumeration and :meth:`BDD.condition` (a ``psi`` in the syntax of
:mod:`ltlreact.logic.boolexpr`).

Why not Spot's BuDDy (``spot.buddy``): BuDDy is one process-wide manager
whose variables belong to Spot's ``bdd_dict`` (every translation allocates
them there), so a check would share, grow and risk renumbering the node
table the translations of the same process use; and only
:mod:`ltlreact.logic.spot_adapter` may import ``spot``. The check's BDDs
are small (a group's queries and the sensors its conditions read), so a
manager per check, owned by its caller and freed with it, is the simpler
contract. Its size is bounded: past ``max_nodes`` nodes it raises
:class:`BddLimit`.

>>> m = BDD(["q1", "q2", "a", "b"])
>>> f = m.and_(m.iff(m.var("q1"), m.condition("a & !b")), m.iff(m.var("q2"), m.condition("b")))
>>> act = m.exists(f, ["a", "b"])
>>> sorted(tuple(sorted(k for k, v in s.items() if v)) for s in m.assignments(act, ["q1", "q2"]))
[(), ('q1',), ('q2',)]
>>> top = m.maximal(act, ["q1", "q2"])
>>> [tuple(sorted(k for k, v in s.items() if v)) for s in m.assignments(top, ["q1", "q2"])]
[('q1',), ('q2',)]
>>> m.count(act, ["q1", "q2"])
3
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence

from ltlreact.errors import LtlreactError
from ltlreact.logic.boolexpr import Parser

__all__ = ["BDD", "BddLimit", "FALSE", "TRUE", "MAX_VARS"]

#: The most variables a manager takes: the recursive operations go as deep as
#: twice the variables, within Python's default recursion limit of 1000.
MAX_VARS = 400

#: The two terminal nodes.
FALSE = 0
TRUE = 1



class BddLimit(LtlreactError):
    """A BDD grew past its manager's node bound."""

    hint = "the conditions are too entangled for the bound; raise it or simplify the `when`s"


class BDD:
    """A BDD manager over the variables ``names``, in that order (the first is the root level).

    Nodes are ints: :data:`FALSE`, :data:`TRUE`, or an index into the node
    table. Every operation returns a node of this manager.
    """

    def __init__(self, names: Iterable[str], *, max_nodes: int = 500_000) -> None:
        self.names: tuple[str, ...] = tuple(names)
        self.level: dict[str, int] = {n: i for i, n in enumerate(self.names)}
        if len(self.names) > MAX_VARS:
            raise BddLimit(f"{len(self.names)} BDD variables, over the bound of {MAX_VARS}")
        if len(self.level) != len(self.names):
            raise LtlreactError("a BDD variable is given twice", hint="name each variable once")
        self.max_nodes = max_nodes
        # node -> (level, low, high); terminals sit below every level
        bottom = len(self.names)
        self._nodes: list[tuple[int, int, int]] = [(bottom, 0, 0), (bottom, 1, 1)]
        self._unique: dict[tuple[int, int, int], int] = {}
        self._ite: dict[tuple[int, int, int], int] = {}

    # ------------------------------------------------------------------ building

    def __len__(self) -> int:
        """Return the number of nodes made so far (terminals included)."""
        return len(self._nodes)

    def _mk(self, lvl: int, lo: int, hi: int) -> int:
        if lo == hi:
            return lo
        key = (lvl, lo, hi)
        got = self._unique.get(key)
        if got is None:
            if len(self._nodes) >= self.max_nodes:
                raise BddLimit(f"the BDD passed its bound of {self.max_nodes} nodes")
            got = len(self._nodes)
            self._nodes.append(key)
            self._unique[key] = got
        return got

    def var(self, name: str) -> int:
        """Return the BDD of variable ``name``."""
        return self._mk(self.level[name], FALSE, TRUE)

    def lvl(self, u: int) -> int:
        """Return the level of node ``u`` (``len(names)`` for a terminal)."""
        return self._nodes[u][0]

    def low(self, u: int) -> int:
        """Return ``u``'s child where its variable is false."""
        return self._nodes[u][1]

    def high(self, u: int) -> int:
        """Return ``u``'s child where its variable is true."""
        return self._nodes[u][2]

    def _cof(self, u: int, lvl: int) -> tuple[int, int]:
        n = self._nodes[u]
        return (n[1], n[2]) if n[0] == lvl else (u, u)

    def ite(self, f: int, g: int, h: int) -> int:
        """Return ``if f then g else h``."""
        stack: list[tuple[int, int, int, int]] = [(f, g, h, 0)]
        out: list[int] = []
        while stack:
            f, g, h, state = stack.pop()
            if state == 0:
                if f == TRUE:
                    out.append(g)
                    continue
                if f == FALSE:
                    out.append(h)
                    continue
                if g == h:
                    out.append(g)
                    continue
                if g == TRUE and h == FALSE:
                    out.append(f)
                    continue
                got = self._ite.get((f, g, h))
                if got is not None:
                    out.append(got)
                    continue
                lvl = min(self._nodes[f][0], self._nodes[g][0], self._nodes[h][0])
                f0, f1 = self._cof(f, lvl)
                g0, g1 = self._cof(g, lvl)
                h0, h1 = self._cof(h, lvl)
                stack.append((f, g, h, 1))
                stack.append((f1, g1, h1, 0))
                stack.append((f0, g0, h0, 0))
            else:
                hi = out.pop()
                lo = out.pop()
                lvl = min(self._nodes[f][0], self._nodes[g][0], self._nodes[h][0])
                r = self._mk(lvl, lo, hi)
                self._ite[(f, g, h)] = r
                out.append(r)
        return out[0]

    def not_(self, f: int) -> int:
        """Return ``!f``."""
        return self.ite(f, FALSE, TRUE)

    def and_(self, *fs: int) -> int:
        """Return the conjunction of ``fs``."""
        r = TRUE
        for f in fs:
            r = self.ite(r, f, FALSE)
        return r

    def or_(self, *fs: int) -> int:
        """Return the disjunction of ``fs``."""
        r = FALSE
        for f in fs:
            r = self.ite(r, TRUE, f)
        return r

    def iff(self, f: int, g: int) -> int:
        """Return ``f <-> g``."""
        return self.ite(f, g, self.not_(g))

    def cube(self, values: Mapping[str, bool]) -> int:
        """Return the conjunction of the literals ``name = value``."""
        r = TRUE
        for name in sorted(values, key=self.level.__getitem__, reverse=True):
            lvl = self.level[name]
            r = self._mk(lvl, FALSE, r) if values[name] else self._mk(lvl, r, FALSE)
        return r

    def condition(self, text: str) -> int:
        """Return the BDD of Boolean condition ``text`` (:mod:`ltlreact.logic.boolexpr` syntax).

        >>> m = BDD(["a", "b"])
        >>> m.condition("a -> b") == m.or_(m.not_(m.var("a")), m.var("b"))
        True
        """
        return Parser(text, _Nodes(self)).parse()

    # ------------------------------------------------------------ quantifying

    def exists(self, f: int, names: Iterable[str]) -> int:
        """Return ``f`` with the variables ``names`` existentially quantified."""
        levels = frozenset(self.level[n] for n in names)
        memo: dict[int, int] = {}

        def go(u: int) -> int:
            if u <= TRUE:
                return u
            got = memo.get(u)
            if got is None:
                lvl, lo, hi = self._nodes[u]
                a, b = go(lo), go(hi)
                got = self.or_(a, b) if lvl in levels else self._mk(lvl, a, b)
                memo[u] = got
            return got

        return self._rec(go, f)

    def down(self, f: int, names: Sequence[str]) -> int:
        """Return the downward closure of ``f`` over ``names`` (read as sets: true = member).

        An assignment is in it when it is at most (pointwise) some assignment
        of ``f``; ``f`` may read only ``names``.
        """
        levels = frozenset(self.level[n] for n in names)
        memo: dict[int, int] = {}

        def go(u: int) -> int:
            if u <= TRUE:
                return u
            got = memo.get(u)
            if got is None:
                lvl, lo, hi = self._nodes[u]
                a, b = go(lo), go(hi)
                got = self._mk(lvl, self.or_(a, b), b) if lvl in levels else self._mk(lvl, a, b)
                memo[u] = got
            return got

        return self._rec(go, f)

    def up(self, f: int, names: Sequence[str]) -> int:
        """Return the upward closure of ``f`` over ``names`` (``f`` reads only ``names``)."""
        memo: dict[int, int] = {}

        def go(u: int) -> int:
            if u <= TRUE:
                return u
            got = memo.get(u)
            if got is None:
                lvl, lo, hi = self._nodes[u]
                a, b = go(lo), go(hi)
                got = self._mk(lvl, a, self.or_(a, b))
                memo[u] = got
            return got

        _ = names
        return self._rec(go, f)

    def maximal(self, f: int, names: Sequence[str]) -> int:
        """Return the maximal elements of ``f`` read as a set of subsets of ``names``.

        ``f`` must read only ``names``. Recursively on the variables in order:
        an element with ``x = 1`` is maximal iff its rest is maximal among the
        ``x = 1`` part; one with ``x = 0`` iff its rest is maximal among the
        ``x = 0`` part and at most no rest of the ``x = 1`` part.
        """
        levels = sorted(self.level[n] for n in names)
        memo: dict[tuple[int, int], int] = {}

        def go(u: int, i: int) -> int:
            if u == FALSE or i == len(levels):
                return u
            key = (u, i)
            got = memo.get(key)
            if got is None:
                lvl = levels[i]
                lo, hi = self._cof(u, lvl)
                top_hi = go(hi, i + 1)
                top_lo = self.and_(go(lo, i + 1), self.not_(self.down(hi, names)))
                got = self._mk(lvl, top_lo, top_hi)
                memo[key] = got
            return got

        return self._rec(lambda u: go(u, 0), f)

    def _rec(self, fn: Callable[[int], int], f: int) -> int:
        """Run the recursive ``fn`` on ``f`` (depth at most twice the variables: see MAX_VARS)."""
        return fn(f)

    # ------------------------------------------------------------- reading

    def count(self, f: int, names: Sequence[str]) -> int:
        """Return how many assignments of ``names`` satisfy ``f`` (which reads only them)."""
        levels = sorted(self.level[n] for n in names)
        pos = {lv: i for i, lv in enumerate(levels)}
        k = len(levels)
        memo: dict[int, int] = {}

        def idx(u: int) -> int:
            return k if u <= TRUE else pos[self._nodes[u][0]]

        def go(u: int) -> int:
            if u == FALSE:
                return 0
            if u == TRUE:
                return 1
            got = memo.get(u)
            if got is None:
                i = idx(u)
                _, lo, hi = self._nodes[u]
                got = (go(lo) << (idx(lo) - i - 1)) + (go(hi) << (idx(hi) - i - 1))
                memo[u] = got
            return got

        return self._rec(lambda u: go(u) << idx(u), f)

    def assignments(self, f: int, names: Sequence[str]) -> Iterator[dict[str, bool]]:
        """Yield every assignment of ``names`` satisfying ``f`` (which reads only them).

        In order: a variable's true branch first, so the largest sets come first.
        """
        order = sorted(names, key=self.level.__getitem__)
        stack: list[tuple[int, int, dict[str, bool]]] = [(f, 0, {})]
        while stack:
            u, i, acc = stack.pop()
            if u == FALSE:
                continue
            if i == len(order):
                yield acc
                continue
            lvl = self.level[order[i]]
            lo, hi = self._cof(u, lvl)
            stack.append((lo, i + 1, {**acc, order[i]: False}))
            stack.append((hi, i + 1, {**acc, order[i]: True}))

    def pick(self, f: int, prefer: Mapping[str, bool] | None = None) -> dict[str, bool] | None:
        """Return one satisfying assignment of the variables on its path, or None if ``f`` is false.

        At each node the branch ``prefer`` names is taken when it is not false.
        """
        if f == FALSE:
            return None
        want = prefer or {}
        out: dict[str, bool] = {}
        u = f
        while u > TRUE:
            lvl, lo, hi = self._nodes[u]
            name = self.names[lvl]
            first = want.get(name, False)
            take_hi = first if (hi if first else lo) != FALSE else not first
            out[name] = take_hi
            u = hi if take_hi else lo
        return out


class _Nodes:
    """The :class:`~ltlreact.logic.boolexpr.Algebra` of one manager's BDD nodes."""

    names_hint = "a condition uses the manager's variables and Boolean operators"

    def __init__(self, m: BDD) -> None:
        self.m = m

    def const(self, value: bool) -> int:
        return TRUE if value else FALSE

    def var(self, name: str) -> int | None:
        return self.m.var(name) if name in self.m.level else None

    def not_(self, a: int) -> int:
        return self.m.not_(a)

    def all_(self, parts: list[int]) -> int:
        return self.m.and_(*parts)

    def any_(self, parts: list[int]) -> int:
        return self.m.or_(*parts)

    def iff(self, a: int, b: int) -> int:
        return self.m.iff(a, b)
