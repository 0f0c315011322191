"""Event files: a scenario's sensor events, checked against a spec.

An event file is ``{events: [...], repeat: {start, period}}`` or a bare list
of events (docs/spec-format.md); every error is located like a spec's.
"""

from __future__ import annotations

from pathlib import Path

from ltlreact.errors import SpecError, SpecErrors
from ltlreact.spec import geometry as geo
from ltlreact.spec.collector import Collector, did_you_mean, short
from ltlreact.spec.limits import Limits
from ltlreact.spec.model import Event, EventFile, Spec
from ltlreact.spec.reading import read_file
from ltlreact.spec.structure import structure
from ltlreact.spec.yamlloc import KeyPath, load_located

__all__ = ["load_event_file", "load_events"]


def _looks_like_events(data: object) -> bool:
    """Return whether ``data`` has an event file's shape (a list, or a map with ``events``)."""
    if isinstance(data, list):
        return all(isinstance(e, dict) for e in data)
    return isinstance(data, dict) and "events" in data and \
        all(isinstance(k, str) for k in data)


def load_events(path: str | Path, spec: Spec, *, limits: Limits | None = None
                ) -> tuple[Event, ...]:
    """Return the events of the event file ``path``, checked against ``spec``.

    The file is ``{events: [...]}`` or a bare list; steps strictly increase;
    every sensor exists; locations only for sensors with a location and inside
    the workspace. Raise :class:`SpecErrors` with every located error.
    """
    return load_event_file(path, spec, limits=limits).events


def load_event_file(path: str | Path, spec: Spec, *, limits: Limits | None = None
                    ) -> EventFile:
    """Return the event file ``path`` (events and ``repeat``), checked like :func:`load_events`.

    With ``repeat: {start, period}`` every event must lie before ``start + period``.
    """
    lim = limits or Limits()
    p = Path(path)
    try:
        text, _ = read_file(p, lim)
        data, locs = load_located(text, file=str(p), max_nodes=lim.max_yaml_nodes,
                                  max_depth=lim.max_depth, max_int_chars=lim.max_int_chars)
    except SpecError as exc:
        raise SpecErrors([exc]) from None
    ctx = Collector(file=str(p), locs=locs)
    if not _looks_like_events(data):
        # say what is wrong without quoting the file: it may be any file of the machine
        raise SpecErrors([SpecError(
            f"{p} is not an event file: its top level is neither a list of events nor a "
            "mapping with an `events` list", location=ctx.locs.location(()),
            hint="give a file written as docs/spec-format.md describes (events, repeat)")])
    root: KeyPath = ()
    if isinstance(data, list):
        data = {"events": data}
        locs.values[("events",)] = locs.values.get((), (1, 1))
        for k in list(locs.values):
            if k and isinstance(k[0], int):
                locs.values[("events",) + k] = locs.values[k]
        for k in list(locs.keys):
            if k and isinstance(k[0], int):
                locs.keys[("events",) + k] = locs.keys[k]
    ef = structure(ctx, data, EventFile, root)
    if ef is None:
        raise SpecErrors(ctx.errors)
    located = {n for n, s in spec.sensors.items() if s.location is not None} | {
        n for n, e in spec.environment.items() if e.location is not None}
    last = -1
    for i, ev in enumerate(ef.events):
        base: KeyPath = ("events", i)
        if ev.step <= last:
            ctx.err(base + ("step",), f"step {ev.step} does not come after step {last}",
                    "list events in strictly increasing steps; merge events of one step")
        last = max(last, ev.step)
        for s in ev.set:
            if s not in spec.sensors:
                ctx.err(base + ("set", s), f"unknown sensor {s!r}",
                        did_you_mean(s, spec.sensors, f"sensors are: {', '.join(spec.sensors)}"),
                        at_key=True)
        for s, c in ev.location.items():
            if s not in spec.sensors:
                ctx.err(base + ("location", s), f"unknown sensor {s!r}",
                        did_you_mean(s, spec.sensors, f"sensors are: {', '.join(spec.sensors)}"),
                        at_key=True)
            elif s not in located:
                ctx.err(base + ("location", s), f"sensor {s!r} has no location",
                        "give the sensor a location in the spec", at_key=True)
            elif c is not None and not geo.is_cell(spec.workspace, c):
                ctx.err(base + ("location", s), f"location {short(c)} is outside the "
                        "workspace", "give a cell of the workspace")
    if ef.repeat is not None:
        end = ef.repeat.start + ef.repeat.period
        for i, ev in enumerate(ef.events):
            if ev.step >= end:
                ctx.err(("events", i, "step"), f"step {ev.step} is after the first period "
                        f"[{ef.repeat.start}, {end}) of repeat",
                        "list the prefix and one period only; the period repeats itself")
    if ctx.errors:
        raise SpecErrors(ctx.errors)
    return ef
