"""creategroup (Sec. III-A1) on the paper's two examples and on edge cases."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st
from spec_helpers import BASE, check_text_file

from ltlreact.grouping import Group, create_groups, overlap_graph, sigma
from ltlreact.spec import load_spec

SURV = Path(__file__).resolve().parents[1] / "examples" / "surveillance" / "spec.yaml"


def test_surveillance_groups_example_iii_1() -> None:
    spec = load_spec("examples/surveillance/spec.yaml")
    assert sigma(spec) == {"phi1": {"r1", "r2"}, "phi2": {"r3"}, "phi3": {"r1", "r2"},
                           "phi4": {"r1"}, "phi5": {"r2"}, "phi6": {"r3"}}
    assert create_groups(spec) == (
        Group(0, ("phi1", "phi3", "phi4", "phi5"), ("r1", "r2")),
        Group(1, ("phi2", "phi6"), ("r3",)))


def test_warehouse_groups_appendix_b() -> None:
    spec = load_spec("examples/warehouse/spec.yaml")
    groups = create_groups(spec)
    assert [g.queries for g in groups] == [
        ("phi1", "phi2", "phi3", "phi4"), ("phi5", "phi6", "phi7", "phi8"), ("phi9", "phi10")]
    assert [g.robots for g in groups] == [("r1",), ("r2",), ("r3",)]


def test_overlap_graph_edges() -> None:
    spec = load_spec("examples/surveillance/spec.yaml")
    g = overlap_graph(spec)
    assert g.has_edge("phi1", "phi4") and g.has_edge("phi4", "phi3")
    assert not g.has_edge("phi4", "phi5")  # linked only through phi1 / phi3
    assert not g.has_edge("phi1", "phi2")


def test_groups_partition_and_stable_order(tmp_path: Path) -> None:
    # q3 shares no robot with q1/q2 and comes last; q0 uses no proposition
    text = BASE.replace("  - {name: q2", '  - {name: q0, when: "t", then: "true"}\n  - {name: q2')
    text += '  - {name: q3, when: "t", then: "GF h"}\n'
    text = text.replace("b: {cells: [[4, 0]], robots: [r1, r2]}",
                        "b: {cells: [[4, 0]], robots: [r1]}")
    r = check_text_file(tmp_path, text)
    assert r.valid, [str(e) for e in r.errors]
    assert r.groups == (("q1",), ("q0",), ("q2", "q3"))
    assert r.group_robots == (("r1",), (), ("r2",))
    names = [q for g in r.groups for q in g]
    assert sorted(names) == sorted({"q0", "q1", "q2", "q3"})


@settings(max_examples=200, deadline=None)
@given(st.dictionaries(st.sampled_from([f"q{i}" for i in range(9)]),
                       st.frozensets(st.sampled_from(["r1", "r2", "r3", "r4", "r5"]),
                                     max_size=3), min_size=1))
def test_union_find_components_are_the_overlap_graphs(sig) -> None:
    """create_groups' union-find gives networkx's connected components of the graph
    linking queries whose Sigma overlap (the paper's creategroup)."""
    import networkx as nx

    from ltlreact.grouping import _components

    g = nx.Graph()
    g.add_nodes_from(sig)
    names = list(sig)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if sig[a] & sig[b]:
                g.add_edge(a, b)
    want = sorted(sorted(c) for c in nx.connected_components(g))
    assert sorted(sorted(c) for c in _components(sig)) == want


def test_planning_a_spec_does_not_import_networkx() -> None:
    import subprocess
    import sys
    code = ("import sys; from ltlreact.spec import load_spec; "
            "from ltlreact.grouping import create_groups; "
            f"create_groups(load_spec({str(SURV)!r})); "
            "print('networkx' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "False"
