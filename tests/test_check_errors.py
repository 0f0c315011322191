"""Every error class of the checker, with the expected line, column and key path."""

from __future__ import annotations

from pathlib import Path

import pytest
from spec_helpers import BASE, check_text_file, only_error, pos, where

from ltlreact.checking import check_file
from ltlreact.errors import FormulaSyntaxError, NotInFragment, SpecError
from ltlreact.spec import Limits


def test_base_spec_is_valid(tmp_path: Path) -> None:
    r = check_text_file(tmp_path, BASE)
    assert r.valid, [str(e) for e in r.errors]
    assert r.groups == (("q1", "q2"),)


def test_malformed_yaml(tmp_path: Path) -> None:
    text = BASE.replace("size: [5, 4]", "size: [5, 4")
    e = only_error(check_text_file(tmp_path, text))
    assert "malformed YAML" in e.message
    line, col, _ = where(e)
    assert line == 4  # the parser notices at the next line
    assert col is not None and col >= 1


def test_yaml_python_tag_is_refused(tmp_path: Path) -> None:
    text = BASE.replace("s: true", "s: !!python/object/apply:os.system [ls]")
    e = only_error(check_text_file(tmp_path, text))
    assert "bad YAML value" in e.message
    assert where(e)[:2] == pos(text, "!!python")


def test_duplicate_key(tmp_path: Path) -> None:
    text = BASE.replace("  t: {initial: false}", "  t: {initial: false}\n  s: false")
    e = only_error(check_text_file(tmp_path, text))
    assert "duplicate key 's'" in e.message
    assert where(e) == (*pos(text, "s: false"), "sensors.s")


def test_unknown_key(tmp_path: Path) -> None:
    text = BASE.replace("motion: 4}", "motion: 4, speed: 3}")
    e = only_error(check_text_file(tmp_path, text))
    assert e.message == "unknown key 'speed'"
    assert e.hint is not None and "move_cost" in e.hint
    assert where(e) == (*pos(text, "speed"), "robots.r1.speed")


def test_missing_key(tmp_path: Path) -> None:
    text = BASE.replace("  b: {cells: [[4, 0]], robots: [r1, r2]}", "  b: {cells: [[4, 0]]}")
    e = only_error(check_text_file(tmp_path, text))
    assert "missing key 'robots'" in e.message
    assert where(e) == (*pos(text, "b: {"), "propositions.b")


def test_missing_top_level_section(tmp_path: Path) -> None:
    text = BASE.replace("sensors:\n  s: true\n  t: {initial: false}\n", "")
    r = check_text_file(tmp_path, text)
    assert not r.valid
    assert any("missing key 'sensors'" in e.message for e in r.errors)


def test_wrong_type(tmp_path: Path) -> None:
    text = BASE.replace("stay_cost: 1", "stay_cost: cheap")
    e = only_error(check_text_file(tmp_path, text))
    assert "integer" in e.message
    assert where(e) == (*pos(text, "cheap"), "robots.r2.stay_cost")


def test_all_structural_errors_at_once(tmp_path: Path) -> None:
    text = BASE.replace("stay_cost: 1", "stay_cost: cheap").replace("motion: 4}", "motion: 5}")
    r = check_text_file(tmp_path, text)
    paths = {e.location.path for e in r.errors if e.location}
    assert {"robots.r2.stay_cost", "robots.r1.motion"} <= paths


def test_duplicate_name_across_sections(tmp_path: Path) -> None:
    text = BASE.replace("  t: {initial: false}", "  a: {initial: false}")
    e = only_error(check_text_file(tmp_path, text))
    assert "name 'a' is used for a sensor and a proposition" in e.message
    assert where(e) == (*pos(text, "a: {initial"), "sensors.a")


def test_duplicate_query_name(tmp_path: Path) -> None:
    text = BASE.replace("name: q2", "name: q1")
    e = only_error(check_text_file(tmp_path, text))
    assert "duplicate query name 'q1'" in e.message
    assert where(e) == (*pos(text, "q1", 1), "queries[1].name")


# Spot 2.13 reads X1 as the atomic proposition "X1", so X1 is accepted.
@pytest.mark.parametrize("name", ["Goal", "Fire", "GF", "Xa", "'true'"])
def test_name_spot_would_misread(tmp_path: Path, name: str) -> None:
    text = BASE.replace("  h: {", f"  {name}: {{").replace("start: h", f"start: {name}")
    bare = name.strip("'")
    r = check_text_file(tmp_path, text)
    e = r.errors[0]
    assert "misread by Spot" in e.message and e.hint and "rename" in e.hint
    assert where(e) == (*pos(text, f"{name}: {{"), f"propositions.{bare}")


