"""The spec models and their located validator (ltlreact/spec/fields.py, model.py).

- each kind of bad value is refused with one located error that says what the key takes;
- the models are frozen, compare and hash by value, and check their constructor arguments;
- Hypothesis: random valid spec data (drawn by hand from docs/spec-format.md, not from the
  declarations) validates and round-trips, and the JSON Schema accepts it; a random mutation
  (a wrong type, an unknown key, a missing key) gives exactly one error at the right key path
  and line, never a traceback, and the JSON Schema refuses it too. No JSON Schema validator is
  installed, so a small evaluator of the keywords the schema uses is written here.
"""

from __future__ import annotations

import copy
import dataclasses
import json
from collections.abc import Mapping
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from spec_helpers import BASE, pos

from ltlreact.spec import json_schema, validate_text
from ltlreact.spec import model as m
from ltlreact.spec.fields import ModelError, check_data, from_data
from ltlreact.spec.yamlloc import format_path, load_located

# ------------------------------------------------------- located errors, one per kind


def _errors(text: str) -> list[tuple[int | None, int | None, str | None, str, str]]:
    v = validate_text(text, file="s.yaml")
    return [(e.location.line, e.location.column, e.location.path, e.message, e.hint or "")
            for e in v.errors if e.location is not None]


@pytest.mark.parametrize(("old", "new", "needle", "path", "words"), [
    # a string where an integer goes, an integer below its bound, a Boolean for an integer
    ("stay_cost: 1", "stay_cost: cheap", "cheap", "robots.r2.stay_cost",
     "stay_cost takes an integer >= 0 (got 'cheap')"),
    ("stay_cost: 1", "stay_cost: -1", "-1", "robots.r2.stay_cost",
     "stay_cost takes an integer >= 0 (got -1)"),
    ("motion: 4}", "motion: 4, move_cost: true}", "true", "robots.r1.move_cost",
     "move_cost takes an integer >= 1 (got True)"),
    # a choice outside its literals (a float 4.0 is not the integer 4)
    ("motion: 4}", "motion: 5}", "5}", "robots.r1.motion",
     "motion takes one of 4, 8, 6, 26 or 'graph' (got 5)"),
    ("motion: 4}", "motion: 4.0}", "4.0", "robots.r1.motion", "motion takes one of"),
    # cells: a float coordinate, too many coordinates, a mapping
    ("start: [0, 0]", "start: [0, 0.5]", "[0, 0.5]", "robots.r1.start",
     "start takes a cell [x, y] or [x, y, z] (integers), or a name (got [0, 0.5])"),
    ("cells: [[4, 3]]", "cells: [[4, 3, 1, 1]]", "[4, 3, 1", "propositions.h.cells[0]",
     "cells[0] takes a cell"),
    # list lengths: size has 2 or 3 dimensions, each >= 1; robots has at least one name
    ("size: [5, 4]", "size: [5]", "[5]", "workspace.grid.size",
     "size takes a list of 2 or 3 integers >= 1 (got [5])"),
    ("size: [5, 4]", "size: [5, 0]", "0]", "workspace.grid.size[1]",
     "size[1] takes an integer >= 1 (got 0)"),
    ("robots: [r2]}", "robots: []}", "[]}", "propositions.h.robots",
     "robots takes a list of at least one robot name (got [])"),
    # a string where a list goes, a number where a string goes
    ("robots: [r2]}", "robots: r2}", "r2}", "propositions.h.robots",
     "robots takes a list of at least one robot name (got 'r2')"),
    ("name: q2", "name: 2", "2, when", "queries[1].name", "name takes a string (got 2)"),
    # a sensor is true/false or a mapping (the short form), a Boolean only for initial
    ("  s: true", "  s: 1", "1\n", "sensors.s",
     "sensor s takes true/false, or {initial, location} (got 1)"),
    ("t: {initial: false}", "t: {initial: no_}", "no_", "sensors.t.initial",
     "initial takes true or false (got 'no_')"),
    # a robot entry that is not a mapping names the robot
    ("r1: {start: [0, 0], motion: 4}", "r1: 7", "7", "robots.r1",
     "robot r1 takes a mapping with the keys start, motion, move_cost, stay_cost, layer"),
    # "exactly one of" rules: at the mapping, with the offending content
    ("b: {cells: [[4, 0]], robots: [r1, r2]}", "b: {robots: [r1, r2]}", "{robots",
     "propositions.b", "give exactly one of cells and near_sensor"),
    ('{name: q2, when: "!s", then: "F h"}', '{name: q2, when: "!s"}', "{name: q2",
     "queries[1]", "give both when and then (or a whole formula)"),
    ('{name: q2, when: "!s", then: "F h"}', '{name: q2, when: "!s", then: x, formula: y}',
     "{name: q2", "queries[1]", "give either when + then, or formula, not both"),
    ("workspace:\n  grid:", "workspace:\n  graph: {nodes: [a]}\n  grid:", "graph",
     "workspace", "give exactly one of grid and graph"),
    ("sensors:", "version: 2\nsensors:", "2\n", "version", "version takes 1 (got 2)"),
])
def test_each_kind_of_bad_value_is_one_located_error(
        old: str, new: str, needle: str, path: str, words: str) -> None:
    text = BASE.replace(old, new, 1)
    assert text != BASE
    errs = _errors(text)
    assert len(errs) == 1, errs
    line, col, got_path, message, hint = errs[0]
    assert got_path == path
    if path == "workspace":  # the rule is placed at the workspace's mapping, under its key
        assert (line, col) == (2, 3)
    else:
        assert (line, col) == pos(text, needle)
    assert message.startswith(words) and "(got " in message
    assert "docs/spec-format.md" in hint


