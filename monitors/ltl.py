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


class _Parser:
    def __init__(self, text: str) -> None:
        self.source = text
        self.toks = _tokens(text, text)
        self.i = 0

    def peek(self) -> str | None:
        return self.toks[self.i][0] if self.i < len(self.toks) else None

    def fail(self, what: str) -> FormulaError:
        where = self.toks[self.i][2] + 1 if self.i < len(self.toks) else len(self.source) + 1
        return FormulaError(f"formula {self.source!r}: {what} at character {where}",
                            hint="check the parentheses and operators; names that start "
                                 "with F, G or X must be quoted")

    def take(self, kind: str) -> None:
        if self.peek() != kind:
            raise self.fail(f"expected {kind!r}")
        self.i += 1

    def parse(self) -> Formula:
        if not self.toks:
            raise self.fail("empty formula")
        f = self.implication()
        if self.i != len(self.toks):
            raise self.fail(f"unexpected {self.toks[self.i][1]!r}")
        return f

    def implication(self) -> Formula:
        left = self.disjunction()
        k = self.peek()
        if k in ("->", "<->"):
            self.i += 1
            right = self.implication()
            return Formula("implies" if k == "->" else "equiv", (left, right))
        return left

    def disjunction(self) -> Formula:
        parts = [self.xor()]
        while self.peek() == "|":
            self.i += 1
            parts.append(self.xor())
        return disj(*parts)

    def xor(self) -> Formula:
        left = self.conjunction()
        while self.peek() == "xor":
            self.i += 1
            left = Formula("xor", (left, self.conjunction()))
        return left

    def conjunction(self) -> Formula:
        parts = [self.binary_temporal()]
        while self.peek() == "&":
            self.i += 1
            parts.append(self.binary_temporal())
        return conj(*parts)

    def binary_temporal(self) -> Formula:
        left = self.unary()
        k = self.peek()
        if k in ("U", "W", "R", "M"):
            self.i += 1
            return Formula(k, (left, self.binary_temporal()))
        return left

    def unary(self) -> Formula:
        k = self.peek()
        if k == "!":
            self.i += 1
            return neg(self.unary())
        if k in ("X", "F", "G"):
            self.i += 1
            return Formula(k, (self.unary(),))
        if k == "(":
            self.i += 1
            f = self.implication()
            self.take(")")
            return f
        if k == "ap":
            name = self.toks[self.i][1]
            self.i += 1
            if self.peek() in ("=0", "=1"):  # Wring's suffixes: p=0 is !p, p=1 is p
                self.i += 1
                return neg(ap(name)) if self.toks[self.i - 1][0] == "=0" else ap(name)
            return ap(name)
        if k in ("true", "false"):
            self.i += 1
            return TRUE if k == "true" else FALSE
        raise self.fail("expected a formula" if k is None else
                        f"unexpected {self.toks[self.i][1]!r}")


def parse(text: str) -> Formula:
    """Return the formula written ``text``; raise :class:`FormulaError` if it does not parse.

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
        raise FormulaError(f"formula {text!r} is not a string")
    return _Parser(text).parse()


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
