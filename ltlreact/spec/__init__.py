"""Spec files: models, located loading and every check that needs no planner (docs/spec-format.md).

This package is the bottom layer: it imports only :mod:`ltlreact.errors`,
:mod:`ltlreact.logic` (the Spot adapter), the standard library and
PyYAML. The checks that need the planner, and ``check_file`` with the groups
that ``ltlreact check`` prints, are in :mod:`ltlreact.checking`.

Modules: :mod:`~ltlreact.spec.model` (the models, frozen dataclasses checked when
built), :mod:`~ltlreact.spec.fields` (the declared fields that check data and
give the JSON Schema),
:mod:`~ltlreact.spec.yamlloc` (located YAML), :mod:`~ltlreact.spec.geometry`
(cells, obstacles, reachability), :mod:`~ltlreact.spec.limits`,
:mod:`~ltlreact.spec.reading` (files within the size bound),
:mod:`~ltlreact.spec.collector` (located errors),
:mod:`~ltlreact.spec.structure` (YAML onto the models),
:mod:`~ltlreact.spec.sections` and :mod:`~ltlreact.spec.queries` (the rules),
:mod:`~ltlreact.spec.events` (event files), :mod:`~ltlreact.spec.load` (the
layers in order).

Public API (others code against these names):

- :func:`load_spec` ``(path) -> Spec``: raise :class:`~ltlreact.errors.SpecErrors`
  holding every located error.
- :func:`check_text` ``(text) -> (spec or None, errors, notes)``: never raise for bad input.
- :func:`validate_file` / :func:`validate_text` ``-> Validation``: the same
  checks, keeping the spec and query locations for the checks above.
- :class:`Spec` (frozen): ``.robots``, ``.propositions``, ``.sensors``,
  ``.queries`` (each :class:`Query` with ``.name``, ``.psi``, ``.phi`` in
  Spot's syntax), ``.environment``, ``.events_path``, ``.source``, ``.sha256``.
- :func:`load_events` ``(path, spec) -> tuple[Event, ...]``; :func:`load_event_file`.
- :func:`json_schema`: the JSON Schema of the file format.
- :class:`Limits`, :func:`did_you_mean`, :func:`error_json`, :func:`split_conjunction`.

>>> spec = load_spec("examples/surveillance/spec.yaml")
>>> [q.name for q in spec.queries]
['phi1', 'phi2', 'phi3', 'phi4', 'phi5', 'phi6']
>>> spec.query("phi6").psi, spec.query("phi6").phi
('!b3', 'Fp10')
"""

from __future__ import annotations

from ltlreact.spec.collector import did_you_mean, error_json
from ltlreact.spec.events import load_event_file, load_events
from ltlreact.spec.limits import Limits
from ltlreact.spec.load import Validation, check_text, load_spec, validate_file, validate_text
from ltlreact.spec.model import (
    Event,
    Proposition,
    Query,
    Robot,
    Sensor,
    Spec,
    SpecFile,
    Workspace,
    json_schema,
)
from ltlreact.spec.queries import split_conjunction

__all__ = [
    "Event",
    "Limits",
    "Proposition",
    "Query",
    "Robot",
    "Sensor",
    "Spec",
    "SpecFile",
    "Validation",
    "Workspace",
    "check_text",
    "did_you_mean",
    "error_json",
    "json_schema",
    "load_event_file",
    "load_events",
    "load_spec",
    "split_conjunction",
    "validate_file",
    "validate_text",
]
