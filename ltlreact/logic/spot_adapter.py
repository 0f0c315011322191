"""The one module of ltlreact that imports Spot.

Everything Spot does for ltlreact goes through the functions here: parsing
(with the paper's symbols), name checks, Boolean and fragment tests,
satisfiability and equivalence, translation to a :class:`~ltlreact.logic.buchi.Buchi`
under a time and memory limit, and checking an ultimately periodic word.

Why one module of over 600 lines: CONTRIBUTING keeps one adapter around
Spot, so that a change of Spot's API (or of its process-dependent printing)
is met in one place; splitting it would spread ``import spot`` again.

References: A. Duret-Lutz et al., "From Spot 2.0 to Spot 2.10: What's new?",
CAV 2022; the Spot Python documentation (spot.lre.epita.fr).
"""

from __future__ import annotations

import functools
import json
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar, cast

from ltlreact.errors import FormulaSyntaxError, SpotMissing, TranslationLimit
from ltlreact.logic import translation_cache
from ltlreact.logic.buchi import Buchi, BuchiEdge, Cube, Guard

__all__ = [
    "spot_version",
    "require_spot",
    "normalize_symbols",
    "parse",
    "canonical",
    "atoms",
    "next_and_negated",
    "is_boolean",
    "misread_name",
    "quote",
    "is_satisfiable",
    "are_equivalent",
    "match_fragment",
    "translate",
    "TRANSLATE_OPTIONS",
    "PARITY_OPTIONS",
    "ParityAutomaton",
    "translate_parity",
    "word_satisfies",
    "formula_size",
    "evaluate_boolean",
]



class _NotLoaded:
    """Stands for ``spot`` or ``buddy`` until first used; then the module replaces it.

    Importing Spot costs about 35 ms of every process. A process whose
    questions are all answered from the on-disk cache (a spec planned
    before) never loads it.
    """

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):   # introspection (doctest, inspect.unwrap) loads nothing
            raise AttributeError(name)
        _load_spot()
        return getattr(globals()[self._name], name)

    def __init__(self, name: str) -> None:
        self._name = name


spot: Any = _NotLoaded("spot")
buddy: Any = _NotLoaded("buddy")
_SPOT_ERROR: Exception | None = None
#: Spot's version once known (from the cache or from Spot), for the life of the process.
_VERSION: str | None = None


def _load_spot() -> None:
    """Import Spot and BuDDy into this module, or raise :class:`SpotMissing`."""
    global spot, buddy, _SPOT_ERROR
    if not isinstance(spot, _NotLoaded):
        return
    if _SPOT_ERROR is None:
        try:  # pragma: no cover - exercised by the environment, not by a test
            import spot as real_spot  # isort: skip  (spot must come first: it sets up buddy)
            import buddy as real_buddy  # isort: skip
        except Exception as exc:  # noqa: BLE001 - any failure to import means "missing"
            _SPOT_ERROR = exc
        else:
            spot, buddy = real_spot, real_buddy
            return
    raise SpotMissing(f"Spot's Python bindings are not installed ({_SPOT_ERROR})")

T = TypeVar("T")

#: Paper / Unicode symbols accepted in formulas, mapped to Spot's syntax.
_SYMBOLS = {
    "□": " G ", "◻": " G ", "◇": " F ", "⋄": " F ", "◊": " F ", "○": " X ", "◯": " X ",
    "∧": " & ", "∨": " | ", "¬": " ! ", "⇒": " -> ", "→": " -> ", "⇔": " <-> ",
    "↔": " <-> ", "⊤": " true ", "⊥": " false ",
}
_SYMBOL_RE = re.compile("|".join(map(re.escape, _SYMBOLS)))

#: Formulas whose syntax tree is larger than this are translated in a child
#: process that can be stopped at the time limit; smaller ones in-process
#: (a child costs about 15 ms; results are cached). Size alone does not
#: bound Spot's time: ``G(b -> F((F a1 & .. & F a4) W !b)) & G(!b -> F((F g) W b))``
#: has 28 nodes and takes about 5 s, so the in-process bound is kept low.
SUBPROCESS_SIZE = 20


