r"""LTL formulas as plain immutable trees: parsing, printing, Boolean evaluation.

The parser reads LTL as Spot 2.13's infix parser (``spot.parse_infix_psl``)
does: its lexer is emulated rule for rule, so runs of unary operators glued to
a name or a parenthesis split as in Spot (``FG(p1)`` is ``F G p1``,
``GF(a & b)`` is ``G F (a & b)``, ``Fp1`` is ``F p1``, ``FG1`` is ``F G1``,
``F1`` is a name, ``p Ua`` is ``p U a``), with Spot's operator spellings
(``&& * /\ || + \/ ^ => --> <=> V =0 =1 () [] <>``) and the paper's symbols
``□ ◇ ○ ∧ ∨ ¬ ⇒``. PSL/SERE operators (``{...}``, ``;``, ``[*]``, ``X[n]``)
are rejected. What Spot's infix parser rejects is rejected too; unlike
``spot.formula`` there is no fallback to the LBT prefix syntax (which reads a
lone ``FG`` as an atom). :func:`to_spot` prints a fully parenthesised formula
with every atomic proposition quoted, so Spot reads back exactly the same tree.

Precedence, lowest first: ``-> <->`` (right associative), ``|``, ``xor``,
``&``, ``U W R M`` (right associative), then the prefix operators ``! X F G``.
The parser keeps its own stacks (no recursion) and refuses, with a
:class:`~monitors.errors.FormulaError`, a text over :data:`MAX_CHARS`
characters or nested deeper than :data:`MAX_DEPTH` (operators in operators,
or parentheses in parentheses), so that no later walk over the tree recurses
too deep.

>>> f = parse("□(b ⇒ ◇ p) & Fq")
>>> str(f)
'(G(b -> F p) & F q)'
>>> sorted(f.atoms())
['b', 'p', 'q']
>>> to_spot(parse("a U b U c"))
'("a" U ("b" U "c"))'
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from monitors.errors import FormulaError

__all__ = [
    "Formula",
    "TRUE",
    "FALSE",
    "ap",
    "neg",
    "conj",
    "disj",
    "implies",
    "parse",
    "to_spot",
    "eval_boolean",
    "UNARY",
    "BINARY",
    "MAX_CHARS",
    "MAX_DEPTH",
]

#: Prefix temporal/Boolean operators.
UNARY = ("not", "X", "F", "G")
#: Binary operators (``and``/``or`` are n-ary).
BINARY = ("U", "W", "R", "M", "implies", "equiv", "xor")

@dataclass(frozen=True)
class Formula:
    """One node of an LTL formula: ``op`` with ``args`` (``name`` for ``ap``)."""

    op: str
    args: tuple[Formula, ...] = ()
    name: str = ""

    def atoms(self) -> frozenset[str]:
        """Return the atomic propositions of the formula."""
        if self.op == "ap":
            return frozenset((self.name,))
        out: frozenset[str] = frozenset()
        for a in self.args:
            out |= a.atoms()
        return out

    def is_boolean(self) -> bool:
        """Return whether the formula has no temporal operator."""
        if self.op in ("X", "F", "G", "U", "W", "R", "M"):
            return False
        return all(a.is_boolean() for a in self.args)

    def has_next(self) -> bool:
        """Return whether ``X`` occurs in the formula."""
        return self.op == "X" or any(a.has_next() for a in self.args)

    def subformulas(self) -> Iterator[Formula]:
        """Yield every subformula once, children before parents."""
        seen: set[Formula] = set()

        def walk(f: Formula) -> Iterator[Formula]:
            for a in f.args:
                yield from walk(a)
            if f not in seen:
                seen.add(f)
                yield f

        yield from walk(self)

    def __str__(self) -> str:
        return _show(self, lambda n: n)


TRUE = Formula("true")
FALSE = Formula("false")


def ap(name: str) -> Formula:
    """Return the atomic proposition ``name``."""
    return Formula("ap", (), name)


def neg(f: Formula) -> Formula:
    """Return ``!f``."""
    return Formula("not", (f,))


def conj(*fs: Formula) -> Formula:
    """Return the conjunction of ``fs`` (``true`` when empty)."""
    if not fs:
        return TRUE
    return fs[0] if len(fs) == 1 else Formula("and", tuple(fs))


def disj(*fs: Formula) -> Formula:
    """Return the disjunction of ``fs`` (``false`` when empty)."""
    if not fs:
        return FALSE
    return fs[0] if len(fs) == 1 else Formula("or", tuple(fs))


def implies(a: Formula, b: Formula) -> Formula:
    """Return ``a -> b``."""
    return Formula("implies", (a, b))


_INFIX = {"and": "&", "or": "|", "implies": "->", "equiv": "<->", "xor": "xor",
          "U": "U", "W": "W", "R": "R", "M": "M"}
_PREFIX = {"not": "!", "X": "X ", "F": "F ", "G": "G "}


def _show(f: Formula, name: Callable[[str], str]) -> str:
    if f.op == "ap":
        return name(f.name)
    if f.op in ("true", "false"):
        return f.op
    if f.op in _PREFIX:
        inner = _show(f.args[0], name)
        sym = _PREFIX[f.op]
        if f.args[0].op in _PREFIX or f.args[0].op in ("ap", "true", "false") or \
                inner.startswith("("):
            return f"{sym.strip()}{inner}" if sym == "!" or inner.startswith("(") \
                else f"{sym}{inner}"
        return f"{sym.strip()}({inner})"
    sep = f" {_INFIX[f.op]} "
    return "(" + sep.join(_show(a, name) for a in f.args) + ")"


def to_spot(f: Formula) -> str:
    """Return ``f`` in Spot's syntax, fully parenthesised, every atom quoted.

    >>> to_spot(parse("G(a -> F(b W !a))"))
    'G("a" -> F("b" W !"a"))'
    """
    return _show(f, lambda n: '"' + n.replace("\\", "\\\\").replace('"', '\\"') + '"')


# --------------------------------------------------------------------- parser

# Spot 2.13's infix lexer (spot/parsetl/scantl.ll), rule for rule, for LTL:
# at each position the longest match wins, ties go to the earlier rule. After
# an atomic proposition or ")" the lexer is in its "not_prop" state, where a
# name may not start with F G X M R U V W nor have F G X as second letter (so
# "p Ua" is "p U a"); elsewhere a name may not start with F G X unless a digit
# follows (so "FG(a)" is "F G a", "Fp1" is "F p1", "FG1" is "F G1", "F1" is a
# name). Every other token sends the lexer back to its initial state.
_INIT, _NOT_PROP = 0, 1

_SPOT_RULES: tuple[tuple[str, str, int | None], ...] = (
    # (regular expression, token kind, state after; None keeps the state)
    (r"\(", "(", _INIT),
    (r"\)", ")", _NOT_PROP),
    (r"1|[tT][rR][uU][eE]", "true", _INIT),
    (r"0|[fF][aA][lL][sS][eE]", "false", _INIT),
    (r"!|~|¬", "!", _INIT),
    (r"first_match|##|\[\]->|\|->|↦|\[\]=>|\|=>|⤇|<>->|◇->|⋄->|♢->|<>=>|◇=>|⋄=>|♢=>"
     r"|;|:|\[\*|\[\+\]|\[:|\[=|\[->|\[-->|\[→|\[⟶|\{|\}|Ⓧ|̅|̄", "psl", _INIT),
    (r"\|\||\||\+|\\/|∨|∪", "|", _INIT),
    (r"&&|/\\|∧|∩|&|\*", "&", _INIT),
    (r"\^|xor|⊕", "xor", _INIT),
    (r"->|-->|→|⟶|=>|⇒|⟹", "->", _INIT),
    (r"<->|<-->|↔|<=>|⇔", "<->", _INIT),
    (r"[XFG][ \t\n\r]*\[(?!\])", "psl", _INIT),  # X[n], F[n..m], G[n..m] (TSLF sugar)
    (r"F|<>|◇|⋄|♢", "F", _INIT),
    (r"G|\[\]|□|⬜|◻", "G", _INIT),
    (r"U", "U", _INIT),
    (r"R|V", "R", _INIT),
    (r"X|\(\)|○|◯", "X", _INIT),
    (r"W", "W", _INIT),
    (r"M", "M", _INIT),
    (r"=0", "=0", None),
    (r"=1", "=1", None),
    (r"[ \t\n\r]+", "ws", None),
    (r"\"(?:[^\\\"]|\\.)*\"", "quoted", _NOT_PROP),
    # not in Spot: the paper's lozenge and the constants as symbols (as in ltlreact)
    (r"◊", "F", _INIT),
    (r"⊤", "true", _INIT),
    (r"⊥", "false", _INIT),
)
_NAME_RULES = {
    _INIT: r"[a-zA-EH-WYZ_.][a-zA-Z0-9_.]*|[FGX][0-9][a-zA-Z0-9_.]*",
    _NOT_PROP: r"[a-zA-EH-LN-QSTYZ_.][a-zA-EH-WYZ0-9_.][a-zA-Z0-9_.]*"
               r"|[a-zA-EH-LN-QSTYZ_.][a-zA-EH-WYZ0-9_.]*",
}
_COMPILED = tuple((re.compile(rx), kind, nxt) for rx, kind, nxt in _SPOT_RULES)
_NAMES = {st: re.compile(rx) for st, rx in _NAME_RULES.items()}
_NAME_RANK = 22  # the name rule comes after the rules above it in Spot's lexer
_ESCAPE = re.compile(r"\\(.)", re.DOTALL)


def _tokens(text: str, source: str) -> list[tuple[str, str, int]]:
    """Return ``(kind, value, position)`` tokens of ``text`` as Spot's lexer cuts them."""
    out: list[tuple[str, str, int]] = []
    state = _INIT
    pos = 0
    while pos < len(text):
        best: tuple[int, int, str, int | None] | None = None  # (length, -rank, kind, state)
        for rank, (rx, kind, nxt) in enumerate(_COMPILED):
            m = rx.match(text, pos)
            if m and m.end() > pos and (best is None or m.end() - pos > best[0]):
                best = (m.end() - pos, -rank, kind, nxt)
        m = _NAMES[state].match(text, pos)
        if m and m.end() > pos and (best is None or m.end() - pos > best[0]
                                    or (m.end() - pos == best[0] and -_NAME_RANK > best[1])):
            best = (m.end() - pos, -_NAME_RANK, "name", _NOT_PROP)
        if best is None:
            what = "an unclosed string" if text[pos] == '"' else \
                f"unexpected character {text[pos]!r}"
            raise FormulaError(
                f"formula {source!r}: {what} at character {pos + 1}",
                hint="use Spot's syntax (G F X U W R M & | ! -> <->) or the paper's symbols")
        length, _, kind, nxt = best
        value = text[pos:pos + length]
        if kind == "psl":
            raise FormulaError(
                f"formula {source!r}: {value.strip()!r} at character {pos + 1} is a PSL/SERE "
                "operator, which the monitor does not read",
                hint="write the property in LTL (G F X U W R M & | ! -> <->)")
        if kind == "quoted":
            out.append(("ap", _ESCAPE.sub(r"\1", value[1:-1]), pos))
        elif kind == "name":
            out.append(("ap", value, pos))
        elif kind != "ws":
            out.append((kind, value, pos))
        if nxt is not None:
            state = nxt
        pos += length
    return out