def test_invalid_name(tmp_path: Path) -> None:
    text = BASE.replace("  t: {initial: false}", "  t-1: {initial: false}")
    e = only_error(check_text_file(tmp_path, text))
    assert "not a valid name" in e.message
    assert where(e) == (*pos(text, "t-1"), "sensors.t-1")


def test_start_on_obstacle(tmp_path: Path) -> None:
    text = BASE.replace("start: [0, 0]", "start: [2, 2]")
    e = only_error(check_text_file(tmp_path, text))
    assert "starts on the obstacle" in e.message
    assert where(e) == (*pos(text, "[2, 2]", 1), "robots.r1.start")


def test_start_outside_grid(tmp_path: Path) -> None:
    text = BASE.replace("start: [0, 0]", "start: [7, 0]")
    e = only_error(check_text_file(tmp_path, text))
    assert "outside the workspace" in e.message
    assert where(e) == (*pos(text, "[7, 0]"), "robots.r1.start")


def test_start_unknown_proposition(tmp_path: Path) -> None:
    text = BASE.replace("start: h", "start: home")
    e = only_error(check_text_file(tmp_path, text))
    assert "neither a cell nor a proposition" in e.message
    assert where(e) == (*pos(text, "home"), "robots.r2.start")


def test_motion_not_fitting_grid(tmp_path: Path) -> None:
    text = BASE.replace("motion: 8", "motion: 26")
    e = only_error(check_text_file(tmp_path, text))
    assert "does not fit a 2-D grid" in e.message
    assert where(e) == (*pos(text, "26"), "robots.r2.motion")


def test_proposition_cell_on_obstacle(tmp_path: Path) -> None:
    text = BASE.replace("a: {cells: [[0, 3]]", "a: {cells: [[0, 3], [2, 2]]")
    e = only_error(check_text_file(tmp_path, text))
    assert "is an obstacle" in e.message
    assert where(e) == (*pos(text, "[2, 2]", 1), "propositions.a.cells[1]")


def test_proposition_unreachable(tmp_path: Path) -> None:
    # wall off the top-left corner cell (0, 3) from r1 (4-neighbour)
    text = BASE.replace("obstacles: [[2, 2]]", "obstacles: [[2, 2], [0, 2], [1, 3]]")
    e = only_error(check_text_file(tmp_path, text))
    assert "reachable" in e.message and "r1" in e.message
    assert where(e) == (*pos(text, "[[0, 3]]"), "propositions.a.cells")


def test_unknown_robot_of_proposition(tmp_path: Path) -> None:
    text = BASE.replace("robots: [r1, r2]}", "robots: [r1, r9]}")
    e = only_error(check_text_file(tmp_path, text))
    assert "unknown robot 'r9'" in e.message
    assert where(e) == (*pos(text, "r9"), "propositions.b.robots[1]")


def test_formula_syntax_error(tmp_path: Path) -> None:
    text = BASE.replace('"F a & F b"', '"F a & (F b"')
    e = only_error(check_text_file(tmp_path, text))
    assert isinstance(e, FormulaSyntaxError)
    assert where(e) == (*pos(text, '"F a & (F b"'), "queries[0].then")


def test_whole_formula_not_in_fragment(tmp_path: Path) -> None:
    text = BASE.replace('{name: q2, when: "!s", then: "F h"}',
                        '{name: q2, formula: "G(!s -> F h)"}')
    e = only_error(check_text_file(tmp_path, text))
    assert isinstance(e, NotInFragment)
    assert where(e) == (*pos(text, '"G(!s'), "queries[1].formula")


@pytest.mark.parametrize("formula", ["G(!s -> F((F h) W s))", "G(s | F(F h W s))",
                                     "□(¬s ⇒ ◇((◇ h) W s))"])
def test_whole_formula_in_fragment_up_to_normalisation(tmp_path: Path, formula: str) -> None:
    text = BASE.replace('{name: q2, when: "!s", then: "F h"}',
                        f'{{name: q2, formula: "{formula}"}}')
    r = check_text_file(tmp_path, text)
    assert r.valid, [str(e) for e in r.errors]
    assert r.spec is not None and r.spec.query("q2").phi == "Fh"


def test_psi_not_boolean(tmp_path: Path) -> None:
    text = BASE.replace('when: "s"', 'when: "F s"')
    e = only_error(check_text_file(tmp_path, text))
    assert isinstance(e, NotInFragment) and "not Boolean" in e.message
    assert where(e) == (*pos(text, '"F s"'), "queries[0].when")


