"""Check 2, the reduction lemma: ``Phi_redc`` is what ``Phi`` asks once the environment settles.

Paper: Singh & Saha, Sec. III-A2 (``Phi_p^redc``) and Theorem III.3. With
queries ``Q_k = G(e_k -> F(r_k W !e_k))`` on fresh atoms (``e_k`` for
``psi_k``, ``r_k`` for ``phi_k``), a valuation ``v`` of the ``e_k`` and
``E_v`` the conjunction of the literals of ``v``, the check proves with Spot,
for ``n = 1..3`` queries and every ``v``, that

    FG E_v  ->  ( (Q_1 & ... & Q_n)  <->  AND_{k : v_k} FG r_k )

is valid ("sufficient": the reduced formula implies ``Phi`` once the
environment is constant; "necessary": nothing weaker would do). Validity is
closed under substitution, so the schema covers every Boolean ``psi_k`` and
LTL ``phi_k``; correlated ``psi`` (sharing sensors) only remove valuations.
Steps:

``schematic``
    the equivalence above, for every ``n`` and ``v``.
``paper-box``
    Algorithm 1, line 38 plans for ``G phi`` (the text says ``FG phi``):
    ``F(G E_v & AND_{k : v_k} G r_k) -> Phi`` is valid too, i.e. planning ``G
    phi`` from the re-planning instant on is sound.
``manager``
    on the example specs: for every group and sensor valuation (all of them,
    or a seeded sample), what the manager plans for,
    ``ltlreact.problem.reduced_spec(group.queries, query_status(group,
    values))`` (the only builder of ``Phi_redc``), is equivalent (Spot) to
    the conjunction of ``FG(phi_k)`` over the group's queries whose ``psi_k``
    holds, evaluated here independently.
``instance``
    the lemma itself on the real formulas of the example specs, one query at
    a time, for every valuation (or a seeded sample) of the sensors its
    ``psi`` reads: ``FG E_v -> (Q <-> FG phi)`` when ``psi`` holds at ``v``,
    ``FG E_v -> Q`` otherwise (the per-group statement is their conjunction).

>>> check_reduction(quick=True).status
'pass'
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Sequence
from typing import Any

from ltlreact.problem import problem_from_spec, query_status, reduced_spec
from ltlreact.spec import load_spec
from proofs import _examples, _spot
from proofs._result import FAIL, PASS, SKIP, CheckResult, Step, run_step
from proofs.fragment import QUERY

__all__ = ["Selection", "ReducedSpec", "paper_selection", "check_reduction"]

#: Which queries enter ``Phi_redc`` at valuation ``v`` (tuple of psi values): query ``k`` or not.
Selection = Callable[[Sequence[bool], int], bool]
#: The signature of ``ltlreact.problem.reduced_spec(queries, status)``.
ReducedSpec = Callable[[Sequence[Any], Sequence[bool]], str]


def paper_selection(v: Sequence[bool], k: int) -> bool:
    """Return whether query ``k`` enters ``Phi_redc`` at ``v``: exactly when ``psi_k`` holds."""
    return bool(v[k])


def _literal(atom: str, value: bool) -> str:
    return atom if value else f"!{atom}"


def _conj(parts: Sequence[str]) -> str:
    return " & ".join(f"({p})" for p in parts) if parts else "true"


def _schematic(n_max: int, select: Selection, reduced: str) -> tuple[str, str]:
    checked = 0
    for n in range(1, n_max + 1):
        phi = _conj([QUERY.format(psi=f"e{k}", phi=f"r{k}") for k in range(n)])
        for v in itertools.product((False, True), repeat=n):
            env = _conj([_literal(f"e{k}", v[k]) for k in range(n)])
            red = _conj([reduced.format(phi=f"r{k}") for k in range(n) if select(v, k)])
            for name, claim in (("sufficient", f"(FG({env}) & {red}) -> ({phi})"),
                                ("necessary", f"(FG({env}) & ({phi})) -> {red}")):
                word = _spot.counterexample(claim)
                if word is not None:
                    return FAIL, (f"n={n}, v={''.join('1' if b else '0' for b in v)}: "
                                  f"{name} fails on the word {word}")
                checked += 1
    return PASS, f"{checked} valid implications (n = 1..{n_max}, every valuation)"


def _paper_box(n_max: int) -> tuple[str, str]:
    for n in range(1, n_max + 1):
        phi = _conj([QUERY.format(psi=f"e{k}", phi=f"r{k}") for k in range(n)])
        for v in itertools.product((False, True), repeat=n):
            env = _conj([_literal(f"e{k}", v[k]) for k in range(n)])
            red = _conj([f"G(r{k})" for k in range(n) if v[k]])
            word = _spot.counterexample(f"F(G({env}) & {red}) -> ({phi})")
            if word is not None:
                return FAIL, f"n={n}: planning G phi from the re-plan instant fails on {word}"
    return PASS, f"F(G E_v & AND G r_k) -> Phi valid for n = 1..{n_max}"


def _load_examples() -> list[tuple[str, Any, Any]] | str:
    paths = _examples.example_paths()
    if not paths:
        return "no example specs in this checkout"
    return [(p.parent.name, spec, problem_from_spec(spec).groups)
            for p in paths for spec in [load_spec(p)]]


def _expected(group: Any, values: dict[str, bool]) -> str:
    true = {k for k, b in values.items() if b}
    active = [q.phi for q in group.queries if _examples.holds(q.psi, true)]
    return _conj([f"FG({phi})" for phi in active])


def _manager(limit: int, seed: int, impl: ReducedSpec | None) -> tuple[str, str]:
    reduced: ReducedSpec = reduced_spec if impl is None else impl
    loaded = _load_examples()
    if isinstance(loaded, str):
        return SKIP, loaded
    compared = 0
    for name, spec, groups in loaded:
        sensors = sorted(spec.sensors)
        for values in _examples.valuations(sensors, limit, seed):
            for g in groups:
                got = reduced(g.queries, query_status(g, values))
                want = _expected(g, values)
                if not _spot.equivalent(got, want):
                    return FAIL, (f"{name}, group {g.name} {[q.name for q in g.queries]}, "
                                  f"sensors {values}: the manager plans {got!r}, the lemma "
                                  f"asks {want!r}")
                compared += 1
    return PASS, f"{compared} (spec, group, valuation) triples agree"


def _instance(per_spec: int, seed: int) -> tuple[str, str]:
    loaded = _load_examples()
    if isinstance(loaded, str):
        return SKIP, loaded
    checked = 0
    for name, spec, _groups in loaded:
        for q in spec.queries:
            sensors = sorted(_spot_atoms(q.psi))
            query = QUERY.format(psi=q.psi, phi=q.phi)
            for values in _examples.valuations(sensors, per_spec, seed):
                env = _conj([_literal(s, values[s]) for s in sensors])
                true = {s for s, b in values.items() if b}
                red = f"FG({q.phi})" if _examples.holds(q.psi, true) else "true"
                word = _spot.counterexample(f"FG({env}) -> (({query}) <-> ({red}))")
                if word is not None:
                    return FAIL, (f"{name}, {q.name}, sensors {values}: the query and its "
                                  f"reduced form {red} differ on {word}")
                checked += 1
    return PASS, (f"{checked} (query, valuation of its psi's sensors) instances valid; "
                  "a group's reduced spec is the conjunction of these")


def _spot_atoms(text: str) -> set[str]:
    spot = _spot.spot
    return {str(a.ap_name()) for a in spot.atomic_prop_collect(_spot.formula(text))}


def check_reduction(*, select: Selection = paper_selection, reduced: str = "FG({phi})",
                    reduced_spec: ReducedSpec | None = None, quick: bool = False,
                    seed: int = 0) -> CheckResult:
    """Check the reduction lemma.

    ``select`` and ``reduced`` state the schematic claim, ``reduced_spec``
    replaces the manager's function; mutation tests change them. ``seed``
    draws the sample of sensor valuations where there are too many.
    """
    start = time.perf_counter()
    steps: list[Step] = [
        run_step("schematic", lambda: _schematic(2 if quick else 3, select, reduced)),
        run_step("paper-box", lambda: _paper_box(2 if quick else 3)),
        run_step("manager", lambda: _manager(8 if quick else 1024, seed, reduced_spec)),
        run_step("instance", lambda: _instance(2 if quick else 64, seed)),
    ]
    return CheckResult.of("reduction", "FG env = v and the reduced spec imply Phi, and only it",
                          steps, time.perf_counter() - start)
