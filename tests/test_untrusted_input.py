"""Untrusted input never crashes or hangs the checker or the monitor.

One regression test per class a robustness run found (recursive aliases,
integers of over 4,300 digits, long ``events`` paths, deep formulas for the
checker and for the monitor's parser, deep and huge JSON in trace lines),
each ending in a located error of the reader's own class; then Hypothesis
runs of :mod:`ltlreact.testing.mutations` through
:func:`ltlreact.checking.check_file`, :func:`ltlreact.spec.load_spec`,
:func:`monitors.spec.load_spec` and :func:`monitors.trace.read_trace`, in
process, each input under a generous wall-clock bound (a hang detector, not
a speed target). The slow tier runs the campaign's sizes: 10,000 specs and
2,000 traces (``benchmarks/robustness.py`` counts the same outcomes).
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ltlreact.checking import ActivationLimits, check_file
from ltlreact.errors import SpecError, SpecErrors
from ltlreact.spec import load_spec
from ltlreact.spec.limits import Limits
from ltlreact.testing.mutations import call_bounded, spec_mutants, trace_mutants
from monitors.errors import FormulaError, MalformedSpec, MalformedTrace, MonitorError
from monitors.ltl import parse as monitor_parse
from monitors.spec import Spec
from monitors.spec import load_spec as monitor_load_spec
from monitors.trace import parse_trace, read_trace
from monitors.tracefile import trace_lines

ROOT = Path(__file__).resolve().parent.parent
SURVEILLANCE = ROOT / "examples" / "surveillance" / "spec.yaml"
WAREHOUSE = ROOT / "examples" / "warehouse" / "spec.yaml"
BASE = SURVEILLANCE.read_text(encoding="utf-8")
BOUND = 10.0  # seconds per input: a hang detector
#: The check's own time budgets in these tests (the defaults, 6 s for the product check and
#: 30 s for the activation sets, are past BOUND): a check that honours them ends well within
#: BOUND, however hard the mutated formula, so only an unbounded step trips the detector.
CHECK_LIMITS = Limits(product_check_s=2.0)
ACTIVATION_LIMITS = ActivationLimits(budget_s=2.0)

TINY = """workspace: {grid: {size: [3, 1]}}
robots: {r1: {start: [0, 0]}}
propositions: {p: {cells: [[2, 0]], robots: [r1]}}
sensors: {b: true}
queries: [{name: q1, when: b, then: F p}]
"""


def write_spec(tmp_path: Path, text: str | bytes, name: str = "spec.yaml",
               seed: Path = SURVEILLANCE) -> Path:
    """Write ``text`` as a spec beside a copy of ``seed``'s event file."""
    path = tmp_path / name
    events = seed.parent / "events.yaml"
    if events.is_file():
        (tmp_path / "events.yaml").write_text(events.read_text(encoding="utf-8"),
                                              encoding="utf-8")
    if isinstance(text, str):
        path.write_text(text, encoding="utf-8")
    else:
        path.write_bytes(text)
    return path


def checked(path: Path) -> list[SpecError]:
    """Return the errors ``check_file`` reports, asserting each is located."""
    b = call_bounded(lambda: check_file(path, limits=CHECK_LIMITS,
                                         activation=ACTIVATION_LIMITS), BOUND)
    assert not b.hung, f"check_file ran {b.seconds:.1f} s"
    assert b.error is None, f"check_file raised {b.error!r}"
    assert b.value is not None
    for e in b.value.errors:  # in the spec, or in its event file
        assert isinstance(e, SpecError)
        assert e.location is not None and e.location.file, str(e)
        assert e.location.line is not None and e.location.column is not None, str(e)
    return list(b.value.errors)


def one_error(path: Path, text: str) -> SpecError:
    errors = checked(path)
    assert errors, "the spec must be invalid"
    assert any(text in e.message for e in errors), [str(e) for e in errors]
    return next(e for e in errors if text in e.message)


def monitor_error(path: Path, cls: type[MonitorError] = MalformedSpec) -> MonitorError:
    b = call_bounded(lambda: monitor_load_spec(path), BOUND)
    assert not b.hung
    assert isinstance(b.error, cls), repr(b.error)
    assert b.error.file == str(path) and (b.error.line is not None or b.error.path), \
        str(b.error)
    return b.error


def replace_phi(text: str) -> str:
    return BASE.replace('then: "F p5 & F p6 & F p7"', f'then: "{text}"')


# ------------------------------------------------------------ the checker (ltlreact.spec)

@pytest.mark.parametrize("alias", ["&a [*a]", "&m {k: *m}", "&a [1, [2, *a]]"])
def test_recursive_alias_is_located(tmp_path: Path, alias: str) -> None:
    text = BASE.replace("name: persistent-surveillance", f"name: {alias}")
    e = one_error(write_spec(tmp_path, text), "refers to a collection that contains it")
    assert e.location is not None and e.location.line == 13


