"""The own route's LTL satisfiability: a tableau, its emptiness check and a witness lasso.

Used for the verdicts on a finite trace (:mod:`monitors.finite`), where the
question is not what a word does but whether *some* infinite word satisfies a
formula. No automata library and no Spot: the formula is put in negation
normal form (``U``, ``R``, ``X``, ``&``, ``|`` over literals) and expanded the
way of Gerth, Peled, Vardi and Wolper ("Simple on-the-fly automatic
verification of linear temporal logic", PSTV 1995): a *state* is the set of
formulas that must hold from the current position on; each of its
*expansions* (a node) is one consistent choice for the current letter, the
set of formulas due at the next position, and the set of ``a U b`` put off
(expanded as ``a & X(a U b)``). The formula is satisfiable iff a cycle
reachable from the initial state passes, for every ``a U b``, a node that does
not put it off; the search (Couvreur's on-the-fly SCC algorithm, FME 1999)
stops at the first such cycle. Expansions are generated lazily, non-branching
formulas first, and a disjunction or an until already met by the current
choice is not branched on, so that ``G(F p1 & ... & F p16)`` finds its cycle at
the first node instead of enumerating ``2^16``.

A "satisfiable" answer comes with a witness: a lasso :class:`~monitors.lasso.Word`
read off the cycle, which :func:`satisfiable` checks with the own evaluator
(:func:`monitors.lasso.holds`) before it answers; a witness that fails is a
bug and raises :class:`~monitors.errors.MonitorError`. An "unsatisfiable"
answer has no certificate of its own: with ``--route both`` it must agree with
Spot's (:func:`monitors.spot_route.is_unsatisfiable`).

>>> from monitors.ltl import parse
>>> satisfiable(parse("G F a & F G !a"))
False
>>> w = witness(parse("G(F a & F !a) & X X b"))
>>> w is not None and holds(parse("G(F a & F !a) & X X b"), w)
True
"""

from __future__ import annotations

import functools
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from monitors.errors import MonitorError
from monitors.lasso import Word, holds
from monitors.ltl import Formula, to_spot

__all__ = ["satisfiable", "witness", "BUDGET", "Undecided"]

#: Steps (partial expansions and vertices visited) the search may take before it gives
#: up: about 5 s of the worst random formulas seen, far beyond what fragment specs need.
BUDGET = 100_000

# NNF node kinds (a node is a tuple; its id is its index in ``_Nnf.nodes``)
_TRUE, _FALSE, _LIT, _AND, _OR, _X, _U, _R = range(8)


class Undecided(MonitorError):
    """The tableau needed more than :data:`BUDGET` steps; no answer.

    Fix: nothing is wrong with the input; the caller falls back to Spot, or to
    ``inconclusive`` without it.
    """