def test_unknown_and_missing_keys_are_located_at_keys() -> None:
    text = BASE.replace("motion: 8,", "motoin: 8,")
    (e,) = _errors(text)
    assert e[:4] == (*pos(text, "motoin"), "robots.r2.motoin", "unknown key 'motoin'")
    assert e[4].startswith("did you mean 'motion'? allowed keys here: layer, motion, ")
    text = BASE.replace("  r1: {start: [0, 0], motion: 4}", "  r1: {motion: 4}")
    (e,) = _errors(text)
    assert e[:4] == (*pos(text, "r1: {"), "robots.r1", "missing key 'start' in robots.r1")


def test_a_non_mapping_document_is_one_error() -> None:
    assert [e[3] for e in _errors("- 1\n")] == [
        "the document must be a mapping of keys (workspace, robots, ...)"]


# -------------------------------------------------------------- the models themselves


def _instances() -> list[Any]:
    grid = m.Grid(size=(3, 2), obstacles=([0, 1],))
    return [grid, m.Graph(nodes=("a", "b"), edges=(("a", "b", 1),)), m.Workspace(grid=grid),
            m.Robot(start=(0, 0)), m.Proposition(cells=((1, 1),), robots=("r",)),
            m.Sensor(initial=True), m.QueryEntry(name="q", formula="G(s -> F(p W !s))"),
            m.ResponseStep(prop="p"), m.SensorLocationModel(entries=((0, 0),)),
            m.EnvironmentSensor(normal=False), m.Query(name="q", psi="s", phi="F p"),
            m.Event(step=0, set={"s": True}), m.Repeat(start=0, period=2),
            m.EventFile(events=(m.Event(step=1, location={"s": None}),)),
            m.SpecFile(workspace=m.Workspace(grid=grid), robots={"r": m.Robot(start=(0, 0))},
                       propositions={}, sensors={"s": True}, phi="G(s -> F(s W !s))")]


@pytest.mark.parametrize("obj", _instances(), ids=lambda o: type(o).__name__)
def test_models_are_frozen_and_compare_by_value(obj: Any) -> None:
    name = dataclasses.fields(obj)[0].name
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(obj, name, getattr(obj, name))
    again = dataclasses.replace(obj)
    assert again == obj and again is not obj
    if not _has_mapping(obj):
        assert hash(again) == hash(obj)  # models without mappings are usable as keys


def _has_mapping(obj: Any) -> bool:
    if isinstance(obj, dict):
        return True
    if isinstance(obj, tuple):
        return any(_has_mapping(x) for x in obj)
    if dataclasses.is_dataclass(obj):
        return any(_has_mapping(getattr(obj, f.name)) for f in dataclasses.fields(obj))
    return False