def test_alias_bomb_is_bounded(tmp_path: Path) -> None:
    levels = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    levels += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 10) + "]" for k in range(1, 9)]
    one_error(write_spec(tmp_path, "\n".join(levels) + "\n" + BASE), "expands to more than")


@pytest.mark.parametrize("digits", [4301, 20_000])
def test_huge_integer_is_located(tmp_path: Path, digits: int) -> None:
    text = BASE.replace("size: [11, 11]", f"size: [{'9' * digits}, 11]")
    e = one_error(write_spec(tmp_path, text), "over the limit of 100")
    assert e.location is not None and (e.location.line, e.location.column) == (16, 12)
    assert e.location.path == "workspace.grid.size[0]"


def test_base60_integer_is_refused_before_conversion(tmp_path: Path) -> None:
    text = BASE.replace("size: [11, 11]", f"size: [{':'.join(['59'] * 5000)}, 11]")
    one_error(write_spec(tmp_path, text), "over the limit of 100")


@pytest.mark.parametrize("events", ["a" * 5000, "/".join(["d" * 200] * 30), "é" * 200])
def test_long_events_path_is_located(tmp_path: Path, events: str) -> None:
    text = re.sub(r"^events: .*$", lambda _: f"events: {events}", BASE, flags=re.M)
    e = one_error(write_spec(tmp_path, text), "the events path has")
    assert e.location is not None and e.location.path == "events"


def test_events_path_with_nul_is_located(tmp_path: Path) -> None:
    text = re.sub(r"^events: .*$", lambda _: 'events: "a\\0b.yaml"', BASE, flags=re.M)
    one_error(write_spec(tmp_path, text), "not found")


@pytest.mark.parametrize("formula", [
    "(" * 300 + "p5" + ")" * 300,
    "G(F(" * 150 + "p5" + "))" * 150,
    "!" * 3000 + "p5",
    "X(p5 & " * 150 + "p6" + ")" * 150,
    " U ".join(["p5"] * 500),
    "GF" * 1000 + "p5",
])
def test_deep_formula_is_refused_before_spot(tmp_path: Path, formula: str) -> None:
    e = one_error(write_spec(tmp_path, replace_phi(formula)), "over the limit of 200")
    assert e.location is not None and e.location.path == "queries[1].then"


@pytest.mark.parametrize("formula", ["G[0..200] F[0..200] G[0..200] p5", "X[254] p5"])
def test_bounded_operators_are_refused(tmp_path: Path, formula: str) -> None:
    one_error(write_spec(tmp_path, replace_phi(formula)), "bounded operator")


def test_formulas_below_the_bound_still_pass(tmp_path: Path) -> None:
    assert checked(write_spec(tmp_path, replace_phi("(" * 150 + "F p5" + ")" * 150))) == []


@pytest.mark.parametrize("wrap", [("[" * 3000, "]" * 3000), ("{a: " * 300, "}" * 300)])
def test_deep_yaml_is_located(tmp_path: Path, wrap: tuple[str, str]) -> None:
    text = BASE.replace("name: persistent-surveillance", f"name: {wrap[0]}1{wrap[1]}")
    e = one_error(write_spec(tmp_path, text), "nests collections more than 200 deep")
    assert e.location is not None and e.location.line == 13


def test_non_utf8_byte_is_located(tmp_path: Path) -> None:
    data = BASE.encode().replace(b"name: persistent", b"name: pers\xffistent")
    e = one_error(write_spec(tmp_path, data), "not UTF-8")
    assert e.location is not None and (e.location.line, e.location.column) == (13, 11)


def test_control_character_is_located(tmp_path: Path) -> None:
    e = one_error(write_spec(tmp_path, BASE.replace("name: pers", "name: pe\x07rs")),
                  "not allowed in YAML")
    assert e.location is not None and (e.location.line, e.location.column) == (13, 9)


@pytest.mark.parametrize("text", ["", "# only a comment\n", "[1, 2]\n", "just text\n"])
def test_wrong_document_type_is_located(tmp_path: Path, text: str) -> None:
    one_error(write_spec(tmp_path, text), "must be a mapping")


def test_load_spec_raises_its_own_error(tmp_path: Path) -> None:
    with pytest.raises(SpecErrors) as info:
        load_spec(write_spec(tmp_path, "a: &x [*x]\n"))
    assert "refers to a collection" in str(info.value)


# ------------------------------------------------------------ the monitor's spec reader

@pytest.mark.parametrize("formula", [
    "(" * 300 + "p" + ")" * 300, "!" * 2000 + "p", " U ".join(["p"] * 1000),
    "G(F(" * 300 + "p" + "))" * 300, "p & " * 2000 + "p"])