def spot_version() -> str | None:
    """Return Spot's version string, or None when Spot is not installed.

    Before Spot is loaded, the version is read from the on-disk cache, where
    it is kept per fingerprint of the installed Spot files (their paths,
    sizes and modification times: :func:`ltlreact.logic.translation_cache.
    module_fingerprint`); an unknown fingerprint loads Spot to ask it.
    """
    global _VERSION
    if _VERSION is not None:
        return _VERSION
    disk = translation_cache.default_cache("facts")
    fp = translation_cache.module_fingerprint(("spot",)) if disk is not None else None
    known = disk.load_spot_version(fp) if disk is not None and fp is not None else None
    if known is not None and isinstance(spot, _NotLoaded):
        _VERSION = known
        return known
    try:
        _load_spot()
    except SpotMissing:
        return None
    _VERSION = str(spot.version())
    if disk is not None and fp is not None and known != _VERSION:
        disk.store_spot_version(fp, _VERSION)
    return _VERSION


def require_spot() -> None:
    """Raise :class:`SpotMissing` unless Spot's bindings import (loading them)."""
    _load_spot()


#: Answers of this process, by question and formula text (cleared past this many).
_FACTS_MAX = 4096
_facts: dict[tuple[str, str], Any] = {}


def _fact(question: str, encode: Callable[[Any], Any], decode: Callable[[Any], Any],
          ) -> Callable[[Callable[[str], T]], Callable[[str], T]]:
    """Keep a function's answers on disk per Spot version and formula text.

    The functions kept this way are pure functions of their text for a given
    Spot version (:func:`parse`'s operand order aside, which is any order
    Spot printed; nothing compares two of its answers), so an answer read
    back is one Spot gave. A syntax error is never kept: it is raised by
    Spot each time. With every answer cached, a process never loads Spot.
    """

    def wrap(fn: Callable[[str], T]) -> Callable[[str], T]:
        @functools.wraps(fn)   # the doctests and docs read fn's; __wrapped__ is the live call
        def remembered(text: str) -> T:
            key = (question, text)
            if key in _facts:
                return cast(T, _facts[key])
            disk = translation_cache.default_cache("facts")
            version = spot_version() if disk is not None else None
            if disk is not None and version is not None:
                hit = disk.load_fact(version, question, text, decode)
                if hit is not None:
                    got = cast(T, hit[0])
                    _remember(key, got)
                    return got
            got = fn(text)
            _remember(key, got)
            if disk is not None and version is not None:
                disk.store_fact(version, question, text, encode(got))
            return got

        return remembered

    return wrap


def _remember(key: tuple[str, str], value: Any) -> None:
    if len(_facts) >= _FACTS_MAX:
        _facts.clear()
    _facts[key] = value


def _same(x: Any) -> Any:
    return x


def _text_of(x: Any) -> str:
    if not isinstance(x, str):
        raise ValueError(f"{x!r} is not a formula text")
    return x


def _yes_no(x: Any) -> bool:
    if not isinstance(x, bool):
        raise ValueError(f"{x!r} is not a yes/no answer")
    return x


def _names_out(names: frozenset[str]) -> list[str]:
    return sorted(names)


def _names_in(x: Any) -> frozenset[str]:
    if not isinstance(x, list) or not all(isinstance(a, str) for a in x):
        raise ValueError(f"{x!r} is not a list of names")
    return frozenset(x)


def _count(x: Any) -> int:
    if not isinstance(x, int) or isinstance(x, bool) or x < 0:
        raise ValueError(f"{x!r} is not a count")
    return x


def _next_out(x: tuple[bool, frozenset[str]]) -> list[Any]:
    return [x[0], sorted(x[1])]


def _next_in(x: Any) -> tuple[bool, frozenset[str]]:
    if not isinstance(x, list) or len(x) != 2:
        raise ValueError(f"{x!r} is not a pair")
    return _yes_no(x[0]), _names_in(x[1])


def _pair_out(x: tuple[str, str] | None) -> list[str] | None:
    return None if x is None else [x[0], x[1]]


def _pair_in(x: Any) -> tuple[str, str] | None:
    if x is None:
        return None
    if not isinstance(x, list) or len(x) != 2:
        raise ValueError(f"{x!r} is not a pair")
    return _text_of(x[0]), _text_of(x[1])


def _gf_out(x: tuple[frozenset[str], ...] | None) -> list[list[str]] | None:
    return None if x is None else [sorted(d) for d in x]


def _gf_in(x: Any) -> tuple[frozenset[str], ...] | None:
    if x is None:
        return None
    if not isinstance(x, list):
        raise ValueError(f"{x!r} is not a list of disjunctions")
    return tuple(_names_in(d) for d in x)


