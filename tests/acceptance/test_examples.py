"""Every bundled example (and our own specs) through every verb, as a user runs them.

For each case of ``conftest.CASES``: ``check`` (text and ``--json``), ``plan --json``,
``run`` under both policies (text and ``--json``), ``simulate`` under both policies,
``monitor`` on each simulated trace and ``report`` on the ``wait`` run, each with the
exit code docs/cli.md gives for the example's documented outcome.
"""

from __future__ import annotations

import json
import re

import pytest

from acceptance.accept_lib import (
    CASES,
    DEFAULT_ROUTE_PROBES,
    EXAMPLES,
    POLICIES,
    Case,
    cli,
    no_traceback,
    omegas,
    one_json,
    result,
    show,
)

CHECKED = [c for c in CASES if c.check_plan]
VERDICT = {0: "SATISFIED", 1: "VIOLATED"}


def _ids(cases: list[Case] | tuple[Case, ...]) -> list[str]:
    return [c.id for c in cases]


def _runs(fmt: str) -> list:
    return [pytest.param(c, p, id=f"{c.id}-{p}") for c in CASES for p in POLICIES
            if fmt in c.formats[p]]


def test_every_example_is_a_case() -> None:
    """A new spec or event file under examples/ must be added to CASES."""
    specs = {c.spec.resolve() for c in CASES}
    events = {c.events.resolve() for c in CASES if c.events is not None}
    for path in sorted(EXAMPLES.rglob("*.yaml")):
        if path.name.startswith("events") and path.parent.name != "regressions":
            continue  # an example's bundled event file, run with its spec
        assert path.resolve() in specs | events, f"{path} is not in tests/acceptance CASES"
    for c in CASES:  # each case runs under both policies, in both formats overall
        assert {f for p in POLICIES for f in c.formats[p]} == {"text", "json"}, c.id


@pytest.mark.parametrize("case", CHECKED, ids=_ids(CHECKED))
def test_check_names_the_groups_omega(case: Case, elsewhere) -> None:
    text = cli("check", case.spec, cwd=elsewhere)
    assert text.returncode == 0, show(text)
    no_traceback(text)
    head = re.search(r"valid, (\d+) quer(?:y|ies) in (\d+) groups?", text.stdout)
    assert head, "no 'valid, N queries in M groups' line" + show(text)
    names = re.findall(r"^\s+(\S+) \{", text.stdout, flags=re.M)
    assert names == omegas(int(head.group(2))), show(text)

    js = cli("check", case.spec, "--json", cwd=elsewhere)
    assert js.returncode == 0, show(js)
    doc = one_json(js)
    assert isinstance(doc, dict) and doc["valid"] is True and doc["errors"] == [], show(js)
    assert doc["group_names"] == omegas(len(doc["groups"])) == names, show(js)
    queries = sum(len(g) for g in doc["groups"])
    assert queries == int(head.group(1)), "text and --json disagree on the queries" + show(js)


@pytest.mark.parametrize("case", CHECKED, ids=_ids(CHECKED))
def test_plan_json_plans_every_group(case: Case, elsewhere) -> None:
    proc = cli("plan", case.spec, "--json", cwd=elsewhere, timeout=180)
    assert proc.returncode == 0, show(proc)
    no_traceback(proc)
    plans = one_json(proc)
    assert isinstance(plans, list) and plans, show(proc)
    assert [p["group"] for p in plans] == omegas(len(plans)), show(proc)
    for p in plans:
        assert "error" not in p, f"{p['group']}: {p.get('error')}" + show(proc)
        if p.get("active"):
            assert {"prefix", "suffix", "cost"} <= set(p), f"{p['group']} has no plan" + show(proc)