#: How deep a formula may nest (operators in operators, parentheses in parentheses).
MAX_DEPTH = 200
#: How many characters a formula may have.
MAX_CHARS = 4096

# Binding strength of the binary operators (higher binds tighter) and whether
# they group to the right; ``&`` and ``|`` are n-ary at one parenthesis level.
_PREC = {"->": 1, "<->": 1, "|": 2, "xor": 3, "&": 4, "U": 5, "W": 5, "R": 5, "M": 5}
_RIGHT = frozenset(("->", "<->", "U", "W", "R", "M"))
_NODE = {"->": "implies", "<->": "equiv", "|": "or", "xor": "xor", "&": "and",
         "U": "U", "W": "W", "R": "R", "M": "M"}
_PREFIX_OPS = {"!": "not", "X": "X", "F": "F", "G": "G"}


class _Parser:
    """Operator-precedence parsing with explicit stacks: no recursion, depth bounded.

    Builds the same trees as the grammar in the module docstring (``&``/``|``
    n-ary within one parenthesis level, ``U W R M -> <->`` to the right,
    ``xor`` to the left, prefix operators tightest).
    """

    def __init__(self, text: str, max_depth: int) -> None:
        self.source = text
        self.toks = _tokens(text, text)
        self.max_depth = max_depth
        # operands: (formula, depth, n-ary op it may be extended by, or "")
        self.out: list[tuple[Formula, int, str]] = []
        # operators: ("(", token index), ("pre", op), ("bin", op)
        self.ops: list[tuple[str, Any]] = []
        self.open = 0  # parentheses open

    def fail(self, what: str, i: int) -> FormulaError:
        where = self.toks[i][2] + 1 if i < len(self.toks) else len(self.source) + 1
        return FormulaError(f"formula {self.source!r}: {what} at character {where}",
                            hint="check the parentheses and operators; names that start "
                                 "with F, G or X must be quoted")

    def push(self, f: Formula, depth: int, i: int, nary: str = "") -> None:
        if depth > self.max_depth:
            raise FormulaError(
                f"formula {_cut(self.source)!r} nests deeper than {self.max_depth} levels "
                f"(at character {self.toks[min(i, len(self.toks) - 1)][2] + 1})",
                hint="split the query into smaller ones, or remove redundant parentheses")
        self.out.append((f, depth, nary))

    def reduce(self, i: int) -> None:
        """Apply the operator on top of the stack to its operands."""
        kind, op = self.ops.pop()
        if kind == "pre":
            f, d, _ = self.out.pop()
            self.push(Formula(_PREFIX_OPS[op], (f,)), d + 1, i)
            return
        b, db, _ = self.out.pop()
        a, da, nary = self.out.pop()
        node = _NODE[op]
        if op in ("&", "|"):
            if nary == node:
                self.push(Formula(node, a.args + (b,)), max(da, db + 1), i, node)
            else:
                self.push(Formula(node, (a, b)), max(da, db) + 1, i, node)
        else:
            self.push(Formula(node, (a, b)), max(da, db) + 1, i)

    def parse(self) -> Formula:
        if not self.toks:
            raise self.fail("empty formula", 0)
        i, n = 0, len(self.toks)
        toks = self.toks
        while True:
            # an operand: prefix operators and parentheses, then an atom or a constant
            while True:
                k = toks[i][0] if i < n else None
                if k in _PREFIX_OPS:
                    self.ops.append(("pre", k))
                elif k == "(":
                    self.open += 1
                    if self.open > self.max_depth:
                        raise FormulaError(
                            f"formula {_cut(self.source)!r} nests parentheses deeper than "
                            f"{self.max_depth} (at character {toks[i][2] + 1})",
                            hint="remove redundant parentheses, or split the query")
                    self.ops.append(("(", i))
                else:
                    break
                i += 1
            if k == "ap":
                name = toks[i][1]
                i += 1
                if i < n and toks[i][0] in ("=0", "=1"):  # Wring's suffixes: p=0 is !p
                    i += 1
                    self.push(neg(ap(name)) if toks[i - 1][0] == "=0" else ap(name),
                              2 if toks[i - 1][0] == "=0" else 1, i)
                else:
                    self.push(ap(name), 1, i)
            elif k in ("true", "false"):
                self.push(TRUE if k == "true" else FALSE, 1, i)
                i += 1
            else:
                raise self.fail("expected a formula" if k is None else
                                f"unexpected {toks[i][1]!r}", i)
            # operators after the operand: closing parentheses, then a binary operator
            while True:
                while self.ops and self.ops[-1][0] == "pre":
                    self.reduce(i)
                k = toks[i][0] if i < n else None
                if k != ")":
                    break
                while self.ops and self.ops[-1][0] == "bin":
                    self.reduce(i)
                if not self.ops:
                    raise self.fail("unexpected ')'", i)
                self.ops.pop()  # the "("
                self.open -= 1
                f, d, _ = self.out.pop()
                self.out.append((f, d, ""))  # a parenthesised & is not extended
                i += 1
            if k in _PREC:
                prec = _PREC[k]
                while self.ops and self.ops[-1][0] == "bin" and (
                        _PREC[self.ops[-1][1]] > prec
                        or (_PREC[self.ops[-1][1]] == prec and k not in _RIGHT)):
                    self.reduce(i)
                self.ops.append(("bin", k))
                i += 1
                continue
            while self.ops and self.ops[-1][0] == "bin":
                self.reduce(i)
            if self.ops:  # an open parenthesis
                raise self.fail("expected ')'", i)
            if i != n:
                raise self.fail(f"unexpected {toks[i][1]!r}", i)
            return self.out[-1][0]