def normalize_symbols(text: str) -> str:
    """Return ``text`` with the paper's symbols replaced by Spot's.

    >>> normalize_symbols("□(b ⇒ ◇ p)")
    ' G (b  ->   F  p)'
    """
    return _SYMBOL_RE.sub(lambda m: _SYMBOLS[m.group(0)], text)


def _parse(text: str) -> Any:
    require_spot()
    norm = normalize_symbols(text)
    pf = spot.parse_infix_psl(norm)
    if pf.errors:
        # the bindings do not expose pf.errors as a list: let spot.formula format them
        try:
            spot.formula(norm)
            msg = "syntax error"
        except SyntaxError as exc:
            lines = [x for x in str(exc).splitlines() if x.strip()]
            msg = lines[-1] if lines else "syntax error"
        raise FormulaSyntaxError(
            f"formula {text!r} does not parse: {msg}",
            hint="use Spot's syntax (G F X U W & | ! ->) or the paper's symbols; "
                 "quote names that start with F, G or X")
    return pf.f


@_fact("parse", _same, _text_of)
def parse(text: str) -> str:
    """Return ``text`` parsed and printed in Spot's syntax.

    Spot orders the operands of ``&`` and ``|`` by when the process built
    them, so the text may vary between processes; :func:`canonical` does not.

    >>> parse("□ (b -> ◇ p)")
    'G(b -> Fp)'
    """
    return str(_parse(text).to_str())


_UNARY = {"Not": "!", "X": "X", "F": "F", "G": "G"}
_BINARY = {"U": "U", "W": "W", "R": "R", "M": "M", "Implies": "->", "Equiv": "<->",
           "Xor": "xor"}
_NARY = {"And": " & ", "Or": " | "}


def _canonical_text(g: Any) -> tuple[str, bool]:
    """Return ``g`` printed with sorted ``&``/``|`` operands, and whether it needs parentheses."""
    k = g.kind()
    if k in (spot.op_ap, spot.op_tt, spot.op_ff):
        return str(g.to_str()), False
    kids = [_canonical_text(c) for c in g]
    for name, sym in _UNARY.items():
        if k == getattr(spot, f"op_{name}"):
            text, compound = kids[0]
            return (f"{sym}({text})" if compound else f"{sym}{text}"), False
    for name, sym in _BINARY.items():
        if k == getattr(spot, f"op_{name}"):
            a, b = (f"({t})" if c else t for t, c in kids)
            return f"{a} {sym} {b}", True
    for name, sym in _NARY.items():
        if k == getattr(spot, f"op_{name}"):
            parts = sorted(((not c.is_boolean(), f"({t})" if p else t)
                            for c, (t, p) in zip(g, kids, strict=True)))
            return sym.join(t for _, t in parts), True
    return f"({g.to_str()})", False  # PSL operators: Spot's own text


@_fact("canonical", _same, _text_of)
def canonical(text: str) -> str:
    """Return ``text`` in Spot's syntax with ``&``/``|`` operands sorted (Booleans first).

    The same formula text gives the same result in every process, whatever
    it built before (unlike :func:`parse`); the planner keys its caches by it.

    >>> canonical("FG(F p2 & F p1) & (b | a)")
    '(a | b) & FG(Fp1 & Fp2)'
    """
    return _canonical_text(_parse(text))[0]


@_fact("size", _same, _count)
def formula_size(text: str) -> int:
    """Return the number of nodes of the syntax tree of ``text``."""
    return int(spot.length(_parse(text)))


@_fact("atoms", _names_out, _names_in)
def atoms(text: str) -> frozenset[str]:
    """Return the atomic propositions of ``text``.

    >>> sorted(atoms("G(a -> F(b W !a))"))
    ['a', 'b']
    """
    return frozenset(str(ap.ap_name()) for ap in spot.atomic_prop_collect(_parse(text)))


@_fact("next-and-negated", _next_out, _next_in)
def next_and_negated(text: str) -> tuple[bool, frozenset[str]]:
    """Return whether ``text`` uses ``X``, and the atoms negated in its negation normal form.

    ``ltlreact check`` warns about both: the dispatcher's inserted waits can
    break a formula that counts steps or forbids a cell (docs/spec-format.md).

    >>> next_and_negated("F a & G !b"), next_and_negated("G(a -> X b)")
    ((False, frozenset({'b'})), (True, frozenset({'a'})))
    """
    nnf = spot.negative_normal_form(_parse(text))
    uses_next = False
    negated: set[str] = set()
    stack = [nnf]
    while stack:
        g = stack.pop()
        k = g.kind()
        if k in (spot.op_X, getattr(spot, "op_strong_X", spot.op_X)):
            uses_next = True
        if k == spot.op_Not and g[0].kind() == spot.op_ap:
            negated.add(str(g[0].ap_name()))
            continue
        stack.extend(g)
    return uses_next, frozenset(negated)


