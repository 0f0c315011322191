"""Mapping loaded YAML onto the pydantic models, with every error located.

:func:`structure` validates plain data against a model and turns each of
pydantic's errors into a located one: an unknown key at the key (with the
allowed keys of that mapping), a missing key at its parent, a bad value at
the value.
"""

from __future__ import annotations

import types
import typing
from collections.abc import Iterable
from typing import Any

import pydantic
from pydantic import BaseModel

from ltlreact.spec.collector import Collector, did_you_mean, short
from ltlreact.spec.model import SpecFile
from ltlreact.spec.yamlloc import KeyPath, format_path

__all__ = ["structure"]


def _unwrap(tp: Any) -> list[Any]:
    """Return the model classes / containers reachable inside annotation ``tp``."""
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        return _unwrap(typing.get_args(tp)[0])
    if origin in (typing.Union, types.UnionType):
        return [x for a in typing.get_args(tp) for x in _unwrap(a)]
    return [tp]


def _model_at(path: KeyPath, root: type[BaseModel] = SpecFile) -> type[BaseModel] | None:
    """Return the model class that describes the mapping at ``path`` of a ``root`` file."""
    cur: list[Any] = [root]
    for part in path:
        nxt: list[Any] = []
        for tp in cur:
            if isinstance(tp, type) and issubclass(tp, BaseModel):
                if isinstance(part, str) and part in tp.model_fields:
                    nxt += _unwrap(tp.model_fields[part].annotation)
                continue
            origin = typing.get_origin(tp)
            args = typing.get_args(tp)
            if origin is dict and isinstance(part, str):
                nxt += _unwrap(args[1])
            elif origin is tuple and isinstance(part, int) and args:
                nxt += _unwrap(args[0])
        cur = nxt
    for tp in cur:
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            return tp
    return None


def _data_path(data: Any, loc: Iterable[Any]) -> tuple[KeyPath, bool]:
    """Return the part of pydantic's ``loc`` that indexes ``data``, and if it is complete."""
    out: list[str | int] = []
    cur = data
    for part in loc:
        if isinstance(cur, dict) and isinstance(part, str) and part in cur:
            out.append(part)
            cur = cur[part]
        elif isinstance(cur, list) and isinstance(part, int) and 0 <= part < len(cur):
            out.append(part)
            cur = cur[part]
        elif isinstance(cur, dict) and isinstance(part, str):
            return tuple(out) + (part,), False
        # else: a union tag or validator name, not part of the data
    return tuple(out), True


def structure(ctx: Collector, data: Any, model: type[BaseModel], root: KeyPath = ()) -> Any:
    """Validate ``data`` against ``model``; record errors; return the model or None."""
    if not isinstance(data, dict):
        ctx.err(root, "the document must be a mapping of keys (workspace, robots, ...)"
                if not root else "expected a mapping here",
                "see docs/spec-format.md for the layout of a spec file")
        return None
    try:
        return model.model_validate(data)
    except pydantic.ValidationError as exc:
        seen: set[tuple[KeyPath, str]] = set()
        for e in exc.errors(include_url=False):
            path, complete = _data_path(data, e["loc"])
            _record(ctx, seen, model, root, root + path, complete, e)
        return None


def _record(ctx: Collector, seen: set[tuple[KeyPath, str]], model: type[BaseModel],
            root: KeyPath, path: KeyPath, complete: bool, e: Any) -> None:
    """Record pydantic's error ``e`` at ``path``, once per path and kind."""
    kind = e["type"]
    if kind == "extra_forbidden":
        key = (path, kind)
        if key in seen:
            return
        seen.add(key)
        owner = _model_at(path[len(root):-1], model)
        allowed = sorted(owner.model_fields) if owner is not None else []
        ctx.err(path, f"unknown key {path[-1]!r}",
                did_you_mean(str(path[-1]), allowed,
                             f"allowed keys here: {', '.join(allowed)}" if allowed
                             else "remove it or check its spelling"), at_key=True)
    elif kind == "missing" or not complete:
        parent = path[:-1]
        key = (path, "missing")
        if key in seen:
            return
        seen.add(key)
        ctx.err(parent, f"missing key {path[-1]!r}"
                + (f" in {format_path(parent)}" if parent else ""),
                "add it; see docs/spec-format.md", at_key=True)
    else:
        key = (path, "value")
        if key in seen:
            return
        seen.add(key)
        msg = e["msg"].removeprefix("Value error, ")
        ctx.err(path, f"{msg} (got {short(e.get('input'))})",
                "see docs/spec-format.md for what this key takes")