def test_constructors_normalise_and_check() -> None:
    assert m.Grid(size=[3, 2], obstacles=[[0, 1]]).obstacles == ((0, 1),)
    assert m.Robot(start=[1, 2]).start == (1, 2)
    sf = _instances()[-1]
    assert sf.sensors == {"s": m.Sensor(initial=True, location=None)} and sf.environment == {}
    assert m.Workspace(grid={"size": [2, 2]}).grid == m.Grid(size=(2, 2))
    for bad in (lambda: m.Robot(start=1.5), lambda: m.Robot(start=(0, 0), move_cost=0),
                lambda: m.Grid(size=(3, True)), lambda: m.Workspace(),
                lambda: m.Proposition(cells=(), near_sensor="s", robots=("r",)),
                lambda: m.Event(step=3), lambda: m.Repeat(start=0, period=0),
                lambda: m.Query(name="q", psi=None, phi="p")):
        with pytest.raises(ModelError):
            bad()
    with pytest.raises(ModelError, match="stay_cost takes an integer >= 0"):
        dataclasses.replace(m.Robot(start=(0, 0)), stay_cost=-1)


# ------------------------------------------- a small evaluator of the schema's keywords

_ANNOTATIONS = {"$schema", "$defs", "title", "description", "default"}
_KNOWN = _ANNOTATIONS | {"type", "enum", "const", "minimum", "properties", "required",
                         "additionalProperties", "minProperties", "items", "prefixItems",
                         "minItems", "maxItems", "anyOf", "$ref"}
_TYPES = {"string": lambda v: isinstance(v, str), "boolean": lambda v: isinstance(v, bool),
          "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
          "array": lambda v: isinstance(v, list), "object": lambda v: isinstance(v, dict),
          "null": lambda v: v is None}


def _keywords(s: Any) -> set[str]:
    out: set[str] = set()
    if isinstance(s, dict):
        out |= set(s)
        for k, v in s.items():
            if k in ("properties", "$defs"):
                for sub in v.values():
                    out |= _keywords(sub)
            elif k not in ("enum", "const", "default", "required"):
                out |= _keywords(v)
    elif isinstance(s, list):
        for x in s:
            out |= _keywords(x)
    return out


def _same(a: Any, b: Any) -> bool:
    return type(a) is type(b) and a == b


def _accepts(s: Any, v: Any, root: Mapping[str, Any]) -> bool:
    """Return whether JSON value ``v`` is valid under schema ``s`` (draft 2020-12 subset)."""
    if s is True:
        return True
    if s is False:
        return False
    if "$ref" in s:
        ref = s["$ref"].removeprefix("#/$defs/")
        if not _accepts(root["$defs"][ref], v, root):
            return False
    checks = [
        "type" not in s or _TYPES[s["type"]](v),
        "enum" not in s or any(_same(v, c) for c in s["enum"]),
        "const" not in s or _same(v, s["const"]),
        "anyOf" not in s or any(_accepts(x, v, root) for x in s["anyOf"]),
    ]
    if not all(checks):
        return False
    if _TYPES["integer"](v) and "minimum" in s and v < s["minimum"]:
        return False
    if isinstance(v, list):
        pre = s.get("prefixItems", [])
        if not s.get("minItems", 0) <= len(v) <= s.get("maxItems", len(v)):
            return False
        if not all(_accepts(p, x, root) for p, x in zip(pre, v, strict=False)):
            return False
        if not all(_accepts(s.get("items", True), x, root) for x in v[len(pre):]):
            return False
    if isinstance(v, dict):
        props = s.get("properties", {})
        if len(v) < s.get("minProperties", 0) or any(k not in v for k in s.get("required", ())):
            return False
        for k, x in v.items():
            sub = props.get(k, s.get("additionalProperties", True))
            if not _accepts(sub, x, root):
                return False
    return True


SCHEMA = json_schema()