@_fact("boolean", _same, _yes_no)
def is_boolean(text: str) -> bool:
    """Return whether ``text`` has no temporal operator.

    >>> is_boolean("a & !b"), is_boolean("F a")
    (True, False)
    """
    return bool(_parse(text).is_boolean())


@_fact("misread-name", _same, _yes_no)
def misread_name(name: str) -> bool:
    """Return whether Spot would not read ``name`` alone as that atomic proposition.

    >>> misread_name("Goal"), misread_name("Fire"), misread_name("goal")
    (True, True, False)
    """
    require_spot()
    pf = spot.parse_infix_psl(name)
    if pf.errors:
        return True
    f = pf.f
    return not (f.kind() == spot.op_ap and str(f.ap_name()) == name)


def quote(name: str) -> str:
    """Return ``name`` quoted for Spot when it needs quoting."""
    return f'"{name}"' if misread_name(name) else name


@_fact("satisfiable", _same, _yes_no)
def is_satisfiable(text: str) -> bool:
    """Return whether some infinite word satisfies ``text``.

    >>> is_satisfiable("F a & G !a"), is_satisfiable("GF a")
    (False, True)
    """
    return not spot.translate(_parse(text), "low").is_empty()


def are_equivalent(a: str, b: str, *, timeout: float | None = 60.0,
                   memory_mb: int = 4096) -> bool:
    """Return whether formulas ``a`` and ``b`` are equivalent.

    Spot translates both formulas to decide it, which a large formula can
    make exponential: past :data:`SUBPROCESS_SIZE` syntax-tree nodes in all,
    the check runs in a child process stopped after ``timeout`` seconds or
    ``memory_mb`` MiB, raising :class:`TranslationLimit` (as
    :func:`translate` does). The answer is kept on disk beside the
    translations (per Spot version and the two texts;
    :mod:`ltlreact.logic.translation_cache`).

    >>> are_equivalent("G(a -> F(b W !a))", "FG a -> FG b")
    True
    """
    disk = translation_cache.default_cache()
    version = spot_version() or ""
    if disk is not None and version:
        hit = disk.load_answer(version, "equivalent", [a, b])
        if hit is not None:
            return hit
    got = bool(_limited(_equivalent_now, json.dumps([a, b]), timeout, 0, memory_mb,
                        size=formula_size(a) + formula_size(b), what="equivalence check"))
    if disk is not None:
        disk.store_answer(version, "equivalent", [a, b], got)
    return got


def _equivalent_now(pair: str, _max_states: int) -> bool:
    a, b = json.loads(pair)
    return bool(spot.are_equivalent(_parse(a), _parse(b)))


@_fact("fragment", _pair_out, _pair_in)
def match_fragment(text: str) -> tuple[str, str] | None:
    """Return ``(psi, phi)`` if ``text`` is ``G(psi -> F(phi W !psi))``, else None.

    Matches up to Spot's parsing normalisation (``G(!psi | F(...))`` too).

    Spot orders the operands of ``&`` by when the process first built them, so
    the order below may vary between processes:

    >>> psi, phi = match_fragment("G((b1 & b2) -> F((F p1 & F p2) W !(b1 & b2)))")
    >>> psi, sorted(phi.split(" & "))
    ('b1 & b2', ['Fp1', 'Fp2'])
    >>> match_fragment("G(b -> F p)") is None
    True
    """
    f = _parse(text)
    if f.kind() != spot.op_G:
        return None
    body = f[0]
    if body.kind() == spot.op_Implies:
        psi, rhs = body[0], body[1]
        candidates = [(psi, rhs)]
    elif body.kind() == spot.op_Or and body.size() == 2:
        candidates = [(spot.formula.Not(body[i]), body[1 - i]) for i in (0, 1)]
    else:
        return None
    for psi, rhs in candidates:
        if not psi.is_boolean() or rhs.kind() != spot.op_F:
            continue
        w = rhs[0]
        if w.kind() != spot.op_W:
            continue
        phi, release = w[0], w[1]
        if release.is_boolean() and spot.are_equivalent(release, spot.formula.Not(psi)):
            return str(psi.to_str()), str(phi.to_str())
    return None


