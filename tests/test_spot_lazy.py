"""Spot is loaded only when an answer is not cached (ltlreact.logic.spot_adapter).

A process whose every question about a formula (its atoms, canonical text,
fragment, GF conjuncts, translation, ...) is answered from the on-disk cache
never imports Spot; the answers must be exactly Spot's, and a changed Spot
install must be asked again.
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlreact.errors import FormulaSyntaxError, SpotMissing
from ltlreact.logic import spot_adapter as sa
from ltlreact.logic import translation_cache as tc

ROOT = Path(__file__).resolve().parents[1]

_OWN_SPEC = """version: 1
workspace: {grid: {size: [7, 6], obstacles: [[3, 1], [3, 2], [3, 3]]}}
robots:
  r1: {start: [0, 0], motion: 4, stay_cost: 0}
  r2: {start: [6, 5], motion: 4, stay_cost: 0}
propositions:
  dock: {cells: [[0, 5]], robots: [r1, r2]}
  bay: {cells: [[6, 0], [5, 0]], robots: [r1, r2]}
  lab: {cells: [[2, 2]], robots: [r1]}
sensors:
  alarm: {initial: false}
queries:
  - {name: patrol, when: "true", then: "G F dock & G F bay"}
  - {name: respond, when: "alarm", then: "F lab & G F bay"}