class _Nnf:
    """Formulas in negation normal form, hash-consed to small integers."""

    def __init__(self) -> None:
        self.nodes: list[tuple[int, Any, Any]] = []
        self.ids: dict[tuple[int, Any, Any], int] = {}
        self.memo: dict[tuple[int, bool], int] = {}
        self.keep: list[Formula] = []  # keeps the ids of ``memo`` alive
        self.true = self.make(_TRUE)
        self.false = self.make(_FALSE)

    def make(self, kind: int, a: Any = None, b: Any = None) -> int:
        key = (kind, a, b)
        i = self.ids.get(key)
        if i is None:
            i = self.ids[key] = len(self.nodes)
            self.nodes.append(key)
        return i

    def junction(self, kind: int, parts: list[int]) -> int:
        """Return the flattened ``&`` (``kind == _AND``) or ``|`` of ``parts``."""
        unit, zero = (self.true, self.false) if kind == _AND else (self.false, self.true)
        flat: set[int] = set()
        for p in parts:
            k = self.nodes[p]
            if p == zero:
                return zero
            if p == unit:
                continue
            if k[0] == kind:
                flat.update(k[1])
            else:
                flat.add(p)
        for p in flat:  # a literal and its negation
            k = self.nodes[p]
            if k[0] == _LIT and self.ids.get((_LIT, k[1], not k[2])) in flat:
                return zero
        if not flat:
            return unit
        if len(flat) == 1:
            return next(iter(flat))
        return self.make(kind, tuple(sorted(flat)))

    def of(self, f: Formula, pos: bool = True) -> int:
        """Return the id of ``f`` (``pos``) or of ``!f`` (not ``pos``) in NNF."""
        key = (id(f), pos)
        hit = self.memo.get(key)
        if hit is not None:
            return hit
        self.keep.append(f)
        r = self._of(f, pos)
        self.memo[key] = r
        return r

    def _of(self, f: Formula, pos: bool) -> int:
        op, args = f.op, f.args
        if op == "ap":
            return self.make(_LIT, f.name, pos)
        if op in ("true", "false"):
            return self.true if (op == "true") == pos else self.false
        if op == "not":
            return self.of(args[0], not pos)
        if op in ("and", "or"):
            kind = _AND if (op == "and") == pos else _OR
            return self.junction(kind, [self.of(a, pos) for a in args])
        if op == "implies":  # a -> b == !a | b
            fa, fb = args
            if pos:
                return self.junction(_OR, [self.of(fa, False), self.of(fb, True)])
            return self.junction(_AND, [self.of(fa, True), self.of(fb, False)])
        if op in ("equiv", "xor"):
            fa, fb = args
            same = (op == "equiv") == pos
            return self.junction(_OR, [
                self.junction(_AND, [self.of(fa, True), self.of(fb, same)]),
                self.junction(_AND, [self.of(fa, False), self.of(fb, not same)])])
        if op == "X":  # !X a == X !a on infinite words
            return self.make(_X, self.of(args[0], pos))
        if op == "F":  # F a == true U a; !F a == false R !a
            a = self.of(args[0], pos)
            return self.until(self.true, a) if pos else self.release(self.false, a)
        if op == "G":
            a = self.of(args[0], pos)
            return self.release(self.false, a) if pos else self.until(self.true, a)
        a_, b_ = args
        if op in ("U", "R"):  # !(a U b) == !a R !b
            a, b = self.of(a_, pos), self.of(b_, pos)
            return self.until(a, b) if (op == "U") == pos else self.release(a, b)
        if op == "W":  # a W b == b R (a | b); !(a W b) == !b U (!a & !b)
            a, b = self.of(a_, pos), self.of(b_, pos)
            if pos:
                return self.release(b, self.junction(_OR, [a, b]))
            return self.until(b, self.junction(_AND, [a, b]))
        if op == "M":  # a M b == b U (a & b); !(a M b) == !b R (!a | !b)
            a, b = self.of(a_, pos), self.of(b_, pos)
            if pos:
                return self.until(b, self.junction(_AND, [a, b]))
            return self.release(b, self.junction(_OR, [a, b]))
        raise MonitorError(f"the tableau has no rule for operator {op!r}")  # pragma: no cover

    def until(self, a: int, b: int) -> int:
        if b in (self.true, self.false) or a == self.false:
            return b
        return self.make(_U, a, b)

    def release(self, a: int, b: int) -> int:
        if b in (self.true, self.false) or a == self.true:
            return b
        return self.make(_R, a, b)


@dataclass(frozen=True)
class _Node:
    """One expansion of a state: the letter's literals, what is due next, what is put off."""

    nxt: frozenset[int]
    pending: frozenset[int]
    lits: tuple[tuple[str, bool], ...]


