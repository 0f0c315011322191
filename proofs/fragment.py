"""Check 1, the fragment lemma: ``G(psi -> F(phi W !psi))`` is ``FG psi -> FG phi``.

Paper: Singh & Saha, Eq. (II.2) and the proof of Theorem III.3. The check
is schematic: ``psi`` and ``phi`` are fresh atoms ``e`` and ``r``. LTL
validity is closed under uniform substitution of formulas for atoms, so a
valid schema stays valid for every Boolean ``psi`` and every LTL ``phi``
(docs/theory.md, "Check 1"). Steps:

``equivalence``
    the query template and the claim template are equivalent (Spot).
``instances``
    the same on the paper's own queries (Table I and the warehouse), a sanity
    check of the substitution argument on non-atomic ``psi`` and ``phi``.
``prefix-independence``
    ``Q <-> X Q`` is valid: the truth of a query does not depend on any finite
    prefix. This is what "pure liveness" and "response time is outside its
    semantics" mean here, and it survives substitution (a validity).
``liveness``
    Spot's liveness test on the schema: no finite prefix violates it.
``response-time``
    for every delay ``k``, the word ``(e & !r)^k (e & r)^omega`` satisfies the
    query: no bound on the response time is part of the formula.

>>> check_fragment(quick=True).status
'pass'
>>> check_fragment(query="G({psi} -> F({phi}))", quick=True).status
'fail'
"""

from __future__ import annotations

import time

from proofs import _spot
from proofs._result import FAIL, PASS, CheckResult, Step, run_step

__all__ = ["QUERY", "CLAIM", "INSTANCES", "check_fragment"]

#: The fragment's query, with ``{psi}`` and ``{phi}`` to fill in.
QUERY = "G(({psi}) -> F(({phi}) W !({psi})))"
#: What the query is claimed to be equivalent to.
CLAIM = "FG({psi}) -> FG({phi})"

#: (psi, phi) of the paper's queries: Table I and the warehouse case study.
INSTANCES: tuple[tuple[str, str], ...] = (
    ("(b1 & b2) | ((b1 | b2) & !intrusion)", "F p1 & F p2 & F p3 & F p4"),
    ("b3", "F p5 & F p6 & F p7"),
    ("(b1 | b2) & intrusion", "F follow"),
    ("!b1", "F p8"),
    ("i2", "(F p2 & F sd2) & G((p2 -> X(!p2 U sd2)) & (sd2 -> X(!sd2 U p2)))"),
    ("s1 & !i2", "(F sp1 & F d) & G(sp1 -> (!sp1 U d))"),
    ("a | !c", "G(p -> X q) & (q U (r W p))"),
)

_ATOMS = {"psi": "e", "phi": "r"}


def _equivalence(query: str, claim: str) -> tuple[str, str]:
    q, c = query.format(**_ATOMS), claim.format(**_ATOMS)
    if _spot.equivalent(q, c):
        return PASS, f"{q}  ==  {c}"
    word = _spot.counterexample(f"({q}) <-> ({c})")
    return FAIL, f"{q} and {c} differ on the word {word}"


def _instances(query: str, claim: str, instances: tuple[tuple[str, str], ...]) -> tuple[str, str]:
    for psi, phi in instances:
        q, c = query.format(psi=psi, phi=phi), claim.format(psi=psi, phi=phi)
        if not _spot.equivalent(q, c):
            word = _spot.counterexample(f"({q}) <-> ({c})")
            return FAIL, f"psi={psi!r}, phi={phi!r}: the two differ on {word}"
    return PASS, f"{len(instances)} instances equivalent"


def _prefix_independence(query: str) -> tuple[str, str]:
    q = query.format(**_ATOMS)
    word = _spot.counterexample(f"({q}) <-> X({q})")
    if word is None:
        return PASS, f"({q}) <-> X({q}) is valid"
    return FAIL, f"({q}) <-> X({q}) fails on {word}: a finite prefix decides the query"


def _liveness(query: str) -> tuple[str, str]:
    q = query.format(**_ATOMS)
    if _spot.is_liveness(q):
        return PASS, f"{q} is a liveness property"
    return FAIL, f"{q} is not a liveness property: some finite prefix violates it"


def _response_time(query: str, max_delay: int) -> tuple[str, str]:
    q = query.format(**_ATOMS)
    for k in range(max_delay + 1):
        word = "; ".join(["e & !r"] * k + ["cycle{e & r}"])
        if not _spot.satisfies_lasso(q, word):
            return FAIL, f"the response after {k} steps ({word}) violates {q}"
    return PASS, f"responses after 0..{max_delay} steps all satisfy {q}"


def check_fragment(*, query: str = QUERY, claim: str = CLAIM, quick: bool = False) -> CheckResult:
    """Check the fragment lemma; ``query``/``claim`` are templates (mutation tests change them)."""
    start = time.perf_counter()
    instances = INSTANCES[:3] if quick else INSTANCES
    steps: list[Step] = [
        run_step("equivalence", lambda: _equivalence(query, claim)),
        run_step("instances", lambda: _instances(query, claim, instances)),
        run_step("prefix-independence", lambda: _prefix_independence(query)),
        run_step("liveness", lambda: _liveness(query)),
        run_step("response-time", lambda: _response_time(query, 3 if quick else 12)),
    ]
    return CheckResult.of("fragment", "G(psi -> F(phi W !psi)) == FG psi -> FG phi",
                          steps, time.perf_counter() - start)
