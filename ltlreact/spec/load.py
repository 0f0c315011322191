"""Check a spec's text layer by layer, collecting every located error; load spec files.

:func:`validate_text` runs the layers in order and stops at the first layer
that fails, reporting every error of that layer at once:

1. the size bound, safe YAML with duplicate-key detection
   (:mod:`~ltlreact.spec.yamlloc`);
2. structure: unknown or missing keys, wrong types (:mod:`~ltlreact.spec.structure`);
3. names, workspace, robots, propositions, sensors and environment
   (:mod:`~ltlreact.spec.sections`);
4. queries (:mod:`~ltlreact.spec.queries`), then the bundled event file
   (:mod:`~ltlreact.spec.events`).

The checks that need the planner (product emptiness) run above this package,
in :mod:`ltlreact.checking`, on the spec and the query locations of a
:class:`Validation`. Errors are :class:`~ltlreact.errors.SpecError` (or its
subclasses :class:`~ltlreact.errors.FormulaSyntaxError` and
:class:`~ltlreact.errors.NotInFragment`) located by file, 1-based line and
column, and key path such as ``queries[2].then``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from ltlreact.errors import Location, SpecError, SpecErrors
from ltlreact.spec.collector import Collector, short
from ltlreact.spec.events import load_events
from ltlreact.spec.limits import Limits
from ltlreact.spec.model import Spec, SpecFile
from ltlreact.spec.queries import check_queries
from ltlreact.spec.reading import digest, read_file
from ltlreact.spec.sections import (
    check_environment,
    check_names,
    check_propositions,
    check_robots,
    check_sensors,
    check_workspace,
)
from ltlreact.spec.structure import structure
from ltlreact.spec.yamlloc import Locations, load_located

__all__ = ["Validation", "check_text", "load_spec", "validate_file", "validate_text"]


@dataclass(frozen=True)
class Validation:
    """What the checks of this package found in one spec text.

    ``spec`` is set once every layer has run (``errors`` may then still hold
    the event-count bound); the checks above the package run on it, placing
    their errors at ``phi_locations[query name]``.
    """

    errors: tuple[SpecError, ...] = ()
    spec: Spec | None = None
    phi_locations: Mapping[str, Location] = field(default_factory=dict)

    @property
    def valid(self) -> bool:
        """Return whether the spec passed every check of this package."""
        return self.spec is not None and not self.errors


def validate_text(text: str, *, file: str | None = None, base_dir: Path | None = None,
                  limits: Limits | None = None, sha256: str | None = None) -> Validation:
    """Check spec ``text``; never raise for bad input.

    ``base_dir`` resolves the ``events`` path (default: the file's directory).
    """
    lim = limits or Limits()
    ctx = Collector(file=file, locs=Locations(file=file))
    raw = text.encode("utf-8", "surrogatepass")
    if len(raw) > lim.max_bytes:
        ctx.err((), f"the spec has {len(raw)} bytes, over the limit of {lim.max_bytes}",
                "split it, or describe large obstacle areas with a map")
        return Validation(tuple(ctx.errors))
    try:
        data, locs = load_located(text, file=file, max_nodes=lim.max_yaml_nodes,
                                  max_depth=lim.max_depth, max_int_chars=lim.max_int_chars)
    except SpecError as exc:
        return Validation((exc,))
    ctx.locs = locs
    f = structure(ctx, data, SpecFile)
    if f is None:
        return Validation(tuple(ctx.errors))
    check_names(ctx, f)
    ws_ok = check_workspace(ctx, f, lim)
    if ctx.errors or not ws_ok:
        return Validation(tuple(ctx.errors))
    robots = check_robots(ctx, f, lim)
    check_propositions(ctx, f, robots, lim)
    sensors = check_sensors(ctx, f, lim)
    check_environment(ctx, f)
    if ctx.errors:
        return Validation(tuple(ctx.errors))
    queries = check_queries(ctx, f, lim)
    events_path: Path | None = None
    if f.events is not None:
        root = base_dir if base_dir is not None else (
            Path(file).parent if file else Path.cwd())
        events_path = _events_file(ctx, root, f.events, lim)
    if ctx.errors:
        return Validation(tuple(ctx.errors))
    spec = Spec(name=f.name, workspace=f.workspace, robots=robots,
                propositions=dict(f.propositions), sensors=sensors,
                queries=tuple(q for q, _ in queries), environment=dict(f.environment),
                events_path=events_path, source=Path(file) if file else None,
                sha256=sha256 or digest(raw))
    if events_path is not None and not _events_ok(ctx, spec, events_path, lim):
        return Validation(tuple(ctx.errors))
    return Validation(tuple(ctx.errors), spec,
                      {q.name: ctx.locs.location(path) for q, path in queries})


def _events_file(ctx: Collector, root: Path, events: str, lim: Limits) -> Path | None:
    """Return the path of the ``events`` file; record an error if it cannot be one."""
    parts = events.replace("\\", "/").split("/")
    longest = max((len(x.encode("utf-8", "surrogatepass")) for x in parts), default=0)
    if len(events) > lim.max_path_chars or longest > lim.max_name_bytes:
        ctx.err(("events",), f"the events path has {len(events)} characters"
                + (f" and a name of {longest} bytes" if longest > lim.max_name_bytes else "")
                + f", over the limit of {lim.max_path_chars} characters and "
                f"{lim.max_name_bytes} bytes per name", "give a short path relative to "
                "the spec file")
        return None
    path = root / events
    if not lim.allow_outside_paths and "\0" not in events and not _inside(root, path):
        ctx.err(("events",), f"event file {short(events)} is outside the spec's folder "
                f"{root}", "move the event file into the spec's folder (or below it); "
                "`ltlreact check --allow-outside-paths` accepts it where it is")
        return None
    try:
        found = "\0" not in events and path.is_file()
    except (OSError, ValueError) as exc:
        why = getattr(exc, "strerror", None) or str(exc)
        ctx.err(("events",), f"event file {short(events)} cannot be looked up: {why}",
                "give a path relative to the spec file")
        return None
    if not found:
        ctx.err(("events",), f"event file {short(events)} not found (looked for {path})",
                "give a path relative to the spec file")
    return path


def _inside(root: Path, path: Path) -> bool:
    """Return whether ``path`` (symbolic links followed) lies in ``root``'s folder tree."""
    try:
        return path.resolve().is_relative_to(root.resolve())
    except (OSError, ValueError, RuntimeError):
        return False


def _events_ok(ctx: Collector, spec: Spec, events_path: Path, lim: Limits) -> bool:
    """Check the bundled event file; return False if it cannot be loaded."""
    try:
        events = load_events(events_path, spec, limits=lim)
    except SpecErrors as exc:
        ctx.errors.extend(exc.errors)
        return False
    if len(events) > lim.max_events:
        ctx.err(("events",), f"the event file has {len(events)} events, over the limit",
                "split the scenario")
    return True


def validate_file(path: str | Path, *, limits: Limits | None = None) -> Validation:
    """Read and check the spec file ``path``; never raise for a bad or unreadable file."""
    lim = limits or Limits()
    p = Path(path)
    try:
        text, data = read_file(p, lim)
    except SpecError as exc:
        return Validation((exc,))
    return validate_text(text, file=str(p), limits=lim, sha256=digest(data))


def check_text(text: str, *, file: str | None = None, base_dir: Path | None = None,
               limits: Limits | None = None, sha256: str | None = None
               ) -> tuple[Spec | None, list[SpecError], list[str]]:
    """Check spec ``text``; return ``(spec or None, errors, notes)``; never raise for bad input.

    Runs every check but the planner's (see :func:`ltlreact.checking.check_text`),
    so ``notes`` is empty. ``base_dir`` resolves the ``events`` path.
    """
    v = validate_text(text, file=file, base_dir=base_dir, limits=limits, sha256=sha256)
    return (v.spec if v.valid else None), list(v.errors), []


def load_spec(path: str | Path, *, limits: Limits | None = None) -> Spec:
    """Return the checked spec of ``path``; raise :class:`SpecErrors` with every located error.

    Every check of ``ltlreact check`` runs except the product-emptiness check,
    which explores the robots' product with each query's automaton and is
    left to :func:`ltlreact.checking.check_file` / ``ltlreact check``.
    """
    v = validate_file(path, limits=limits)
    if v.spec is None or v.errors:
        raise SpecErrors(list(v.errors))
    return v.spec