def test_the_schema_uses_only_keywords_the_evaluator_knows() -> None:
    assert _keywords(SCHEMA) <= _KNOWN, _keywords(SCHEMA) - _KNOWN
    assert SCHEMA["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    # the references resolve, and every model is described
    refs = {s.removeprefix("#/$defs/") for s in json.dumps(SCHEMA).split('"') if "#/$defs/" in s}
    assert refs == set(SCHEMA["$defs"])
    assert _accepts(SCHEMA, yaml.safe_load(BASE), SCHEMA)
    assert not _accepts(SCHEMA, {**yaml.safe_load(BASE), "version": 2}, SCHEMA)


# -------------------------------------------------- random valid data, random mutations

_NAME = st.from_regex(r"[a-z][a-z0-9_]{0,5}", fullmatch=True)
_TEXT = st.text("ab !&|()FG", max_size=8)
_INT = st.integers(-3, 40)
_CELL = st.one_of(st.lists(_INT, min_size=2, max_size=3), _NAME)


@st.composite
def _spec_data(draw: st.DrawFn) -> dict[str, Any]:
    """Return plain data of a structurally valid spec file (docs/spec-format.md)."""
    opt = st.booleans()
    if draw(opt):
        grid: dict[str, Any] = {"size": draw(st.lists(st.integers(1, 9), min_size=2, max_size=3))}
        if draw(opt):
            grid["obstacles"] = draw(st.lists(_CELL, max_size=3))
        if draw(opt):
            grid["map"] = draw(st.one_of(st.none(), st.text(".#\n", max_size=6)))
        ws: dict[str, Any] = {"grid": grid}
    else:
        graph: dict[str, Any] = {"nodes": draw(st.lists(_NAME, max_size=4))}
        if draw(opt):
            graph["edges"] = draw(st.lists(st.tuples(_NAME, _NAME, _INT).map(list), max_size=3))
        if draw(opt):
            graph["directed"] = draw(st.booleans())
        ws = {"graph": graph}
    robots = draw(st.dictionaries(_NAME, st.fixed_dictionaries(
        {"start": _CELL}, optional={"motion": st.sampled_from([4, 8, 6, 26, "graph", None]),
                                    "move_cost": st.integers(1, 5),
                                    "stay_cost": st.integers(0, 5), "layer": _NAME}),
        min_size=1, max_size=3))
    where = st.one_of(st.fixed_dictionaries({"cells": st.lists(_CELL, max_size=3)}),
                      st.fixed_dictionaries({"near_sensor": _NAME}))
    props = draw(st.dictionaries(_NAME, st.tuples(where, st.lists(_NAME, min_size=1,
                                                                  max_size=2)).map(
        lambda t: {**t[0], "robots": t[1]}), max_size=3))
    sensors = draw(st.dictionaries(_NAME, st.one_of(st.booleans(), st.fixed_dictionaries(
        {"initial": st.booleans()}, optional={"location": st.one_of(st.none(), _CELL)})),
        max_size=3))
    data: dict[str, Any] = {"workspace": ws, "robots": robots, "propositions": props,
                            "sensors": sensors}
    if draw(opt):
        query = st.one_of(
            st.fixed_dictionaries({"name": _NAME, "when": _TEXT, "then": _TEXT}),
            st.fixed_dictionaries({"name": _NAME, "formula": _TEXT}))
        data["queries"] = draw(st.lists(query, max_size=3))
    else:
        data["phi"] = draw(_TEXT)
    if draw(opt):
        step = st.fixed_dictionaries({"prop": _NAME}, optional={
            "robots": st.one_of(st.none(), st.lists(_NAME, max_size=2)),
            "stay": st.integers(1, 4)})
        env = st.fixed_dictionaries({"normal": st.booleans()}, optional={
            "response": st.lists(step, max_size=2),
            "location": st.fixed_dictionaries(
                {"entries": st.lists(_CELL, min_size=1, max_size=2)},
                optional={"moves": st.sampled_from([0, 4, 8, 6, 26])})})
        data["environment"] = draw(st.dictionaries(_NAME, env, max_size=2))
    for key, value in (("version", st.just(1)), ("name", st.one_of(st.none(), _TEXT)),
                       ("events", _NAME)):
        if draw(opt):
            data[key] = draw(value)
    return data


# the mappings of the format that are models (a key there is a field name), as patterns
# over key paths: "*" is any name, "#" any list index
_MODELS: dict[tuple[str, ...], tuple[str, ...]] = {
    (): ("workspace", "robots", "propositions", "sensors"),
    ("workspace",): (), ("workspace", "grid"): ("size",), ("workspace", "graph"): ("nodes",),
    ("robots", "*"): ("start",), ("propositions", "*"): ("robots",),
    ("sensors", "*"): ("initial",), ("queries", "#"): ("name",),
    ("environment", "*"): ("normal",), ("environment", "*", "response", "#"): ("prop",),
    ("environment", "*", "location"): ("entries",),
}


def _pattern(path: tuple[Any, ...]) -> tuple[str, ...] | None:
    for pat in _MODELS:
        if len(pat) == len(path) and all(
                p == x or (p == "*" and isinstance(x, str)) or (p == "#" and isinstance(x, int))
                for p, x in zip(pat, path, strict=True)):
            return pat
    return None


def _walk(data: Any, path: tuple[Any, ...] = ()) -> list[tuple[tuple[Any, ...], Any]]:
    out = [(path, data)]
    if isinstance(data, dict):
        for k, v in data.items():
            out += _walk(v, path + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += _walk(v, path + (i,))
    return out


def _plain(obj: Any) -> Any:
    """Return a model as plain YAML data (long forms, lists)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: _plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, tuple):
        return [_plain(v) for v in obj]
    return obj


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_spec_data())
def test_random_valid_data_validates_and_round_trips(data: dict[str, Any]) -> None:
    f, issues = check_data(m.SpecFile, data)
    assert issues == [] and isinstance(f, m.SpecFile)
    assert _accepts(SCHEMA, data, SCHEMA)
    assert all(isinstance(s, m.Sensor) for s in f.sensors.values())
    for r in f.robots.values():
        assert isinstance(r.start, str) or (type(r.start) is tuple and len(r.start) in (2, 3))
    plain = _plain(f)
    assert from_data(m.SpecFile, plain) == f   # normalising again changes nothing
    assert _accepts(SCHEMA, json.loads(json.dumps(plain)), SCHEMA)


def _at(data: Any, path: tuple[Any, ...]) -> Any:
    for k in path:
        data = data[k]
    return data


def _mutate(data: dict[str, Any], choice: int, kind: int) -> tuple[dict[str, Any], Any] | None:
    """Return ``(mutated data, expectation)`` or None if ``kind`` does not apply here."""
    spots = [(p, v) for p, v in _walk(data)]
    mut = copy.deepcopy(data)
    if kind == 0:  # a wrong type: no key of the format takes a float
        p, _ = spots[1:][choice % (len(spots) - 1)]
        parent = mut
        for k in p[:-1]:
            parent = parent[k]
        parent[p[-1]] = 2.5
        if p[:-1] != ("workspace", "grid", "size") and isinstance(parent, list) and \
                len(parent) in (2, 3) and all(isinstance(x, int) for x in _at(data, p[:-1])):
            return mut, ("value", p[:-1])  # a coordinate: the cell as a whole is refused
        return mut, ("value", p)
    models = [(p, v) for p, v in spots if isinstance(v, dict) and _pattern(p) is not None]
    p, v = models[choice % len(models)]
    target = mut
    for k in p:
        target = target[k]
    if kind == 1:  # an unknown key
        target["zz_unknown"] = 1
        return mut, ("unknown", p + ("zz_unknown",))
    pat = _pattern(p)
    assert pat is not None
    required = [k for k in _MODELS[pat] if k in v]
    if not required:
        return None
    key = required[choice % len(required)]
    del target[key]
    return mut, ("missing", p + (key,))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_spec_data(), st.integers(0, 10_000), st.integers(0, 2))
def test_a_random_mutation_is_exactly_one_located_error(data: dict[str, Any], choice: int,
                                                        kind: int) -> None:
    got = _mutate(data, choice, kind)
    if got is None:
        return
    mut, (what, path) = got
    _, issues = check_data(m.SpecFile, mut)
    assert [(i.kind, i.path) for i in issues] == [(what, path)], issues
    assert not _accepts(SCHEMA, mut, SCHEMA)
    text = yaml.safe_dump(mut, sort_keys=False)
    v = validate_text(text, file="s.yaml")   # never raises
    assert len(v.errors) == 1 and v.spec is None, [str(e) for e in v.errors]
    loc = v.errors[0].location
    assert loc is not None
    _, locs = load_located(text, file="s.yaml")
    if what == "value":
        where, shown = locs.value(path), path
        assert "takes" in v.errors[0].message and "2.5" in v.errors[0].message
    else:
        shown = path if what == "unknown" else path[:-1]
        where = locs.key(shown) if shown else (1, 1)
        assert v.errors[0].message.startswith(f"{what} key {path[-1]!r}")
    assert (loc.line, loc.column) == where
    assert loc.path == (format_path(shown) or None)