def _cubes(cond: Any, varname: dict[int, str]) -> Guard:
    isop = spot.minato_isop(cond)
    cubes: list[Cube] = []
    c = isop.next()
    while c != buddy.bddfalse:
        pos: list[str] = []
        neg: list[str] = []
        x = c
        while x != buddy.bddtrue:
            v = buddy.bdd_var(x)
            if buddy.bdd_high(x) == buddy.bddfalse:
                neg.append(varname[v])
                x = buddy.bdd_low(x)
            else:
                pos.append(varname[v])
                x = buddy.bdd_high(x)
        cubes.append((frozenset(pos), frozenset(neg)))
        c = isop.next()
    return tuple(cubes)


#: Generalized Büchi automata with up to this many acceptance sets are
#: degeneralised by the subset construction (order-insensitive); more sets use
#: Spot's ordered degeneralisation, whose size stays linear in the sets.
SUBSET_MAX_SETS = 10


def _translate_now(text: str, max_states: int) -> Buchi:
    f = _parse(text)
    aut = spot.translate(f, "TGBA", "small", "high")
    acc = aut.acc()
    nsets = int(acc.num_sets())
    ordered = not acc.is_generalized_buchi() or nsets > SUBSET_MAX_SETS
    if ordered:
        aut = spot.degeneralize_tba(aut) if acc.is_generalized_buchi() else spot.translate(
            f, "Buchi", "small", "high")
        nsets = int(aut.acc().num_sets())
    d = aut.get_dict()
    varname = {d.varnum(ap): str(ap.ap_name()) for ap in aut.ap()}
    state_acc = bool(aut.prop_state_acc().is_true())
    out: list[list[tuple[int, Guard, frozenset[int]]]] = [[] for _ in range(aut.num_states())]
    for e in aut.edges():
        if e.cond == buddy.bddfalse:
            continue
        marks = aut.state_acc_sets(e.src) if state_acc else e.acc
        out[e.src].append((int(e.dst), _cubes(e.cond, varname), frozenset(marks.sets())))
    init = int(aut.get_init_state_number())
    if nsets <= 1 or ordered:
        edges = [[BuchiEdge(dst=q, guard=g, accepting=(nsets == 0 or bool(m))) for q, g, m in es]
                 for es in out]
    else:
        edges, init = _subset_degeneralize(out, init, nsets, max_states, text)
    if len(edges) > max_states:
        raise TranslationLimit(
            f"the Büchi automaton of {text!r} has {len(edges)} states, over the "
            f"limit of {max_states}")
    # the automaton's own propositions: Spot drops those the language does not depend on
    # (FG(b & G !(a & X X X !b)) reads only b), so robots serving only them stay idle
    aps = frozenset(str(ap.ap_name()) for ap in aut.ap())
    return Buchi(formula=str(f.to_str()), aps=aps, init=init,
                 edges=tuple(tuple(es) for es in edges), degeneralization=(
                     "ordered" if ordered and nsets > 0 else "subset"))


def _subset_degeneralize(out: list[list[tuple[int, Guard, frozenset[int]]]], init: int,
                         nsets: int, max_states: int, text: str,
                         ) -> tuple[list[list[BuchiEdge]], int]:
    """Return a Büchi automaton of a generalized one by the subset construction.

    A state ``(q, S)`` remembers the acceptance sets seen since the last
    accepting edge; an edge completing ``S`` is accepting and resets it. Unlike
    the ordered (counter) degeneralisation, a cycle that meets every set once,
    in any order, is an accepting cycle of the same length, so minimum-cost
    cycles of a product are not inflated by the order the sets happen to be
    met in (planning ``GF a & GF b`` must not prefer one visiting order).
    """
    full = frozenset(range(nsets))
    index: dict[tuple[int, frozenset[int]], int] = {(init, frozenset()): 0}
    todo: list[tuple[int, frozenset[int]]] = [(init, frozenset())]
    edges: list[list[BuchiEdge]] = [[]]
    while todo:
        q, seen = todo.pop()
        src = index[(q, seen)]
        for dst, guard, marks in out[q]:
            got = seen | marks
            accepting = got == full
            key = (dst, frozenset() if accepting else got)
            if key not in index:
                if len(index) >= max_states:
                    raise TranslationLimit(
                        f"the Büchi automaton of {text!r} has over {max_states} states")
                index[key] = len(edges)
                edges.append([])
                todo.append(key)
            edges[src].append(BuchiEdge(dst=index[key], guard=guard, accepting=accepting))
    return edges, 0