def test_psi_uses_proposition(tmp_path: Path) -> None:
    text = BASE.replace('when: "s"', 'when: "s & a"')
    e = only_error(check_text_file(tmp_path, text))
    assert "uses the proposition 'a'" in e.message
    assert where(e) == (*pos(text, '"s & a"'), "queries[0].when")


def test_phi_uses_sensor(tmp_path: Path) -> None:
    text = BASE.replace('then: "F a & F b"', 'then: "F a & F t"')
    e = only_error(check_text_file(tmp_path, text))
    assert "uses the sensor 't'" in e.message
    assert where(e) == (*pos(text, '"F a & F t"'), "queries[0].then")


def test_unknown_name_in_formula(tmp_path: Path) -> None:
    text = BASE.replace('then: "F a & F b"', 'then: "F a & F c"')
    e = only_error(check_text_file(tmp_path, text))
    assert "unknown name 'c'" in e.message
    assert where(e) == (*pos(text, '"F a & F c"'), "queries[0].then")


def test_phi_unsatisfiable(tmp_path: Path) -> None:
    text = BASE.replace('then: "F a & F b"', 'then: "F a & G !a"')
    e = only_error(check_text_file(tmp_path, text))
    assert "unsatisfiable" in e.message
    assert where(e) == (*pos(text, '"F a & G !a"'), "queries[0].then")


def test_phi_that_can_hold_but_never_forever(tmp_path: Path) -> None:
    # a & X !a is satisfiable, but FG(a & X !a) is not: no plan can serve it
    text = BASE.replace('then: "F a & F b"', 'then: "a & X !a"')
    e = only_error(check_text_file(tmp_path, text))
    assert "FG(" in e.message and "unsatisfiable" in e.message and "can hold" in e.message
    assert where(e) == (*pos(text, '"a & X !a"'), "queries[0].then")


def test_phi_satisfiable_but_no_run(tmp_path: Path) -> None:
    # r1 alone cannot stay forever at both a and b (different cells)
    text = BASE.replace('then: "F a & F b"', 'then: "F G a & F G (b | a) & F G !b"')
    assert check_text_file(tmp_path, text).valid
    text = BASE.replace('robots: [r1, r2]}', 'robots: [r1]}').replace(
        'then: "F a & F b"', 'then: "F G a & F G b"')
    e = only_error(check_text_file(tmp_path, text))
    assert "no infinite run" in e.message and "r1" in e.message
    assert where(e) == (*pos(text, '"F G a & F G b"'), "queries[0].then")


def test_grid_too_large(tmp_path: Path) -> None:
    text = BASE.replace("size: [5, 4]", "size: [5000, 4000]")
    e = only_error(check_text_file(tmp_path, text))
    assert "over the limit" in e.message
    assert where(e) == (*pos(text, "[5000, 4000]"), "workspace.grid.size")


def test_formula_too_long(tmp_path: Path) -> None:
    long = " & ".join(["F a"] * 2000)
    text = BASE.replace('"F a & F b"', f'"{long}"')
    e = only_error(check_text_file(tmp_path, text))
    assert "over the limit" in e.message
    assert where(e)[2] == "queries[0].then"


def test_file_too_large(tmp_path: Path) -> None:
    p = tmp_path / "big.yaml"
    p.write_text(BASE + "#" * (1 << 20) + "\n", encoding="utf-8")
    e = only_error(check_file(p))
    assert "over the limit" in e.message and e.location and e.location.file == str(p)


def test_alias_bomb_is_bounded(tmp_path: Path) -> None:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [*a{i - 1}, *a{i - 1}, *a{i - 1}, *a{i - 1}, *a{i - 1}, "
              f"*a{i - 1}, *a{i - 1}, *a{i - 1}, *a{i - 1}, *a{i - 1}]" for i in range(1, 9)]
    e = only_error(check_text_file(tmp_path, "\n".join(lines) + "\n"))
    assert "more than" in e.message and "YAML nodes" in e.message


def test_translation_limit(tmp_path: Path) -> None:
    # over spot_adapter.SUBPROCESS_SIZE nodes, so it runs in a child with the time limit
    big = " & ".join(f"G(a -> F(b & X(a U b))) & (a U (b U (a W b{i})))" for i in range(6))
    props = "".join(f"  b{i}: {{cells: [[4, 0]], robots: [r1]}}\n" for i in range(6))
    text = BASE.replace("sensors:", props + "sensors:").replace('"F a & F b"', f'"{big}"')
    p = tmp_path / "spec.yaml"
    p.write_text(text, encoding="utf-8")
    r = check_file(p, limits=Limits(translate_timeout=1e-6))
    e = only_error(r)
    assert "did not finish" in e.message
    assert where(e)[2] == "queries[0].then"