def test_monitor_parser_bounds_deep_formulas(formula: str) -> None:
    b = call_bounded(lambda: monitor_parse(formula), BOUND)
    assert isinstance(b.error, FormulaError), repr(b.error)
    assert "over the limit" in b.error.message or "deeper than 200" in b.error.message


def test_monitor_parser_still_reads_deep_but_bounded_formulas() -> None:
    f = monitor_parse("(" * 200 + "F p" + ")" * 200)
    assert str(f) == "F p"
    assert monitor_parse("!" * 199 + "p").op == "not"


def test_monitor_spec_deep_formula_is_located(tmp_path: Path) -> None:
    text = TINY.replace("then: F p", "then: " + '"' + "(" * 300 + "F p" + ")" * 300 + '"')
    e = monitor_error(write_spec(tmp_path, text), FormulaError)
    assert e.path == "queries[0].then"


@pytest.mark.parametrize("value, text", [
    ("&a [*a]", "refers to a collection that contains it"),
    ("[" * 3000 + "]" * 3000, "more than 200 deep"),
    ("9" * 5000, "over the limit of 100"),
    ("*nowhere", "has no anchor"),
])
def test_monitor_spec_yaml_bounds(tmp_path: Path, value: str, text: str) -> None:
    e = monitor_error(write_spec(tmp_path, TINY + f"name: {value}\n"))
    assert text in e.message and e.line == 6


def test_monitor_spec_alias_bomb_is_bounded(tmp_path: Path) -> None:
    levels = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    levels += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 10) + "]" for k in range(1, 9)]
    e = monitor_error(write_spec(tmp_path, "\n".join(levels) + "\n" + TINY))
    assert "expands to more than" in e.message


def test_monitor_spec_non_utf8_is_located(tmp_path: Path) -> None:
    e = monitor_error(write_spec(tmp_path, TINY.encode().replace(b"q1", b"q\xc31")))
    assert (e.line, e.column) == (5, 19)


def test_monitor_spec_unhashable_names_are_errors(tmp_path: Path) -> None:
    text = TINY.replace("robots: [r1]", "robots: [[r1]]")
    e = monitor_error(write_spec(tmp_path, text))
    assert e.path == "propositions.p.robots[0]"


@pytest.mark.parametrize("key, value", [("obstacles", "true"), ("obstacles", "5"),
                                        ("obstacles", "{a: 1}")])
def test_monitor_spec_non_lists_are_errors(tmp_path: Path, key: str, value: str) -> None:
    text = TINY.replace("size: [3, 1]", f"size: [3, 1], {key}: {value}")
    e = monitor_error(write_spec(tmp_path, text))
    assert e.path == f"workspace.grid.{key}" and "expected a list" in e.message


# ------------------------------------------------------------ the monitor's trace reader

@pytest.fixture()
def tiny_trace() -> tuple[Spec, list[str]]:
    spec = Spec.from_text(TINY)
    cells = [(0, 0), (1, 0), (2, 0), (1, 0)]
    return spec, trace_lines(spec, [{"b": True}] * 4, [{}] * 4, [{"r1": c} for c in cells], 1)


def _with(lines: list[str], i: int, key: str, raw: str) -> list[str]:
    rec: dict[str, Any] = json.loads(lines[i])
    rec[key] = "\u0000"
    return lines[:i] + [json.dumps(rec).replace('"\\u0000"', raw)] + lines[i + 1:]


@pytest.mark.parametrize("raw, text", [
    ("[" * 100_000 + "]" * 100_000, "nested deeper than 200"),
    ('{"a": ' * 5000 + "1" + "}" * 5000, "nested deeper than 200"),
    ("9" * 5000, "too many digits"),
    ("-" + "1" * 4400, "too many digits"),
    ("NaN", "is not a JSON number"),
    ("Infinity", "is not a JSON number"),
])
def test_trace_line_bounds(tiny_trace: tuple[Spec, list[str]], raw: str, text: str) -> None:
    spec, lines = tiny_trace
    for i, key in ((0, "robots"), (2, "t"), (len(lines) - 1, "loop_start")):
        bad = _with(lines, i, key, raw)
        b = call_bounded(lambda bad=bad: parse_trace(bad, spec, "t.jsonl"), BOUND)
        assert isinstance(b.error, MalformedTrace), repr(b.error)
        assert b.error.line == i + 1 and text in b.error.message, str(b.error)
        assert b.error.exit_code == 2


def test_trace_non_utf8_is_located(tmp_path: Path, tiny_trace: tuple[Spec, list[str]]) -> None:
    spec, lines = tiny_trace
    path = tmp_path / "t.jsonl"
    path.write_bytes(("\n".join(lines) + "\n").encode().replace(b'"t": 1', b'"t\xff": 1'))
    with pytest.raises(MalformedTrace) as info:
        read_trace(path, spec)
    assert info.value.line == 3 and "column 20" in info.value.message


