"""Differential tests: the monitor's LTL parser reads every string as Spot 2.13 does.

Spot's reference is ``spot.parse_infix_psl`` (its infix parser, the one
ltlreact's adapter uses; ``spot.formula`` falls back to the LBT prefix syntax
when that fails, e.g. it reads ``FG`` alone as an atom, which the monitor does
not). Formulas are printed in several styles: compact (``GFa``), spaced, fully
parenthesised and with the paper's symbols; and random token soups probe the
lexer's corner cases (``FG(p1)``, ``FG1``, ``p Ua``, ``Falsex``...).
"""

from __future__ import annotations

import re

import pytest
import spot
from hypothesis import example, given
from hypothesis import strategies as st

from monitors.errors import FormulaError
from monitors.ltl import Formula, ap, parse, to_spot

# names a bare identifier can hold, and names that must be quoted
NAMES = ("a", "b", "p1", "sd1", "e", "x_1", "true_x", "aF", "U1", "F1", "g.x")
QUOTED = ("Fire", "GF", "X", "xor", "True", "a b", 'q"t')

UNARY_OPS = ("not", "X", "F", "G")
BINARY_OPS = ("and", "or", "implies", "equiv", "xor", "U", "W", "R", "M")

formulas = st.recursive(
    st.sampled_from([ap(x) for x in NAMES + QUOTED] + [Formula("true"), Formula("false")]),
    lambda sub: st.one_of(
        st.tuples(st.sampled_from(UNARY_OPS), sub).map(lambda t: Formula(t[0], (t[1],))),
        st.tuples(st.sampled_from(BINARY_OPS), sub, sub).map(
            lambda t: Formula(t[0], (t[1], t[2])))),
    max_leaves=8)

_BARE = re.compile(r"[a-zA-EH-WYZ_.][a-zA-Z0-9_.]*|[FGX][0-9][a-zA-Z0-9_.]*\Z")
_KEYWORD = re.compile(r"(?i:true|false)|xor|[URVWM]\Z")


def name(n: str) -> str:
    if _BARE.fullmatch(n) and not _KEYWORD.fullmatch(n):
        return n
    return '"' + n.replace("\\", "\\\\").replace('"', '\\"') + '"'


STYLES = {
    # style: (prefix ops, infix ops, constants, glue prefix ops to their operand)
    "compact": ({"not": "!", "X": "X", "F": "F", "G": "G"},
                {"and": "&", "or": "|", "implies": "->", "equiv": "<->", "xor": "xor"},
                ("true", "false"), True),
    "spaced": ({"not": "! ", "X": "X ", "F": "F ", "G": "G "},
               {"and": "&&", "or": "||", "implies": "=>", "equiv": "<=>", "xor": "^"},
               ("1", "0"), False),
    "paper": ({"not": "¬", "X": "○", "F": "◇", "G": "□"},
              {"and": "∧", "or": "∨", "implies": "⇒", "equiv": "⇔", "xor": "xor"},
              ("true", "false"), True),
}


def show(f: Formula, style: str, parens: bool) -> str:
    """Print ``f`` in ``style``; ``parens`` puts every operand in parentheses."""
    pre, inf, consts, glue = STYLES[style]
    if f.op == "ap":
        return name(f.name)
    if f.op in ("true", "false"):
        return consts[0] if f.op == "true" else consts[1]
    if f.op in UNARY_OPS:
        inner = show(f.args[0], style, parens)
        if parens or f.args[0].op not in UNARY_OPS + ("ap", "true", "false"):
            inner = f"({inner})"
        sep = "" if glue else " "
        if f.op != "not" and glue and inner[0] in "01":
            sep = " "  # F1 and G0 are names in Spot
        return pre[f.op].strip() + sep + inner
    op = inf.get(f.op, f.op)
    return "(" + f" {op} ".join(show(a, style, parens) for a in f.args) + ")"


def spot_reads(text: str) -> spot.formula | None:
    """Return Spot's reading of ``text``, or None when Spot reports an error."""
    pf = spot.parse_infix_psl(text)
    return None if pf.errors else pf.f


def ours(text: str) -> spot.formula | None:
    try:
        return spot.formula(to_spot(parse(text)))
    except FormulaError:
        return None


@given(formulas, st.sampled_from(sorted(STYLES)), st.booleans())
def test_every_printing_style_parses_to_the_tree_as_spot_reads_it(
        f: Formula, style: str, parens: bool) -> None:
    text = show(f, style, parens)
    tree = spot.formula(to_spot(f))
    assert spot_reads(text) == tree, text
    assert ours(text) == tree, text


TOKENS = ("F", "G", "X", "U", "W", "R", "M", "V", "!", "~", "&", "&&", "|", "->", "<->", "xor",
          "^", "(", ")", "()", "a", "b", "p1", "1", "0", "true", "False", "e", "x_1", "Ua",
          "aU", "=0", "=1", "*", "+", "□", "◇", "○", "∧", "∨", "¬", "⇒", '"Fa"', "FG", "GF",
          "Fp1", "G1", "XX", "GFX", "Falsex", "FGtrue", "xorb", "bF", "V1", "/\\", "\\/")


@given(st.lists(st.tuples(st.sampled_from(TOKENS), st.sampled_from(["", " "])),
                min_size=1, max_size=9))
@example([("FG", ""), ("(", ""), ("p1", ""), (")", "")])
@example([("GF", ""), ("(", ""), ("a", " "), ("&", " "), ("b", ""), (")", "")])
@example([("p1", " "), ("Ua", "")])
@example([("FG", ""), ("1", "")])
def test_token_soup_is_read_as_spot_reads_it(parts: list[tuple[str, str]]) -> None:
    text = "".join(t + sep for t, sep in parts)
    assert ours(text) == spot_reads(text), text


@pytest.mark.parametrize(("text", "tree"), [
    ("FG(p1)", "F G p1"), ("GF(a & b)", "G F (a & b)"), ("Fp1", "F p1"), ("FGx", "F G x"),
    ("XX(a)", "X X a"), ("GFX(a)", "G F X a"), ("GFXa", "G F X a"), ("FG1", 'F "G1"'),
    ("F1", '"F1"'), ("FUa", 'F "Ua"'), ("p Ua", "p U a"), ("G(a)U(b)", "(G a) U b"),
    ("Ftrue_x", 'F "true_x"'), ("a=0 U b", "!a U b"), ("()a", "X a"), ("X[]a", "X G a"),
])
def test_glued_operators(text: str, tree: str) -> None:
    assert spot.formula(to_spot(parse(text))) == spot.formula(tree)


@pytest.mark.parametrize("text", ["FG", "XXX", "FW", "Falsex", "a xorb", "(a)bF", "1U0"])
def test_strings_spots_infix_parser_rejects_are_rejected(text: str) -> None:
    assert spot_reads(text) is None
    with pytest.raises(FormulaError, match="formula"):
        parse(text)


@pytest.mark.parametrize("text", ["{a}", "a ; b", "X[2] a", "a[*]", "Ⓧa", "a |-> b"])
def test_psl_is_rejected_with_a_hint(text: str) -> None:
    with pytest.raises(FormulaError, match="PSL/SERE"):
        parse(text)
