"""Check 3, the grouping lemma: groups with disjoint robots can be planned separately.

Paper: Singh & Saha, Sec. III-A1 (``creategroup``, ``Sigma_i``). The joint
label of proposition ``p`` is true when *some* robot owning ``p`` is on a
``p`` cell: ``p = OR_{r in owners(p)} at_r_p`` (per-robot atoms ``at_r_p``).
A group's planner only knows its own robots, so it plans for
``zeta[p := OR_{r in owners(p) & group} at_r_p]``.

**Side condition** (S): every proposition of a group's formulas is owned only
by robots of that group. Under (S) the local and the joint substitution
coincide, so a group's formula mentions only its own robots' atoms and the
union of independently planned runs satisfies the conjunction. The paper's
``Sigma_i`` (every robot that owns a proposition of ``phi_i``) makes (S) hold
by construction; it fails when a proposition is owned by robots of two groups
and used by only one of them, as a grouping by other means could produce.

Steps:

``schematic``
    with (S): ``zeta_A[local] & zeta_B[local] -> zeta_A[joint] & zeta_B[joint]``
    is valid for each formula shape of :data:`SHAPES` (Spot).
``side-condition``
    without (S) (``p`` also owned by group B's robot): the implication is
    *invalid* for the shapes that use ``p`` negatively (B's robot steps on a
    ``p`` cell; Spot must produce that counterexample) and still valid for
    the positive-only ones (LTL is monotone in positive atoms).
``examples``
    on the example specs, ``ltlreact.grouping.create_groups`` returns a
    partition of the queries into groups with pairwise disjoint robot sets,
    each query's ``Sigma`` (recomputed here) inside its group, and (S).
    Skips, with the reason, until ``ltlreact.grouping`` exists.

>>> check_grouping(quick=True).status
'pass'
>>> check_grouping(owners=SHARED_OWNERS, quick=True).status
'fail'
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable, Mapping
from typing import Any

from ltlreact.grouping import create_groups as ltlreact_groups
from ltlreact.spec import load_spec
from proofs import _examples, _spot
from proofs._result import FAIL, PASS, SKIP, CheckResult, Step, run_step

__all__ = ["GROUPS", "OWNERS", "SHARED_OWNERS", "SHAPES", "check_grouping"]

#: Two groups: A (robots a1, a2) and B (robot b1).
GROUPS: Mapping[str, frozenset[str]] = {"A": frozenset({"a1", "a2"}), "B": frozenset({"b1"})}
#: Owners of each proposition, satisfying the side condition: A uses p, q; B uses s.
OWNERS: Mapping[str, frozenset[str]] = {
    "p": frozenset({"a1", "a2"}), "q": frozenset({"a1"}), "s": frozenset({"b1"})}
#: The same with p also owned by B's robot: the side condition fails.
SHARED_OWNERS: Mapping[str, frozenset[str]] = {**OWNERS, "p": frozenset({"a1", "a2", "b1"})}

#: (zeta_A, zeta_B, whether the split stays sound when p is shared with B).
SHAPES: tuple[tuple[str, str, bool], ...] = (
    ("FG(F p & F q)", "FG(F s)", True),
    ("G F p & (q U p)", "G(s -> F !s)", True),
    ("FG((F p & F q) & G((p -> X(!p U q)) & (q -> X(!q U p))))", "FG(F s)", False),
    ("FG(F q & G !p)", "F G s", False),
)


def _substitute(zeta: str, owners: Mapping[str, frozenset[str]], robots: frozenset[str]) -> str:
    def repl(m: re.Match[str]) -> str:
        p = m.group(0)
        if p not in owners:
            return p
        who = sorted(owners[p] & robots)
        return "(" + " | ".join(f"at_{r}_{p}" for r in who) + ")" if who else "false"

    return re.sub(r"\b[a-z]\b", repl, zeta)


def _split_claim(a: str, b: str, owners: Mapping[str, frozenset[str]]) -> str:
    every = frozenset().union(*GROUPS.values())
    local = (f"({_substitute(a, owners, GROUPS['A'])}) & "
             f"({_substitute(b, owners, GROUPS['B'])})")
    joint = f"({_substitute(a, owners, every)}) & ({_substitute(b, owners, every)})"
    return f"({local}) -> ({joint})"


def _schematic(owners: Mapping[str, frozenset[str]],
               shapes: tuple[tuple[str, str, bool], ...]) -> tuple[str, str]:
    for a, b, _ in shapes:
        word = _spot.counterexample(_split_claim(a, b, owners))
        if word is not None:
            return FAIL, (f"zeta_A={a!r}, zeta_B={b!r}: the union of the group runs violates "
                          f"the conjunction on {word}")
    return PASS, f"{len(shapes)} shapes: independent group plans compose"


def _side_condition(shapes: tuple[tuple[str, str, bool], ...]) -> tuple[str, str]:
    seen = []
    for a, b, sound in shapes:
        word = _spot.counterexample(_split_claim(a, b, SHARED_OWNERS))
        if sound and word is not None:
            return FAIL, f"zeta_A={a!r} uses p positively, yet sharing p breaks it on {word}"
        if not sound and word is None:
            return FAIL, (f"zeta_A={a!r}: expected sharing p with group B to break the split, "
                          "but Spot finds no counterexample")
        if word is not None:
            seen.append(f"{a!r} broken by {word}")
    return PASS, "p shared with B: " + "; ".join(seen) + "; positive-only shapes still compose"


GroupFn = Callable[[Any], Any]


def _owners_of(spec: Any) -> dict[str, frozenset[str]]:
    return {name: frozenset(p.robots) for name, p in spec.propositions.items()}


def _examples_step(create_groups: GroupFn | None) -> tuple[str, str]:
    if create_groups is None:
        create_groups = ltlreact_groups
    paths = _examples.example_paths()
    if not paths:
        return SKIP, "no example specs in this checkout"
    notes = []
    for path in paths:
        spec = load_spec(path)
        owners = _owners_of(spec)
        groups = tuple(create_groups(spec))
        where = path.parent.name
        names = [q for g in groups for q in g.queries]
        if sorted(names) != sorted(q.name for q in spec.queries) or len(set(names)) != len(names):
            return FAIL, f"{where}: the groups {[g.queries for g in groups]} do not partition " \
                         "the queries"
        for i, g in enumerate(groups):
            for h in groups[i + 1:]:
                shared = set(g.robots) & set(h.robots)
                if shared:
                    return FAIL, (f"{where}: groups {g.queries} and {h.queries} share robots "
                                  f"{sorted(shared)}")
            for qname in g.queries:
                q = spec.query(qname)
                for p in sorted(_spot_atoms(q.phi)):
                    outside = owners.get(p, frozenset()) - set(g.robots)
                    if outside:
                        return FAIL, (f"{where}: side condition fails: {p} (in {qname}, group "
                                      f"{g.queries}) is also owned by {sorted(outside)}, robots "
                                      "of another group")
        notes.append(f"{where}: {len(groups)} groups")
    return PASS, "partition, disjoint robots and the side condition hold (" + \
        ", ".join(notes) + ")"


def _spot_atoms(text: str) -> set[str]:
    spot = _spot.spot
    return {str(a.ap_name()) for a in spot.atomic_prop_collect(_spot.formula(text))}


def check_grouping(*, owners: Mapping[str, frozenset[str]] = OWNERS,
                   create_groups: GroupFn | None = None, quick: bool = False) -> CheckResult:
    """Check the grouping lemma; ``owners``/``create_groups`` are what mutation tests change."""
    start = time.perf_counter()
    shapes = SHAPES[::2] if quick else SHAPES
    steps: list[Step] = [
        run_step("schematic", lambda: _schematic(owners, shapes)),
        run_step("side-condition", lambda: _side_condition(shapes)),
        run_step("examples", lambda: _examples_step(create_groups)),
    ]
    return CheckResult.of("grouping", "groups with disjoint robots plan separately",
                          steps, time.perf_counter() - start)
