"""The checks of ``proofs/`` pass, in reduced form by default and in full under ``-m slow``."""

from __future__ import annotations

import doctest
import importlib
import json

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ltlreact.cli.main import main
from proofs import _spot, check_fragment, check_grouping, check_protocol, check_reduction
from proofs._result import FAIL, PASS, SKIP, CheckResult, Step
from proofs.fragment import CLAIM, QUERY
from proofs.runner import names, run

MODULES = ["proofs._result", "proofs._spot", "proofs._examples", "proofs.fragment",
           "proofs.reduction", "proofs.grouping", "proofs.runner"]


@pytest.mark.parametrize("modname", MODULES)
def test_doctests(modname: str) -> None:
    res = doctest.testmod(importlib.import_module(modname))
    assert res.attempted > 0 and res.failed == 0


def _assert_passed(r: CheckResult) -> None:
    assert r.ok, "\n".join(f"{s.name}: {s.detail}" for s in r.failures())
    assert r.steps and all(s.status in (PASS, SKIP) for s in r.steps)


def test_fragment_quick() -> None:
    _assert_passed(check_fragment(quick=True))


def test_reduction_quick_compares_with_the_manager() -> None:
    r = check_reduction(quick=True)
    _assert_passed(r)
    # the comparison with ltlreact.problem.reduced_spec must really have run
    assert r.step("manager").status == PASS
    assert r.step("instance").status == PASS


def test_grouping_quick_checks_the_examples() -> None:
    r = check_grouping(quick=True)
    _assert_passed(r)
    assert r.step("examples").status == PASS


def test_protocol_quick() -> None:
    r = check_protocol(quick=True)
    _assert_passed(r)
    assert {s.name for s in r.steps} >= {"wait/safety", "wait/fresh0", "wait/settle0",
                                         "preempt/safety", "preempt/fresh0", "preempt/settle0"}


def test_all_skipped_is_a_failure() -> None:
    r = CheckResult.of("x", "x", [Step("a", SKIP, "no data")], 0.0)
    assert r.status == FAIL and r.failures()[0].name == "nothing-checked"


def test_protocol_fails_without_spin(monkeypatch: pytest.MonkeyPatch) -> None:
    import proofs.protocol as protocol

    monkeypatch.setattr(protocol.shutil, "which", lambda name: None)
    r = protocol.check_protocol(quick=True)
    assert r.status == FAIL
    assert "spin is not installed" in r.step("spin").detail


_BOOL_ATOMS = st.sampled_from(["a", "b", "c"])
_ROBOT_ATOMS = st.sampled_from(["p", "q"])


def _bool_formula() -> st.SearchStrategy[str]:
    return st.recursive(_BOOL_ATOMS, lambda sub: st.one_of(
        sub.map(lambda x: f"!({x})"),
        st.tuples(sub, sub, st.sampled_from(["&", "|", "->"])).map(
            lambda t: f"({t[0]}) {t[2]} ({t[1]})")), max_leaves=4)


def _ltl_formula() -> st.SearchStrategy[str]:
    return st.recursive(_ROBOT_ATOMS, lambda sub: st.one_of(
        st.tuples(st.sampled_from(["!", "X", "F", "G"]), sub).map(lambda t: f"{t[0]}({t[1]})"),
        st.tuples(sub, sub, st.sampled_from(["&", "|", "U", "W"])).map(
            lambda t: f"({t[0]}) {t[2]} ({t[1]})")), max_leaves=4)


@given(psi=_bool_formula(), phi=_ltl_formula())
def test_fragment_lemma_on_random_substitutions(psi: str, phi: str) -> None:
    # the schematic check covers these by substitution; here Spot confirms instances
    assert _spot.equivalent(QUERY.format(psi=psi, phi=phi), CLAIM.format(psi=psi, phi=phi))


def test_cli_prove_quick_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["prove", "--quick", "--json", "fragment", "grouping"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ok"] is True
    assert [c["name"] for c in out["checks"]] == ["fragment", "grouping"]
    assert out["environment"]["spot"]


def test_cli_prove_text_and_exit_codes(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["prove", "--quick", "fragment"]) == 0
    assert "PASS  fragment" in capsys.readouterr().out
    assert main(["prove", "nosuch"]) == 2
    assert "unknown checks: nosuch" in capsys.readouterr().err
    assert main(["prove", "--list"]) == 0
    assert [line.split()[0] for line in capsys.readouterr().out.splitlines()] == list(names())


def test_cli_prove_exits_1_on_a_failed_check(monkeypatch: pytest.MonkeyPatch,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    import proofs.runner as runner

    broken = CheckResult.of("fragment", "broken", [Step("x", FAIL, "seen")], 0.0)
    monkeypatch.setitem(runner.CHECKS, "fragment", ("broken", lambda quick: broken))
    assert main(["prove", "fragment"]) == 1
    assert "FAIL  fragment" in capsys.readouterr().out


@pytest.mark.slow
def test_prove_all_full() -> None:
    for r in run():
        _assert_passed(r)
