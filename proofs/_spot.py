"""Spot, used directly by the proofs (not through ltlreact's adapter).

The checks are meant to justify what ltlreact's adapter and planner rely on,
so they do not go through that adapter: a bug in its parsing normalisation
cannot hide a failed lemma. This module is the one place of ``proofs`` that
imports Spot.

>>> equivalent("G(a -> F(b W !a))", "FG a -> FG b")
True
>>> counterexample("G(a -> F b)") is not None
True
"""

from __future__ import annotations

from typing import Any

from ltlreact.errors import SpotMissing

__all__ = ["formula", "equivalent", "valid", "counterexample", "is_liveness",
           "satisfies_lasso", "version"]

try:  # pragma: no cover - depends on the environment
    import spot  # isort: skip

    _ERROR: Exception | None = None
except Exception as exc:  # noqa: BLE001 - any import failure means "missing"
    spot = None
    _ERROR = exc


def _require() -> None:
    if spot is None:
        raise SpotMissing(f"the proofs need Spot's Python bindings ({_ERROR})")


def version() -> str:
    """Return Spot's version."""
    _require()
    return str(spot.version())


def formula(text: str) -> Any:
    """Return ``text`` parsed by Spot (raises on a syntax error)."""
    _require()
    pf = spot.parse_infix_psl(text)
    if pf.errors:
        raise ValueError(f"formula {text!r} does not parse: {pf.errors[0][1]}")
    return pf.f


def equivalent(a: str, b: str) -> bool:
    """Return whether ``a`` and ``b`` are equivalent LTL formulas."""
    return bool(spot.are_equivalent(formula(a), formula(b)))


def counterexample(text: str) -> str | None:
    """Return a lasso word violating ``text``, or None when ``text`` is valid."""
    neg = spot.translate(spot.formula.Not(formula(text)))
    word = neg.accepting_word()
    if word is None:
        return None
    word.simplify()
    return str(word)


def valid(text: str) -> bool:
    """Return whether every infinite word satisfies ``text``."""
    return counterexample(text) is None


def is_liveness(text: str) -> bool:
    """Return whether every finite word extends to a model of ``text``."""
    return bool(spot.is_liveness(formula(text)))


def satisfies_lasso(text: str, word: str) -> bool:
    """Return whether the lasso ``word`` (e.g. ``a; cycle{!a}``) satisfies ``text``."""
    neg = spot.translate(spot.formula.Not(formula(text)))
    w = spot.parse_word(word, neg.get_dict())
    return not bool(neg.intersects(w.as_automaton()))