def test_trace_names_print_escaped(tiny_trace: tuple[Spec, list[str]]) -> None:
    spec, lines = tiny_trace
    rec = json.loads(lines[2])
    rec["robots"] = {"r1": [1, 0], "r\x1b[2J\ud800": [0, 0]}
    with pytest.raises(MalformedTrace) as info:
        parse_trace(lines[:2] + [json.dumps(rec)] + lines[3:], spec, "t.jsonl")
    text = str(info.value)
    assert "\x1b" not in text and "\\x1b" in text
    text.encode("utf-8")  # no lone surrogate left


# ------------------------------------------------------------ mutation campaigns

SEEDS = [SURVEILLANCE, WAREHOUSE]
ALL_SEEDS = [*SEEDS, *sorted((ROOT / "examples" / "scalability").glob("*.yaml"))]


def seeded_mutants(seeds: list[Path]) -> Any:
    """Return a strategy of ``(seed path, (kind, bytes))``."""
    return st.sampled_from(seeds).flatmap(
        lambda p: spec_mutants([p.read_text(encoding="utf-8")]).map(lambda m: (p, m)))


def _spec_outcome(path: Path, data: bytes) -> None:
    path.write_bytes(data)
    checked(path)
    b = call_bounded(lambda: monitor_load_spec(path), BOUND)
    assert not b.hung, f"monitor spec loader ran {b.seconds:.1f} s"
    if b.error is not None:
        assert isinstance(b.error, MonitorError), repr(b.error)
        assert b.error.file == str(path) and (b.error.line is not None or b.error.path), \
            str(b.error)


def _traces() -> tuple[Spec, list[list[str]]]:
    spec = monitor_load_spec(SURVEILLANCE)
    start = {r: spec.robots[r].start for r in spec.robots}
    steps = [dict(start)] * 3
    sensors = [{s: spec.sensors[s].initial for s in spec.sensors}] * 3
    locations: list[dict[str, Any]] = [{"intrusion": None}] * 3
    finite = trace_lines(spec, sensors, locations, steps, None)
    lasso = trace_lines(spec, sensors, locations, steps, 1)
    return spec, [finite, lasso]


TRACE_SPEC, TRACES = _traces()


def _trace_outcome(path: Path, data: bytes) -> None:
    path.write_bytes(data)
    b = call_bounded(lambda: read_trace(path, TRACE_SPEC), BOUND)
    assert not b.hung, f"trace reader ran {b.seconds:.1f} s"
    if b.error is not None:
        assert isinstance(b.error, MonitorError), repr(b.error)
        assert b.error.file == str(path) and b.error.line is not None, str(b.error)


_FAST = settings(max_examples=30, deadline=None,
                 suppress_health_check=[HealthCheck.function_scoped_fixture,
                                        HealthCheck.too_slow, HealthCheck.data_too_large])
_SLOW = settings(max_examples=10_000, deadline=None,
                 suppress_health_check=list(HealthCheck))


@_FAST
@given(seeded_mutants(SEEDS))
def test_mutated_specs_give_located_errors(tmp_path_factory: pytest.TempPathFactory,
                                           mutant: tuple[Path, tuple[str, bytes]]) -> None:
    seed, (_, data) = mutant
    _spec_outcome(write_spec(tmp_path_factory.mktemp("m"), b"", seed=seed), data)


@_FAST
@given(trace_mutants(TRACES))
def test_mutated_traces_give_located_errors(tmp_path_factory: pytest.TempPathFactory,
                                            mutant: tuple[int, str, bytes]) -> None:
    _trace_outcome(tmp_path_factory.mktemp("t") / "trace.jsonl", mutant[2])


@pytest.mark.slow
@_SLOW
@given(seeded_mutants(ALL_SEEDS))
def test_ten_thousand_mutated_specs(tmp_path_factory: pytest.TempPathFactory,
                                    mutant: tuple[Path, tuple[str, bytes]]) -> None:
    seed, (_, data) = mutant
    _spec_outcome(write_spec(tmp_path_factory.mktemp("m"), b"", seed=seed), data)


@pytest.mark.slow
@settings(_SLOW, max_examples=2_000)
@given(trace_mutants(TRACES))
def test_two_thousand_mutated_traces(tmp_path_factory: pytest.TempPathFactory,
                                     mutant: tuple[int, str, bytes]) -> None:
    _trace_outcome(tmp_path_factory.mktemp("t") / "trace.jsonl", mutant[2])


def test_strategies_cover_every_kind() -> None:
    kinds: set[str] = set()

    @settings(max_examples=60, deadline=None, database=None)
    @given(spec_mutants([BASE]))
    def collect(m: tuple[str, bytes]) -> None:
        kinds.add(m[0])

    collect()
    assert len(kinds) >= 6