@pytest.mark.parametrize(("case", "policy"), _runs("text"))
def test_run_text(case: Case, policy: str, runner) -> None:
    proc = runner.run(case, policy)
    want = case.outcome[policy]
    assert proc.returncode == want, f"want exit {want}" + show(proc)
    no_traceback(proc)
    assert f"Phi {VERDICT[want]}" in proc.stdout, show(proc)
    assert re.search(r"groups omega1 \{", proc.stdout), show(proc)
    out = runner.run_dir(case, policy, "text")
    for name in ("trace.jsonl", "planning.jsonl", "events.jsonl", "summary.json",
                 "monitor.json", "report/report.md"):
        assert (out / name).is_file(), f"{name} missing in {out}" + show(proc)


@pytest.mark.parametrize(("case", "policy"), _runs("json"))
def test_run_json(case: Case, policy: str, runner) -> None:
    proc = runner.run(case, policy, "json")
    want = case.outcome[policy]
    assert proc.returncode == want, f"want exit {want}" + show(proc)
    no_traceback(proc)
    doc = one_json(proc)
    assert isinstance(doc, dict), show(proc)
    assert doc["exit_code"] == want, show(proc)
    assert doc["monitor"]["verdict"] == VERDICT[want].lower(), show(proc)
    assert [g["group"] for g in doc["groups"]] == omegas(len(doc["groups"])), show(proc)
    assert doc["simulation"]["policy"] == policy, show(proc)


@pytest.mark.parametrize("policy", POLICIES)
@pytest.mark.parametrize("case", CASES, ids=_ids(CASES))
def test_simulate_writes_the_run(case: Case, policy: str, runner) -> None:
    res = runner.sim(case, policy)
    proc = result(res["simulate"])
    assert proc.returncode == 0, show(proc)
    no_traceback(proc)
    summary = res["dir"] / "summary.json"
    assert summary.is_file(), show(proc)
    doc = json.loads(summary.read_text())
    assert doc["policy"] == policy and doc["plans_failed"] == 0, doc


@pytest.mark.parametrize("policy", POLICIES)
@pytest.mark.parametrize("case", CASES, ids=_ids(CASES))
def test_monitor_the_simulated_trace(case: Case, policy: str, runner) -> None:
    res = runner.sim(case, policy)
    assert "monitor" in res, "simulate wrote no trace" + show(result(res["simulate"]))
    proc = result(res["monitor"])
    want = case.outcome[policy]
    assert proc.returncode == want, f"want exit {want}" + show(proc)
    no_traceback(proc)
    assert re.search(rf"Phi: {VERDICT[want]}\b", proc.stdout), show(proc)
    routes = "spot, own" if case.route == "both" else case.route
    assert f"[routes: {routes}]" in proc.stdout, show(proc)


@pytest.mark.parametrize("case", CASES, ids=_ids(CASES))
def test_report_of_the_wait_run(case: Case, runner) -> None:
    res = runner.sim(case, "wait")
    assert "report" in res, "simulate wrote no trace" + show(result(res["simulate"]))
    proc = result(res["report"])
    assert proc.returncode == case.outcome["wait"], show(proc)
    no_traceback(proc)
    md = runner.report_dir(case) / "report.md"
    assert md.is_file() and md.stat().st_size > 0, show(proc)
    assert "omega1" in md.read_text(), "the report does not name the groups omega1, ..."


PROBED = [c for c in CASES if c.id in DEFAULT_ROUTE_PROBES]


@pytest.mark.parametrize("case", PROBED, ids=_ids(PROBED))
def test_monitor_default_route_finishes(case: Case, runner) -> None:
    """The cases run with ``--route own`` because the default route (both: Spot and the
    own evaluator) did not finish on them; it must (docs/cli.md: the route defaults to
    both in run, monitor and report) within DEFAULT_ROUTE_TIMEOUT s, where the own route
    takes a few seconds. Probed on a finite trace (ws40_4+1) and a lasso (ws40_12+4)."""
    res = runner.sim(case, "wait")
    assert "monitor-default" in res, "simulate wrote no trace" + show(result(res["simulate"]))
    proc = result(res["monitor-default"])  # fails on a timeout of DEFAULT_ROUTE_TIMEOUT s
    assert proc.returncode == result(res["monitor"]).returncode, show(proc)
    assert "[routes: spot, own]" in proc.stdout, show(proc)