def _cut(text: str) -> str:
    return text if len(text) <= 60 else text[:57] + "..."


def parse(text: str, *, max_chars: int = MAX_CHARS, max_depth: int = MAX_DEPTH) -> Formula:
    """Return the formula written ``text``; raise :class:`FormulaError` if it does not parse.

    A text over ``max_chars`` characters, or nesting over ``max_depth``
    levels (operators or parentheses), is refused before anything recurses
    on it: every walk over a :class:`Formula` is recursive.

    >>> str(parse("GFa -> Fp1 W !b"))
    '(G F a -> (F p1 W !b))'
    >>> str(parse("FG(p1) & GF(a & b)"))
    '(F G p1 & G F(a & b))'
    >>> parse("a &")
    Traceback (most recent call last):
    ...
    monitors.errors.FormulaError: formula 'a &': expected a formula at character 4
      hint: check the parentheses and operators; names that start with F, G or X must be quoted
    """
    if not isinstance(text, str):
        raise FormulaError(f"formula {_cut(repr(text))} is not a string")
    if len(text) > max_chars:
        raise FormulaError(f"formula {_cut(text)!r} has {len(text)} characters, over the "
                           f"limit of {max_chars}", hint="split the query into smaller ones")
    return _Parser(text, max_depth).parse()


def eval_boolean(f: Formula, value: Mapping[str, bool]) -> bool:
    """Return the truth of the Boolean formula ``f`` under ``value``.

    >>> eval_boolean(parse("(b1 & b2) | !i"), {"b1": True, "b2": False, "i": True})
    False
    """
    op = f.op
    if op == "ap":
        return bool(value[f.name])
    if op == "true":
        return True
    if op == "false":
        return False
    if op == "not":
        return not eval_boolean(f.args[0], value)
    if op == "and":
        return all(eval_boolean(a, value) for a in f.args)
    if op == "or":
        return any(eval_boolean(a, value) for a in f.args)
    a, b = (eval_boolean(x, value) for x in f.args)
    if op == "implies":
        return (not a) or b
    if op == "equiv":
        return a == b
    if op == "xor":
        return a != b
    raise FormulaError(f"formula {f} is not Boolean")