def test_events_file_missing(tmp_path: Path) -> None:
    text = BASE + "events: nowhere.yaml\n"
    e = only_error(check_text_file(tmp_path, text))
    assert "not found" in e.message
    assert where(e) == (*pos(text, "nowhere.yaml"), "events")


def test_event_file_errors_are_located_in_it(tmp_path: Path) -> None:
    ev = "events:\n  - {step: 5, set: {s: false}}\n  - {step: 5, set: {zz: true}}\n"
    (tmp_path / "ev.yaml").write_text(ev, encoding="utf-8")
    r = check_text_file(tmp_path, BASE + "events: ev.yaml\n")
    assert not r.valid
    got = {(e.location.file, e.location.path, e.location.line, e.location.column)
           for e in r.errors if e.location}
    f = str(tmp_path / "ev.yaml")
    assert (f, "events[1].step", *pos(ev, "5", 1)) in got
    assert (f, "events[1].set.zz", *pos(ev, "zz")) in got


def test_near_sensor_needs_location(tmp_path: Path) -> None:
    text = BASE.replace("  b: {cells: [[4, 0]], robots: [r1, r2]}",
                        "  b: {near_sensor: t, robots: [r1, r2]}")
    e = only_error(check_text_file(tmp_path, text))
    assert "has no location" in e.message
    assert where(e) == (*pos(text, "near_sensor: t") [:1], pos(text, "t, robots")[1],
                        "propositions.b.near_sensor")


def test_map_shape(tmp_path: Path) -> None:
    text = BASE.replace("obstacles: [[2, 2]]", 'map: "....\\n.....\\n.....\\n....."')
    e = only_error(check_text_file(tmp_path, text))
    assert "4 lines of 5 characters" in e.message
    assert where(e) == (*pos(text, '"....'), "workspace.grid.map")


def test_environment_unknown_sensor_and_bad_robot(tmp_path: Path) -> None:
    text = BASE + ("environment:\n  zz: {normal: true}\n"
                   "  s: {normal: true, response: [{prop: a, robots: [r2]}]}\n")
    r = check_text_file(tmp_path, text)
    msgs = {(e.message, where(e)) for e in r.errors}
    assert ("unknown sensor 'zz'", (*pos(text, "zz"), "environment.zz")) in msgs
    assert ("robot r2 cannot make a true",
            (*pos(text, "r2]}]"), "environment.s.response[0].robots[0]")) in msgs


def test_phi_split_into_queries(tmp_path: Path) -> None:
    q = 'phi: "G(s -> F((F a & F b) W !s)) & G(!s -> F((F h) W s))"\n'
    text = BASE[: BASE.index("queries:")] + q
    r = check_text_file(tmp_path, text)
    assert r.valid, [str(e) for e in r.errors]
    assert r.spec is not None
    assert [(x.name, x.psi, x.phi) for x in r.spec.queries] == [
        ("phi1", "s", "Fa & Fb"), ("phi2", "!s", "Fh")]


def test_phi_not_a_conjunction_of_queries(tmp_path: Path) -> None:
    text = BASE[: BASE.index("queries:")] + 'phi: "G(s -> F a) | G(a)"\n'
    r = check_text_file(tmp_path, text)
    assert not r.valid
    assert all(isinstance(e, SpecError) and e.location and e.location.path == "phi"
               for e in r.errors)


def test_unreadable_file_is_reported_not_raised(tmp_path: Path) -> None:
    p = tmp_path / "bin.yaml"
    p.write_bytes(b"\xff\xfe\x00bad")
    e = only_error(check_file(p))
    assert "UTF-8" in e.message


# -- shared start cells; "did you mean" for unknown names ----------------------------------

SHARED_START = """\
workspace: {grid: {size: [4, 1]}}
robots:
  r1: {start: [0, 0]}
  r2: {start: [0, 0]}
propositions:
  p: {cells: [[3, 0]], robots: [r1]}
sensors:
  s: true
queries:
  - {name: q1, when: "s", then: "F p"}
"""


def test_ground_robots_sharing_a_start_cell_are_rejected(tmp_path: Path) -> None:
    e = only_error(check_text_file(tmp_path, SHARED_START))
    assert "r1" in e.message and "r2" in e.message and "[0, 0]" in e.message
    assert where(e) == (*pos(SHARED_START, "[0, 0]", 1), "robots.r2.start")
    assert e.location is not None and e.location.file == str(tmp_path / "spec.yaml")
    assert e.hint is not None and "start cell of its own" in e.hint