def _child(conn: Any, text: str, max_states: int, memory_bytes: int,
           make: Callable[[str, int], Any]) -> None:  # pragma: no cover
    import resource

    try:
        resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
    except (ValueError, OSError):
        pass
    try:
        conn.send(("ok", make(text, max_states)))
    except MemoryError:
        conn.send(("memory", None))
    except TranslationLimit as exc:
        conn.send(("limit", exc.message))
    except BaseException as exc:  # noqa: BLE001 - report anything to the parent
        conn.send(("error", repr(exc)))
    finally:
        conn.close()


#: The translation options, part of every on-disk cache key (change it with them).
TRANSLATE_OPTIONS = f"ltl2tgba TGBA small high; subset<={SUBSET_MAX_SETS} else ordered"
#: The options of :func:`translate_parity`, part of its cache keys.
PARITY_OPTIONS = "parity max even deterministic colored high"


def translate(text: str, *, timeout: float | None = 60.0, max_states: int = 100_000,
              memory_mb: int = 4096) -> Buchi:
    """Return a Büchi automaton of ``text`` (Spot's ltl2tgba, degeneralised).

    Large formulas are translated in a child process that is stopped after
    ``timeout`` seconds or ``memory_mb`` MiB, raising :class:`TranslationLimit`.
    Translations are kept on disk per formula text, options and Spot version
    (:mod:`ltlreact.logic.translation_cache`; ``LTLREACT_NO_CACHE=1`` turns it
    off): a cached automaton is the one Spot gave, read back as the same
    :class:`Buchi`, and one over ``max_states`` is translated again (so the
    limit is met the same way). Within a process the planner keeps
    translations in its :class:`~ltlreact.planner.cache.PlannerCache`.

    >>> b = translate("GF a")
    >>> b.num_states, sorted(b.aps)
    (1, ['a'])
    """
    disk = translation_cache.default_cache()
    version = spot_version() or ""
    if disk is not None and version:
        hit = disk.load_buchi(version, TRANSLATE_OPTIONS, text)
        if hit is not None and hit.num_states <= max_states:
            return hit
    require_spot()
    got: Buchi = _limited(_translate_now, parse(text), timeout, max_states, memory_mb)
    if disk is not None:
        disk.store_buchi(version, TRANSLATE_OPTIONS, text, got)
    return got


def _limited(make: Callable[[str, int], Any], norm: str, timeout: float | None,
             max_states: int, memory_mb: int, *, size: int | None = None,
             what: str = "translation") -> Any:
    """Return ``make(norm, max_states)``, in a child process stopped at the limits if large.

    ``size`` is the formula size that decides (default: ``norm``'s own);
    ``what`` names the work in the messages of the limits.
    """
    if timeout is None or (formula_size(norm) if size is None else size) <= SUBPROCESS_SIZE:
        return make(norm, max_states)
    import multiprocessing as mp  # only here: a plan of small formulas never starts a child

    from ltlreact import children

    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    # not a daemon (ltlreact.children): a planner worker may translate, and so may its child
    proc = children.start(ctx, _child, (child, norm, max_states, memory_mb << 20, make),
                          name="ltlreact-translate")
    child.close()
    try:
        if not parent.poll(timeout):
            raise TranslationLimit(
                f"Spot's {what} of {norm!r} did not finish within {timeout:g} s",
                hint="split the query into smaller ones, or raise --translate-timeout")
        try:
            status, payload = parent.recv()
        except EOFError:
            status, payload = "memory", None
    finally:
        if proc.is_alive():
            proc.kill()
        proc.join()
        parent.close()
    if status == "ok":
        return payload
    if status == "memory":
        raise TranslationLimit(f"Spot's {what} of {norm!r} ran past {memory_mb} MiB")
    if status == "limit":
        raise TranslationLimit(str(payload))
    raise RuntimeError(f"Spot's {what} of {norm!r} failed: {payload}")


@dataclass(frozen=True)
class ParityAutomaton:
    """A complete-or-partial *deterministic* parity automaton as plain data (max even).

    ``edges[q]`` lists ``(dst, guard, color)``: every edge has exactly one
    color, and a run is accepting iff the largest color it sees infinitely
    often is even. At most one edge of a state is enabled by any letter.
    """

    formula: str
    aps: frozenset[str]
    init: int
    edges: tuple[tuple[tuple[int, Guard, int], ...], ...]

    @property
    def num_states(self) -> int:
        """Return the number of states."""
        return len(self.edges)


