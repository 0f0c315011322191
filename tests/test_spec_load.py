"""load_spec, the Spec model, events and the JSON Schema."""

from __future__ import annotations

import dataclasses
import hashlib
from pathlib import Path

import pytest
from spec_helpers import BASE

from ltlreact.errors import SpecErrors
from ltlreact.spec import json_schema, load_events, load_spec


def test_load_surveillance() -> None:
    p = Path("examples/surveillance/spec.yaml")
    spec = load_spec(p)
    assert list(spec.robots) == ["r1", "r2", "r3"]
    assert spec.robots["r1"].start == (4, 0) and spec.robots["r1"].motion == 4
    assert spec.robots["r3"].stay_cost == 1 and spec.robots["r3"].layer == "air"
    assert spec.sensors["intrusion"].initial is False and spec.sensors["b1"].initial is True
    assert spec.propositions["follow"].near_sensor == "intrusion"
    assert spec.source == p and spec.events_path == p.parent / "events.yaml"
    assert spec.sha256 == hashlib.sha256(p.read_bytes()).hexdigest()
    assert spec.query("phi3").psi == "intrusion & (b1 | b2)"
    assert set(spec.environment) == {"b1", "b2", "b3", "intrusion"}
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.name = "other"  # type: ignore[misc]
    with pytest.raises(KeyError):
        spec.query("nope")


def test_load_spec_raises_all_errors(tmp_path: Path) -> None:
    p = tmp_path / "s.yaml"
    p.write_text(BASE.replace("stay_cost: 1", "stay_cost: -1").replace("motion: 4}", "motion: 5}"),
                 encoding="utf-8")
    with pytest.raises(SpecErrors) as info:
        load_spec(p)
    assert {e.location.path for e in info.value.errors if e.location} == {
        "robots.r1.motion", "robots.r2.stay_cost"}


def test_load_spec_missing_file(tmp_path: Path) -> None:
    with pytest.raises(SpecErrors, match="cannot read"):
        load_spec(tmp_path / "none.yaml")


def test_surveillance_events() -> None:
    spec = load_spec("examples/surveillance/spec.yaml")
    assert spec.events_path is not None
    ev = load_events(spec.events_path, spec)
    # the bundled events keep the environment assumption: the intruder is lost through the
    # model's own response, not by an event (docs/closed-loop.md)
    assert [e.step for e in ev] == [47, 60, 78]
    # the intruder enters at the open corner (0, 10) (an entry) and moves to (0, 9)
    assert ev[0].set == {"intrusion": True} and ev[0].location == {"intrusion": (0, 10)}
    assert ev[1].set == {} and ev[1].location == {"intrusion": (0, 9)}
    assert ev[2].set == {"b3": False}


def test_the_papers_literal_events() -> None:
    spec = load_spec("examples/surveillance/spec.yaml")
    ev = load_events(spec.source.parent / "events-paper.yaml", spec)
    assert [e.step for e in ev] == [47, 60, 72, 78]
    # step 72: "r2 assumes that the intruder is lost" (Sec. IV-A), an event of its own
    assert ev[2].set == {"intrusion": False} and ev[2].location == {"intrusion": None}
    assert ev[3].set == {"b3": False}


def test_warehouse_events() -> None:
    spec = load_spec("examples/warehouse/spec.yaml")
    assert spec.events_path is not None
    ev = load_events(spec.events_path, spec)
    assert [(e.step, dict(e.set)) for e in ev] == [
        (10, {"i2": True}), (20, {"d1": True}), (79, {"i3": True}), (96, {"i1": True})]


def test_events_bare_list_and_errors(tmp_path: Path) -> None:
    spec = load_spec("examples/surveillance/spec.yaml")
    p = tmp_path / "e.yaml"
    p.write_text("- {step: 3, set: {b1: false}}\n- {step: 9, location: {b1: [1, 1]}}\n",
                 encoding="utf-8")
    with pytest.raises(SpecErrors) as info:
        load_events(p, spec)
    (e,) = info.value.errors
    assert "has no location" in e.message and e.location is not None
    assert (e.location.line, e.location.path) == (2, "events[1].location.b1")


def test_json_schema_covers_the_format() -> None:
    s = json_schema()
    defs = s["$defs"]
    assert set(defs["Robot"]["properties"]) == {"start", "motion", "move_cost", "stay_cost",
                                                "layer"}
    assert set(defs["Proposition"]["properties"]) == {"cells", "near_sensor", "robots"}
    assert set(defs["QueryEntry"]["properties"]) == {"name", "when", "then", "formula"}
    assert "graph" in defs["Workspace"]["properties"]