"""

_PROBE = ("import sys, json; from ltlreact.cli.main import main; "
          "code = main(['plan', sys.argv[1], '--json'] + sys.argv[2:]); "
          "print(json.dumps('spot' in sys.modules), file=sys.stderr); sys.exit(code)")


def _plan(spec: Path, cache: Path | None, *args: str) -> tuple[list[dict[str, Any]], bool]:
    env = {k: v for k, v in __import__("os").environ.items()
           if k not in ("LTLREACT_CACHE_DIR", "LTLREACT_NO_CACHE")}
    if cache is None:
        env["LTLREACT_NO_CACHE"] = "1"
    else:
        env["LTLREACT_CACHE_DIR"] = str(cache)
    out = subprocess.run([sys.executable, "-c", _PROBE, str(spec), *args], capture_output=True,
                         text=True, timeout=300, check=False, env=env)
    assert out.returncode == 0, out.stderr
    groups = json.loads(out.stdout)
    for g in groups:
        g.pop("time_s", None)
        g.pop("stats", None)
    return groups, json.loads(out.stderr.strip().splitlines()[-1])


@pytest.mark.parametrize(("spec", "sensors"), [("own", []), ("own", ["--sensors", "alarm=1"]),
                                               ("examples/warehouse/spec.yaml", [])])
def test_a_second_process_plans_the_same_without_loading_spot(
        tmp_path: Path, spec: str, sensors: list[str]) -> None:
    if spec == "own":
        path = tmp_path / "spec.yaml"
        path.write_text(_OWN_SPEC, encoding="utf-8")
    else:
        path = ROOT / spec
    reference, loaded0 = _plan(path, None, *sensors)
    first, loaded1 = _plan(path, tmp_path / "cache", *sensors)
    second, loaded2 = _plan(path, tmp_path / "cache", *sensors)
    assert (loaded0, loaded1, loaded2) == (True, True, False)
    assert first == reference
    assert second == reference
    assert all("cost" in g for g in reference)


@pytest.fixture
def fresh(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A fresh cache folder, this process's answers forgotten, Spot's version not yet known."""
    monkeypatch.setenv("LTLREACT_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("LTLREACT_NO_CACHE", raising=False)
    monkeypatch.setattr(sa, "_facts", {})
    monkeypatch.setattr(sa, "_VERSION", None)
    yield tmp_path


def _unload(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make the adapter see Spot as not loaded yet (the module stays in sys.modules)."""
    monkeypatch.setattr(sa, "spot", sa._NotLoaded("spot"))
    monkeypatch.setattr(sa, "buddy", sa._NotLoaded("buddy"))
    monkeypatch.setattr(sa, "_VERSION", None)
    monkeypatch.setattr(sa, "_facts", {})


def test_the_version_is_asked_again_when_the_installed_files_change(
        fresh: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    real = sa.spot_version()
    prints = {"now": "fingerprint-A"}
    monkeypatch.setattr(tc, "module_fingerprint", lambda names: prints["now"])
    _unload(monkeypatch)
    assert sa.spot_version() == real
    assert not isinstance(sa.spot, sa._NotLoaded)   # unknown files: Spot was asked
    _unload(monkeypatch)
    assert sa.spot_version() == real
    assert isinstance(sa.spot, sa._NotLoaded)       # known files: read from the cache
    prints["now"] = "fingerprint-B"
    _unload(monkeypatch)
    assert sa.spot_version() == real
    assert not isinstance(sa.spot, sa._NotLoaded)


def test_a_missing_spot_is_reported_not_guessed(
        fresh: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _unload(monkeypatch)
    monkeypatch.setattr(sa, "_SPOT_ERROR", ImportError("no module named spot"))
    monkeypatch.setattr(tc, "module_fingerprint", lambda names: None)
    assert sa.spot_version() is None
    with pytest.raises(SpotMissing, match="no module named spot"):
        sa.require_spot()
    with pytest.raises(SpotMissing):
        sa.atoms("F a")


_AP = st.sampled_from(["a", "b", "c", "p1"])


def _formulas() -> st.SearchStrategy[str]:
    def grow(inner: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
        return st.one_of(
            st.builds(lambda op, x: f"{op}({x})", st.sampled_from(["!", "F", "G", "X"]), inner),
            st.builds(lambda x, op, y: f"({x}) {op} ({y})", inner,
                      st.sampled_from(["&", "|", "->", "U", "W", "<->"]), inner))

    return st.recursive(st.one_of(_AP, st.sampled_from(["true", "false"])), grow, max_leaves=6)


_FACTS: list[tuple[str, Callable[[str], Any]]] = [
    ("parse", sa.parse), ("canonical", sa.canonical), ("atoms", sa.atoms),
    ("is_boolean", sa.is_boolean), ("formula_size", sa.formula_size),
    ("next_and_negated", sa.next_and_negated), ("gf_conjuncts", sa.gf_conjuncts),
    ("match_fragment", sa.match_fragment), ("is_satisfiable", sa.is_satisfiable)]


@settings(max_examples=40, deadline=None)
@given(text=_formulas(), which=st.sampled_from(_FACTS),
       wrap=st.sampled_from(["{}", "G(b -> F(({}) W !b))", "FG({})", "GF({}) & GF a"]))
def test_a_cached_answer_is_spots_answer(tmp_path_factory: pytest.TempPathFactory, text: str,
                                         which: tuple[str, Callable[[str], Any]],
                                         wrap: str) -> None:
    name, fn = which
    formula = wrap.format(text)
    live = fn.__wrapped__(formula)   # type: ignore[attr-defined]
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("LTLREACT_CACHE_DIR", str(tmp_path_factory.mktemp("facts")))
        mp.delenv("LTLREACT_NO_CACHE", raising=False)
        mp.setattr(sa, "_facts", {})
        stored = fn(formula)
        mp.setattr(sa, "_facts", {})
        read_back = fn(formula)
    if name == "parse":   # one process: Spot prints the same formula the same way
        assert stored == read_back == live
    else:
        assert stored == read_back == live, name


def test_misread_names_are_cached_per_name(fresh: Path) -> None:
    assert [sa.misread_name(n) for n in ("Goal", "goal", "Xray", "x1")] == [True, False, True,
                                                                             False]
    sa._facts.clear()
    assert [sa.misread_name(n) for n in ("Goal", "goal", "Xray", "x1")] == [True, False, True,
                                                                             False]
    assert len(list((fresh / "facts").glob("*.json"))) == 4 + 1   # the names and the version


def test_a_corrupted_fact_is_a_miss_and_is_mended(fresh: Path) -> None:
    assert sa.atoms("G(a -> F(b W !a))") == {"a", "b"}
    entries = list((fresh / "facts").glob("*.json"))
    for e in entries:
        data = json.loads(e.read_text())
        if data["key"][0] == "fact":
            data["value"] = ["not", 3]
            e.write_text(json.dumps(data))
    sa._facts.clear()
    assert sa.atoms("G(a -> F(b W !a))") == {"a", "b"}
    sa._facts.clear()
    stored = [json.loads(e.read_text()) for e in (fresh / "facts").glob("*.json")]
    assert ["a", "b"] in [d["value"] for d in stored if d["key"][0] == "fact"]


def test_a_syntax_error_is_never_cached(fresh: Path) -> None:
    for _ in range(2):
        with pytest.raises(FormulaSyntaxError):
            sa.atoms("G(a ->")
    facts = [json.loads(e.read_text()) for e in (fresh / "facts").glob("*.json")]
    assert not [d for d in facts if d["key"][0] == "fact"]


def test_the_top_level_phi_check_compares_process_independent_texts(fresh: Path) -> None:
    # the check of a monolithic phi (queries.py) compares two texts: canonical ones, which
    # a cached answer from another process matches, whatever order that process printed
    assert sa.canonical("G(b & a) & F c") == sa.canonical("(F c) & (G(a & b))")