def _parity_now(text: str, max_states: int) -> ParityAutomaton:
    f = _parse(text)
    aut = spot.translate(f, "parity max even", "deterministic", "colored", "high")
    if not aut.is_deterministic():  # pragma: no cover - Spot's contract for "deterministic"
        raise TranslationLimit(f"Spot returned a nondeterministic parity automaton of {text!r}")
    if aut.num_states() > max_states:
        raise TranslationLimit(
            f"the deterministic parity automaton of {text!r} has {aut.num_states()} states, "
            f"over the limit of {max_states}")
    d = aut.get_dict()
    varname = {d.varnum(ap): str(ap.ap_name()) for ap in aut.ap()}
    state_acc = bool(aut.prop_state_acc().is_true())
    out: list[list[tuple[int, Guard, int]]] = [[] for _ in range(aut.num_states())]
    for e in aut.edges():
        if e.cond == buddy.bddfalse:
            continue
        marks = list((aut.state_acc_sets(e.src) if state_acc else e.acc).sets())
        color = max(marks) if marks else -1   # "colored" gives one; none would be the least
        out[e.src].append((int(e.dst), _cubes(e.cond, varname), int(color)))
    aps = frozenset(str(ap.ap_name()) for ap in aut.ap())
    return ParityAutomaton(formula=str(f.to_str()), aps=aps,
                           init=int(aut.get_init_state_number()),
                           edges=tuple(tuple(es) for es in out))


def _parity_to_json(a: ParityAutomaton) -> dict[str, Any]:
    return {"formula": a.formula, "aps": sorted(a.aps), "init": a.init,
            "edges": [[[dst, [[sorted(p), sorted(n)] for p, n in g], color]
                       for dst, g, color in es] for es in a.edges]}


def _parity_from_json(data: dict[str, Any]) -> ParityAutomaton:
    n = len(data["edges"])
    edges = []
    for es in data["edges"]:
        row = []
        for dst, g, color in es:
            if not (isinstance(dst, int) and 0 <= dst < n and isinstance(color, int)):
                raise ValueError("malformed parity edge")
            row.append((dst, tuple((frozenset(map(str, p)), frozenset(map(str, q)))
                                   for p, q in g), color))
        edges.append(tuple(row))
    init = data["init"]
    if not (isinstance(init, int) and 0 <= init < n and isinstance(data["formula"], str)):
        raise ValueError("malformed parity header")
    return ParityAutomaton(formula=data["formula"], aps=frozenset(map(str, data["aps"])),
                           init=init, edges=tuple(edges))


def translate_parity(text: str, *, timeout: float | None = 60.0, max_states: int = 10_000,
                     memory_mb: int = 4096) -> ParityAutomaton:
    """Return a deterministic parity automaton of ``text`` (Spot: parity max even, colored).

    Limited like :func:`translate` (:class:`TranslationLimit` past ``timeout``,
    ``memory_mb`` or ``max_states``) and cached on disk like it. The planner
    uses it to prove that one round of a cycle stands for its repetition
    (docs/planning.md, "Which automaton").

    >>> a = translate_parity("FG a")
    >>> a.num_states, sorted({c for es in a.edges for _, _, c in es})
    (1, [0, 1])
    """
    disk = translation_cache.default_cache()
    version = spot_version() or ""
    key = ["parity", PARITY_OPTIONS, version, text]
    if disk is not None and version:
        hit = disk.load(key, _parity_from_json)
        if hit is not None and hit.num_states <= max_states:
            return hit
    require_spot()
    got: ParityAutomaton = _limited(_parity_now, parse(text), timeout, max_states, memory_mb)
    if disk is not None:
        disk.store(key, _parity_to_json(got))
    return got


def _letter(true_aps: Iterable[str], universe: Sequence[str]) -> str:
    true = set(true_aps)
    if not universe:
        return "1"
    return " & ".join(f'"{a}"' if a in true else f'!"{a}"' for a in universe)


