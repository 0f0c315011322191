"""Bounds on a formula's text, checked before the text reaches Spot.

Spot parses deep formulas, but everything that walks its syntax tree in
Python (printing, the fragment match, the planner's keys) recurses once per
level, and Spot's bounded operators (``X[n]``, ``F[n..m]``, ``G[n..m]``,
``[*n..m]``) multiply a formula's size: ``G[0..254] F[0..254] G[0..254] a``
is 30 characters whose tree Spot cannot print in minutes. So the reader
measures the text first, in one linear pass without recursion:

- :func:`nesting` returns the depth of parentheses and an upper bound on the
  depth of the syntax tree Spot will build (prefix operators ``! X F G`` and
  chains of binary operators ``U W R M -> <-> xor`` add a level each,
  ``&``/``|`` one level per parenthesis);
- :func:`problem` returns what is wrong with a text over ``max_depth``, or
  with a bounded operator, or None.

>>> nesting("G(b -> F((F p1 & F p2) W !b))")
(3, 7)
>>> nesting("F p1 & F p2 & F p3 & F p4")
(0, 3)
>>> nesting("a U b U c U d")
(0, 4)
>>> nesting("(" * 300 + "p" + ")" * 300)[0]
300
>>> problem("X[3] p", 200)[0]
"the bounded operator '[3]' is not supported"
>>> problem("GF p", 200) is None
True
"""

from __future__ import annotations

import re

__all__ = ["nesting", "problem"]

#: Prefix operators of Spot's syntax and the paper's symbols (one level each).
_UNARY = frozenset("!~¬○◯◇⋄♢◊□⬜◻")
#: Binary operators that are not n-ary (one level each in a chain).
_BINARY = frozenset("^⊕→⟶⇒⟹↔⇔")
_ARROW = frozenset("-<>=")
_NARY = frozenset("&|*+∧∨∩∪")
_WORD = re.compile(r"[A-Za-z0-9_.]+")
_BOUNDED = re.compile(r"\[[^\]\[]*[0-9][^\]\[]*\]?")
_QUOTED = re.compile(r'"(?:[^\\"]|\\.)*"?', re.DOTALL)


class _Level:
    """One parenthesis level: binary operators, n-ary kinds, the deepest operand so far."""

    __slots__ = ("binary", "nary", "best", "run")

    def __init__(self, run: int = 0) -> None:
        self.binary = 0
        self.nary: set[str] = set()
        self.best = 0
        self.run = 0  # prefix operators before the operand being read

    def depth(self) -> int:
        return self.binary + len(self.nary) + self.best

    def operand(self, depth: int) -> None:
        self.best = max(self.best, self.run + depth)
        self.run = 0


def nesting(text: str) -> tuple[int, int]:
    """Return ``(parentheses depth, bound on the syntax tree's depth)`` of ``text``.

    Linear in the text; no recursion. The bound is never below the depth of
    the tree Spot builds for a text it accepts (PSL's bounded operators
    aside, which :func:`problem` refuses).
    """
    stack = [_Level()]
    parens = 0
    after_operand = False
    i = 0
    n = len(text)
    while i < n:
        ch = text[i]
        top = stack[-1]
        if ch == '"':
            m = _QUOTED.match(text, i)
            i = m.end() if m else n
            top.operand(1)
            after_operand = True
            continue
        if text.startswith("()", i) or text.startswith("[]", i) or text.startswith("<>", i):
            top.run += 1  # X, G, F
            i += 2
            after_operand = False
            continue
        if ch in "({":
            stack.append(_Level())
            parens = max(parens, len(stack) - 1)
            after_operand = False
        elif ch in ")}":
            if len(stack) > 1:
                child = stack.pop()
                stack[-1].operand(max(1, child.depth()))
            after_operand = True
        elif ch in _UNARY:
            top.run += 1
            after_operand = False
        elif ch in _BINARY:
            top.binary += 1
            after_operand = False
        elif ch in _ARROW:
            j = i
            while j < n and text[j] in _ARROW:
                j += 1
            top.binary += 1
            i = j
            after_operand = False
            continue
        elif ch in _NARY or ch in "/\\":
            top.nary.add("&" if ch in "&*∧∩/" else "|")
            after_operand = False
        elif ch.isalnum() or ch in "_.":
            m = _WORD.match(text, i)
            word = m.group(0) if m else ch
            i += len(word)
            if word == "xor" or (after_operand and word[0] in "UWRMV"):
                top.binary += 1
                word = word[1:] if word != "xor" else ""
                after_operand = False
            k = 0
            while k < len(word) and word[k] in "FGX":
                k += 1
            top.run += k
            if k < len(word):
                top.operand(1)
                after_operand = True
            continue
        i += 1
    while len(stack) > 1:  # unclosed: Spot reports the syntax error
        child = stack.pop()
        stack[-1].operand(max(1, child.depth()))
    top = stack[0]
    top.operand(0)
    return parens, top.depth()


def problem(text: str, max_depth: int) -> tuple[str, str] | None:
    """Return ``(message, hint)`` if ``text`` is past a bound, else None."""
    bare = _QUOTED.sub('""', text)
    m = _BOUNDED.search(bare)
    if m is not None:
        return (f"the bounded operator {m.group(0)!r} is not supported",
                "write X X p for X[2] p; bounded operators (X[n], F[n..m], G[n..m], [*n]) "
                "multiply a formula's size")
    parens, depth = nesting(text)
    if parens > max_depth:
        return (f"the formula nests parentheses {parens} deep, over the limit of {max_depth}",
                "remove redundant parentheses, or split the query")
    if depth > max_depth:
        return (f"the formula nests operators about {depth} deep, over the limit of "
                f"{max_depth}", "split the query into smaller ones")
    return None
