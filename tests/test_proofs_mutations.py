"""Mutate each check's claim and assert the check then FAILS: no check passes vacuously."""

from __future__ import annotations

import pytest

from ltlreact.grouping import Group, create_groups
from ltlreact.problem import reduced_spec
from proofs import check_fragment, check_grouping, check_protocol, check_reduction
from proofs.grouping import SHARED_OWNERS


def _failed(r: object, step: str) -> None:
    assert r.status == "fail", f"the mutated check passed: {r}"  # type: ignore[attr-defined]
    assert step in {s.name for s in r.failures()}  # type: ignore[attr-defined]


# -- check 1 -------------------------------------------------------------------

@pytest.mark.parametrize("query", [
    "G(({psi}) -> F({phi}))",                 # the W !psi dropped
    "G(({psi}) -> F(({phi}) U !({psi})))",    # W weakened to U
    "G(({psi}) -> G F({phi}))",
])
def test_fragment_without_weak_until_fails(query: str) -> None:
    _failed(check_fragment(query=query, quick=True), "equivalence")


def test_fragment_with_a_wrong_claim_fails() -> None:
    _failed(check_fragment(claim="GF({psi}) -> GF({phi})", quick=True), "equivalence")


def test_fragment_prefix_dependent_query_fails() -> None:
    r = check_fragment(query="({psi}) -> F(({phi}) W !({psi}))", quick=True)
    _failed(r, "prefix-independence")


# -- check 2 -------------------------------------------------------------------

def test_reduction_with_inactive_queries_fails() -> None:
    _failed(check_reduction(select=lambda v, k: True, quick=True), "schematic")


def test_reduction_with_the_selection_swapped_fails() -> None:
    _failed(check_reduction(select=lambda v, k: not v[k], quick=True), "schematic")


def test_reduction_with_a_weaker_reduced_formula_fails() -> None:
    _failed(check_reduction(reduced="GF({phi})", quick=True), "schematic")


def test_reduction_catches_a_manager_that_drops_a_query() -> None:
    def drops_last(queries, status) -> str:
        s = reduced_spec(queries, status)
        return s.rsplit(" & FG(", 1)[0] if " & FG(" in s else s

    _failed(check_reduction(reduced_spec=drops_last, quick=True), "manager")


def test_reduction_catches_a_manager_that_ignores_psi() -> None:
    def always_all(queries, status) -> str:
        return reduced_spec(queries, (True,) * len(queries))

    _failed(check_reduction(reduced_spec=always_all, quick=True), "manager")


# -- check 3 -------------------------------------------------------------------

def test_grouping_without_the_side_condition_fails() -> None:
    _failed(check_grouping(owners=SHARED_OWNERS, quick=True), "schematic")


def test_grouping_catches_groups_sharing_robots() -> None:
    def per_query(spec: object) -> tuple[Group, ...]:
        return tuple(Group(index=i, queries=(q,), robots=g.robots)
                     for i, (g, q) in enumerate((g, q) for g in create_groups(spec)  # type: ignore[arg-type]
                                                for q in g.queries))

    _failed(check_grouping(create_groups=per_query, quick=True), "examples")


def test_grouping_catches_a_proposition_owned_outside_its_group() -> None:
    def narrowed(spec: object) -> tuple[Group, ...]:
        # the same partition, but each group claims only its first robot
        return tuple(Group(index=g.index, queries=g.queries, robots=g.robots[:1])
                     for g in create_groups(spec))  # type: ignore[arg-type]

    _failed(check_grouping(create_groups=narrowed, quick=True), "examples")


def test_grouping_catches_a_lost_query() -> None:
    def loses(spec: object) -> tuple[Group, ...]:
        gs = create_groups(spec)  # type: ignore[arg-type]
        return gs[:-1]

    _failed(check_grouping(create_groups=loses, quick=True), "examples")


# -- check 4 -------------------------------------------------------------------

@pytest.mark.parametrize(("mutation", "policy", "run"), [
    ("NO_STATUS", "wait", "wait/fresh0"),          # status_p[k] never updated
    ("NO_REPLAN", "preempt", "preempt/fresh0"),    # replan_p never set: lost update
    ("NO_READY", "wait", "wait/fresh0"),           # ready_p never set
    ("NO_READY_RESET", "wait", "wait/safety"),     # ready_p never reset: deadlock
    ("NO_FREE", "preempt", "preempt/safety"),      # dispatcher.free never raised: deadlock
    ("NO_STOP", "preempt", "preempt/safety"),      # preempt without stopping the robots
])
def test_protocol_without_a_flag_update_fails(mutation: str, policy: str, run: str) -> None:
    r = check_protocol(quick=True, policies=(policy,), mutations=(mutation,), only=(run,))
    _failed(r, run)


@pytest.mark.parametrize("policy", ["wait", "preempt"])
def test_protocol_with_the_policy_swapped_fails(policy: str) -> None:
    run = f"{policy}/safety"
    _failed(check_protocol(quick=True, policies=(policy,), swap_claims=True, only=(run,)), run)


@pytest.mark.slow
def test_protocol_unbounded_serve_distinguishes_the_policies() -> None:
    # swapped: wait is claimed to starve and preempt to serve; both must fail
    r = check_protocol(swap_claims=True, only=("wait/unbounded-serve", "preempt/unbounded-serve"))
    assert {s.name for s in r.failures()} == {"wait/unbounded-serve", "preempt/unbounded-serve"}