def word_satisfies(text: str, prefix: Sequence[Iterable[str]],
                   loop: Sequence[Iterable[str]]) -> bool:
    """Return whether the word ``prefix . loop^omega`` satisfies ``text``.

    Every letter is given as the set of true propositions and is fully valued
    over the formula's atoms (a partial letter would mean "some completion").

    >>> word_satisfies("GF a & GF b", [], [{"a"}, {"b"}])
    True
    >>> word_satisfies("FG a", [{"a"}], [{"a"}, set()])
    False
    """
    require_spot()
    if not loop:
        raise ValueError("the loop of a lasso word must not be empty")
    f = _parse(text)
    universe = sorted(str(ap.ap_name()) for ap in spot.atomic_prop_collect(f))
    pre = "; ".join(_letter(x, universe) for x in prefix)
    cyc = "; ".join(_letter(x, universe) for x in loop)
    word_text = f"{pre}; cycle{{{cyc}}}" if pre else f"cycle{{{cyc}}}"
    neg = spot.translate(spot.formula.Not(f))
    word = spot.parse_word(word_text, neg.get_dict())
    return not bool(neg.intersects(word.as_automaton()))


def evaluate_boolean(text: str, true_atoms: Iterable[str]) -> bool:
    """Return the truth value of the Boolean formula ``text`` when exactly ``true_atoms`` hold.

    >>> evaluate_boolean("(b1 & b2) | ((b1 | b2) & !intrusion)", {"b1"})
    True
    >>> evaluate_boolean("b1 -> intrusion", {"b1"})
    False
    """
    f = _parse(text)
    if not f.is_boolean():
        raise ValueError(f"{text!r} is not a Boolean formula (it has temporal operators)")
    true = frozenset(true_atoms)

    def ev(g: Any) -> bool:
        k = g.kind()
        if k == spot.op_ap:
            return str(g.ap_name()) in true
        if k == spot.op_tt:
            return True
        if k == spot.op_ff:
            return False
        kids = [ev(c) for c in g]
        if k == spot.op_Not:
            return not kids[0]
        if k == spot.op_And:
            return all(kids)
        if k == spot.op_Or:
            return any(kids)
        if k == spot.op_Implies:
            return (not kids[0]) or kids[1]
        if k == spot.op_Equiv:
            return kids[0] == kids[1]
        if k == spot.op_Xor:
            return kids[0] != kids[1]
        raise ValueError(f"unexpected operator in Boolean formula {text!r}: {g}")

    return ev(f)


@_fact("gf-conjuncts", _gf_out, _gf_in)
def gf_conjuncts(text: str) -> tuple[frozenset[str], ...] | None:
    """Return ``(D_1, .., D_k)`` if ``text`` is equivalent to ``GF(|D_1) & .. & GF(|D_k)``.

    Each ``D_j`` is a set of atomic propositions (a positive disjunction);
    ``()`` means ``true``. Return None for any other formula. The answer is
    read off Spot's simplified formula: Spot's simplifier preserves
    equivalence, and the reading is syntactic (``G(F a & F b)`` is
    ``GF a & GF b``), so a non-None answer is exact. No automaton is built:
    for ``k`` conjuncts the explicit automaton has ``2^k`` edges, and Spot's
    equivalence check of 16 conjuncts alone takes over 10 s.

    >>> sorted(sorted(d) for d in gf_conjuncts("FG(F a & F b) & G F (c | d)"))
    [['a'], ['b'], ['c', 'd']]
    >>> gf_conjuncts("GF a & G !b") is None
    True
    """
    require_spot()
    f = _parse(text)
    simp = spot.tl_simplifier(spot.tl_simplifier_options(True, True, True)).simplify(f)

    def disj(g: Any) -> frozenset[str] | None:
        if g.kind() == spot.op_ap:
            return frozenset({str(g.ap_name())})
        if g.kind() == spot.op_Or:
            out: set[str] = set()
            for x in g:
                if x.kind() != spot.op_ap:
                    return None
                out.add(str(x.ap_name()))
            return frozenset(out)
        return None

    def conj(g: Any) -> list[frozenset[str]] | None:
        if g.kind() == spot.op_tt:
            return []
        if g.kind() == spot.op_And:
            out: list[frozenset[str]] = []
            for x in g:
                got = conj(x)
                if got is None:
                    return None
                out.extend(got)
            return out
        if g.kind() == spot.op_G and g[0].kind() == spot.op_F:
            d = disj(g[0][0])
            return None if d is None else [d]
        if g.kind() == spot.op_G and g[0].kind() == spot.op_And:
            out = []
            for x in g[0]:
                if x.kind() != spot.op_F:
                    return None
                d = disj(x[0])
                if d is None:
                    return None
                out.append(d)
            return out
        return None

    got = conj(simp)
    if got is None:
        return None
    return tuple(sorted(set(got), key=lambda d: sorted(d)))