class _Tableau:
    def __init__(self, f: Formula) -> None:
        self.nnf = _Nnf()
        self.root = self.nnf.of(f)
        self.atoms = sorted(f.atoms())
        untils = [i for i, k in enumerate(self.nnf.nodes) if k[0] == _U]
        self.bit = {u: 1 << j for j, u in enumerate(untils)}
        self.all = (1 << len(untils)) - 1
        self._forced: dict[int, frozenset[int]] = {}
        self.work = 0
        self.budget = BUDGET

    def step(self) -> None:
        """Count one step of work; raise :class:`Undecided` past the budget."""
        self.work += 1
        if self.work > self.budget:
            raise Undecided(f"the own satisfiability check of a formula over "
                            f"{len(self.atoms)} atoms needs more than {self.budget} steps")

    def forced(self, g: int) -> frozenset[int]:
        """Return the formulas that ``g`` puts in the current expansion without a branch."""
        hit = self._forced.get(g)
        if hit is None:
            k = self.nnf.nodes[g]
            hit = frozenset((g,))
            if k[0] == _AND:
                for h in k[1]:
                    hit |= self.forced(h)
            elif k[0] == _R and k[1] == self.nnf.false:
                hit |= self.forced(k[2])
            self._forced[g] = hit
        return hit

    def normal(self, state: set[int]) -> frozenset[int]:
        """Return ``state`` without the formulas another member forces anyway.

        The expansions are the same (a forced formula is expanded once), so
        ``{G(F a & F b), F a}`` and ``{G(F a & F b)}`` are one state. A formula
        is forced only by a larger one, so no two members drop each other.
        """
        if len(state) < 2:
            return frozenset(state)
        covered: set[int] = set()
        for h in state:
            covered |= self.forced(h) - {h}
        return frozenset(state - covered)

    def met(self, g: int, old: set[int], lits: dict[str, bool]) -> bool:
        """Return whether the current choice already makes ``g`` hold (no branch needed)."""
        if g in old or g == self.nnf.true:
            return True
        k = self.nnf.nodes[g]
        if k[0] == _LIT:
            return lits.get(k[1]) is k[2]
        if k[0] == _OR:
            return any(self.met(h, old, lits) for h in k[1])
        if k[0] == _AND:
            return all(self.met(h, old, lits) for h in k[1])
        return False

    def expand(self, state: frozenset[int]) -> Iterator[_Node]:
        """Yield the distinct expansions of ``state``, lazily, depth first."""
        nodes = self.nnf.nodes
        seen: set[tuple[frozenset[int], frozenset[int]]] = set()
        # a partial expansion: (todo, old, lits, nxt, pending)
        stack: list[tuple[list[int], set[int], dict[str, bool], set[int], set[int]]] = [
            (sorted(state), set(), {}, set(), set())]
        while stack:
            self.step()
            todo, old, lits, nxt, pend = stack.pop()
            later: list[int] = []
            dead = False
            while (todo or later) and not dead:
                if not todo:  # every non-branching formula is done: branch on one
                    g = later.pop(0)
                    if g in old:
                        continue
                    k = nodes[g]
                    if self.met(g, old, lits) and k[0] == _OR:
                        old.add(g)
                        continue
                    old.add(g)
                    if k[0] == _OR:
                        alts = [[h] for h in k[1]]
                        extra: list[tuple[set[int], set[int]]] = [(set(), set())] * len(alts)
                    elif k[0] == _U:
                        a, b = k[1], k[2]
                        if self.met(b, old, lits):
                            continue
                        alts = [[b], [a]]
                        extra = [(set(), set()), ({g}, {g})]
                    else:  # _R: a R b == (a & b) | (b & X(a R b))
                        a, b = k[1], k[2]
                        if self.met(a, old, lits):
                            todo.append(b)
                            continue
                        alts = [[a, b], [b]]
                        extra = [(set(), set()), ({g}, set())]
                    for alt, (nx, pe) in reversed(list(zip(alts, extra, strict=True))):
                        stack.append((later + alt, set(old), dict(lits), nxt | nx, pend | pe))
                    dead = True  # this partial is replaced by its branches
                    break
                g = todo.pop()
                if g in old:
                    continue
                k = nodes[g]
                kind = k[0]
                if kind == _TRUE:
                    continue
                if kind == _FALSE:
                    dead = True
                    break
                old.add(g)
                if kind == _LIT:
                    name, val = k[1], k[2]
                    have = lits.get(name)
                    if have is not None and have is not val:
                        dead = True
                        break
                    lits[name] = val
                elif kind == _AND:
                    todo.extend(k[1])
                elif kind == _X:
                    nxt.add(k[1])
                elif kind == _R and k[1] == self.nnf.false:  # G b: b now and G b next
                    todo.append(k[2])
                    nxt.add(g)
                else:  # _OR, _U, _R: branching, after every non-branching formula
                    old.discard(g)
                    later.append(g)
            if dead:
                continue
            key = (self.normal(nxt), frozenset(pend))
            if key not in seen:
                seen.add(key)
                yield _Node(key[0], key[1], tuple(sorted(lits.items())))

    def search(self, budget: int) -> Word | None:
        """Return a witness lasso of the formula, or None when there is none."""
        self.work, self.budget = 0, budget
        init = self.normal({self.root})
        # vertices: states (frozensets of NNF ids) and their expansions (_Node)
        index: dict[object, int] = {}
        dead = -1
        roots: list[tuple[int, int]] = []  # (index of the root, acceptance bits so far)
        active: list[object] = []
        children: dict[object, list[object]] = {}
        dfs: list[tuple[object, Iterator[object]]] = []

        def successors(v: object) -> Iterator[object]:
            if isinstance(v, _Node):
                yield v.nxt
                return
            assert isinstance(v, frozenset)
            kids = children.setdefault(v, [])
            for n in self.expand(v):
                kids.append(n)
                yield n

        def push(v: object) -> None:
            self.step()
            index[v] = len(index)
            roots.append((index[v], self.acc(v) if isinstance(v, _Node) else 0))
            active.append(v)
            dfs.append((v, successors(v)))

        push(init)
        while dfs:
            v, it = dfs[-1]
            w = next(it, None)
            if w is None:
                dfs.pop()
                if roots[-1][0] == index[v]:
                    roots.pop()
                    while True:
                        x = active.pop()
                        index[x] = dead
                        if x is v:
                            break
                continue
            if w not in index:
                push(w)
                continue
            if index[w] == dead:
                continue
            acc = 0
            while True:
                n, a = roots.pop()
                acc |= a
                if n <= index[w]:
                    break
            roots.append((n, acc))
            if acc == self.all:
                members = {x for x in active if index[x] >= n}
                path = [x for x, _ in dfs]
                return self._lasso(path, members, children)
        return None

    def acc(self, n: _Node) -> int:
        """Return the acceptance bits of node ``n``: the untils it does not put off."""
        return self.all & ~sum(self.bit[u] for u in n.pending)

    def _meets(self, y: object, need: int) -> bool:
        return isinstance(y, _Node) and bool(self.acc(y) & need)

    def _lasso(self, path: list[object], members: set[object],
               children: dict[object, list[object]]) -> Word:
        """Return the lasso: the DFS path into the cycle, then a cycle meeting every until."""
        entry = next(i for i, x in enumerate(path) if x in members)
        prefix = [x for x in path[:entry] if isinstance(x, _Node)]
        start = path[entry]
        if isinstance(start, _Node):  # enter the cycle at a state
            prefix.append(start)
            start = start.nxt
        need = self.all
        loop: list[_Node] = []
        here = start
        while need:
            steps = _bfs(here, members, children,
                         functools.partial(self._meets, need=need))
            loop += steps
            need &= ~self.acc(steps[-1])
            here = steps[-1].nxt
        if here != start or not loop:
            loop += _bfs(here, members, children, lambda y: y == start)
        letters = [{a for a, on in n.lits if on} for n in prefix + loop]
        return Word.from_letters(letters, len(prefix), self.atoms)