def test_a_start_given_as_a_proposition_is_compared_by_its_cell(tmp_path: Path) -> None:
    text = SHARED_START.replace("r2: {start: [0, 0]}", "r2: {start: home}").replace(
        "  p: {", "  home: {cells: [[0, 0]], robots: [r2]}\n  p: {")
    e = only_error(check_text_file(tmp_path, text))
    assert "robots r1 and r2" in e.message and "'home'" in e.message
    assert where(e)[2] == "robots.r2.start"


def test_robots_of_different_layers_may_share_a_start_cell(tmp_path: Path) -> None:
    text = SHARED_START.replace("r2: {start: [0, 0]}", "r2: {start: [0, 0], layer: air}")
    r = check_text_file(tmp_path, text)
    assert r.valid, [str(e) for e in r.errors]


def test_unknown_proposition_in_a_formula_suggests_the_closest(tmp_path: Path) -> None:
    text = BASE.replace("  a: {cells: [[0, 3]], robots: [r1]}",
                        "  alpha: {cells: [[0, 3]], robots: [r1]}").replace(
        'then: "F a & F b"', 'then: "F alpah & F b"')
    e = only_error(check_text_file(tmp_path, text))
    assert "unknown name 'alpah'" in e.message
    assert e.hint is not None and e.hint.startswith("did you mean 'alpha'?")
    assert where(e) == (*pos(text, '"F alpah & F b"'), "queries[0].then")


def test_unknown_key_suggests_the_closest(tmp_path: Path) -> None:
    text = BASE.replace("motion: 4}", "motoin: 4}")
    e = only_error(check_text_file(tmp_path, text))
    assert e.message == "unknown key 'motoin'"
    assert e.hint is not None and e.hint.startswith("did you mean 'motion'?")
    assert where(e) == (*pos(text, "motoin"), "robots.r1.motoin")


def test_unknown_names_elsewhere_suggest_the_closest(tmp_path: Path) -> None:
    text = BASE.replace("robots: [r1, r2]}", "robots: [r1, rr2]}").replace(
        "  t: {initial: false}", "  t: {initial: false}\n  smoke: false") + (
        "environment:\n  smokey: {normal: false}\n")
    r = check_text_file(tmp_path, text)
    hints = {where(e)[2]: e.hint for e in r.errors}
    assert hints["propositions.b.robots[1]"].startswith("did you mean 'r2'?")
    assert hints["environment.smokey"].startswith("did you mean 'smoke'?")


def test_unknown_sensor_in_an_event_file_suggests_the_closest(tmp_path: Path) -> None:
    from ltlreact.errors import SpecErrors
    from ltlreact.spec import load_event_file

    text = BASE.replace("  t: {initial: false}", "  t: {initial: false}\n  smoke: false")
    r = check_text_file(tmp_path, text)
    assert r.valid and r.spec is not None, [str(e) for e in r.errors]
    p = tmp_path / "ev.yaml"
    ev = "events:\n  - {step: 3, set: {smoek: true}}\n"
    p.write_text(ev, encoding="utf-8")
    with pytest.raises(SpecErrors) as info:
        load_event_file(p, r.spec)
    e = only_one(info.value.errors)
    assert e.message == "unknown sensor 'smoek'"
    assert e.location is not None and e.location.file == str(p)
    assert where(e) == (*pos(ev, "smoek"), "events[0].set.smoek")
    assert e.hint is not None and e.hint.startswith("did you mean 'smoke'?")
    # an unknown key of an event file, too
    p.write_text("events:\n  - {step: 3, sett: {s: true}}\n", encoding="utf-8")
    with pytest.raises(SpecErrors) as info:
        load_event_file(p, r.spec)
    e = only_one(info.value.errors)
    assert e.message == "unknown key 'sett'" and where(e)[2] == "events[0].sett"
    assert e.hint is not None and e.hint.startswith("did you mean 'set'?")


def only_one(errors: list[SpecError]) -> SpecError:
    assert len(errors) == 1, [str(e) for e in errors]
    return errors[0]


def test_unknown_query_name_suggests_the_closest(tmp_path: Path) -> None:
    r = check_text_file(tmp_path, BASE)
    assert r.spec is not None
    with pytest.raises(KeyError, match=r"unknown query 'q11'; did you mean 'q1'\?"):
        r.spec.query("q11")