def _bfs(here: object, members: set[object], children: dict[object, list[object]],
         target: Callable[[object], bool]) -> list[_Node]:
    """Return the nodes of a shortest path, of one step at least, from ``here`` to a target.

    Only vertices of ``members`` and edges already explored (``children``) are used.
    """
    parent: dict[object, object] = {}
    queue: deque[object] = deque([here])
    seen = {here}
    while queue:
        x = queue.popleft()
        for y in ([x.nxt] if isinstance(x, _Node) else children.get(x, [])):
            if y not in members:
                continue
            if target(y):
                out = [y] if isinstance(y, _Node) else []
                z = x
                while z is not here:
                    if isinstance(z, _Node):
                        out.append(z)
                    z = parent[z]
                return out[::-1]
            if y not in seen:
                seen.add(y)
                parent[y] = x
                queue.append(y)
    raise MonitorError("the tableau's cycle is not strongly connected")  # pragma: no cover


@functools.lru_cache(maxsize=512)
def witness(f: Formula, budget: int = BUDGET) -> Word | None:
    """Return a lasso word satisfying ``f``, or None when ``f`` is unsatisfiable.

    Raises :class:`Undecided` when the search needs more than ``budget`` steps.
    """
    return _Tableau(f).search(budget)


def satisfiable(f: Formula, budget: int = BUDGET) -> bool:
    """Return whether some infinite word satisfies ``f`` (checked on the witness).

    Raises :class:`Undecided` when the search needs more than ``budget`` steps.
    """
    w = witness(f, budget)
    if w is None:
        return False
    if not holds(f, w):
        raise MonitorError(f"the own tableau's witness for {to_spot(f)} does not satisfy it "
                           "(a bug of the monitor)")
    return True
